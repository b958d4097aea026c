//! schema/contours.schema.json says what the JSON reader accepts: the same keys, the same
//! units, and the bundled JSON example satisfies it.

use flatloft::geom::LengthUnit;
use serde_json::Value;

use crate::common::{read_str, root};

fn schema() -> Value {
    serde_json::from_str(&std::fs::read_to_string(root().join("schema/contours.schema.json")).unwrap()).unwrap()
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v["properties"].as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn schema_matches_the_reader() {
    let s = schema();
    assert_eq!(keys(&s), ["curves", "name", "units"]);
    assert_eq!(keys(&s["$defs"]["curve"]), ["closed", "name", "points"]);
    let units: Vec<&str> = s["properties"]["units"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u.as_str().unwrap())
        .collect();
    let ours: Vec<String> = <LengthUnit as clap::ValueEnum>::value_variants()
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(units, ours);
    // every key the schema lists is accepted by the reader
    let doc = r#"{"name": "n", "units": "cm", "_c": 1, "curves": [
        {"name": "a", "closed": false, "points": [[0,0,0],[1,0,0]], "_x": null},
        {"points": [[0,1,0],[1,1,0]]}]}"#;
    read_str("s.json", doc).unwrap();
}

/// A minimal check of a document against this schema's structure (types, required keys,
/// additional properties, enums, array lengths) — enough for the shapes the schema uses.
fn conforms(doc: &Value, schema: &Value, root: &Value) -> Result<(), String> {
    if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
        let name = r.trim_start_matches("#/$defs/");
        return conforms(doc, &root["$defs"][name], root);
    }
    if let Some(e) = schema.get("enum")
        && !e.as_array().unwrap().contains(doc)
    {
        return Err(format!("{doc} not in {e}"));
    }
    match schema.get("type").and_then(Value::as_str) {
        Some("object") => {
            let o = doc.as_object().ok_or("not an object")?;
            for r in schema.get("required").and_then(Value::as_array).into_iter().flatten() {
                if !o.contains_key(r.as_str().unwrap()) {
                    return Err(format!("missing {r}"));
                }
            }
            for (k, v) in o {
                match schema["properties"].get(k) {
                    Some(s) => conforms(v, s, root)?,
                    None if k.starts_with('_') => {}
                    None => return Err(format!("unknown key {k}")),
                }
            }
        }
        Some("array") => {
            let a = doc.as_array().ok_or("not an array")?;
            let len = a.len() as u64;
            if schema.get("minItems").and_then(Value::as_u64).is_some_and(|n| len < n) {
                return Err("too short".into());
            }
            if schema.get("maxItems").and_then(Value::as_u64).is_some_and(|n| len > n) {
                return Err("too long".into());
            }
            for v in a {
                conforms(v, &schema["items"], root)?;
            }
        }
        Some("string") if !doc.is_string() => return Err("not a string".into()),
        Some("boolean") if !doc.is_boolean() => return Err("not a boolean".into()),
        Some("number") if !doc.is_number() => return Err("not a number".into()),
        _ => {}
    }
    Ok(())
}

#[test]
fn bundled_json_example_conforms_to_the_schema() {
    let s = schema();
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("watch/examples/cone_ellipses.json")).unwrap())
            .unwrap();
    conforms(&doc, &s, &s).unwrap();
    let bad: Value = serde_json::json!({"curves": [{"points": [[0, 0]]}]});
    assert!(conforms(&bad, &s, &s).is_err());
}
