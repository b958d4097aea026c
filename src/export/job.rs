//! Every output file of one job but the reports: the surface, each profile's cutting file
//! and the strain map, written into memory in parallel (they are independent of each other)
//! and listed in that order.

use super::{ExportOptions, Format, Profile, dxf, heatmap, hpgl, obj, part, sheet, svg};
use crate::contour::ContourSet;
use crate::flatten::StripPiece;
use crate::skin::Mesh;
use crate::verify::PieceFigures;

/// What a job's files are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct JobParts<'a> {
    /// The job's name (safe as a folder name), written into the files' titles.
    pub job: &'a str,
    /// The contours read.
    pub set: &'a ContourSet,
    /// The surface's mesh the pieces come from.
    pub mesh: &'a Mesh,
    /// The flattened pieces, one per strip.
    pub pieces: &'a [StripPiece],
    /// Their check's figures, one per piece.
    pub figures: &'a [PieceFigures],
}

/// One file written into memory.
#[derive(Clone, Debug)]
pub struct OutputFile {
    /// Its name in the job's folder.
    pub name: String,
    /// Its contents.
    pub bytes: Vec<u8>,
    /// The profile it was written for (cutting files only).
    pub profile: Option<String>,
    /// Its format's name.
    pub format: String,
}

/// The files, and what the HTML report shows of them.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// In writing order: surface.obj, the cutting files in profile order, strain.png.
    pub files: Vec<OutputFile>,
    /// The profiles' warnings (pieces wider than the sheet, text set beside a part).
    pub warnings: Vec<String>,
    /// The pattern drawn as SVG, and the name of its profile: the first SVG profile's file,
    /// or the built-in laser-svg profile's drawing when no SVG profile was chosen.
    pub pattern: (String, String),
    /// The strain at the map's colour scale's end.
    pub strain_end: f64,
    /// How much of its sheet each cutting file's layout uses, in profile order.
    pub sheets: Vec<SheetUse>,
}

/// How much of its sheet or roll one cutting file's layout uses (millimetres).
#[derive(Clone, Debug, PartialEq)]
pub struct SheetUse {
    /// The profile.
    pub profile: String,
    /// Its file.
    pub file: String,
    /// The sheet's or roll's width the profile gives.
    pub sheet_width_mm: f64,
    /// The layout's width: the profile's, or more where a piece fits no way across.
    pub width_mm: f64,
    /// The length of sheet or roll the layout uses.
    pub length_mm: f64,
    /// Parts laid out.
    pub parts: usize,
    /// The area inside the parts' cut lines (their seam allowance included).
    pub parts_area_mm2: f64,
    /// The pieces split into parts to fit the sheet.
    pub splits: Vec<super::SplitPiece>,
}

impl SheetUse {
    /// The parts' area over the area used (`width_mm × length_mm`): the fraction of the
    /// material that becomes parts.
    pub fn utilisation(&self) -> f64 {
        let used = self.width_mm * self.length_mm;
        if used > 0.0 { self.parts_area_mm2 / used } else { 0.0 }
    }

    fn of(sheet: &sheet::Sheet, profile: &Profile) -> SheetUse {
        SheetUse {
            profile: profile.name.clone(),
            file: profile.file.clone(),
            sheet_width_mm: profile.sheet_width_mm,
            width_mm: sheet.width,
            length_mm: sheet.height,
            parts: sheet.pieces.len(),
            parts_area_mm2: sheet.pieces.iter().map(|d| super::signed_area(&d.cut).abs()).sum(),
            splits: sheet.splits.clone(),
        }
    }
}

/// Writing an output failed.
#[derive(Debug, thiserror::Error)]
#[error("writing {output} failed: {message}")]
pub struct ExportError {
    /// The output's file name.
    pub output: String,
    /// Why.
    pub message: String,
}

impl ExportError {
    /// Writing `output` failed for `why`.
    pub fn new(output: &str, why: impl std::fmt::Display) -> ExportError {
        ExportError {
            output: output.into(),
            message: why.to_string(),
        }
    }
}

impl Outputs {
    /// The strain map's PNG (the last file).
    pub fn strain_png(&self) -> &[u8] {
        self.files.last().map_or(&[], |f| &f.bytes)
    }
}

/// Writes the surface, the cutting file of each of `opts.profiles` and the strain map.
pub fn write_outputs(parts: JobParts<'_>, opts: &ExportOptions) -> Result<Outputs, ExportError> {
    use rayon::prelude::*;
    let JobParts { job, pieces, .. } = parts;
    let facts = part::facts(job, parts.set, pieces, parts.figures);
    let has_svg = opts.profiles.iter().any(|p| p.format == Format::Svg);
    let surface = || {
        let mut buf = Vec::new();
        obj::write_surface(&mut buf, parts.mesh, parts.set.unit, job, pieces)
            .map_err(|e| ExportError::new("surface.obj", e))
            .map(|()| buf)
    };
    let cutting_file = |profile: &Profile| cutting_file(pieces, &facts, profile, job, opts);
    let strain_map = || {
        let preview = Profile::built_in("laser-svg").expect("built in");
        let sheet = sheet::build_picture(pieces, &preview).map_err(|e| ExportError::new("strain.png", e))?;
        let pattern = if has_svg {
            None
        } else {
            let mut buf = Vec::new();
            svg::write(&mut buf, &sheet, &preview.colors, &format!("flatloft {job}"))
                .map_err(|e| ExportError::new("report.html", e))?;
            Some((String::from_utf8_lossy(&buf).into_owned(), preview.name.clone()))
        };
        let (png, end) = heatmap::render(pieces, &sheet).map_err(|e| ExportError::new("strain.png", e))?;
        Ok::<_, ExportError>((png, end, pattern))
    };
    let (surface, (cutting, strain)) = rayon::join(surface, || {
        rayon::join(
            || {
                opts.profiles
                    .par_iter()
                    .map(cutting_file)
                    .collect::<Result<Vec<_>, _>>()
            },
            strain_map,
        )
    });
    let (cutting, (strain_png, strain_end, preview_pattern)) = (cutting?, strain?);
    let mut files = vec![OutputFile {
        name: "surface.obj".into(),
        bytes: surface?,
        profile: None,
        format: "obj".into(),
    }];
    let mut pattern = preview_pattern;
    let mut warnings = Vec::new();
    let mut sheets = Vec::new();
    for (profile, (bytes, wide, usage)) in opts.profiles.iter().zip(cutting) {
        warnings.extend(wide);
        sheets.push(usage);
        if profile.format == Format::Svg && pattern.is_none() {
            pattern = Some((String::from_utf8_lossy(&bytes).into_owned(), profile.name.clone()));
        }
        files.push(OutputFile {
            name: profile.file.clone(),
            bytes,
            profile: Some(profile.name.clone()),
            format: profile.format.to_string(),
        });
    }
    files.push(OutputFile {
        name: "strain.png".into(),
        bytes: strain_png,
        profile: None,
        format: "png".into(),
    });
    Ok(Outputs {
        files,
        warnings,
        pattern: pattern.unwrap_or_default(),
        strain_end,
        sheets,
    })
}

/// One profile's cutting file, and its warnings.
fn cutting_file(
    pieces: &[StripPiece],
    facts: &[part::PartFacts],
    profile: &Profile,
    job: &str,
    opts: &ExportOptions,
) -> Result<(Vec<u8>, Vec<String>, SheetUse), ExportError> {
    let sheet = sheet::build(pieces, facts, profile).map_err(|e| ExportError::new(&profile.file, e))?;
    let mut buf = Vec::new();
    let written = match profile.format {
        Format::DxfAstm => {
            let style = dxf::Style {
                name: job.to_string(),
                author: format!("flatloft {}", env!("CARGO_PKG_VERSION")),
                created: opts.created.clone(),
            };
            dxf::write_astm(&mut buf, &sheet, &style)
        }
        Format::DxfPlate => dxf::write_plate(&mut buf, &sheet),
        Format::Svg => svg::write(&mut buf, &sheet, &profile.colors, &format!("flatloft {job}")),
        Format::Hpgl => hpgl::write(&mut buf, &sheet, &profile.pens),
    };
    written.map_err(|e| ExportError::new(&profile.file, e))?;
    let warnings = too_wide(&sheet, profile)
        .into_iter()
        .chain(sheet.warnings.iter().map(ToString::to_string))
        .collect();
    Ok((buf, warnings, SheetUse::of(&sheet, profile)))
}

/// A warning for a profile whose sheet is narrower than some pieces every way: they are laid
/// out on rows of their own, and the file's sheet is widened to hold them.
fn too_wide(sheet: &sheet::Sheet, profile: &Profile) -> Option<String> {
    let wide: Vec<String> = sheet
        .pieces
        .iter()
        .filter(|d| !d.placement.fits)
        .map(|d| {
            let b = d.placement.bbox;
            format!("{} {:.1} mm", d.id(), b[1].x() - b[0].x())
        })
        .collect();
    if wide.is_empty() {
        return None;
    }
    let (how, fix) = if profile.rotate_to_fit {
        ("at its narrowest", "split the piece, or raise `sheet_width_mm`")
    } else {
        (
            "across the sheet",
            "set `rotate_to_fit`, split the piece, or raise `sheet_width_mm`",
        )
    };
    Some(format!(
        "{}: {} piece(s) wider than the sheet ({:.1} mm less {:.1} mm spacing at each edge), each {how}: {}; they run past the sheet's width in {} ({fix})",
        profile.name,
        wide.len(),
        profile.sheet_width_mm,
        profile.spacing_mm,
        wide.join(", "),
        profile.file
    ))
}
