//! Triangle meshes from STL or OBJ files, and their surface sampled into a cloud with normals.

use super::PointCloud;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use parry3d_f64::shape::TriMesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Loads an STL (binary or ASCII) or OBJ mesh, multiplying coordinates by `scale` (1.0 for files
/// in metres, 0.001 for millimetres).
pub fn load_mesh(path: &Path, scale: f64) -> Result<TriMesh> {
    crate::files::check_size(path, crate::files::MAX_GEOMETRY_BYTES, "a mesh")?;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::InvalidConfig(format!("mesh scale {scale} must be positive")));
    }
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let (vertices, indices): (Vec<Point3<f64>>, Vec<[u32; 3]>) = match extension.as_deref() {
        Some("stl") => {
            let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
            let mesh = stl_io::read_stl(&mut file)
                .map_err(|e| Error::file(path, format!("not a readable STL file: {e}")))?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| Point3::new(v[0] as f64, v[1] as f64, v[2] as f64) * scale)
                .collect();
            let indices = mesh
                .faces
                .iter()
                .map(|f| [f.vertices[0] as u32, f.vertices[1] as u32, f.vertices[2] as u32])
                .collect();
            (vertices, indices)
        }
        Some("obj") => {
            let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
            let (models, _) = tobj::load_obj(path, &options)
                .map_err(|e| Error::file(path, format!("not a readable OBJ file: {e}")))?;
            let mut vertices = Vec::new();
            let mut indices = Vec::new();
            for model in models {
                let base = vertices.len() as u32;
                vertices.extend(model.mesh.positions.chunks_exact(3).map(|c| {
                    Point3::new(c[0] as f64, c[1] as f64, c[2] as f64) * scale
                }));
                indices.extend(model.mesh.indices.chunks_exact(3).map(|c| [base + c[0], base + c[1], base + c[2]]));
            }
            (vertices, indices)
        }
        _ => return Err(Error::file(path, "unknown mesh format (expected .stl or .obj)")),
    };
    if let Some(v) = vertices.iter().find(|v| !v.coords.iter().all(|c| c.is_finite())) {
        return Err(Error::file(path, format!("vertex {v} is not finite")));
    }
    if indices.iter().flatten().any(|&i| i as usize >= vertices.len()) {
        return Err(Error::file(path, "a face refers to a vertex that does not exist"));
    }
    TriMesh::new(vertices, indices).map_err(|e| Error::file(path, format!("invalid mesh: {e:?}")))
}

/// How densely to sample a mesh's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSampling {
    /// Mean spacing between samples, metres (the count is area / spacing²).
    pub spacing: f64,
    /// Upper bound on the number of samples.
    pub max_points: usize,
    /// Seed of the sampler, so that the same mesh always gives the same cloud.
    pub seed: u64,
}

impl Default for MeshSampling {
    fn default() -> Self {
        Self { spacing: 0.001, max_points: 300_000, seed: 0 }
    }
}

/// Samples points uniformly by area on the mesh's triangles, each with its triangle's normal.
pub fn sample_surface(mesh: &TriMesh, sampling: &MeshSampling) -> Result<PointCloud> {
    let triangles: Vec<_> = mesh.triangles().filter(|t| t.area() > 1e-14).collect();
    let areas: Vec<f64> = triangles.iter().map(|t| t.area()).collect();
    let total: f64 = areas.iter().sum();
    if triangles.is_empty() || total <= 0.0 {
        return Err(Error::InvalidCloud("the mesh has no surface to sample".into()));
    }
    let count = ((total / sampling.spacing.powi(2)).ceil() as usize).clamp(1, sampling.max_points);
    let mut rng = ChaCha8Rng::seed_from_u64(sampling.seed);
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut running = 0.0;
    for a in &areas {
        running += a;
        cumulative.push(running);
    }
    let mut points = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    for _ in 0..count {
        let target = rng.random::<f64>() * total;
        let i = cumulative.partition_point(|&c| c < target).min(triangles.len() - 1);
        let t = &triangles[i];
        let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        points.push(t.a + (t.b - t.a) * u + (t.c - t.a) * v);
        normals.push(t.normal().map(|n| n.into_inner()).unwrap_or(Vector3::z()));
    }
    PointCloud::new(points, Some(normals))
}
