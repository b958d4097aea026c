//! # flatloft
//!
//! Turns ordered 3D contour curves (ship stations, plank laps, airfoil sections, body
//! girths) into flat cutting patterns: it skins the curves with G1 curved triangular patches
//! whose assembly is chosen to be as developable as possible, flattens each strip into one
//! pattern piece with a checked distortion report, and writes the cutting files.
//!
//! The stages, in the order a job runs them ([`pipeline::process`] is the table of
//! contents):
//!
//! - [`geom`]: points, vectors, units, tolerances, B-splines;
//! - [`contour`]: every input format read into one validated [`contour::ContourSet`];
//! - [`skin`]: the patches, their assembly by dynamic programming, the tessellation;
//! - [`flatten`]: one pattern piece per strip, its distortion and strain floors;
//! - [`verify`]: the independent check of every piece, and refinement where it disagrees;
//! - [`nest`]: parts laid out on a strip as short as the search finds (jagua-rs answers the
//!   collision questions), and the `flatloft nest` command's instances and files;
//! - [`export`]: the cutting files (DXF, SVG, HP-GL), the surface and the strain map;
//! - [`report`]: report.json, report.html and the other reports' types;
//! - [`daemon`]: the shell (files, clock, hot folder, workers); the rest never touches them.
//!
//! ```
//! use flatloft::contour::{NoIncludes, Source};
//! use flatloft::pipeline::{self, NoClock, PipelineConfig};
//!
//! // a truncated cone: two circles, a developable surface between them
//! let mut csv = String::from("curve,x_mm,y_mm,z_mm,closed\n");
//! for (curve, r, z) in [("base", 300.0, 0.0), ("top", 200.0, 250.0)] {
//!     for i in 0..32 {
//!         let t = i as f64 / 32.0 * std::f64::consts::TAU;
//!         csv += &format!("{curve},{},{},{z},true\n", r * t.cos(), r * t.sin());
//!     }
//! }
//! let cfg = PipelineConfig::default();
//! let job = pipeline::process(csv.as_bytes(), &Source::new("cone.csv"), &mut NoIncludes, &cfg, &mut NoClock)?;
//! // one piece, which unrolls without strain
//! assert_eq!(job.report.pieces.len(), 1);
//! assert!(job.report.pieces[0].principal_strain_max < 1e-3);
//! // and every cutting file, the surface, the strain map and the reports
//! let names: Vec<&str> = job.files.iter().map(|(name, _)| name.as_str()).collect();
//! assert!(names.contains(&"plates.dxf") && names.ends_with(&["report.html", "report.json"]));
//! # Ok::<(), flatloft::pipeline::JobError>(())
//! ```
//!
//! ARCHITECTURE.md has the code map, the dependency graph and the invariants.

pub mod contour;
pub mod daemon;
pub mod export;
pub mod flatten;
pub mod geom;
pub mod nest;
pub mod pipeline;
pub mod report;
pub mod skin;
pub mod verify;
