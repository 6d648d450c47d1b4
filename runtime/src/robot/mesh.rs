//! Triangle meshes read from OBJ (tobj), STL (binary or ASCII) and COLLADA
//! `.dae` (mesh-loader) files, and the named groups of an OBJ file (the one
//! OBJ reader of the workspace: lm-geo fits planes and lines to them).
//!
//! Coordinates are multiplied by a caller-given scale on load: URDF meshes
//! are in metres (scale 1000 × the URDF `scale`), cell meshes in [mm].

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::math::{Real, Vec3};

/// A triangle mesh [mm].
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    pub vertices: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Why a mesh file could not be read.
#[derive(Debug, Error)]
pub enum MeshError {
    #[error("{path}: cannot read the mesh: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a valid {format} mesh: {message}")]
    Parse {
        path: PathBuf,
        format: &'static str,
        message: String,
    },
    #[error("{path}: mesh format `{extension}` is not read (expected .obj, .stl or .dae)")]
    UnknownFormat { path: PathBuf, extension: String },
    #[error("{path}: vertex {vertex} is not a finite point ({x}, {y}, {z})")]
    NonFinite {
        path: PathBuf,
        /// 1-based, in file order (an OBJ `v` line's number among the `v`
        /// lines).
        vertex: usize,
        x: f64,
        y: f64,
        z: f64,
    },
    #[error("{path}: the mesh has no triangles")]
    Empty { path: PathBuf },
    #[error("{path}: triangle {triangle} uses vertex {index}, but there are {count}")]
    BadIndex {
        path: PathBuf,
        /// 0-based; for [`load_obj_groups`], the face (polygon or segment).
        triangle: usize,
        index: usize,
        count: usize,
    },
}

impl TriMesh {
    /// Read `path` (by extension, any case: `.obj`, `.stl` or `.dae`),
    /// scaling each axis.
    pub fn load(path: &Path, scale: Vec3) -> Result<TriMesh, MeshError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        let mesh = match extension.as_str() {
            "obj" => load_obj(path)?,
            "stl" => load_with_mesh_loader(path, "STL")?,
            "dae" => load_with_mesh_loader(path, "COLLADA")?,
            _ => {
                return Err(MeshError::UnknownFormat {
                    path: path.to_path_buf(),
                    extension,
                })
            }
        };
        if mesh.triangles.is_empty() {
            return Err(MeshError::Empty {
                path: path.to_path_buf(),
            });
        }
        // A NaN or infinite vertex would poison every distance and bound
        // computed from the mesh: refused here, naming it.
        if let Some((i, v)) = mesh
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::NonFinite {
                path: path.to_path_buf(),
                vertex: i + 1,
                x: v.x,
                y: v.y,
                z: v.z,
            });
        }
        let count = mesh.vertices.len();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| i as usize >= count) {
                return Err(MeshError::BadIndex {
                    path: path.to_path_buf(),
                    triangle: t,
                    index: bad as usize,
                    count,
                });
            }
        }
        Ok(TriMesh {
            vertices: mesh
                .vertices
                .into_iter()
                .map(|v| v.component_mul(&scale))
                .collect(),
            triangles: mesh.triangles,
        })
    }

    /// Axis-aligned bounds (min, max) [mm].
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::repeat(Real::INFINITY);
        let mut hi = Vec3::repeat(Real::NEG_INFINITY);
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }
}

/// One `g` / `o` block of an OBJ file, as written: its vertices [file
/// units, unscaled] and its faces, each a list of indices into `vertices`
/// with the file's winding: polygons (three corners or more) and the
/// segments of `l` polylines (two). A name that appears in several blocks
/// gives several `ObjGroup`s, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjGroup {
    pub name: String,
    pub vertices: Vec<Vec3>,
    pub faces: Vec<Vec<u32>>,
}

/// The groups of the OBJ file `path`, faces untriangulated and polylines
/// kept (what a fit to a named face or edge needs). Refuses a non-finite
/// vertex (numbered 1-based across the groups' vertex lists in order) and a
/// face naming a vertex the group lacks.
pub fn load_obj_groups(path: &Path) -> Result<Vec<ObjGroup>, MeshError> {
    let groups = read_obj(path)?;
    let mut number = 0usize;
    for g in &groups {
        for v in &g.vertices {
            number += 1;
            if !v.iter().all(|c| c.is_finite()) {
                return Err(MeshError::NonFinite {
                    path: path.to_path_buf(),
                    vertex: number,
                    x: v.x,
                    y: v.y,
                    z: v.z,
                });
            }
        }
    }
    Ok(groups)
}

/// The one reading of OBJ text (tobj), shared by [`TriMesh::load`] and
/// [`load_obj_groups`]: polygons as written, lines kept, points dropped.
fn read_obj(path: &Path) -> Result<Vec<ObjGroup>, MeshError> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: false,
    };
    let (models, _materials) = tobj::load_obj(path, &options).map_err(|e| match e {
        tobj::LoadError::OpenFileFailed => MeshError::Io {
            path: path.to_path_buf(),
            source: std::fs::File::open(path)
                .err()
                .unwrap_or_else(|| std::io::Error::other("cannot open")),
        },
        other => MeshError::Parse {
            path: path.to_path_buf(),
            format: "OBJ",
            message: other.to_string(),
        },
    })?;
    let mut groups = Vec::with_capacity(models.len());
    let mut face_number = 0usize;
    for model in models {
        let m = model.mesh;
        let vertices: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real))
            .collect();
        // An all-triangle block comes with no arities.
        let arities: Vec<usize> = if m.face_arities.is_empty() {
            vec![3; m.indices.len() / 3]
        } else {
            m.face_arities.iter().map(|&a| a as usize).collect()
        };
        let mut faces = Vec::with_capacity(arities.len());
        let mut cursor = 0usize;
        for a in arities {
            let face = m
                .indices
                .get(cursor..cursor + a)
                .ok_or_else(|| MeshError::Parse {
                    path: path.to_path_buf(),
                    format: "OBJ",
                    message: format!("face {face_number} of group `{}` is cut short", model.name),
                })?;
            if let Some(&bad) = face.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::BadIndex {
                    path: path.to_path_buf(),
                    triangle: face_number,
                    index: bad as usize,
                    count: vertices.len(),
                });
            }
            faces.push(face.to_vec());
            cursor += a;
            face_number += 1;
        }
        groups.push(ObjGroup {
            name: model.name,
            vertices,
            faces,
        });
    }
    Ok(groups)
}

/// The OBJ file's polygons as one triangle mesh: each polygon fanned from
/// its first corner, `l` polylines left out, and each group's vertices kept
/// only where a triangle uses them, in the order of first use.
fn load_obj(path: &Path) -> Result<TriMesh, MeshError> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for group in read_obj(path)? {
        // Group vertex index → index in the joined mesh, once used.
        let mut joined: Vec<Option<u32>> = vec![None; group.vertices.len()];
        let mut take = |i: u32| -> u32 {
            *joined[i as usize].get_or_insert_with(|| {
                vertices.push(group.vertices[i as usize]);
                (vertices.len() - 1) as u32
            })
        };
        for face in group.faces.iter().filter(|f| f.len() >= 3) {
            let first = face[0];
            for pair in face[1..].windows(2) {
                let a = take(first);
                let b = take(pair[0]);
                let c = take(pair[1]);
                triangles.push([a, b, c]);
            }
        }
    }
    Ok(TriMesh {
        vertices,
        triangles,
    })
}

/// STL and COLLADA through mesh-loader: every mesh of the file (COLLADA
/// node transforms and `<unit>` applied, so vertices come in metres) joined
/// into one.
fn load_with_mesh_loader(path: &Path, format: &'static str) -> Result<TriMesh, MeshError> {
    let mut data = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    // Many exporters start binary STL files with "solid" too, which reads
    // as ASCII: a file whose size is exactly that of a binary STL of its
    // triangle count is binary, so its header is blanked.
    if format == "STL" && data.len() >= 84 && data.starts_with(b"solid") {
        let count = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
        if data.len() == 84 + 50 * count {
            data[..5].copy_from_slice(b"     ");
        }
    }
    // mesh-loader 0.1 applies a COLLADA file's <unit> before the node
    // transforms (node × unit, not unit × node), so a node's translation
    // stays in the file's unit while its vertices are scaled: 5 cm came
    // out as 5 m. The unit is taken out of the file here and applied to
    // the transformed vertices instead (a uniform scale, so after the
    // node transform is right).
    let unit = if format == "COLLADA" {
        take_collada_unit(&mut data)
    } else {
        1.0
    };
    let parse = |e: std::io::Error| MeshError::Parse {
        path: path.to_path_buf(),
        format,
        message: e.to_string(),
    };
    let scene = without_panic(|| match format {
        "STL" => mesh_loader::stl::from_slice(&data),
        _ => mesh_loader::collada::from_slice(&data),
    })
    .ok_or_else(|| MeshError::Parse {
        path: path.to_path_buf(),
        format,
        message: "its elements do not fit together (an index past its data)".to_string(),
    })?
    .map_err(parse)?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in scene.meshes {
        let base = vertices.len() as u32;
        vertices.extend(
            m.vertices
                .iter()
                .map(|p| Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real) * unit),
        );
        triangles.extend(
            m.faces
                .iter()
                .map(|f| [base + f[0], base + f[1], base + f[2]]),
        );
    }
    Ok(TriMesh {
        vertices,
        triangles,
    })
}

/// Runs a third-party reader, its panic turned into `None` (mesh-loader's
/// COLLADA reader indexes its arrays unchecked and has `panic!()`s on
/// inconsistent files: found by the `cell` fuzz target). The panic hook
/// stays silent for this thread meanwhile, so nothing reaches stderr; the
/// hook is wrapped once, and any other panic goes to the hook there was.
fn without_panic<T>(f: impl FnOnce() -> T) -> Option<T> {
    use std::cell::Cell;
    thread_local! {
        static QUIET: Cell<bool> = const { Cell::new(false) };
    }
    static WRAP: std::sync::Once = std::sync::Once::new();
    WRAP.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    result.ok()
}

/// The `meter` of the first `<unit>` of a COLLADA file's `<asset>` (1
/// when there is none or it does not read), set to 1 in `data`.
fn take_collada_unit(data: &mut Vec<u8>) -> Real {
    let Ok(text) = std::str::from_utf8(data) else {
        return 1.0;
    };
    let asset_end = text.find("</asset>").unwrap_or(0);
    let Some(at) = text[..asset_end].find("<unit") else {
        return 1.0;
    };
    let tag_end = at + text[at..].find('>').unwrap_or(0);
    let tag = &text[at..tag_end];
    let Some(m) = tag.find("meter=") else {
        return 1.0;
    };
    let value_start = at + m + "meter=".len() + 1;
    let quote = text.as_bytes()[value_start - 1];
    let Some(len) = text[value_start..].find(quote as char) else {
        return 1.0;
    };
    let value = &text[value_start..value_start + len];
    match value.trim().parse::<Real>() {
        Ok(u) if u.is_finite() && u > 0.0 => {
            let mut out = Vec::with_capacity(data.len());
            out.extend_from_slice(&data[..value_start]);
            out.push(b'1');
            out.extend_from_slice(&data[value_start + len..]);
            *data = out;
            u
        }
        _ => 1.0,
    }
}
