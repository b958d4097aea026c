//! The flattening part of report.json: one entry per pattern piece.

use schemars::JsonSchema;
use serde::Serialize;

use super::common::{Tool, round};
use crate::flatten::DiskFloor;
use crate::flatten::Flat;

/// Strain figures (edge strain l2d/l3d − 1).
#[derive(Debug, Serialize, JsonSchema)]
pub struct Strain {
    /// Largest stretch.
    pub max_stretch: f64,
    /// Largest compression (positive).
    pub max_compression: f64,
    /// Largest |strain|.
    pub max_abs: f64,
    /// Mean |strain| over edges.
    pub mean_abs: f64,
    /// RMS over edges.
    pub rms: f64,
    /// Area-weighted mean |strain|.
    pub area_weighted_mean: f64,
    /// Fraction of the area whose triangles grew.
    pub area_fraction_stretched: f64,
}

/// Min and max.
#[derive(Debug, Serialize, JsonSchema)]
pub struct Range {
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// Mean and max.
#[derive(Debug, Serialize, JsonSchema)]
pub struct MeanMax {
    /// Mean.
    pub mean: f64,
    /// Largest.
    pub max: f64,
}

/// One pattern piece.
#[derive(Debug, Serialize, JsonSchema)]
pub struct Piece {
    /// Piece id (`P<K>`, the id every file of the job uses).
    pub id: String,
    /// The two curves the piece lies between, when it comes from a strip.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strip: Option<[usize; 2]>,
    /// 3D area, in the model's unit squared.
    pub area_3d: f64,
    /// 2D area.
    pub area_2d: f64,
    /// Length of the 2D outline (the cut length without seam allowance).
    pub perimeter_2d: f64,
    /// Edge strain.
    pub strain: Strain,
    /// Per-triangle area ratio A2/A3.
    pub area_ratio: Range,
    /// Corner-angle change, degrees.
    pub angle_change_deg: MeanMax,
    /// Largest Jacobian σ1/σ2.
    pub sigma_ratio_max: f64,
    /// Largest principal strain, max(σ1 − 1, 1 − σ2) over the triangles: the strain the floor
    /// bounds. It is at least every edge's |strain|, and well above it in needle triangles.
    pub principal_strain_max: f64,
    /// Flipped triangles (0 for a cuttable piece).
    pub flipped_triangles: usize,
    /// Triangles squeezed below a millionth of their 3D area (0 for a cuttable piece).
    pub collapsed_triangles: usize,
    /// Crossing outline segments (0 for a cuttable piece).
    pub boundary_self_intersections: usize,
    /// Solver iterations: local/global steps plus Newton steps (for an annular piece, those of
    /// the chosen cut's fit and of the final solve).
    pub iterations: usize,
    /// Mesh size.
    pub vertices: usize,
    /// Mesh size.
    pub faces: usize,
    /// Largest relative difference of a seam's 2D length between this piece and the
    /// neighbour that shares it (absent for a single mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seam_mismatch: Option<f64>,
    /// 3D length of the cut that opened an annular strip (0 when none was needed).
    pub cut_length: f64,
    /// The bridge an annular strip was cut open along (absent when none was needed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut: Option<Cut>,
    /// Rulings (bending lines) kept on the piece.
    pub rulings: usize,
    /// Largest distance of the piece's mesh from the G1 surface (face centroids), model unit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface_deviation_max: Option<f64>,
    /// Patches of the strip that turn inside out (see the skin's `inverted_patches`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inverted_patches: Option<usize>,
    /// Lower bounds and estimates of the max strain.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor: Option<Floor>,
    /// `principal_strain_max / floor.milnor`, never below 1 (absent when the bound is 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_over_floor: Option<f64>,
    /// The independent check: the flat piece remeshed by a refined constrained Delaunay
    /// triangulation, its nodes lifted onto the design surface, measured again.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<Check>,
}

/// The CDT check of a piece.
#[derive(Debug, Serialize, JsonSchema)]
pub struct Check {
    /// Vertices of the check mesh.
    pub vertices: usize,
    /// Triangles of the check mesh.
    pub faces: usize,
    /// Its largest |edge strain|.
    pub max_abs: f64,
    /// Its RMS edge strain.
    pub rms: f64,
    /// Its largest |edge strain| with its nodes on the piece's own mesh instead of the design
    /// surface: where the check disagrees, this says why. Near the solver's max strain, the
    /// piece's mesh does not follow the surface; far from it as well, the piece's edges miss
    /// the direction of the largest strain.
    pub on_mesh_max_abs: f64,
    /// |check max − solver max|.
    pub max_abs_difference: f64,
    /// The largest `max_abs_difference` at which the check confirms the solver's figures
    /// (`flatten::AGREEMENT`).
    pub tolerance: f64,
    /// `max_abs_difference <= tolerance`: the solver's strain figures hold on the design
    /// surface, not only on the piece's mesh.
    pub agrees: bool,
    /// Centroid of the check's most strained triangle, in the model's unit: where to look when
    /// the two disagree.
    pub worst_at: [f64; 3],
}

/// Where an annular strip was cut open: along one bridge (a ruling) between its contours.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct Cut {
    /// The bridge's sample on the lower contour (index in `curves[K].samples`).
    pub lower_sample: u32,
    /// The bridge's sample on the upper contour.
    pub upper_sample: u32,
    /// Its lower end as a fraction of the lower contour's length from the first sample.
    pub at: f64,
    /// `auto` (the lowest max strain of `compared` evenly spaced bridges) or `option`
    /// (the fraction given with `--cut`).
    pub chosen: String,
    /// How many bridges were compared.
    pub compared: usize,
}

/// What physics allows (see `flatten::floor`).
#[derive(Debug, Serialize, JsonSchema)]
pub struct Floor {
    /// The best lower bound found on the max principal strain of any flattening of the piece's
    /// mesh: Milnor's argument on a geodesic disk of radius `disk_radius` about `disk_centre`
    /// inside the piece, with the disk's rim length bounded through its angle defects
    /// (Fiala–Hartman), or its area where all of them are negative. 0 when no disk gives one.
    pub milnor: f64,
    /// The curvature of a disk of constant curvature with the same bound, per model unit
    /// squared: positive from the rim form, negative from the area form (0 when none).
    pub disk_curvature: f64,
    /// Radius of the disk, model unit.
    pub disk_radius: f64,
    /// Centre of the disk (a mesh vertex), model unit.
    pub disk_centre: [f64; 3],
    /// Mean Gaussian curvature, per model unit squared: the G1 surface's (Gauss image / area)
    /// for a strip piece, Σ angle defects / area for a mesh given to `flatloft flatten`.
    pub mean_curvature: f64,
    /// |K̄| w²/16 with the mean curvature: an estimate for a long strip, not a bound (strip
    /// pieces only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strip_estimate: Option<f64>,
    /// Median width between the piece's two contours, model unit (strip pieces only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
}

impl Floor {
    /// The floor of a flattening from its disk bound (no strip estimate), in the model's unit.
    pub fn of(disk: &DiskFloor, mean_curvature: f64, to_unit: f64) -> Floor {
        Floor {
            milnor: round(disk.strain, 9),
            disk_curvature: round(disk.curvature / (to_unit * to_unit), 12),
            disk_radius: round(disk.radius * to_unit, 6),
            disk_centre: disk.centre.0.to_array().map(|x| round(x * to_unit, 6)),
            mean_curvature: round(mean_curvature / (to_unit * to_unit), 12),
            strip_estimate: None,
            width: None,
        }
    }
}

impl Piece {
    /// Attach a floor and the ratio of the principal strain to it.
    pub fn with_floor(mut self, floor: Floor) -> Piece {
        self.max_over_floor = (floor.milnor > 0.0).then(|| round(self.principal_strain_max / floor.milnor, 6));
        self.floor = Some(floor);
        self
    }
}

/// Length of the flat outline.
fn outline_length(flat: &Flat) -> f64 {
    let b = &flat.disk.boundary;
    let n = b.len();
    (0..n)
        .map(|i| flat.uv[b[i] as usize].distance(flat.uv[b[(i + 1) % n] as usize]))
        .sum()
}

/// Report entry of a flattened piece; areas converted with `to_unit` (model unit per mm).
pub fn piece(id: String, strip: Option<[usize; 2]>, flat: &Flat, faces: usize, to_unit: f64) -> Piece {
    let d = &flat.distortion;
    let r = |v: f64| round(v, 9);
    let a = to_unit * to_unit;
    Piece {
        id,
        strip,
        area_3d: round(d.area_3d * a, 9),
        area_2d: round(d.area_2d * a, 9),
        perimeter_2d: round(outline_length(flat) * to_unit, 9),
        strain: Strain {
            max_stretch: r(d.max_stretch),
            max_compression: r(d.max_compression),
            max_abs: r(d.max_abs),
            mean_abs: r(d.mean_abs),
            rms: r(d.rms),
            area_weighted_mean: r(d.area_weighted_mean),
            area_fraction_stretched: r(d.area_fraction_stretched),
        },
        area_ratio: Range {
            min: r(d.area_ratio_min),
            max: r(d.area_ratio_max),
        },
        angle_change_deg: MeanMax {
            mean: r(d.angle_change_mean_deg),
            max: r(d.angle_change_max_deg),
        },
        sigma_ratio_max: r(d.sigma_ratio_max),
        principal_strain_max: r(d.principal_max),
        flipped_triangles: d.flipped_triangles,
        collapsed_triangles: d.collapsed_triangles,
        boundary_self_intersections: d.boundary_self_intersections,
        iterations: flat.iterations,
        vertices: flat.uv.len(),
        faces,
        seam_mismatch: None,
        cut_length: 0.0,
        cut: None,
        rulings: 0,
        surface_deviation_max: None,
        inverted_patches: None,
        floor: None,
        max_over_floor: None,
        check: None,
    }
}

/// report.json of `flatloft flatten`.
#[derive(Debug, Serialize, JsonSchema)]
pub struct FlattenReport {
    /// flatloft and its version.
    pub tool: Tool,
    /// The input mesh.
    pub input: String,
    /// Unit of the mesh's coordinates.
    pub units: String,
    /// l2 or minimax.
    pub objective: String,
    /// The piece.
    pub pieces: Vec<Piece>,
}
