//! Triangle meshes read from OBJ and STL (binary or ASCII) files.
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
    #[error("{path}: mesh format `{extension}` is not read (expected .obj or .stl)")]
    UnknownFormat { path: PathBuf, extension: String },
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
    /// Read `path` (by extension: `.obj` or `.stl`), scaling each axis.
    pub fn load(path: &Path, scale: Vec3) -> Result<TriMesh, MeshError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        let mesh = match extension.as_str() {
            "obj" => load_obj(path)?,
            "stl" => load_stl(path)?,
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

fn load_stl(path: &Path) -> Result<TriMesh, MeshError> {
    let mut data = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    // Many exporters start binary files with "solid" too, which stl_io
    // takes for ASCII: a file whose size is exactly that of a binary STL
    // of its triangle count is binary, so its header is blanked.
    if data.len() >= 84 && data.starts_with(b"solid") {
        let count = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
        if data.len() == 84 + 50 * count {
            data[..5].copy_from_slice(b"     ");
        }
    }
    let mut reader = std::io::Cursor::new(data);
    let mesh = stl_io::read_stl(&mut reader).map_err(|e| MeshError::Parse {
        path: path.to_path_buf(),
        format: "STL",
        message: e.to_string(),
    })?;
    let vertices = mesh
        .vertices
        .iter()
        .map(|v| Vec3::new(v.0[0] as Real, v.0[1] as Real, v.0[2] as Real))
        .collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| {
            [
                f.vertices[0] as u32,
                f.vertices[1] as u32,
                f.vertices[2] as u32,
            ]
        })
        .collect();
    Ok(TriMesh {
        vertices,
        triangles,
    })
}
