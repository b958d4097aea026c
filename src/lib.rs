//! # flatloft
//!
//! Turns ordered 3D contour curves (ship stations, plank laps, airfoil sections, body
//! girths) into flat cutting patterns.
//!
//! ```text
//!  contour file ──► contour ──► skin ──► flatten ──► report ──► export ──► DXF / SVG / PNG / JSON
//!   (bytes)        (validated   (G1 patches,  (pattern   (metrics)   (writers)
//!                   ContourSet)  optimal       pieces)
//!                                assembly)
//! ```
//!
//! The core (every module but `daemon` and the binary) does no file, clock or environment
//! access: it works on bytes and values. See ARCHITECTURE.md for the code map and invariants.
//!
//! Today the pipeline reads and validates contours ([`contour`]); the later stages are built
//! in the order above.

pub mod contour;
pub mod daemon;
pub mod export;
pub mod flatten;
pub mod geom;
pub mod pipeline;
pub mod report;
pub mod skin;
pub mod verify;
