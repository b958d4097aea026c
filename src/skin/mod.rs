//! Stage 2: skinning — adaptive sampling, G1 curved triangular patches and their jointly
//! optimal assembly (../shared/paper/method.md).

pub mod curvature;
pub mod curve;
pub mod patch;
pub mod sampling;
