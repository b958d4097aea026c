//! What every report states: the tool that wrote it, and figures rounded so that the output
//! is the same on every platform.

use schemars::JsonSchema;
use serde::Serialize;

/// Round to a fixed number of decimals so that output is stable across platforms.
pub fn round(v: f64, decimals: i32) -> f64 {
    let f = 10f64.powi(decimals);
    let r = (v * f).round() / f;
    if r == 0.0 { 0.0 } else { r }
}

/// Tool identity.
#[derive(Debug, Serialize, JsonSchema)]
pub struct Tool {
    /// "flatloft".
    pub name: &'static str,
    /// Crate version.
    pub version: &'static str,
}

impl Tool {
    /// This build of flatloft.
    pub const THIS: Tool = Tool {
        name: "flatloft",
        version: env!("CARGO_PKG_VERSION"),
    };
}
