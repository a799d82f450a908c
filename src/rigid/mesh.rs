//! Closed triangle meshes from OBJ and STL files (ASCII or binary), for bodies of any shape in
//! 3D. A mesh must be watertight, every edge shared by exactly two triangles, or "inside" has no
//! meaning: such a mesh is rejected with the offending edge named. Inside/outside is decided by
//! the parity of the crossings of a ray with the triangles (Möller & Trumbore 1997).

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// Why a mesh could not be used.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshError(pub String);

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// A closed triangle mesh.
#[derive(Clone, Debug)]
pub struct TriangleMesh {
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[usize; 3]>,
}

impl TriangleMesh {
    /// A mesh from vertices and triangles (vertex indices), checked to be closed.
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[usize; 3]>) -> Result<Self, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError("the mesh has no triangles".into()));
        }
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&v| v >= vertices.len()))
        {
            return Err(MeshError(format!(
                "a triangle refers to vertex {} of {}",
                t.iter().max().unwrap() + 1,
                vertices.len()
            )));
        }
        let mesh = TriangleMesh {
            vertices,
            triangles,
        };
        mesh.check_closed()?;
        Ok(mesh)
    }

    /// Reads an `.obj` or `.stl` file, scaled by `scale` and then shifted by `offset`.
    pub fn load(path: &Path, scale: f64, offset: [f64; 3]) -> Result<Self, MeshError> {
        let bytes = std::fs::read(path)
            .map_err(|e| MeshError(format!("cannot read {}: {e}", path.display())))?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let (vertices, triangles) = match ext.as_deref() {
            Some("obj") => parse_obj(&String::from_utf8_lossy(&bytes))?,
            Some("stl") => parse_stl(&bytes)?,
            _ => {
                return Err(MeshError(format!(
                    "{}: a mesh must be an .obj or .stl file",
                    path.display()
                )));
            }
        };
        let vertices = vertices
            .into_iter()
            .map(|v| std::array::from_fn(|a| v[a] * scale + offset[a]))
            .collect();
        TriangleMesh::new(vertices, triangles)
            .map_err(|e| MeshError(format!("{}: {}", path.display(), e.0)))
    }

    /// Every undirected edge must belong to exactly two triangles, traversed in opposite
    /// directions (a consistently oriented closed surface).
    fn check_closed(&self) -> Result<(), MeshError> {
        let mut edges: HashMap<(usize, usize), (u32, i32)> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = edges.entry((a.min(b), a.max(b))).or_insert((0, 0));
                e.0 += 1;
                e.1 += if a < b { 1 } else { -1 };
            }
        }
        let mut bad: Vec<_> = edges
            .iter()
            .filter(|(_, (count, direction))| *count != 2 || *direction != 0)
            .collect();
        bad.sort();
        if let Some(((a, b), (count, _))) = bad.first() {
            return Err(MeshError(format!(
                "the mesh is not closed: the edge between vertices {} and {} belongs to {} \
                 triangle(s) ({} open or inconsistent edges in all); a body needs a watertight \
                 surface",
                a + 1,
                b + 1,
                count,
                bad.len()
            )));
        }
        Ok(())
    }

    /// Lower and upper corners of the bounding box.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for a in 0..3 {
                lo[a] = lo[a].min(v[a]);
                hi[a] = hi[a].max(v[a]);
            }
        }
        (lo, hi)
    }

    /// Enclosed volume by the divergence theorem (positive for outward-facing triangles).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| self.vertices[k]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum::<f64>()
            .abs()
    }

    /// Whether `p` lies inside: an odd number of crossings of a ray from `p` in a fixed
    /// direction chosen not to align with lattice planes, edges or vertices.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        const DIRECTION: [f64; 3] = [0.577_215_664_9, 0.267_949_192_4, 0.771_105_412_7];
        let mut inside = false;
        for t in &self.triangles {
            let [a, b, c] = t.map(|k| self.vertices[k]);
            if ray_hits_triangle(p, DIRECTION, a, b, c) {
                inside = !inside;
            }
        }
        inside
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Möller-Trumbore: whether the ray `origin + s dir`, `s > 0`, crosses triangle `abc`.
fn ray_hits_triangle(
    origin: [f64; 3],
    dir: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
) -> bool {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let p = cross(dir, e2);
    let det = dot(e1, p);
    if det.abs() < 1e-300 {
        return false;
    }
    let inv = 1.0 / det;
    let t = sub(origin, a);
    let u = dot(t, p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(t, e1);
    let v = dot(dir, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    dot(e2, q) * inv > 0.0
}

type Parsed = (Vec<[f64; 3]>, Vec<[usize; 3]>);

/// Wavefront OBJ: `v x y z` and `f a b c ...` lines (polygons fanned into triangles; `a/b/c`
/// and negative indices accepted).
fn parse_obj(text: &str) -> Result<Parsed, MeshError> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f64> = words.take(3).filter_map(|w| w.parse().ok()).collect();
                if c.len() != 3 {
                    return Err(MeshError(format!("line {}: a vertex needs x y z", n + 1)));
                }
                vertices.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let mut face = Vec::new();
                for w in words {
                    let index: i64 = w
                        .split('/')
                        .next()
                        .and_then(|i| i.parse().ok())
                        .ok_or_else(|| {
                            MeshError(format!("line {}: bad face index `{w}`", n + 1))
                        })?;
                    let k = if index < 0 {
                        vertices.len() as i64 + index
                    } else {
                        index - 1
                    };
                    if k < 0 {
                        return Err(MeshError(format!("line {}: bad face index `{w}`", n + 1)));
                    }
                    face.push(k as usize);
                }
                if face.len() < 3 {
                    return Err(MeshError(format!(
                        "line {}: a face needs three vertices",
                        n + 1
                    )));
                }
                for k in 1..face.len() - 1 {
                    triangles.push([face[0], face[k], face[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((vertices, triangles))
}

/// STL, binary or ASCII; coincident corners are merged into shared vertices.
fn parse_stl(bytes: &[u8]) -> Result<Parsed, MeshError> {
    let mut corners: Vec<[f64; 3]> = Vec::new();
    let binary_len = |count: usize| 84 + 50 * count;
    let is_binary = bytes.len() >= 84 && {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        binary_len(count) == bytes.len()
    };
    if is_binary {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        for t in 0..count {
            let base = 84 + 50 * t + 12;
            for k in 0..3 {
                let c: [f64; 3] = std::array::from_fn(|a| {
                    let o = base + 12 * k + 4 * a;
                    f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
                });
                corners.push(c);
            }
        }
    } else {
        let text = String::from_utf8_lossy(bytes);
        for (n, line) in text.lines().enumerate() {
            let mut words = line.split_whitespace();
            if words.next() == Some("vertex") {
                let c: Vec<f64> = words.take(3).filter_map(|w| w.parse().ok()).collect();
                if c.len() != 3 {
                    return Err(MeshError(format!("line {}: a vertex needs x y z", n + 1)));
                }
                corners.push([c[0], c[1], c[2]]);
            }
        }
        if !corners.len().is_multiple_of(3) {
            return Err(MeshError("an STL facet needs three vertices".into()));
        }
    }
    let mut index: HashMap<[u64; 3], usize> = HashMap::new();
    let mut vertices = Vec::new();
    let mut ids = Vec::with_capacity(corners.len());
    for c in corners {
        let key = c.map(f64::to_bits);
        let id = *index.entry(key).or_insert_with(|| {
            vertices.push(c);
            vertices.len() - 1
        });
        ids.push(id);
    }
    let triangles = ids.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
    Ok((vertices, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        let v = (0..8)
            .map(|k| [(k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64])
            .collect();
        // Outward-facing triangles of the unit cube.
        let t = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        (v, t)
    }

    #[test]
    fn a_closed_cube_has_its_volume_and_inside() {
        let (v, t) = cube();
        let m = TriangleMesh::new(v, t).unwrap();
        assert!((m.volume() - 1.0).abs() < 1e-12);
        assert!(m.contains([0.5, 0.5, 0.5]));
        assert!(m.contains([0.01, 0.99, 0.5]));
        assert!(!m.contains([1.5, 0.5, 0.5]));
        assert!(!m.contains([-0.01, 0.5, 0.5]));
    }

    #[test]
    fn an_open_mesh_is_rejected_with_its_edge() {
        let (v, mut t) = cube();
        t.pop();
        let e = TriangleMesh::new(v, t).unwrap_err().0;
        assert!(
            e.starts_with("the mesh is not closed: the edge between vertices"),
            "{e}"
        );
    }

    #[test]
    fn obj_and_stl_files_load_alike() {
        let (v, t) = cube();
        let dir = std::env::temp_dir().join(format!("tisphi-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut obj = String::new();
        for p in &v {
            obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
        }
        for f in &t {
            obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
        }
        std::fs::write(dir.join("cube.obj"), obj).unwrap();
        let mut stl = String::from("solid cube\n");
        for f in &t {
            stl += "facet normal 0 0 0\nouter loop\n";
            for &k in f {
                stl += &format!("vertex {} {} {}\n", v[k][0], v[k][1], v[k][2]);
            }
            stl += "endloop\nendfacet\n";
        }
        std::fs::write(dir.join("cube.stl"), stl).unwrap();
        for name in ["cube.obj", "cube.stl"] {
            let m = TriangleMesh::load(&dir.join(name), 2.0, [1.0, 0.0, 0.0]).unwrap();
            assert!((m.volume() - 8.0).abs() < 1e-9, "{name}");
            assert!(m.contains([2.0, 1.0, 1.0]), "{name}");
            assert!(!m.contains([0.5, 1.0, 1.0]), "{name}");
        }
        let e = TriangleMesh::load(&dir.join("missing.obj"), 1.0, [0.0; 3]).unwrap_err();
        assert!(e.0.starts_with("cannot read"), "{e}");
    }
}
