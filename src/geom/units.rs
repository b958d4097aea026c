use std::fmt;
use std::str::FromStr;

/// A length unit a contour file may be written in. Everything inside flatloft is in
/// millimetres; the original unit is kept for reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum LengthUnit {
    /// Millimetre (the default).
    #[default]
    Mm,
    /// Centimetre.
    Cm,
    /// Metre.
    M,
    /// Inch (25.4 mm exactly).
    In,
    /// Foot (304.8 mm exactly).
    Ft,
}

impl LengthUnit {
    /// Every unit, in the order they are listed to users.
    pub const ALL: [LengthUnit; 5] = [Self::Mm, Self::Cm, Self::M, Self::In, Self::Ft];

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

    /// The canonical short name (`mm`, `cm`, `m`, `in`, `ft`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Mm => "mm",
            Self::Cm => "cm",
            Self::M => "m",
            Self::In => "in",
            Self::Ft => "ft",
        }
    }

    /// The list of accepted names, for error messages.
    pub fn accepted() -> &'static str {
        "mm, cm, m, in, ft"
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LengthUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mm" | "millimeter" | "millimetre" | "millimeters" | "millimetres" => Ok(Self::Mm),
            "cm" | "centimeter" | "centimetre" | "centimeters" | "centimetres" => Ok(Self::Cm),
            "m" | "meter" | "metre" | "meters" | "metres" => Ok(Self::M),
            "in" | "inch" | "inches" | "\"" => Ok(Self::In),
            "ft" | "foot" | "feet" | "'" => Ok(Self::Ft),
            other => Err(format!("unknown length unit '{other}'; accepted: {}", Self::accepted())),
        }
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
        for u in LengthUnit::ALL {
            assert_eq!(u.name().parse::<LengthUnit>().unwrap(), u);
        }
    }
}
