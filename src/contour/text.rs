//! Small helpers shared by the text readers: UTF-8 decoding with a located error, numbers
//! with located errors, and the point-count limit.

use super::{ErrorKind, Located, Location, ReadResult};

/// The bytes as text, or a [`ErrorKind::NotText`] error naming the line of the first bad byte.
/// A UTF-8 byte-order mark is skipped.
pub(super) fn utf8(bytes: &[u8]) -> ReadResult<&str> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line = good.iter().filter(|b| **b == b'\n').count() + 1;
        Located::new(
            Location::Line(line),
            ErrorKind::NotText(format!(
                "invalid UTF-8 byte at offset {}; save the file as UTF-8 or ASCII",
                e.valid_up_to()
            )),
        )
    })
}

/// Lines with their 1-based numbers, without the line ending.
pub(super) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().map(|(i, l)| (i + 1, l))
}

/// A finite decimal number (`1.5`, `-2e-3`), with a located error otherwise.
pub(super) fn number(s: &str, at: Location) -> ReadResult<f64> {
    let t = s.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(Located::new(at, ErrorKind::NonFinite(format!("{v}")))),
        Err(_) => {
            let lower = t.to_ascii_lowercase();
            if ["nan", "inf", "-inf", "+inf", "infinity", "-infinity"].contains(&lower.as_str()) {
                Err(Located::new(at, ErrorKind::NonFinite(t.to_string())))
            } else {
                Err(Located::new(
                    at,
                    ErrorKind::NotANumber {
                        text: truncate(t, 40),
                        accepted: "a decimal number such as 12.5 or -3e-2",
                    },
                ))
            }
        }
    }
}

/// Shorten `s` for an error message.
pub(super) fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max).collect();
        t.push('…');
        t
    }
}

/// Counts points against the limit as a reader adds them.
#[derive(Clone, Debug)]
pub(super) struct PointBudget {
    count: usize,
    limit: usize,
}

impl PointBudget {
    /// A budget of `limit` points.
    pub(super) fn new(limit: usize) -> Self {
        PointBudget { count: 0, limit }
    }

    /// Points that may still be taken.
    pub(super) fn remaining(&self) -> usize {
        self.limit.saturating_sub(self.count)
    }

    /// The error for taking `n` more points than [`PointBudget::remaining`] allows.
    pub(super) fn overdrawn(&self, n: usize, at: Location) -> Located {
        Located::new(
            at,
            ErrorKind::TooManyPoints {
                count: self.count.saturating_add(n),
                limit: self.limit,
            },
        )
    }

    /// Take `n` points, or fail at `at`.
    pub(super) fn take(&mut self, n: usize, at: impl FnOnce() -> Location) -> ReadResult<()> {
        self.count = self.count.saturating_add(n);
        if self.count > self.limit {
            Err(Located::new(
                at(),
                ErrorKind::TooManyPoints {
                    count: self.count,
                    limit: self.limit,
                },
            ))
        } else {
            Ok(())
        }
    }
}

/// `key=value` pairs of `# flatloft: key=value key=value` header comments, with their lines.
/// Keys are lower-cased. Used by the table readers for what a CSV cannot carry (units, scale,
/// the direction of heights).
pub(super) fn directives(text: &str) -> Vec<(usize, String, String)> {
    let mut out = Vec::new();
    for (n, line) in numbered_lines(text) {
        let l = line.trim().trim_matches('"');
        let Some(rest) = l.strip_prefix('#') else {
            continue;
        };
        let Some(rest) = rest.trim_start().strip_prefix("flatloft:") else {
            continue;
        };
        for pair in rest.split([' ', ',', ';']).filter(|s| !s.is_empty()) {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            out.push((n, k.trim().to_ascii_lowercase(), v.trim().to_string()));
        }
    }
    out
}

/// Parse a boolean cell (`true/false`, `yes/no`, `1/0`, `closed/open`).
pub(super) fn boolean(s: &str) -> Option<bool> {
    match s.trim().to_ascii_lowercase().as_str() {
        "true" | "yes" | "1" | "closed" | "y" | "t" => Some(true),
        "false" | "no" | "0" | "open" | "n" | "f" => Some(false),
        _ => None,
    }
}
