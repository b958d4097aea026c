//! Helpers shared by the integration tests.

use std::path::PathBuf;

use flatloft::contour::{self, ContourError, Format, Parsed, ReadOptions, Source};
use flatloft::daemon::fs::FsIncludes;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// ../shared/data beside the repository, when it exists; prints a notice when it does not.
pub fn shared_data(test: &str) -> Option<PathBuf> {
    let d = root().join("../shared/data");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("SKIPPED {test}: ../shared/data is not present beside the repository");
        None
    }
}

/// Read bytes as a file called `name`.
pub fn read_str(name: &str, body: &str) -> Result<Parsed, ContourError> {
    read_bytes(name, body.as_bytes(), &ReadOptions::default())
}

/// Read bytes as a file called `name` with options.
pub fn read_bytes(name: &str, body: &[u8], opts: &ReadOptions) -> Result<Parsed, ContourError> {
    contour::read(body, &Source::new(name), opts, &mut contour::NoIncludes)
}

/// Read a file from disk the way the CLI does.
pub fn read_path(path: &std::path::Path, opts: &ReadOptions) -> Result<Parsed, ContourError> {
    let bytes = std::fs::read(path).expect("test file readable");
    let mut inc = FsIncludes::beside(path, 1 << 26);
    contour::read(&bytes, &Source::new(path.display().to_string()), opts, &mut inc)
}

/// Options forcing a format.
pub fn fmt(f: Format) -> ReadOptions {
    ReadOptions::default().with_format(f)
}

/// Run the whole pipeline on a bundled example (the files it names, such as a wing's airfoils,
/// resolve beside it).
pub fn process_example(file: &str) -> flatloft::pipeline::JobOutput {
    process_example_with(file, &flatloft::pipeline::PipelineConfig::default())
}

/// [`process_example`] with other options.
pub fn process_example_with(file: &str, cfg: &flatloft::pipeline::PipelineConfig) -> flatloft::pipeline::JobOutput {
    use flatloft::pipeline::{self, NoClock};
    let path = root().join("watch/examples").join(file);
    let bytes = std::fs::read(&path).unwrap();
    pipeline::process(
        &bytes,
        &Source::new(file),
        &mut FsIncludes::beside(&path, 1 << 26),
        cfg,
        &mut NoClock,
    )
    .unwrap()
}
