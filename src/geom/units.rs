use std::str::FromStr;

use super::choice::{UnknownName, parse_choice};

/// A length unit a contour file may be written in. Everything inside flatloft is in
/// millimetres; the original unit is kept for reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum LengthUnit {
    /// Millimetre (the default).
    #[default]
    #[value(
        alias = "millimeter",
        alias = "millimetre",
        alias = "millimeters",
        alias = "millimetres"
    )]
    Mm,
    /// Centimetre.
    #[value(
        alias = "centimeter",
        alias = "centimetre",
        alias = "centimeters",
        alias = "centimetres"
    )]
    Cm,
    /// Metre.
    #[value(alias = "meter", alias = "metre", alias = "meters", alias = "metres")]
    M,
    /// Inch (25.4 mm exactly).
    #[value(alias = "inch", alias = "inches", alias = "\"")]
    In,
    /// Foot (304.8 mm exactly).
    #[value(alias = "foot", alias = "feet", alias = "'")]
    Ft,
}

impl LengthUnit {
    /// Millimetres in one of this unit.
    pub fn mm_per_unit(self) -> f64 {
        match self {
            Self::Mm => 1.0,
            Self::Cm => 10.0,
            Self::M => 1000.0,
            Self::In => 25.4,
            Self::Ft => 304.8,
        }
    }
}

crate::geom::display_as_choice!(LengthUnit);

impl FromStr for LengthUnit {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        parse_choice("length unit", s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_convert() {
        assert_eq!("M".parse::<LengthUnit>().unwrap(), LengthUnit::M);
        assert_eq!("inches".parse::<LengthUnit>().unwrap().mm_per_unit(), 25.4);
        assert!("furlong".parse::<LengthUnit>().is_err());
        for u in <LengthUnit as clap::ValueEnum>::value_variants() {
            assert_eq!(u.to_string().parse::<LengthUnit>().unwrap(), *u);
        }
    }
}
