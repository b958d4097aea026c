use flatloft::contour::{self, ReadOptions, Source, NoIncludes};
use flatloft::skin::{self, SkinOptions, curve, sampling, frames, optimize, Lattice};
use std::time::Instant;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let p = contour::read(&bytes, &Source::new(path.clone()), &ReadOptions::default(), &mut NoIncludes).unwrap();
    let opts = SkinOptions::default();
    let t = Instant::now();
    let size = p.set.bbox().diagonal();
    let curves: Vec<_> = p.set.curves.iter().map(|c| curve::SmoothCurve::new(c, opts.corner_angle)).collect();
    let samples = sampling::sample_all(&curves, &opts.sampling, size);
    let mut lat = Lattice::new(curves, samples);
    lat.creases = frames::detect_creases(&lat, opts.crease_angle);
    let n1 = frames::geometric(&lat);
    println!("prep {:?}", t.elapsed()); let t = Instant::now();
    let strips = lat.len() - 1;
    let ok: Vec<_> = (0..strips).map(|k| optimize::Admissible::new(&lat, k, &n1, opts.max_fold_angle)).collect();
    let arc = optimize::score(&lat, (0..strips).map(|k| optimize::arclength_path(&lat, k)).collect(), &n1, &ok);
    println!("arc {:?}", t.elapsed()); let t = Instant::now();
    let ind = optimize::score(&lat, optimize::independent(&lat, &n1, &ok), &n1, &ok);
    println!("ind {:?}", t.elapsed()); let t = Instant::now();
    let start = if arc.better_than(&ind) { arc.clone() } else { ind.clone() };
    let r = optimize::joint(&lat, start, &n1, &ok, 20);
    println!("joint {:?} sweeps {} acc {}", t.elapsed(), r.sweeps, r.accepted); let t = Instant::now();
    let s = skin::skin(&p.set, &opts).unwrap();
    println!("full skin {:?} {}", t.elapsed(), s.energies.joint);
}
