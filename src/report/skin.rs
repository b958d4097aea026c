//! report.json: the serde model of a job's report.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Serialize;

use super::common::{Tool, round};
use crate::contour::Parsed;
use crate::flatten::StripPiece;
use crate::skin::Mesh;
use crate::skin::{FairOutcome, Skin};
use crate::verify::PieceFigures;

/// The whole report.
#[derive(Debug, Serialize, JsonSchema)]
pub struct Report {
    /// flatloft and its version.
    pub tool: Tool,
    /// The job's name.
    pub job: String,
    /// What was read.
    pub input: Input,
    /// The skinning stage.
    pub skin: SkinReport,
    /// Per curve.
    pub curves: Vec<CurveReport>,
    /// How the strips were flattened.
    pub flatten: FlattenSettings,
    /// The flattened pattern pieces, one per strip.
    pub pieces: Vec<super::flatten::Piece>,
    /// The files written for the job, in writing order (report.json, written last, is not listed).
    pub outputs: Vec<OutputFile>,
    /// How much of its sheet or roll each cutting file's layout uses, in profile order.
    pub sheets: Vec<SheetReport>,
    /// Stage durations in milliseconds (supplied by the caller's clock).
    pub timings_ms: BTreeMap<String, f64>,
    /// Warnings from reading.
    pub warnings: Vec<String>,
}

/// The flattening options of a job.
#[derive(Debug, Serialize, JsonSchema)]
pub struct FlattenSettings {
    /// l2 or minimax.
    pub objective: String,
    /// auto, or the fraction of the lower contour's length where annular strips are cut.
    pub cut: String,
}

impl FlattenSettings {
    /// The report's view of `o`.
    pub fn of(o: &crate::flatten::FlattenOptions) -> FlattenSettings {
        FlattenSettings {
            objective: o.objective.to_string(),
            cut: o.cut.to_string(),
        }
    }
}

/// One output file.
#[derive(Debug, Serialize, JsonSchema)]
pub struct OutputFile {
    /// Name inside the job's folder.
    pub file: String,
    /// The profile that wrote it (cutting files only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<String>,
    /// Its format: obj, dxf-astm, dxf-plate, svg, hpgl, png or html.
    pub format: String,
    /// Size.
    pub bytes: usize,
}

/// How much of its sheet or roll one cutting file's layout uses (millimetres, whatever the
/// model's unit: sheets are the machine's).
#[derive(Debug, Serialize, JsonSchema)]
pub struct SheetReport {
    /// The profile.
    pub profile: String,
    /// Its cutting file.
    pub file: String,
    /// The sheet's or roll's width the profile gives.
    pub sheet_width_mm: f64,
    /// The layout's width: the profile's, or more where a piece fits no way across.
    pub width_mm: f64,
    /// The length of sheet or roll the layout uses.
    pub length_mm: f64,
    /// Parts laid out.
    pub parts: usize,
    /// The area inside the parts' cut lines (their seam allowance included), mm².
    pub parts_area_mm2: f64,
    /// `parts_area_mm2 / (width_mm × length_mm)`: the fraction of the material used that
    /// becomes parts.
    pub utilisation: f64,
    /// The pieces no allowed turn fits across the sheet, split into parts that fit.
    pub splits: Vec<SplitReport>,
}

/// A piece split into parts to fit its sheet.
#[derive(Debug, Serialize, JsonSchema)]
pub struct SplitReport {
    /// The piece (`P7`).
    pub piece: String,
    /// Its parts (`P7-a`, `P7-b` …), across the piece in order.
    pub parts: Vec<String>,
    /// Why: the piece's least extent across the sheet among its allowed turns, cut line
    /// included, mm …
    pub across_mm: f64,
    /// … against the room across the sheet (its width less the spacing at both edges), mm.
    pub room_mm: f64,
    /// Where: each split line's two ends in the flat piece's own plane (as the flattening
    /// gives it, before the layout turns it), mm.
    pub lines: Vec<[[f64; 2]; 2]>,
}

impl SheetReport {
    /// The report's view of `s`.
    pub fn of(s: &crate::export::SheetUse) -> SheetReport {
        SheetReport {
            profile: s.profile.clone(),
            file: s.file.clone(),
            sheet_width_mm: round(s.sheet_width_mm, 6),
            width_mm: round(s.width_mm, 6),
            length_mm: round(s.length_mm, 6),
            parts: s.parts,
            parts_area_mm2: round(s.parts_area_mm2, 6),
            utilisation: round(s.utilisation(), 9),
            splits: s
                .splits
                .iter()
                .map(|p| SplitReport {
                    piece: p.piece.to_string(),
                    parts: p.parts.iter().map(ToString::to_string).collect(),
                    across_mm: round(p.across_mm, 6),
                    room_mm: round(p.room_mm, 6),
                    lines: p
                        .lines
                        .iter()
                        .map(|l| l.map(|q| [round(q.x(), 6), round(q.y(), 6)]))
                        .collect(),
                })
                .collect(),
        }
    }
}

impl OutputFile {
    /// The report's entry of a file written.
    pub fn of(f: &crate::export::OutputFile) -> OutputFile {
        OutputFile {
            file: f.name.clone(),
            profile: f.profile.clone(),
            format: f.format.clone(),
            bytes: f.bytes.len(),
        }
    }
}

/// The input.
#[derive(Debug, Serialize, JsonSchema)]
pub struct Input {
    /// File name as given.
    pub file: String,
    /// BLAKE3 hash of the input's bytes (hex): the job's identity in the hot folder.
    pub hash: String,
    /// Size of the input.
    pub bytes: usize,
    /// Format read.
    pub format: String,
    /// The file's length unit; every length in this report is in it.
    pub units: String,
    /// How the skinning order was decided.
    pub order: String,
}

/// Skinning figures.
#[derive(Debug, Serialize, JsonSchema)]
pub struct SkinReport {
    /// joint, independent or arclength.
    pub correspondence: String,
    /// Σ over patches of |∫∫K dA| of the chosen assembly.
    pub energy: f64,
    /// ∫∫|K| dA of the chosen assembly (Gauss image).
    pub total_abs_curvature: f64,
    /// Σ ∫∫K dA (signed; nearly fixed by the boundary, a check of the sign conventions).
    pub total_signed_curvature: f64,
    /// The energy of the equal arc-length pairing (computed every time).
    pub baseline_arclength_energy: f64,
    /// The energy of the independent per-strip optimum.
    pub baseline_independent_energy: f64,
    /// The energy of the joint optimum.
    pub joint_energy: f64,
    /// Largest angle between patch normals across shared edges, radians.
    pub g1_max_normal_jump_rad: f64,
    /// Largest distance of the surface's contour edges from the input, in the model's unit.
    pub interpolation_max_error: f64,
    /// Block-coordinate-descent sweeps.
    pub iterations: usize,
    /// Accepted moves.
    pub accepted_moves: usize,
    /// Patches.
    pub patches: usize,
    /// Patches of the chosen assembly that fail the fold rule (their flat triangle turns more
    /// than `max_fold_angle` from the surface's tangent plane at a corner): used only where
    /// no path avoids them. The surface may fold over there (0 for a clean skin).
    pub fold_patches: usize,
    /// Patches of the chosen assembly that turn inside out: somewhere inside, the normal
    /// `S_u × S_v` points against the corners' tangent planes, so the surface doubles back on
    /// itself (typically a sliver of a fan; 0 for a clean skin).
    pub inverted_patches: usize,
    /// Samples removed to undo patches that turned inside out in the first assembly (each one
    /// end of such a patch's contour edge; the lattice was then assembled again).
    pub pruned_samples: usize,
    /// The output mesh.
    pub mesh: MeshReport,
}

/// Mesh figures.
#[derive(Debug, Serialize, JsonSchema)]
pub struct MeshReport {
    /// Vertices.
    pub vertices: usize,
    /// Faces.
    pub faces: usize,
    /// Subdivisions per patch edge of the uniform grid.
    pub steps_per_patch_edge: usize,
    /// Vertices added to the grid where the surface bends faster than it follows (faces
    /// halved until their edges' sagitta is within the mesh tolerance).
    pub refined_vertices: usize,
    /// Boundary edges (0 only for a closed surface).
    pub boundary_edges: usize,
    /// Edges with more than two faces (0: manifold and watertight between strips).
    pub non_manifold_edges: usize,
}

/// One curve.
#[derive(Debug, Serialize, JsonSchema)]
pub struct CurveReport {
    /// Index in skinning order.
    pub index: usize,
    /// Name.
    pub name: String,
    /// Closed or open.
    pub closed: bool,
    /// Input points.
    pub input_points: usize,
    /// Adaptive samples.
    pub samples: usize,
    /// Length in the model's unit (of the input polyline).
    pub length: f64,
    /// Present when the curve was faired (`skin::fair`): the contour is then a B-spline
    /// within the fairing tolerance of the input points, not the curve through every one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub faired: Option<FairReport>,
}

/// What fairing did to one curve.
#[derive(Debug, Serialize, JsonSchema)]
pub struct FairReport {
    /// Control points of the fitted cubic B-spline.
    pub control_points: usize,
    /// Largest distance of an input point from the faired curve, in the model's unit.
    pub max_deviation: f64,
    /// The input's roughness: total variation of its discrete curvature over its sum.
    pub roughness: f64,
}

/// The input as given: its name and bytes, and how it was flattened.
#[derive(Clone, Copy, Debug)]
pub struct JobInput<'a> {
    /// File name as given.
    pub file: &'a str,
    /// Its bytes.
    pub bytes: &'a [u8],
    /// The flattening options in force.
    pub flatten: &'a crate::flatten::FlattenOptions,
}

/// Build the report (lengths converted to the model's unit, figures rounded to fixed decimals).
pub fn build(
    input: JobInput,
    parsed: &Parsed,
    skin: &Skin,
    mesh: &Mesh,
    pieces: &[StripPiece],
    figures: &[PieceFigures],
    timings_ms: BTreeMap<String, f64>,
) -> Report {
    let to_unit = 1.0 / parsed.set.unit.mm_per_unit();
    let (bad, boundary) = mesh.edge_report();
    let r9 = |v: f64| round(v, 9);
    Report {
        tool: Tool::THIS,
        job: parsed.set.name.clone(),
        input: Input {
            file: input.file.to_string(),
            hash: crate::contour::ContentHash::of(input.bytes).hex(),
            bytes: input.bytes.len(),
            format: parsed.format.to_string(),
            units: parsed.set.unit.to_string(),
            order: parsed.order.clone(),
        },
        skin: SkinReport {
            correspondence: skin.correspondence.to_string(),
            energy: r9(skin.chosen.energy),
            total_abs_curvature: r9(skin.total_abs_curvature),
            total_signed_curvature: r9(skin.total_signed_curvature),
            baseline_arclength_energy: r9(skin.energies.arclength),
            baseline_independent_energy: r9(skin.energies.independent),
            joint_energy: r9(skin.energies.joint),
            g1_max_normal_jump_rad: round(skin.g1_max_normal_jump, 12),
            interpolation_max_error: round(skin.interpolation_max_error * to_unit, 12),
            iterations: skin.iterations,
            accepted_moves: skin.accepted_moves,
            patches: skin.chosen.paths.iter().map(|p| p.steps.len()).sum(),
            fold_patches: skin.chosen.folds,
            inverted_patches: skin.inversions.len(),
            pruned_samples: skin.pruned_samples,
            mesh: MeshReport {
                vertices: mesh.positions.len(),
                faces: mesh.face_count(),
                steps_per_patch_edge: mesh.steps,
                refined_vertices: mesh.refined_vertices,
                boundary_edges: boundary,
                non_manifold_edges: bad,
            },
        },
        curves: parsed
            .set
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| CurveReport {
                index: i,
                name: c.name.clone(),
                closed: c.closed,
                input_points: c.points.len(),
                samples: skin.lattice.count(i),
                length: round(c.length() * to_unit, 6),
                faired: skin.fairing.get(i).and_then(FairOutcome::faired).map(|f| FairReport {
                    control_points: f.control_points,
                    max_deviation: round(f.max_deviation * to_unit, 9),
                    roughness: round(f.roughness, 6),
                }),
            })
            .collect(),
        flatten: FlattenSettings::of(input.flatten),
        pieces: pieces_report(pieces, figures, &skin.inversions, to_unit),
        outputs: Vec::new(),
        sheets: Vec::new(),
        timings_ms: timings_ms.into_iter().map(|(k, v)| (k, round(v, 3))).collect(),
        warnings: parsed
            .warnings
            .iter()
            .map(ToString::to_string)
            .chain(skin.fairing.iter().enumerate().filter_map(|(i, o)| {
                let FairOutcome::Unfitted(u) = o else { return None };
                let name = parsed.set.curves.get(i).map_or("", |c| c.name.as_str());
                Some(format!(
                    "curve {i} '{name}': its points are noisy (roughness {:.2}) but no B-spline keeps them within the fairing tolerance ({:.4} {}); the contour runs through every point (raise --fair-tol, or [skin] fair_tolerance)",
                    u.roughness,
                    u.tolerance * to_unit,
                    parsed.set.unit
                ))
            }))
            .chain(check_warnings(
                pieces,
                figures,
                &skin.inversions,
                to_unit,
                parsed.set.unit,
            ))
            .chain(floor_warnings(pieces, figures, skin))
            .collect(),
    }
}

/// How far above both its proven floor and the long-strip estimate a piece's principal strain
/// must be before it is called out. The floor bounds the disks inside the piece and the
/// estimate is linear plane-stress theory; a flattening of a surface that curves as its
/// sections demand stays within a few times the larger. An order of magnitude above both, the
/// strain comes from something else: the surface, the mesh or the solver.
const FLOOR_FACTOR: f64 = 10.0;

/// The least principal strain worth a warning: a millimetre in a metre, which a pattern's
/// fit shows.
const NOTICEABLE_STRAIN: f64 = 1e-3;

/// A warning per piece whose principal strain is far above what its curvature implies
/// ([`FLOOR_FACTOR`]), naming its strain, its floor and the likely cause.
fn floor_warnings<'a>(
    pieces: &'a [StripPiece],
    figures: &'a [PieceFigures],
    skin: &'a Skin,
) -> impl Iterator<Item = String> + 'a {
    pieces.iter().zip(figures).filter_map(move |(p, f)| {
        let strain = p.flat.distortion.principal_max;
        let expected = f.floor.strain.max(f.strip_estimate);
        if strain < NOTICEABLE_STRAIN || strain <= FLOOR_FACTOR * expected {
            return None;
        }
        let k = p.strip;
        let (signed, abs) = skin
            .patch_curvature
            .get(k)
            .map_or((0.0, 0.0), |ps| ps.iter().fold((0.0, 0.0), |(s, a), &(ks, ka)| (s + ks, a + ka)));
        let cause = if skin.inversions.iter().any(|i| i.strip == k) {
            "its patches turn inside out (see above)".to_string()
        } else if f.check.as_ref().is_some_and(|c| !c.agrees(p.flat.distortion.max_abs)) {
            "the piece's mesh does not follow the design surface (the check disagrees, see above)".to_string()
        } else if abs > 3.0 * signed.abs() {
            format!(
                "the surface between the sections wrinkles: its ∫∫|K| dA is {abs:.4}, {:.0} times its net ∫∫K dA of {signed:.4}, so curvature of both signs cancels inside its patches",
                abs / signed.abs().max(f64::MIN_POSITIVE)
            )
        } else {
            "a bend too concentrated for the floor's disks and the strip estimate to see (a stem, a chine's end), the piece's cut across it, or the solver's iteration limit".to_string()
        };
        Some(format!(
            "{}: its principal strain {strain:.4} is over {FLOOR_FACTOR} times what its curvature implies (proven floor {:.2e}, long-strip estimate {:.2e}); likely cause: {cause}",
            p.id(),
            f.floor.strain,
            f.strip_estimate,
        ))
    })
}

/// A warning per piece whose independent check does not confirm the solver's figures, and
/// per piece whose patches turn inside out (the most turned one named).
fn check_warnings<'a>(
    pieces: &'a [StripPiece],
    figures: &'a [PieceFigures],
    inversions: &'a [crate::skin::Inversion],
    to_unit: f64,
    unit: crate::geom::LengthUnit,
) -> impl Iterator<Item = String> + 'a {
    // a tenth of a millimetre in the model's unit
    let d = (1.0 - to_unit.log10()).ceil().max(1.0) as usize;
    let at = move |p: crate::geom::Point3| {
        let w = p.to_array().map(|x| x * to_unit);
        format!("({:.d$}, {:.d$}, {:.d$}) {unit}", w[0], w[1], w[2])
    };
    pieces.iter().zip(figures).flat_map(move |(p, f)| {
        let k = p.strip;
        let turned: Vec<&crate::skin::Inversion> = inversions.iter().filter(|i| i.strip == k).collect();
        let worst = turned.iter().min_by(|a, b| a.cos.total_cmp(&b.cos));
        let inverted = worst.map(|w| {
            format!(
                "{}: {} of the strip's patches turn inside out (the surface doubles back on itself), the most near {} (typically a sliver of a fan, a contour edge far shorter than its bridges with the tangent planes turning along it); the flat piece does not describe the surface there",
                p.id(),
                turned.len(),
                at(w.at)
            )
        });
        let check = f.check.as_ref().and_then(|c| {
            let solver = p.flat.distortion.max_abs;
            (!c.agrees(solver)).then(|| {
                // the same check mesh on the piece's own mesh says which of the two it is
                let agree = crate::flatten::AGREEMENT;
                let mut why = Vec::new();
                if (c.on_mesh_max_abs - solver).abs() > agree {
                    why.push(format!(
                        "the piece's edges miss the direction of the largest strain (on its own mesh the check already gives {:.4}; thin faces along the rulings measure little across them)",
                        c.on_mesh_max_abs
                    ));
                }
                if (c.distortion.max_abs - c.on_mesh_max_abs).abs() > agree || why.is_empty() {
                    why.push(format!(
                        "the surface bends faster than the piece's mesh follows (on its own mesh the check gives {:.4})",
                        c.on_mesh_max_abs
                    ));
                }
                if !turned.is_empty() {
                    why.push("the surface turns inside out there (see above)".into());
                }
                format!(
                    "{}: the independent check measures a max strain of {:.4} on the design surface against the solver's {:.4} (difference {:.4} > {}), worst near {}, so the solver's figures {} the piece's strain there: {}",
                    p.id(),
                    c.distortion.max_abs,
                    solver,
                    c.difference(solver),
                    agree,
                    at(c.worst_at),
                    if c.distortion.max_abs > solver { "understate" } else { "overstate" },
                    why.join("; "),
                )
            })
        });
        inverted.into_iter().chain(check)
    })
}

/// Report entries of the strip pieces and their computed figures.
fn pieces_report(
    pieces: &[StripPiece],
    figures: &[PieceFigures],
    inversions: &[crate::skin::Inversion],
    to_unit: f64,
) -> Vec<super::flatten::Piece> {
    pieces
        .iter()
        .zip(figures)
        .map(|(p, f)| {
            let k = p.strip;
            let mut entry = super::flatten::piece(
                p.id().to_string(),
                Some([k, k + 1]),
                &p.flat,
                p.mesh.faces.len(),
                to_unit,
            );
            let g = &f.geometry;
            entry.seam_mismatch = Some(round(f.seam_mismatch, 9));
            if let Some(c) = &p.cut {
                entry.cut_length = round(c.length * to_unit, 6);
                entry.cut = Some(super::flatten::Cut {
                    lower_sample: c.bridge.0,
                    upper_sample: c.bridge.1,
                    at: round(c.at, 6),
                    chosen: if c.auto { "auto" } else { "option" }.into(),
                    compared: c.compared,
                });
            }
            entry.rulings = p.rulings.len();
            entry.surface_deviation_max = Some(round(g.surface_deviation * to_unit, 9));
            entry.inverted_patches = Some(inversions.iter().filter(|i| i.strip == k).count());
            let mut floor = super::flatten::Floor::of(&f.floor, g.mean_curvature, to_unit);
            floor.strip_estimate = Some(round(f.strip_estimate, 9));
            floor.width = Some(round(g.width * to_unit, 6));
            let mut entry = entry.with_floor(floor);
            entry.check = f.check.as_ref().map(|c| super::flatten::Check {
                vertices: c.vertices,
                faces: c.faces,
                max_abs: round(c.distortion.max_abs, 9),
                rms: round(c.distortion.rms, 9),
                on_mesh_max_abs: round(c.on_mesh_max_abs, 9),
                max_abs_difference: round(c.difference(p.flat.distortion.max_abs), 9),
                tolerance: crate::flatten::AGREEMENT,
                agrees: c.agrees(p.flat.distortion.max_abs),
                worst_at: c.worst_at.to_array().map(|x| round(x * to_unit, 6)),
            });
            entry
        })
        .collect()
}
