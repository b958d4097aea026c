//! Wavefront OBJ of the skinned surface: one `o piece-K` object per strip K (between curves K
//! and K + 1), shared `v` and `vn` in the model's unit, faces `f v//vn`.

use std::io::{self, Write};

use crate::geom::LengthUnit;
use crate::skin::tessellate::Mesh;

/// Decimals of coordinates in the model's unit.
const DECIMALS: usize = 6;

fn num(v: f64) -> String {
    let s = format!("{v:.DECIMALS$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Write the mesh; coordinates converted from millimetres to `unit`.
pub fn write_surface(
    w: &mut impl Write,
    mesh: &Mesh,
    unit: LengthUnit,
    job: &str,
) -> io::Result<()> {
    let s = 1.0 / unit.mm_per_unit();
    writeln!(w, "# flatloft surface of job '{job}', units {unit}")?;
    writeln!(
        w,
        "# {} vertices, {} faces, {} pieces",
        mesh.positions.len(),
        mesh.face_count(),
        mesh.strips.len()
    )?;
    for p in &mesh.positions {
        writeln!(
            w,
            "v {} {} {}",
            num(p.coord(0) * s),
            num(p.coord(1) * s),
            num(p.coord(2) * s)
        )?;
    }
    for n in &mesh.normals {
        writeln!(w, "vn {} {} {}", num(n.x), num(n.y), num(n.z))?;
    }
    for (k, faces) in mesh.strips.iter().enumerate() {
        writeln!(w, "o piece-{k}")?;
        for f in faces {
            let (a, b, c) = (f[0] + 1, f[1] + 1, f[2] + 1);
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
    }
    Ok(())
}
