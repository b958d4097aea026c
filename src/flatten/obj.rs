//! Reading a triangle mesh from Wavefront OBJ (`v` and `f`; `v/vt/vn` index forms and
//! negative indices accepted; polygons split into fans), for `flatloft flatten`.

use crate::geom::Point3;

use super::TriMesh;

/// Read `v`/`f` of an OBJ file; an error names the line.
pub fn read(bytes: &[u8], file: &str) -> Result<TriMesh, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("{file}: not UTF-8 text (byte {})", e.valid_up_to()))?;
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let n = n + 1;
        let l = line.split('#').next().unwrap_or("").trim();
        let mut it = l.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it
                    .take(3)
                    .map(|s| s.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("{file}: line {n}: 'v' needs three numbers"))?;
                if c.len() != 3 || c.iter().any(|v| !v.is_finite()) {
                    return Err(format!("{file}: line {n}: 'v' needs three finite numbers"));
                }
                positions.push(Point3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let mut idx = Vec::new();
                for tok in it {
                    let i: i64 = tok
                        .split('/')
                        .next()
                        .unwrap_or("")
                        .parse()
                        .map_err(|_| format!("{file}: line {n}: '{tok}' is not a vertex index"))?;
                    let k = if i > 0 { i - 1 } else { positions.len() as i64 + i };
                    if k < 0 || k >= positions.len() as i64 {
                        return Err(format!(
                            "{file}: line {n}: vertex index {i} is out of range ({} vertices so far)",
                            positions.len()
                        ));
                    }
                    idx.push(k as u32);
                }
                if idx.len() < 3 {
                    return Err(format!("{file}: line {n}: a face needs at least 3 vertices"));
                }
                for k in 1..idx.len() - 1 {
                    faces.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if faces.is_empty() {
        return Err(format!("{file}: no 'f' faces: flatten needs a triangle mesh"));
    }
    Ok(TriMesh { positions, faces })
}
