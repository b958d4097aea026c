//! Reading a triangle mesh from Wavefront OBJ (`v` and `f`; `v/vt/vn` index forms and
//! negative indices accepted; polygons split into fans), for `flatloft flatten`.

use crate::geom::Point3;

use super::TriMesh;

/// An OBJ mesh that cannot be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ObjError {
    /// Not text.
    #[error("{file}: not UTF-8 text (byte {byte})")]
    NotUtf8 {
        /// The file.
        file: String,
        /// The first byte that is not UTF-8.
        byte: usize,
    },
    /// A line that cannot be read.
    #[error("{file}: line {line}: {what}")]
    Line {
        /// The file.
        file: String,
        /// The line (from 1).
        line: usize,
        /// What is wrong with it.
        what: ObjProblem,
    },
    /// No faces.
    #[error("{file}: no 'f' faces: flatten needs a triangle mesh")]
    NoFaces {
        /// The file.
        file: String,
    },
}

/// What is wrong with one line of an OBJ mesh.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ObjProblem {
    /// `v` without three numbers.
    #[error("'v' needs three numbers")]
    VertexNumbers,
    /// `v` with a number that is not finite.
    #[error("'v' needs three finite numbers")]
    VertexFinite,
    /// A face's token that is not an index.
    #[error("'{0}' is not a vertex index")]
    NotAnIndex(String),
    /// A face's index beyond the vertices read so far.
    #[error("vertex index {index} is out of range ({vertices} vertices so far)")]
    OutOfRange {
        /// The index as written (from 1, or negative from the end).
        index: i64,
        /// Vertices read so far.
        vertices: usize,
    },
    /// A face of fewer than three vertices.
    #[error("a face needs at least 3 vertices")]
    ShortFace,
}

/// Read `v`/`f` of an OBJ file; an error names the line.
pub fn read(bytes: &[u8], file: &str) -> Result<TriMesh, ObjError> {
    let at = |line: usize, what: ObjProblem| ObjError::Line {
        file: file.into(),
        line,
        what,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| ObjError::NotUtf8 {
        file: file.into(),
        byte: e.valid_up_to(),
    })?;
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let n = n + 1;
        let l = line.split('#').next().unwrap_or("").trim();
        let mut it = l.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it
                    .take(3)
                    .map(|s| s.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| at(n, ObjProblem::VertexNumbers))?;
                if c.len() != 3 || c.iter().any(|v| !v.is_finite()) {
                    return Err(at(n, ObjProblem::VertexFinite));
                }
                positions.push(Point3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let mut idx = Vec::new();
                for tok in it {
                    let i: i64 = tok
                        .split('/')
                        .next()
                        .unwrap_or("")
                        .parse()
                        .map_err(|_| at(n, ObjProblem::NotAnIndex(tok.into())))?;
                    let k = if i > 0 { i - 1 } else { positions.len() as i64 + i };
                    if k < 0 || k >= positions.len() as i64 {
                        return Err(at(
                            n,
                            ObjProblem::OutOfRange {
                                index: i,
                                vertices: positions.len(),
                            },
                        ));
                    }
                    idx.push(k as u32);
                }
                if idx.len() < 3 {
                    return Err(at(n, ObjProblem::ShortFace));
                }
                for k in 1..idx.len() - 1 {
                    faces.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if faces.is_empty() {
        return Err(ObjError::NoFaces { file: file.into() });
    }
    Ok(TriMesh { positions, faces })
}
