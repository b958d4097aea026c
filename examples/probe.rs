use flatloft::contour::synth;
use flatloft::skin::{self, Correspondence, SamplingOptions, SkinOptions};
fn main() {
    let rot = std::env::args()
        .nth(1)
        .map(|s| s.parse::<f64>().unwrap())
        .unwrap_or(0.3);
    let taper = std::env::args()
        .nth(2)
        .map(|s| s.parse::<f64>().unwrap())
        .unwrap_or(0.55);
    let b = std::env::args()
        .nth(3)
        .map(|s| s.parse::<f64>().unwrap())
        .unwrap_or(250.0);
    for f in [1.0, 0.5, 0.25] {
        let set = synth::elliptic_cone(400.0, b, 600.0, taper, 3, &[48, 36, 30], rot);
        let opts = SkinOptions::default().with_sampling(SamplingOptions::default().refined(f));
        let t = std::time::Instant::now();
        let s = skin::skin(&set, &opts).unwrap();
        println!(
            "f={f} samples={:?} joint={:.3e} ind={:.3e} arc={:.3e} absK={:.3e} g1={:.2e} interp={:.2e} it={} acc={} t={:?}",
            s.lattice
                .samples
                .iter()
                .map(|x| x.len())
                .collect::<Vec<_>>(),
            s.energies.joint,
            s.energies.independent,
            s.energies.arclength,
            s.total_abs_curvature,
            s.g1_max_normal_jump,
            s.interpolation_max_error,
            s.iterations,
            s.accepted_moves,
            t.elapsed()
        );
    }
    let _ = Correspondence::Joint;
}
