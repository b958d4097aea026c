//! The outer shell: everything that touches the file system, the clock or the environment.
//! The one-shot commands in `main.rs` and the hot-folder service use it; the core
//! modules never do.

mod config;
mod debounce;
mod fs;
mod guard;
mod hotfolder;
mod names;
mod service;
mod worker;

pub use config::{Config, ConfigError, LogFormat, WatchMode, resolve_profiles};
pub use fs::{FsIncludes, InputPolicy, read_input};
pub use guard::Guard;
pub use service::run as serve_folder;
pub use worker::main as worker_main;

/// When a job's files are made, as `(dd-mm-yyyy, hh:mm:ss)` UTC for the cutting files that
/// state it: `SOURCE_DATE_EPOCH` (seconds since 1970, the reproducible-builds convention) when
/// it is set and valid, so that a rerun can give the same bytes; the clock otherwise.
pub fn creation_stamp() -> Option<(String, String)> {
    let secs = match std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
    {
        Some(s) => s,
        None => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .ok()?
            .as_secs()
            .try_into()
            .ok()?,
    };
    Some(stamp(secs))
}

/// `secs` since 1970-01-01 UTC as `(dd-mm-yyyy, hh:mm:ss)`.
fn stamp(secs: i64) -> (String, String) {
    let (days, rest) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let (year, month, day) = civil(days);
    (
        format!("{day:02}-{month:02}-{year:04}"),
        format!("{:02}:{:02}:{:02}", rest / 3600, rest % 3600 / 60, rest % 60),
    )
}

/// The proleptic Gregorian (year, month, day) of `days` since 1970-01-01: H. Hinnant's
/// `civil_from_days` ("chrono-Compatible Low-Level Date Algorithms").
pub fn civil(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(month <= 2), month, day)
}

#[cfg(test)]
mod tests {
    #[test]
    fn stamps_are_calendar_dates() {
        assert_eq!(super::stamp(0), ("01-01-1970".into(), "00:00:00".into()));
        // 2000-02-29 12:34:56 UTC, a leap day of a century leap year
        assert_eq!(super::stamp(951_827_696), ("29-02-2000".into(), "12:34:56".into()));
        assert_eq!(super::stamp(1_798_761_599), ("31-12-2026".into(), "23:59:59".into()));
        assert_eq!(super::stamp(-1), ("31-12-1969".into(), "23:59:59".into()));
    }
}
