//! Nesting on the ESICUP strip packing instances: `cargo bench --bench nest` prints, per
//! instance, the density and length of the search at the default budget and at ten times it,
//! each against the best known (../shared/data/nesting/records.csv), with the wall time.
//! `--quick` runs the default budget only. Skipped with a notice when the data is absent.
//! Every layout is checked apart from the search: the pairs of parts that overlap deeper than
//! 1e-4 of the strip's width (a point of one's outline, its vertices and edge midpoints, inside
//! the other) are counted in the last column, which must read 0.

use std::time::Instant;

use flatloft::geom::Point2;
use flatloft::nest::{self, Instance, NestOptions, Nesting};

/// Even-odd containment of `x` in `poly`, and its distance to the outline.
fn depth(x: Point2, poly: &[Point2]) -> f64 {
    let n = poly.len();
    let mut inside = false;
    let mut d = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y() > x.y()) != (b.y() > x.y()) && x.x() < a.x() + (x.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x()) {
            inside = !inside;
        }
        d = d.min(flatloft::geom::distance_to_segment_2d(x, a, b));
    }
    if inside { d } else { 0.0 }
}

/// Pairs of placed parts that overlap deeper than `1e-4 × width`.
fn overlaps(inst: &Instance, n: &Nesting) -> usize {
    let parts: Vec<Vec<Point2>> = n.placements.iter().map(|p| nest::placed_outline(inst, p)).collect();
    let boxes: Vec<[f64; 4]> = parts
        .iter()
        .map(|p| {
            p.iter().fold(
                [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
                |b, q| [b[0].min(q.x()), b[1].min(q.y()), b[2].max(q.x()), b[3].max(q.y())],
            )
        })
        .collect();
    let tol = 1e-4 * inst.strip_width;
    let mut count = 0;
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            let (a, b) = (boxes[i], boxes[j]);
            if a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1] {
                continue;
            }
            let points = |p: &[Point2]| -> Vec<Point2> {
                (0..p.len())
                    .flat_map(|k| [p[k], Point2((p[k].0 + p[(k + 1) % p.len()].0) / 2.0)])
                    .collect()
            };
            let deep = points(&parts[i]).into_iter().any(|x| depth(x, &parts[j]) > tol)
                || points(&parts[j]).into_iter().any(|x| depth(x, &parts[i]) > tol);
            count += usize::from(deep);
        }
    }
    count
}

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/nesting");
    let Ok(records) = std::fs::read_to_string(dir.join("records.csv")) else {
        println!("skipped: {} not found", dir.display());
        return;
    };
    let quick = std::env::args().any(|a| a == "--quick");
    let only: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let factors: &[u64] = if quick { &[1] } else { &[1, 10] };
    println!("instance   budget      density  record   ratio   length     record     time  overlaps");
    let mut ratios: Vec<Vec<f64>> = vec![Vec::new(); factors.len()];
    for line in records.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let (name, record_length, record_density) = (cells[0], cells[4], cells[5]);
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let (record_length, record_density): (f64, f64) =
            (record_length.parse().unwrap(), record_density.parse().unwrap());
        let bytes = std::fs::read(dir.join(format!("{name}.json"))).expect("instance");
        let inst = nest::read_instance(&bytes).expect("reads");
        for (f, &factor) in factors.iter().enumerate() {
            let opts = NestOptions {
                budget: NestOptions::DEFAULT.budget * factor,
                ..NestOptions::DEFAULT
            };
            let t = Instant::now();
            let n = nest::nest(&inst, &opts).expect("nests");
            let secs = t.elapsed().as_secs_f64();
            let ratio = n.density / record_density;
            ratios[f].push(ratio);
            println!(
                "{name:10} {:>3}x {:>9}  {:.4}   {record_density:.4}   {ratio:.3}   {:>9.3}  {record_length:>9.3}  {secs:6.1} s  {}",
                factor,
                opts.budget,
                n.density,
                n.length,
                overlaps(&inst, &n)
            );
        }
    }
    for (f, r) in ratios.iter().enumerate() {
        if let Some(min) = r.iter().copied().reduce(f64::min) {
            let mean = r.iter().sum::<f64>() / r.len() as f64;
            println!(
                "{}x budget: density / record  worst {min:.3}, mean {mean:.3}",
                factors[f]
            );
        }
    }
}
