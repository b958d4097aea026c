//! Closed sets of named choices (options, formats, units): each is an enum deriving clap's
//! `ValueEnum`, whose names (and aliases) are the ones the command line, the config file and
//! the reports use, so a choice's names are written once, on its variants.

use clap::ValueEnum;

/// A name that is none of a choice's.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} '{given}'; accepted: {accepted}")]
pub struct UnknownName {
    /// What was being named (`length unit`, `format`).
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The accepted names, comma-separated.
    pub accepted: String,
}

/// The choice named `s` (case and surrounding blanks ignored; aliases accepted).
pub fn parse_choice<T: ValueEnum>(what: &'static str, s: &str) -> Result<T, UnknownName> {
    T::from_str(s.trim(), true).map_err(|_| UnknownName {
        what,
        given: s.to_string(),
        accepted: accepted::<T>(),
    })
}

/// The name of `v`.
pub fn choice_name<T: ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// Every choice's name, comma-separated, in declaration order.
pub fn accepted<T: ValueEnum>() -> String {
    T::value_variants()
        .iter()
        .map(choice_name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `Display` as the choice's name, for enums deriving `ValueEnum`.
macro_rules! display_as_choice {
    ($($t:ty),*) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(&$crate::geom::choice_name(self))
            }
        }
    )*};
}

pub(crate) use display_as_choice;
