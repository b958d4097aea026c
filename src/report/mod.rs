//! Report models: the serde types written as JSON. Geometry types do not derive `Serialize`;
//! this module converts into these types, so the report format can change without touching
//! the algorithms.

pub mod flatten;
pub mod html;
pub mod inspect;
pub mod skin;
