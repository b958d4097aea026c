//! A nesting instance: a strip of fixed width and the items to cut from it, each a simple
//! polygon with a demand and its allowed orientations.
//!
//! Read from the JSON that jagua-rs and the ESICUP collection's copies use: `name`,
//! `strip_height` (the strip's fixed width), and `items[]` with `id`, `demand`, `shape`
//! (`{"type": "simple_polygon", "data": [[x, y], …]}`) and the orientations, either as
//! `allowed_orientations` (degrees; omitted or `[0]` for none) or as jagua-rs 2's
//! `orientation.rotation` (`discrete` angles, a `stepped` step or `continuous`) with
//! `reflection_axes`.

use serde::Deserialize;

use crate::geom::Point2;

/// Most items (counted with their demand) one instance may ask for: the nesting's cost grows
/// with them, so a larger instance is refused before any is placed.
pub const MAX_ITEMS: usize = 5_000;

/// Most vertices of one item's outline.
pub const MAX_VERTICES: usize = 10_000;

/// How an item may be turned.
#[derive(Clone, Debug, PartialEq)]
pub enum Rotations {
    /// These angles, degrees.
    Discrete(Vec<f64>),
    /// Any angle.
    Continuous,
}

/// One item of an instance.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// The instance's id of the item.
    pub id: u64,
    /// How many copies to cut.
    pub demand: usize,
    /// The outline as given, counter-clockwise or not (closed implicitly).
    pub polygon: Vec<Point2>,
    /// The angles it may be turned by.
    pub rotations: Rotations,
    /// Whether it may also be cut mirrored (across its local y axis).
    pub mirror: bool,
}

impl Item {
    /// The outline's area (absolute).
    pub fn area(&self) -> f64 {
        crate::nest::polygon_area(&self.polygon)
    }
}

/// A strip packing instance.
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    /// Its name (the output folder's).
    pub name: String,
    /// The strip's fixed width (y from 0 to it); the length along x is what the nesting
    /// minimises.
    pub strip_width: f64,
    /// Least distance between parts, and between a part and the strip's edges.
    pub spacing: f64,
    /// The items.
    pub items: Vec<Item>,
}

impl Instance {
    /// Σ area × demand.
    pub fn item_area(&self) -> f64 {
        self.items.iter().map(|i| i.area() * i.demand as f64).sum()
    }

    /// Copies over all items.
    pub fn copies(&self) -> usize {
        self.items.iter().map(|i| i.demand).sum()
    }
}

/// Why an instance is refused, and where.
#[derive(Debug, thiserror::Error)]
pub enum InstanceError {
    /// Not JSON of the accepted shape.
    #[error(
        "line {line}, column {column}: {message}; an instance is {{\"name\", \"strip_height\", \"items\": [{{\"id\", \"demand\", \"shape\": {{\"type\": \"simple_polygon\", \"data\": [[x, y], ...]}}, \"allowed_orientations\": [deg, ...]}}]}}"
    )]
    Json {
        /// Line of the error.
        line: usize,
        /// Column.
        column: usize,
        /// serde's message.
        message: String,
    },
    /// An item that cannot be nested.
    #[error("item {id}: {why}")]
    Item {
        /// The item's id.
        id: u64,
        /// What is wrong.
        why: String,
    },
    /// The strip.
    #[error("`strip_height` (the strip's width) is {0}; it must be a positive finite number")]
    Strip(f64),
    /// No item has a demand.
    #[error("no item has a positive `demand`")]
    Empty,
    /// Too large to nest within the limits.
    #[error("{count} {what}, over the limit of {limit}")]
    TooLarge {
        /// What was counted.
        what: &'static str,
        /// How many.
        count: usize,
        /// The limit.
        limit: usize,
    },
}

#[derive(Deserialize)]
struct RawInstance {
    name: String,
    strip_height: f64,
    #[serde(default)]
    min_item_separation: f64,
    items: Vec<RawItem>,
}

#[derive(Deserialize)]
struct RawItem {
    id: u64,
    demand: u64,
    shape: RawShape,
    #[serde(default)]
    allowed_orientations: Option<Vec<f64>>,
    #[serde(default)]
    orientation: Option<RawOrientation>,
}

#[derive(Deserialize)]
#[serde(tag = "type", content = "data", rename_all = "snake_case")]
enum RawShape {
    SimplePolygon(Vec<[f64; 2]>),
}

#[derive(Deserialize)]
struct RawOrientation {
    rotation: RawRotation,
    #[serde(default)]
    reflection_axes: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
enum RawRotation {
    Discrete { angles: Vec<f64> },
    Stepped { step: f64 },
    Continuous {},
}

/// Read an instance from its JSON.
pub fn read_instance(bytes: &[u8]) -> Result<Instance, InstanceError> {
    let raw: RawInstance = serde_json::from_slice(bytes).map_err(|e| InstanceError::Json {
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    if !(raw.strip_height.is_finite() && raw.strip_height > 0.0) {
        return Err(InstanceError::Strip(raw.strip_height));
    }
    let spacing = raw.min_item_separation;
    let mut items = Vec::with_capacity(raw.items.len());
    let mut copies = 0usize;
    for r in raw.items {
        let bad = |why: String| InstanceError::Item { id: r.id, why };
        let RawShape::SimplePolygon(points) = r.shape;
        if points.len() > MAX_VERTICES {
            return Err(bad(format!(
                "{} vertices, over the limit of {MAX_VERTICES}",
                points.len()
            )));
        }
        let mut polygon: Vec<Point2> = points.into_iter().map(Point2::from).collect();
        if polygon.len() > 3 && polygon.first() == polygon.last() {
            polygon.pop();
        }
        if polygon.len() < 3 || polygon.iter().any(|p| !p.is_finite()) {
            return Err(bad("the outline needs 3 or more finite points".into()));
        }
        if crate::nest::polygon_area(&polygon) <= 0.0 {
            return Err(bad("the outline has no area".into()));
        }
        let (rotations, mirror) = match (r.orientation, r.allowed_orientations) {
            (Some(o), _) => {
                let rot = match o.rotation {
                    RawRotation::Discrete { angles } => Rotations::Discrete(angles),
                    RawRotation::Stepped { step } if step > 0.0 && step <= 360.0 => {
                        let count = (360.0 / step).round() as usize;
                        Rotations::Discrete((0..count).map(|i| i as f64 * 360.0 / count as f64).collect())
                    }
                    RawRotation::Stepped { step } => return Err(bad(format!("rotation step {step}: need (0, 360]"))),
                    RawRotation::Continuous {} => Rotations::Continuous,
                };
                (rot, !o.reflection_axes.is_empty())
            }
            (None, Some(angles)) if !angles.is_empty() => (Rotations::Discrete(angles), false),
            (None, _) => (Rotations::Discrete(vec![0.0]), false),
        };
        if let Rotations::Discrete(a) = &rotations
            && (a.is_empty() || a.iter().any(|x| !x.is_finite()))
        {
            return Err(bad("the rotations must be finite angles, at least one".into()));
        }
        let demand = usize::try_from(r.demand).unwrap_or(usize::MAX);
        copies = copies.saturating_add(demand);
        if copies > MAX_ITEMS {
            return Err(InstanceError::TooLarge {
                what: "items to place",
                count: copies,
                limit: MAX_ITEMS,
            });
        }
        if demand > 0 {
            items.push(Item {
                id: r.id,
                demand,
                polygon,
                rotations,
                mirror,
            });
        }
    }
    if items.is_empty() {
        return Err(InstanceError::Empty);
    }
    Ok(Instance {
        name: raw.name,
        strip_width: raw.strip_height,
        spacing,
        items,
    })
}
