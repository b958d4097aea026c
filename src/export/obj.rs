//! Wavefront OBJ of the skinned surface: one `o P<K>` object per strip K (between curves K
//! and K + 1), shared `v` and `vn` in the model's unit, faces `f v//vn`.

use std::io::{self, Write};

use crate::flatten::StripPiece;
use crate::geom::LengthUnit;
use crate::skin::Mesh;

/// Decimals of coordinates in the model's unit.
const DECIMALS: usize = 9;

fn num(v: f64) -> String {
    let s = format!("{v:.DECIMALS$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// `v` lines of `positions`, scaled by `s` (millimetres to the model's unit).
fn write_vertices(w: &mut impl Write, positions: &[crate::geom::Point3], s: f64) -> io::Result<()> {
    for p in positions {
        writeln!(
            w,
            "v {} {} {}",
            num(p.coord(0) * s),
            num(p.coord(1) * s),
            num(p.coord(2) * s)
        )?;
    }
    Ok(())
}

/// Write the mesh; coordinates converted from millimetres to `unit`. With `pieces` (one per
/// strip, from the flattening), every face is written `f v/vt/vn` with `vt` the piece's flat
/// coordinates.
pub(super) fn write_surface(
    w: &mut impl Write,
    mesh: &Mesh,
    unit: LengthUnit,
    job: &str,
    pieces: &[StripPiece],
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
    write_vertices(w, &mesh.positions, s)?;
    for n in &mesh.normals {
        writeln!(w, "vn {} {} {}", num(n.x), num(n.y), num(n.z))?;
    }
    let mut vt_base = Vec::with_capacity(pieces.len());
    let mut count = 0usize;
    for p in pieces {
        vt_base.push(count);
        for t in &p.flat.uv {
            writeln!(w, "vt {} {}", num(t.x() * s), num(t.y() * s))?;
        }
        count += p.flat.uv.len();
    }
    for (k, faces) in mesh.strips.iter().enumerate() {
        writeln!(w, "o {}", crate::flatten::PieceId(k))?;
        match pieces.get(k) {
            Some(p) => {
                for f in &p.mesh.faces {
                    let v = f.map(|l| p.global[l as usize].0 + 1);
                    let t = f.map(|l| vt_base[k] + l as usize + 1);
                    writeln!(
                        w,
                        "f {}/{}/{} {}/{}/{} {}/{}/{}",
                        v[0], t[0], v[0], v[1], t[1], v[1], v[2], t[2], v[2]
                    )?;
                }
            }
            None => {
                for f in faces {
                    let (a, b, c) = (f[0].0 + 1, f[1].0 + 1, f[2].0 + 1);
                    writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
                }
            }
        }
    }
    Ok(())
}

/// Write a flattened mesh: `v` (3D) and `vt` (2D, both in `unit`), faces `f v/vt`.
pub fn write_flat(
    w: &mut impl Write,
    positions: &[crate::geom::Point3],
    faces: &[[u32; 3]],
    uv: &[crate::geom::Point2],
    unit: LengthUnit,
) -> io::Result<()> {
    let s = 1.0 / unit.mm_per_unit();
    writeln!(w, "# flatloft flattening, units {unit}; vt are the flat coordinates")?;
    write_vertices(w, positions, s)?;
    for t in uv {
        writeln!(w, "vt {} {}", num(t.x() * s), num(t.y() * s))?;
    }
    for f in faces {
        let (a, b, c) = (f[0] + 1, f[1] + 1, f[2] + 1);
        writeln!(w, "f {a}/{a} {b}/{b} {c}/{c}")?;
    }
    Ok(())
}
