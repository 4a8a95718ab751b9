//! Fast normals for a depth view: the covariance of all neighbours within a radius, accumulated
//! on the fly (no neighbour list, no sort), its smallest eigenvector turned to face the camera.
//! Used by [`super::depth_view_cloud`] and fusion, where a frame must be processed in a few ms.

use super::VoxelIndex;
use crate::cloud::PointCloud;
use nalgebra::{Matrix3, Point3, Vector3};
use rayon::prelude::*;

/// One unit normal per point from its neighbours within `radius_m`, facing `viewpoint`
/// (points with fewer than three neighbours get the direction towards the viewpoint).
pub fn estimate_view_normals(cloud: &PointCloud, radius_m: f64, viewpoint: Point3<f64>) -> Vec<Vector3<f64>> {
    let points = cloud.points();
    let towards_view = |p: &Point3<f64>| (viewpoint - p).try_normalize(1e-12).unwrap_or(-Vector3::z());
    let Ok(index) = VoxelIndex::from_points(points, radius_m.max(1e-4)) else {
        return points.iter().map(towards_view).collect();
    };
    points.par_iter().map(|p| facing(neighbourhood_normal(&index, p, radius_m), towards_view(p))).collect()
}

/// A model's normals estimated as a view's are ([`estimate_view_normals`]: over every
/// neighbour within `radius_m`), each turned to agree with the model's own normal there; the
/// model as it is when it has none. A mesh's exact face normals hide a box's outline from
/// point-to-plane registration (a view of a box's top and one side constrains no slide along
/// that side), where the views' normals, and the fused model's averaged from them, bend over
/// an edge and carry it: a model registered to views should be seen the same way.
pub fn with_view_like_normals(model: &PointCloud, radius_m: f64) -> crate::Result<PointCloud> {
    let Some(own) = model.normals() else { return Ok(model.clone()) };
    let Ok(index) = VoxelIndex::from_points(model.points(), radius_m.max(1e-4)) else { return Ok(model.clone()) };
    let normals = model.points().par_iter().zip(own).map(|(p, n)| facing(neighbourhood_normal(&index, p, radius_m), *n)).collect();
    model.clone().with_normals(normals)
}

/// The smallest eigenvector of the covariance of the points of `index` within `radius_m` of
/// `p`; `None` with fewer than three or no dominant plane.
fn neighbourhood_normal(index: &VoxelIndex, p: &Point3<f64>, radius_m: f64) -> Option<Vector3<f64>> {
    let mut count = 0usize;
    let mut sum = Vector3::zeros();
    let mut outer = Matrix3::zeros();
    index.for_each_within(p, radius_m, |q, _| {
        let d = q - p;
        sum += d;
        outer += d * d.transpose();
        count += 1;
    });
    if count < 3 {
        return None;
    }
    let mean = sum / count as f64;
    smallest_eigenvector(&(outer / count as f64 - mean * mean.transpose()))
}

/// `normal` turned to the side of `reference`; `reference` itself when there is no normal.
fn facing(normal: Option<Vector3<f64>>, reference: Vector3<f64>) -> Vector3<f64> {
    match normal {
        Some(n) if n.dot(&reference) < 0.0 => -n,
        Some(n) => n,
        None => reference,
    }
}

/// The unit eigenvector of the smallest eigenvalue of a symmetric 3×3 matrix, in closed form
/// (the trigonometric solution of the characteristic cubic, then the largest cross product of
/// two rows of A − λI); `None` when the matrix is (numerically) a multiple of the identity.
fn smallest_eigenvector(a: &Matrix3<f64>) -> Option<Vector3<f64>> {
    let off = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
    let q = a.trace() / 3.0;
    let diagonal = (a[(0, 0)] - q).powi(2) + (a[(1, 1)] - q).powi(2) + (a[(2, 2)] - q).powi(2);
    let p = ((diagonal + 2.0 * off) / 6.0).sqrt();
    if p.is_nan() || p <= 1e-300 {
        return None;
    }
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    // Eigenvalues q + 2p·cos(φ + 2πk/3); k = 1 gives the smallest.
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let m = a - Matrix3::identity() * smallest;
    let (r0, r1, r2) = (m.row(0).transpose(), m.row(1).transpose(), m.row(2).transpose());
    let candidates = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let best = candidates.iter().max_by(|x, y| x.norm_squared().total_cmp(&y.norm_squared()))?;
    best.try_normalize(1e-300)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_eigenvector_matches_nalgebra() {
        let rotation = nalgebra::Rotation3::from_scaled_axis(Vector3::new(0.3, -0.7, 0.2));
        let a = rotation * Matrix3::from_diagonal(&Vector3::new(4.0, 1e-4, 0.5)) * rotation.transpose();
        let expected = rotation * Vector3::y();
        let found = smallest_eigenvector(&a).expect("distinct eigenvalues");
        assert!(found.dot(&expected).abs() > 1.0 - 1e-9, "{found} vs {expected}");
        assert!(smallest_eigenvector(&Matrix3::identity()).is_none());
    }
}
