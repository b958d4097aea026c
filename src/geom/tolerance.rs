/// One notion of "near" (after truck's `Tolerance`): an absolute length in millimetres
/// plus a relative part scaled by a reference size (usually the model's bounding-box
/// diagonal). Two lengths are the same when they differ by less than
/// `abs_mm + rel * size`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Absolute part, millimetres.
    pub abs_mm: f64,
    /// Relative part, a fraction of the reference size.
    pub rel: f64,
}

impl Tolerance {
    /// Points closer than this are the same point: 1 nm, or 1e-9 of the model size.
    pub const DEFAULT: Tolerance = Tolerance {
        abs_mm: 1e-6,
        rel: 1e-9,
    };

    /// The tolerance as a length for a model of size `size_mm`.
    pub fn at_size(self, size_mm: f64) -> f64 {
        self.abs_mm + self.rel * size_mm.abs()
    }
}

impl Default for Tolerance {
    fn default() -> Self {
        Self::DEFAULT
    }
}
