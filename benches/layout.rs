//! The job's own layouts: `cargo bench --bench layout`.
//!
//! Every bundled example, and the Series 60 from ../shared/data when it is there, goes through
//! the whole pipeline with each built-in profile twice: nested (the profile as shipped) and
//! shelved (the same profile with `[nest] method = "shelf"`). Printed per profile: the
//! utilisation (Σ part area / width × length used) and the length of roll or stock each
//! layout uses, then the job's time with every profile nested and with every one shelved.

use std::path::{Path, PathBuf};
use std::time::Instant;

use flatloft::contour::Source;
use flatloft::daemon::FsIncludes;
use flatloft::export::{ExportOptions, Profile};
use flatloft::pipeline::{self, NoClock, PipelineConfig};
use flatloft::report::SheetReport;

fn config(shelf: bool) -> PipelineConfig {
    let mut export = ExportOptions::default();
    if shelf {
        for p in &mut export.profiles {
            p.nest.method = flatloft::export::Method::Shelf;
        }
    }
    let mut cfg = PipelineConfig::default();
    cfg.export = export;
    cfg
}

/// The job's time, seconds, and its report's sheets.
fn job(path: &Path, cfg: &PipelineConfig) -> (f64, Vec<SheetReport>) {
    let bytes = std::fs::read(path).unwrap();
    let started = Instant::now();
    let out = pipeline::process(
        &bytes,
        &Source::new(path.display().to_string()),
        &mut FsIncludes::beside(path, 1 << 26),
        cfg,
        &mut NoClock,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (started.elapsed().as_secs_f64(), out.report.sheets)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(root.join("watch/examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    inputs.sort();
    let s60 = root.join("../shared/data/series60_cb060_stations.csv");
    if s60.is_file() {
        inputs.push(s60);
    } else {
        eprintln!("Series 60 skipped: ../shared/data is not present beside the repository");
    }
    let profiles: Vec<String> = Profile::all_built_in().into_iter().map(|p| p.name).collect();
    println!("utilisation nested / shelved, and the length each uses (m); the job's time nested / shelved (s)");
    println!("(the shelves turn every long axis across the roll; garment-astm's nest keeps the grain along it)");
    print!("{:<28}", "input");
    for p in &profiles {
        print!(" {p:>32}");
    }
    println!(" {:>14}", "time");
    let (mut gain, mut count) = (0.0, 0);
    for path in &inputs {
        let (t_nest, nested) = job(path, &config(false));
        let (t_shelf, shelved) = job(path, &config(true));
        let name = path.file_name().unwrap().to_string_lossy();
        print!("{name:<28}");
        for (n, s) in nested.iter().zip(&shelved) {
            let wider = if (n.width_mm - s.width_mm).abs() > 1e-9 {
                "*"
            } else {
                " "
            };
            print!(
                " {:>5.1} / {:>5.1} % {:>6.2} / {:>6.2}{wider}",
                100.0 * n.utilisation,
                100.0 * s.utilisation,
                n.length_mm / 1000.0,
                s.length_mm / 1000.0
            );
            gain += n.utilisation / s.utilisation;
            count += 1;
        }
        println!(" {t_nest:>6.2} / {t_shelf:>5.2}");
    }
    println!(
        "mean utilisation nested / shelved over {count} layouts: {:.3}× (* where the two layouts' widths differ)",
        gain / count as f64
    );
}
