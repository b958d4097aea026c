use flatloft::contour::{self, NoIncludes, ReadOptions, Source};
use flatloft::geom::angle;
use flatloft::skin::{self, SkinOptions, Step};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let p = contour::read(
        &bytes,
        &Source::new(path.clone()),
        &ReadOptions::default(),
        &mut NoIncludes,
    )
    .unwrap();
    let s = skin::skin(&p.set, &SkinOptions::default()).unwrap();
    println!(
        "samples {:?} g1 {}",
        s.lattice
            .samples
            .iter()
            .map(|x| x.len())
            .collect::<Vec<_>>(),
        s.g1_max_normal_jump
    );
    let lat = &s.lattice;
    let sc = &s.chosen;
    for (k, path) in sc.paths.iter().enumerate() {
        let tris = path.triangles();
        for x in 0..tris.len() - 1 {
            let (a, b) = (tris[x], tris[x + 1]);
            let ea = match a.step {
                Step::A => 0,
                Step::B => 2,
            };
            let pa = lat.patch(k, a, &sc.normals[k], &sc.normals[k + 1]);
            let pb = lat.patch(k, b, &sc.normals[k], &sc.normals[k + 1]);
            let (u, v) = skin::edge_uv(ea, 0.5);
            let na = pa.frame(u, v).1;
            let (u, v) = skin::edge_uv(1, 0.5);
            let nb = pb.frame(u, v).1;
            if angle(na, nb) > 0.01 {
                println!(
                    "k={k} {a:?} {b:?} angle {} corners a {:?}",
                    angle(na, nb),
                    pa.corners
                );
            }
        }
    }
}
