//! `<input>.error.json`: why the hot folder moved an input to failed/, written beside it.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Why an input failed (`schema/error.schema.json`). The keys are in alphabetical order, the
/// order existing readers of these files expect.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ErrorReport {
    /// The input's name in failed/: its name as dropped, or a free variant of it
    /// (`bad.csv.1`) when that was taken.
    pub failed_as: Option<String>,
    /// The input's name as dropped.
    pub file: String,
    /// `blake3:` and the hex hash of the input's bytes; null when they could not be read.
    pub hash: Option<String>,
    /// What went wrong, naming the file and, where there is one, the line or entity.
    pub message: String,
    /// The stage that failed: `input` (not a regular file), `read`, `skin`, `flatten`,
    /// `export`, `write`, `internal`, or the service's `crash`, `timeout`, `memory`.
    pub stage: String,
    /// When, UTC, `YYYY-MM-DDTHH:MM:SSZ`.
    pub time: String,
    /// When, seconds since 1970.
    pub time_unix: u64,
}
