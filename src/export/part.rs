//! What a part says about itself in the cutting files: its id, how many to cut and of which
//! side, and the plate data a shipyard marks beside it. The figures come from the flattening
//! and its check ([`crate::verify`]); the wording is the writers' concern and lives here, once
//! for every format.

use crate::contour::ContourSet;
use crate::flatten::{PieceId, StripPiece};
use crate::verify::PieceFigures;

/// How a plate is formed after cutting, from the sign of its Gaussian curvature.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Forming {
    /// Developable within 0.1 %: rolled, nothing shrunk.
    RollOnly,
    /// K > 0: the flat plate's edges are too long and are shrunk by line heating.
    ShrinkEdges,
    /// K < 0: its middle is too long and is shrunk.
    ShrinkMiddle,
}

/// The measured facts of one piece that its plate data states.
#[derive(Clone, Debug, PartialEq)]
pub struct PartFacts {
    /// The job (style) name.
    pub job: String,
    /// The names of the two contour curves the piece lies between.
    pub between: [String; 2],
    /// The flat piece's area, mm².
    pub area_mm2: f64,
    /// The largest principal strain of the flattening.
    pub max_strain: f64,
    /// The strain no flattening can go below (Milnor's geodesic-disk bound).
    pub floor_strain: f64,
    /// How the plate is formed.
    pub forming: Forming,
    /// The least and greatest y of the input points of the two curves: which side of the
    /// plane of symmetry the piece is designed on.
    pub y_range: [f64; 2],
}

/// Which side of the design's plane of symmetry (y = 0, with x forward, y to port or to the
/// wearer's left, z up) a part is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Wholly at y ≥ 0: port, or left.
    Port,
    /// Wholly at y ≤ 0: starboard, or right.
    Starboard,
    /// The design is one half of a symmetric whole: the part is cut as a pair, once as drawn
    /// and once mirrored.
    Both,
    /// Crosses y = 0: one part on the centre line.
    Centre,
}

impl Side {
    /// The plate shop's word (`SIDE:` in PARTDATA).
    pub fn plate(self) -> &'static str {
        match self {
            Side::Port => "PORT",
            Side::Starboard => "STBD",
            Side::Both => "BOTH",
            Side::Centre => "CENTRE",
        }
    }

    /// The cutting room's word (a garment piece's annotation; `PAIR L+R`: cut once as drawn
    /// and once mirrored).
    pub fn garment(self) -> &'static str {
        match self {
            Side::Port => "LEFT",
            Side::Starboard => "RIGHT",
            Side::Both => "PAIR L+R",
            Side::Centre => "CENTRE",
        }
    }

    /// Parts to cut per pattern: two of a pair.
    pub fn multiplicity(self) -> u32 {
        if self == Side::Both { 2 } else { 1 }
    }
}

/// A part's identity: its piece, and which part of it when the piece was split to fit its
/// sheet (written `P7` for a whole piece, `P7-a`, `P7-b` … for the parts of a split one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PartId {
    /// The piece.
    pub piece: PieceId,
    /// Which part of the split piece (0 for `a`), or `None` for the whole piece.
    pub split: Option<u16>,
}

impl PartId {
    /// The whole piece.
    pub fn whole(piece: PieceId) -> PartId {
        PartId { piece, split: None }
    }

    /// The `k`-th part of this piece (0 for `a`).
    pub fn part(self, k: usize) -> PartId {
        PartId {
            piece: self.piece,
            split: Some(u16::try_from(k).unwrap_or(u16::MAX)),
        }
    }
}

impl std::fmt::Display for PartId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.split {
            None => write!(f, "{}", self.piece),
            Some(k) if k < 26 => write!(f, "{}-{}", self.piece, char::from(b'a' + k as u8)),
            Some(k) => write!(f, "{}-{}", self.piece, k + 1),
        }
    }
}

/// One piece's identity and data, as every file writes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The id marked on the part and named in every file.
    pub id: PartId,
    /// Parts to cut (the profile's quantity, twice over for a pair).
    pub quantity: u32,
    /// Which side.
    pub side: Side,
    /// The measured facts (`None` outside a job, for example in tests of the layout).
    pub facts: Option<PartFacts>,
}

/// Longest PARTDATA value, characters: a longer one (a long job or curve name) is cut, so that
/// the data block stays small enough to sit inside its plate.
pub(super) const VALUE_MAX: usize = 40;

fn value(s: &str) -> String {
    if s.chars().count() <= VALUE_MAX {
        return s.to_string();
    }
    let mut t: String = s.chars().take(VALUE_MAX - 3).collect();
    t.push_str("...");
    t
}

/// A level in mm: up to 3 decimals, trailing zeros dropped (1000, 62.5).
pub(super) fn mm(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" { "0".into() } else { t.into() }
}

/// Most levels a PARTDATA line lists one by one; more are given as a range.
const LEVELS_LISTED: usize = 6;

/// `x = 1000, 2000 mm`, or `x = 1000 TO 9000 MM EVERY 1000` when there are many.
pub(super) fn levels(axis: &str, levels: &[f64], spacing: f64) -> String {
    if levels.len() > LEVELS_LISTED {
        let (first, last) = (levels[0], levels[levels.len() - 1]);
        format!("{axis} = {} TO {} MM EVERY {}", mm(first), mm(last), mm(spacing))
    } else {
        let list: Vec<String> = levels.iter().map(|&v| mm(v)).collect();
        format!("{axis} = {} MM", list.join(", "))
    }
}

impl Part {
    /// The shipyard's `KEY: VALUE` lines for this part (PARTDATA), before the marked lines'
    /// levels.
    pub fn plate_data(&self) -> Vec<String> {
        let mut out = vec![
            format!("PLATE: {}", self.id),
            format!("QUANTITY: {}", self.quantity),
            format!("SIDE: {}", self.side.plate()),
        ];
        if let Some(f) = &self.facts {
            let forming = match f.forming {
                Forming::RollOnly => "ROLL ONLY (DEVELOPABLE WITHIN 0.1%)",
                Forming::ShrinkEdges => "CONTRACTION: SHRINK EDGES (K > 0)",
                Forming::ShrinkMiddle => "CONTRACTION: SHRINK MIDDLE (K < 0)",
            };
            out.extend([
                format!("JOB: {}", value(&f.job)),
                format!("BETWEEN: {}", value(&format!("{} / {}", f.between[0], f.between[1]))),
                format!("AREA: {:.4} M2", f.area_mm2 / 1e6),
                format!("MAX_STRAIN: {:.4}%", f.max_strain * 100.0),
                format!("STRAIN_FLOOR: {:.4}% (MILNOR)", f.floor_strain * 100.0),
                format!("FORMING: {forming}"),
            ]);
        }
        out.push("UNITS: MM".into());
        out
    }

    /// The garment piece's system text (ASTM D6673 piece text, in the block on layer 1).
    pub fn garment_text(&self) -> Vec<String> {
        vec![
            format!("Piece Name: {}", self.id),
            format!("Quantity: {}", self.quantity),
            format!("Annotation: {}", self.side.garment()),
        ]
    }
}

/// The measured facts each part's plate data states, one per piece.
pub(super) fn facts(job: &str, set: &ContourSet, pieces: &[StripPiece], figures: &[PieceFigures]) -> Vec<PartFacts> {
    pieces
        .iter()
        .zip(figures)
        .map(|(p, f)| {
            let k = p.strip;
            let d = &p.flat.distortion;
            let name = |i: usize| set.curves.get(i).map(|c| c.name.clone()).unwrap_or_default();
            let forming = if d.max_abs < 1e-3 {
                Forming::RollOnly
            } else if f.geometry.mean_curvature > 0.0 {
                Forming::ShrinkEdges
            } else {
                Forming::ShrinkMiddle
            };
            let y = |i: usize| set.curves.get(i).map(|c| c.bbox()).map(|b| [b.min.0.y, b.max.0.y]);
            let y_range = [y(k), y(k + 1)]
                .into_iter()
                .flatten()
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, b| {
                    [r[0].min(b[0]), r[1].max(b[1])]
                });
            PartFacts {
                job: job.to_string(),
                between: [name(k), name(k + 1)],
                y_range,
                area_mm2: d.area_2d,
                max_strain: d.max_abs,
                floor_strain: f.floor.strain,
                forming,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_listed_or_ranged() {
        assert_eq!(levels("x", &[1000.0, 2000.0], 1000.0), "x = 1000, 2000 MM");
        let many: Vec<f64> = (1..=9).map(|k| k as f64 * 250.0).collect();
        assert_eq!(levels("z", &many, 250.0), "z = 250 TO 2250 MM EVERY 250");
        assert_eq!(mm(62.5), "62.5");
        assert_eq!(mm(-0.0001), "0");
    }

    #[test]
    fn long_values_are_cut() {
        assert_eq!(value(&"a".repeat(100)).len(), VALUE_MAX);
        assert_eq!(value("short"), "short");
    }
}
