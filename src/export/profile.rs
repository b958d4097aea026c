//! Output profiles: what one cutting machine wants, as data. A profile is a TOML file
//! (templates/profiles/*.toml ships the built-in ones, which are also compiled in); users add
//! their own and select them with `--profile NAME|FILE.toml` or per hot folder. Unknown keys
//! are refused, and an error names the key and the line.

use serde::Deserialize;

/// The file format a profile writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// DXF R12 in the ASTM D6673 / AAMA layout, Gerber-safe (see `super::dxf::write_astm`).
    DxfAstm,
    /// DXF R12 with flat entities on CUT/MARK/BEND/PARTDATA layers (see `super::dxf::write_plate`).
    DxfPlate,
    /// SVG in mm for laser cutters (see `super::svg::write`).
    Svg,
    /// HP-GL for pen plotters and cutters (see `super::hpgl::write`).
    Hpgl,
}

crate::geom::display_as_choice!(Format);

/// Colours of the SVG operations (shop-specific: red cut / blue mark is common, some shops cut blue).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Colors {
    /// Cut lines.
    pub cut: String,
    /// Marking lines: match marks, grain line, bending lines.
    pub mark: String,
    /// Engraved text.
    pub engrave: String,
}

impl Default for Colors {
    fn default() -> Self {
        Colors {
            cut: "#ff0000".into(),
            mark: "#0000ff".into(),
            engrave: "#000000".into(),
        }
    }
}

/// Pens (tools) of an HP-GL plotter or cutter.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pens {
    /// Tool for cut lines.
    pub cut: u8,
    /// Tool for marking lines.
    pub mark: u8,
    /// Tool for text.
    pub text: u8,
    /// Plotter units per mm (40 for HP-GL's 0.025 mm unit).
    pub units_per_mm: f64,
    /// End with `PG;` (some cutters need the page command to lift the pen and finish).
    pub page_feed: bool,
}

impl Default for Pens {
    fn default() -> Self {
        Pens {
            cut: 1,
            mark: 2,
            text: 2,
            units_per_mm: 40.0,
            page_feed: false,
        }
    }
}

/// One output profile.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Name used with `--profile` and in reports.
    pub name: String,
    /// What the profile is for.
    #[serde(default)]
    pub description: String,
    /// File format.
    pub format: Format,
    /// Output file name inside the job folder.
    pub file: String,
    /// Sheet (material roll or plate stock) width, mm.
    #[serde(default = "defaults::sheet_width")]
    pub sheet_width_mm: f64,
    /// Space between pieces and around the sheet, mm.
    #[serde(default = "defaults::spacing")]
    pub spacing_mm: f64,
    /// Turn each piece so its long axis runs along the sheet.
    #[serde(default = "defaults::yes")]
    pub rotate_to_fit: bool,
    /// Arc length between match marks (notches) along shared seams, mm (0: none).
    #[serde(default = "defaults::mark_spacing")]
    pub mark_spacing_mm: f64,
    /// Length of a match mark, mm.
    #[serde(default = "defaults::mark_length")]
    pub mark_length_mm: f64,
    /// Largest text height, mm: the marked id's cap height where the part has room for it.
    #[serde(default = "defaults::text_height")]
    pub text_height_mm: f64,
    /// Smallest text height, mm: the least cap height of any line on a part (a plate's data
    /// lines, under its larger marked id). A part with no room for its text at this height
    /// gets it beside it, with a leader and a warning (default: a quarter of
    /// `text_height_mm`).
    #[serde(default)]
    pub min_text_height_mm: Option<f64>,
    /// The design is one half of a symmetric whole (y = 0 its plane of symmetry): when all
    /// of it lies on one side of that plane, every piece is cut as a mirrored pair.
    #[serde(default)]
    pub pairs: bool,
    /// Seam allowance, mm: the cut line is offset outward by it and the piece's own outline
    /// becomes the sew line (0: cut on the outline).
    #[serde(default)]
    pub seam_allowance_mm: f64,
    /// Draw the rulings (bending or roll lines) at least this far apart, mm (0: none).
    #[serde(default)]
    pub ruling_spacing_mm: f64,
    /// Mark station (frame) lines, where the surface crosses the planes x = k · this, mm in
    /// the model's axes (0: none).
    #[serde(default)]
    pub station_spacing_mm: f64,
    /// Mark waterlines, where the surface crosses the planes z = k · this, mm (0: none).
    #[serde(default)]
    pub waterline_spacing_mm: f64,
    /// Marking lines (stations, waterlines) stop this far short of the part's edge, mm
    /// (AVEVA's MARKGAP), so that each lies inside its part and the marker never crosses the
    /// cut.
    #[serde(default = "defaults::mark_gap")]
    pub mark_gap_mm: f64,
    /// Pieces to cut of each pattern (garment `Quantity:`).
    #[serde(default = "defaults::quantity")]
    pub quantity: u32,
    /// SVG colours.
    #[serde(default)]
    pub colors: Colors,
    /// HP-GL pens.
    #[serde(default)]
    pub pens: Pens,
    /// How the parts are laid out on the sheet.
    #[serde(default)]
    pub nest: NestRules,
}

/// How a profile lays its parts out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Nested on the roll or bed: as short a length as the search finds within the budget.
    Nest,
    /// Shelves of the sheet's width, tallest first: quick, and wasteful.
    Shelf,
}

crate::geom::display_as_choice!(Method);

/// The turns a nested part may take, measured from its grain: a part's grain (the principal
/// axis of its outline, along which the grain line is drawn) runs along the roll at 0°.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Turns {
    /// Grain along the roll only.
    Fixed,
    /// Grain along the roll, either way (0° and 180°): fabric with a nap-free weave.
    Half,
    /// Quarter turns (0°, 90°, 180°, 270°).
    Quarter,
    /// Any angle.
    Any,
}

crate::geom::display_as_choice!(Turns);

/// The profile's nesting rules (`[nest]`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NestRules {
    /// Nested or shelved.
    pub method: Method,
    /// The turns a part may take (with `method = "nest"`; a shelf layout turns by
    /// `rotate_to_fit`).
    pub rotations: Turns,
    /// With fixed, half or quarter turns, each turn may also be off by up to this much, degrees
    /// (a marker's tilt): tried at −t, −t/2, 0, t/2, t.
    pub tolerance_deg: f64,
    /// Collision evaluations the search may spend: a fixed amount of work, so that the same
    /// job gives the same file on any machine under any load.
    pub budget: u64,
    /// Seed of the search's random choices.
    pub seed: u64,
}

impl Default for NestRules {
    fn default() -> Self {
        NestRules {
            method: Method::Nest,
            rotations: Turns::Any,
            tolerance_deg: 0.0,
            budget: 50_000,
            seed: 1,
        }
    }
}

impl NestRules {
    /// The turns allowed, degrees from the grain along the roll; `None` for any angle.
    pub fn angles(&self) -> Option<Vec<f64>> {
        let base: &[f64] = match self.rotations {
            Turns::Fixed => &[0.0],
            Turns::Half => &[0.0, 180.0],
            Turns::Quarter => &[0.0, 90.0, 180.0, 270.0],
            Turns::Any => return None,
        };
        let t = self.tolerance_deg;
        let tilts: &[f64] = if t > 0.0 { &[-1.0, -0.5, 0.0, 0.5, 1.0] } else { &[0.0] };
        Some(base.iter().flat_map(|b| tilts.iter().map(move |k| b + k * t)).collect())
    }
}

/// Most collision evaluations a profile may give its nesting: about a minute of work.
pub(super) const MAX_NEST_BUDGET: u64 = 50_000_000;

mod defaults {
    pub(super) fn sheet_width() -> f64 {
        1200.0
    }
    pub(super) fn spacing() -> f64 {
        10.0
    }
    pub(super) fn yes() -> bool {
        true
    }
    pub(super) fn mark_spacing() -> f64 {
        100.0
    }
    pub(super) fn mark_length() -> f64 {
        5.0
    }
    pub(super) fn text_height() -> f64 {
        8.0
    }
    pub(super) fn mark_gap() -> f64 {
        2.0
    }
    pub(super) fn quantity() -> u32 {
        1
    }
}

/// The built-in profiles, compiled in from templates/profiles/.
pub const BUILT_IN: [(&str, &str); 4] = [
    (
        "garment-astm",
        include_str!("../../templates/profiles/garment-astm.toml"),
    ),
    (
        "shipyard-plate",
        include_str!("../../templates/profiles/shipyard-plate.toml"),
    ),
    ("laser-svg", include_str!("../../templates/profiles/laser-svg.toml")),
    (
        "plotter-hpgl",
        include_str!("../../templates/profiles/plotter-hpgl.toml"),
    ),
];

/// A profile that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct ProfileError {
    /// Where the profile came from (a file or `built-in NAME`).
    pub origin: String,
    /// What is wrong, naming the key.
    pub message: String,
}

impl Profile {
    /// Parse and check a profile's TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Profile, ProfileError> {
        let err = |message: String| ProfileError {
            origin: origin.to_string(),
            message,
        };
        let p: Profile = toml::from_str(text).map_err(|e| err(e.to_string().trim_end().to_string()))?;
        let positive = [
            ("sheet_width_mm", p.sheet_width_mm),
            ("text_height_mm", p.text_height_mm),
            ("mark_length_mm", p.mark_length_mm),
            ("pens.units_per_mm", p.pens.units_per_mm),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(format!("key `{key}` must be a positive number of mm, found {v}")));
            }
        }
        if let Some(m) = p.min_text_height_mm
            && !(m.is_finite() && m > 0.0 && m <= p.text_height_mm)
        {
            return Err(err(format!(
                "key `min_text_height_mm` must be a positive number of mm no larger than `text_height_mm` ({}), found {m}",
                p.text_height_mm
            )));
        }
        let non_negative = [
            ("spacing_mm", p.spacing_mm),
            ("mark_spacing_mm", p.mark_spacing_mm),
            ("seam_allowance_mm", p.seam_allowance_mm),
            ("ruling_spacing_mm", p.ruling_spacing_mm),
            ("station_spacing_mm", p.station_spacing_mm),
            ("waterline_spacing_mm", p.waterline_spacing_mm),
            ("mark_gap_mm", p.mark_gap_mm),
        ];
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(err(format!("key `{key}` must be 0 or more, found {v}")));
            }
        }
        let name_ok = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !name_ok(&p.name) {
            return Err(err(format!(
                "key `name` must be letters, digits, `-`, `_` or `.`, found {:?}",
                p.name
            )));
        }
        if !name_ok(&p.file) || p.file.starts_with('.') || p.file == "report.json" || p.file == "surface.obj" {
            return Err(err(format!(
                "key `file` must be a plain file name (letters, digits, `-`, `_`, `.`) other than the job's own files, found {:?}",
                p.file
            )));
        }
        if !(p.nest.tolerance_deg.is_finite() && (0.0..=45.0).contains(&p.nest.tolerance_deg)) {
            return Err(err(format!(
                "key `nest.tolerance_deg` must be from 0 to 45 degrees, found {}",
                p.nest.tolerance_deg
            )));
        }
        if p.nest.budget == 0 || p.nest.budget > MAX_NEST_BUDGET {
            return Err(err(format!(
                "key `nest.budget` must be from 1 to {MAX_NEST_BUDGET} collision evaluations, found {}",
                p.nest.budget
            )));
        }
        if p.quantity == 0 {
            return Err(err("key `quantity` must be at least 1".into()));
        }
        for (key, c) in [
            ("colors.cut", &p.colors.cut),
            ("colors.mark", &p.colors.mark),
            ("colors.engrave", &p.colors.engrave),
        ] {
            let hex = c.len() == 7 && c.starts_with('#') && c[1..].chars().all(|h| h.is_ascii_hexdigit());
            if !hex {
                return Err(err(format!(
                    "key `{key}` must be a colour like \"#ff0000\", found {c:?}"
                )));
            }
        }
        Ok(p)
    }

    /// The smallest text height, mm.
    pub fn min_text_height(&self) -> f64 {
        self.min_text_height_mm.unwrap_or(self.text_height_mm / 4.0)
    }

    /// The built-in profile called `name`.
    pub fn built_in(name: &str) -> Option<Profile> {
        BUILT_IN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, t)| Profile::parse(t, &format!("built-in profile {n}")).expect("built-in profiles are valid"))
    }

    /// Every built-in profile, in the order of [`BUILT_IN`].
    pub fn all_built_in() -> Vec<Profile> {
        BUILT_IN.iter().filter_map(|(n, _)| Profile::built_in(n)).collect()
    }
}

/// Check that a set of profiles writes distinct files.
pub fn check_distinct(profiles: &[Profile]) -> Result<(), ProfileError> {
    for (i, p) in profiles.iter().enumerate() {
        if let Some(q) = profiles[..i].iter().find(|q| q.file == p.file) {
            return Err(ProfileError {
                origin: format!("profile {}", p.name),
                message: format!(
                    "writes `{}`, as profile {} does; give one of them another `file`",
                    p.file, q.name
                ),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_profiles_parse_and_write_distinct_files() {
        let all = Profile::all_built_in();
        assert_eq!(all.len(), 4);
        for (p, (n, _)) in all.iter().zip(BUILT_IN) {
            assert_eq!(p.name, n);
        }
        check_distinct(&all).unwrap();
    }

    #[test]
    fn errors_name_the_key() {
        let base = "name = \"x\"\nformat = \"svg\"\nfile = \"x.svg\"\n";
        let e = Profile::parse(&format!("{base}sheet_widht_mm = 3\n"), "my.toml").unwrap_err();
        assert!(
            e.to_string().contains("sheet_widht_mm") && e.to_string().contains("my.toml"),
            "{e}"
        );
        let e = Profile::parse(&format!("{base}sheet_width_mm = -3\n"), "my.toml").unwrap_err();
        assert!(e.to_string().contains("`sheet_width_mm`"), "{e}");
        let e = Profile::parse(&format!("{base}[colors]\ncut = \"red\"\n"), "my.toml").unwrap_err();
        assert!(e.to_string().contains("colors.cut"), "{e}");
        let e = Profile::parse("name = \"x\"\nformat = \"pdf\"\nfile = \"x.pdf\"\n", "my.toml").unwrap_err();
        assert!(e.to_string().contains("format"), "{e}");
        let e = Profile::parse("name = \"x\"\nformat = \"svg\"\nfile = \"../x.svg\"\n", "my.toml").unwrap_err();
        assert!(e.to_string().contains("`file`"), "{e}");
    }
}
