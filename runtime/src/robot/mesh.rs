//! Triangle meshes read from OBJ (tobj), STL (binary or ASCII) and COLLADA
//! `.dae` (mesh-loader) files.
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

fn load_obj(path: &Path) -> Result<TriMesh, MeshError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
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
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in models {
        let base = vertices.len() as u32;
        let m = model.mesh;
        vertices.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real)),
        );
        triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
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
    let parse = |e: std::io::Error| MeshError::Parse {
        path: path.to_path_buf(),
        format,
        message: e.to_string(),
    };
    let scene = match format {
        "STL" => mesh_loader::stl::from_slice(&data),
        _ => mesh_loader::collada::from_slice(&data),
    }
    .map_err(parse)?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in scene.meshes {
        let base = vertices.len() as u32;
        vertices.extend(
            m.vertices
                .iter()
                .map(|p| Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real)),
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
