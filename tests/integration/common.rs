//! Helpers shared by the integration tests.

use std::path::PathBuf;

use flatloft::contour::{self, ContourError, Format, Parsed, ReadOptions, Source};
use flatloft::daemon::FsIncludes;
use flatloft::geom::Point2;

/// The repository root.
pub(crate) fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// ../shared/data beside the repository, when it exists; prints a notice when it does not.
pub(crate) fn shared_data(test: &str) -> Option<PathBuf> {
    let d = root().join("../shared/data");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("SKIPPED {test}: ../shared/data is not present beside the repository");
        None
    }
}

/// Read bytes as a file called `name`.
pub(crate) fn read_str(name: &str, body: &str) -> Result<Parsed, ContourError> {
    read_bytes(name, body.as_bytes(), &ReadOptions::default())
}

/// Read bytes as a file called `name` with options.
pub(crate) fn read_bytes(name: &str, body: &[u8], opts: &ReadOptions) -> Result<Parsed, ContourError> {
    contour::read(body, &Source::new(name), opts, &mut contour::NoIncludes)
}

/// Read a file from disk the way the CLI does.
pub(crate) fn read_path(path: &std::path::Path, opts: &ReadOptions) -> Result<Parsed, ContourError> {
    let bytes = std::fs::read(path).expect("test file readable");
    let mut inc = FsIncludes::beside(path, 1 << 26);
    contour::read(&bytes, &Source::new(path.display().to_string()), opts, &mut inc)
}

/// Options forcing a format.
pub(crate) fn fmt(f: Format) -> ReadOptions {
    ReadOptions::default().with_format(f)
}

/// Run the whole pipeline on a bundled example (the files it names, such as a wing's airfoils,
/// resolve beside it).
pub(crate) fn process_example(file: &str) -> flatloft::pipeline::JobOutput {
    process_example_with(file, &flatloft::pipeline::PipelineConfig::default())
}

/// [`process_example`] with other options.
pub(crate) fn process_example_with(
    file: &str,
    cfg: &flatloft::pipeline::PipelineConfig,
) -> flatloft::pipeline::JobOutput {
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

/// Even-odd containment of `p` in the closed polygon `poly`.
pub(crate) fn inside(p: Point2, poly: &[Point2]) -> bool {
    let n = poly.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x()) {
            c = !c;
        }
    }
    c
}

/// Whether segments `a`–`b` and `c`–`d` meet.
pub(crate) fn meet(a: Point2, b: Point2, c: Point2, d: Point2) -> bool {
    let o = |p: Point2, q: Point2, r: Point2| (q - p).perp_dot(r - p);
    o(a, b, c) * o(a, b, d) <= 0.0 && o(c, d, a) * o(c, d, b) <= 0.0
}

/// Exact containment of a polyline in a polygon: every point inside, and no segment meets an
/// edge.
pub(crate) fn polyline_inside(line: &[Point2], poly: &[Point2]) -> bool {
    let n = poly.len();
    line.iter().all(|&p| inside(p, poly))
        && line
            .windows(2)
            .filter(|w| w[0] != w[1])
            .all(|w| (0..n).all(|i| !meet(w[0], w[1], poly[i], poly[(i + 1) % n])))
}

/// Distance from `x` to the closed polygon `poly`.
pub(crate) fn distance_to_polygon(x: Point2, poly: &[Point2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| flatloft::geom::distance_to_segment_2d(x, poly[i], poly[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// The clearance between two closed polygons: the least distance between their outlines when
/// they are apart, or `None` when they touch or overlap (an edge of one meets an edge of the
/// other, or one holds a vertex of the other).
pub(crate) fn clearance(a: &[Point2], b: &[Point2]) -> Option<f64> {
    let edges =
        |p: &[Point2]| -> Vec<(Point2, Point2)> { (0..p.len()).map(|i| (p[i], p[(i + 1) % p.len()])).collect() };
    let (ea, eb) = (edges(a), edges(b));
    let crossing = ea.iter().any(|&(p, q)| eb.iter().any(|&(r, s)| meet(p, q, r, s)));
    if crossing || inside(a[0], b) || inside(b[0], a) {
        return None;
    }
    let one_way = |p: &[Point2], q: &[Point2]| {
        p.iter()
            .map(|&x| distance_to_polygon(x, q))
            .fold(f64::INFINITY, f64::min)
    };
    Some(one_way(a, b).min(one_way(b, a)))
}
