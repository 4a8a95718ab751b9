//! The Gauss-Newton normal equations of point-to-plane ICP ([`super::register`]) restricted to the
//! motions a registration may find ([`IcpMotion`]): the step, the conditioning that refuses a
//! degenerate geometry, and the covariance of the estimate.
//!
//! A motion δ = (ω, t) is a rotation ω about the source centroid and a translation t, in the
//! target frame. The freedoms are a basis B of the allowed δ (six unit vectors for a free rigid
//! motion; the turn about the sliding plane's normal and the two slides in the plane for a grasp,
//! section III-C: a parallel gripper lets the object slide and turn only in that plane). Rotations
//! are scaled by the source's span (its RMS radius) so that the reduced system H_r = Bₛᵀ H Bₛ
//! compares metres with metres.

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

/// Sums of the linearised residuals over the correspondences: H's upper triangle (21), g (6),
/// Σ r² (unweighted), the inlier count, Σ w r² and Σ w (w the robust kernel's weight).
pub(super) type Sums = [f64; 31];

/// Index of Σ r² in [`Sums`].
pub(super) const SUM_R2: usize = 27;
/// Index of the inlier count in [`Sums`].
pub(super) const SUM_COUNT: usize = 28;
/// Index of Σ w r² in [`Sums`].
pub(super) const SUM_WR2: usize = 29;
/// Index of Σ w in [`Sums`].
pub(super) const SUM_W: usize = 30;

/// Eigenvalues below this fraction of the largest are treated as unconstrained.
const NULL_SPACE: f64 = 1e-6;

/// The motions a registration may find.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IcpMotion {
    /// Any rigid motion (6 degrees of freedom).
    Free,
    /// A turn about `normal` and a slide perpendicular to it (3 degrees of freedom), `normal` in
    /// the target frame: a grasp's sliding plane (section III-C), where a parallel gripper lets
    /// the held object move.
    Planar {
        /// The plane's normal (any non-zero length), target frame.
        normal: Vector3<f64>,
    },
}

impl IcpMotion {
    /// The basis of the allowed motions δ = (ω, t), unscaled. A planar motion with an unusable
    /// normal has none (the registration then refuses as degenerate).
    pub(super) fn basis(&self) -> Vec<Vector6<f64>> {
        match self {
            IcpMotion::Free => (0..6).map(|i| Vector6::ith(i, 1.0)).collect(),
            IcpMotion::Planar { normal } => {
                let Some(n) = normal.try_normalize(1e-12).filter(|n| n.iter().all(|c| c.is_finite())) else {
                    return Vec::new();
                };
                let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
                let e1 = n.cross(&helper).normalize();
                let e2 = n.cross(&e1);
                let rotation = |v: Vector3<f64>| Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0);
                let translation = |v: Vector3<f64>| Vector6::new(0.0, 0.0, 0.0, v.x, v.y, v.z);
                vec![rotation(n), translation(e1), translation(e2)]
            }
        }
    }
}

/// The normal equations of one linearisation, reduced to a basis of freedoms.
pub(super) struct ReducedSystem {
    /// The basis scaled so that rotations are in metres at the span (columns of Bₛ).
    scaled_basis: Vec<Vector6<f64>>,
    /// H_r = Bₛᵀ H Bₛ.
    hessian: DMatrix<f64>,
    /// g_r = Bₛᵀ g.
    gradient: DVector<f64>,
    correspondences: f64,
}

impl ReducedSystem {
    /// The system of `sums` for `basis` with rotations scaled by `span` (metres).
    pub(super) fn new(sums: &Sums, basis: &[Vector6<f64>], span: f64) -> Self {
        let unscale = Vector6::new(1.0 / span, 1.0 / span, 1.0 / span, 1.0, 1.0, 1.0);
        let scaled_basis: Vec<Vector6<f64>> = basis.iter().map(|b| b.component_mul(&unscale)).collect();
        let h = hessian_of(sums);
        let g = Vector6::from_column_slice(&sums[21..27]);
        let k = scaled_basis.len();
        let hessian = DMatrix::from_fn(k, k, |i, j| scaled_basis[i].dot(&(h * scaled_basis[j])));
        let gradient = DVector::from_fn(k, |i, _| scaled_basis[i].dot(&g));
        Self { scaled_basis, hessian, gradient, correspondences: sums[SUM_COUNT] }
    }

    fn usable(&self) -> bool {
        !self.scaled_basis.is_empty() && self.correspondences >= 6.0
    }

    /// The Gauss-Newton step δ = −Bₛ H_r⁺ g_r, the pseudo-inverse truncated to the constrained
    /// directions: a motion the geometry does not observe (a plane's in-plane slide) keeps the
    /// guess instead of taking a wild step. `None` with fewer than six correspondences.
    pub(super) fn step(&self) -> Option<Vector6<f64>> {
        if !self.usable() {
            return None;
        }
        let eigen = self.hessian.clone().symmetric_eigen();
        let largest = eigen.eigenvalues.max();
        if largest.is_nan() || largest <= 0.0 {
            return None;
        }
        let mut reduced = DVector::zeros(self.gradient.len());
        for (i, &lambda) in eigen.eigenvalues.iter().enumerate() {
            if lambda > NULL_SPACE * largest {
                let v = eigen.eigenvectors.column(i);
                reduced -= v * (v.dot(&self.gradient) / lambda);
            }
        }
        let step = self.expand(&reduced);
        step.iter().all(|v| v.is_finite()).then_some(step)
    }

    /// λmin / λmax of H_r (0 for an unusable or degenerate system).
    pub(super) fn conditioning(&self) -> f64 {
        if !self.usable() {
            return 0.0;
        }
        let eigen = self.hessian.clone().symmetric_eigen().eigenvalues;
        let max = eigen.max();
        if max <= 0.0 || max.is_nan() { 0.0 } else { (eigen.min() / max).max(0.0) }
    }

    /// The least constrained allowed motion: the eigenvector of H_r's smallest eigenvalue, mapped
    /// back through Bₛ (a unit step in the scaled coordinates: a rotation part times the span
    /// and a translation part have unit norm together).
    pub(super) fn weakest_motion(&self) -> Option<Vector6<f64>> {
        if !self.usable() {
            return None;
        }
        let eigen = self.hessian.clone().symmetric_eigen();
        let weakest = eigen.eigenvectors.column(eigen.eigenvalues.imin()).into_owned();
        let motion = self.expand(&weakest);
        motion.iter().all(|v| v.is_finite()).then_some(motion)
    }

    /// The covariance of δ (unscaled, 6×6, zero outside the freedoms): the residual variance
    /// `variance` times H_r⁻¹ mapped back through Bₛ, times `inflation` (correlated samples count
    /// less, see [`super::IcpConfig::correlation_length_m`]). `None` when a freedom is
    /// unconstrained (its variance is unbounded).
    pub(super) fn covariance(&self, variance: f64, inflation: f64) -> Option<Matrix6<f64>> {
        if !self.usable() {
            return None;
        }
        let eigen = self.hessian.clone().symmetric_eigen();
        let largest = eigen.eigenvalues.max();
        if !(largest > 0.0) || eigen.eigenvalues.iter().any(|&l| l <= NULL_SPACE * largest) {
            return None;
        }
        let inverse = &eigen.eigenvectors
            * DMatrix::from_diagonal(&eigen.eigenvalues.map(|l| 1.0 / l))
            * eigen.eigenvectors.transpose();
        let k = self.scaled_basis.len();
        let mut covariance = Matrix6::zeros();
        for i in 0..k {
            for j in 0..k {
                covariance += self.scaled_basis[i] * self.scaled_basis[j].transpose() * inverse[(i, j)];
            }
        }
        let covariance = covariance * (variance * inflation);
        covariance.iter().all(|v| v.is_finite()).then_some(covariance)
    }

    fn expand(&self, reduced: &DVector<f64>) -> Vector6<f64> {
        self.scaled_basis.iter().zip(reduced.iter()).map(|(b, &y)| b * y).sum()
    }
}

fn hessian_of(sums: &Sums) -> Matrix6<f64> {
    let mut h = Matrix6::zeros();
    let mut k = 0;
    for row in 0..6 {
        for col in row..6 {
            h[(row, col)] = sums[k];
            h[(col, row)] = sums[k];
            k += 1;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sums of residuals r = nᵀ(δ-moved p − q) for points on three orthogonal planes.
    fn box_corner_sums() -> Sums {
        let mut s = [0.0; 31];
        let normals = [Vector3::x(), Vector3::y(), Vector3::z()];
        for (axis, n) in normals.iter().enumerate() {
            for i in 0..50 {
                let (a, b) = ((i % 7) as f64 * 0.01, (i / 7) as f64 * 0.01);
                let mut p = Vector3::new(a, b, 0.03);
                p = match axis {
                    0 => Vector3::new(0.0, p.x + 0.01, p.y + 0.01),
                    1 => Vector3::new(p.x + 0.01, 0.0, p.y + 0.01),
                    _ => Vector3::new(p.x + 0.01, p.y + 0.01, 0.0),
                };
                add_correspondence(&mut s, &p, n);
            }
        }
        s
    }

    /// Adds one exact correspondence (residual 0, weight 1) at `p` with normal `n`, rotations
    /// about the origin.
    fn add_correspondence(s: &mut Sums, p: &Vector3<f64>, n: &Vector3<f64>) {
        let a = p.cross(n);
        let j = [a.x, a.y, a.z, n.x, n.y, n.z];
        let mut k = 0;
        for row in 0..6 {
            for col in row..6 {
                s[k] += j[row] * j[col];
                k += 1;
            }
        }
        s[SUM_COUNT] += 1.0;
        s[SUM_W] += 1.0;
    }

    #[test]
    fn a_planar_basis_turns_about_the_normal_and_slides_across_it() {
        let normal = Vector3::new(0.0, 0.0, 2.0);
        let basis = IcpMotion::Planar { normal }.basis();
        assert_eq!(basis.len(), 3);
        let turn = basis[0];
        assert!((Vector3::new(turn[0], turn[1], turn[2]) - Vector3::z()).norm() < 1e-12);
        for slide in &basis[1..] {
            let t = Vector3::new(slide[3], slide[4], slide[5]);
            assert!(t.dot(&Vector3::z()).abs() < 1e-12 && (t.norm() - 1.0).abs() < 1e-12);
            assert_eq!(Vector3::new(slide[0], slide[1], slide[2]), Vector3::zeros());
        }
        assert!(IcpMotion::Planar { normal: Vector3::zeros() }.basis().is_empty());
    }

    #[test]
    fn the_covariance_lives_in_the_freedoms_and_shrinks_with_fewer_of_them() {
        let sums = box_corner_sums();
        let free = ReducedSystem::new(&sums, &IcpMotion::Free.basis(), 0.03).covariance(1e-6, 1.0).expect("constrained");
        let planar = ReducedSystem::new(&sums, &IcpMotion::Planar { normal: Vector3::z() }.basis(), 0.03)
            .covariance(1e-6, 1.0)
            .expect("constrained");
        // No variance along the normal, nor in the tilts, for a planar registration.
        for i in [0, 1, 5] {
            assert!(planar[(i, i)].abs() < 1e-18, "{planar}");
            assert!(free[(i, i)] > 0.0, "{free}");
        }
        // Fixing freedoms cannot make the free ones less certain.
        for i in [2, 3, 4] {
            assert!(planar[(i, i)] <= free[(i, i)] * (1.0 + 1e-9), "{i}: {planar} {free}");
        }
        let doubled = ReducedSystem::new(&sums, &IcpMotion::Free.basis(), 0.03).covariance(1e-6, 2.0).expect("constrained");
        assert!((doubled[(3, 3)] - 2.0 * free[(3, 3)]).abs() < 1e-18);
    }

    #[test]
    fn a_single_plane_leaves_its_slides_unbounded() {
        let mut sums = [0.0; 31];
        for i in 0..100 {
            let p = Vector3::new((i % 10) as f64 * 0.01, (i / 10) as f64 * 0.01, 0.0);
            add_correspondence(&mut sums, &p, &Vector3::z());
        }
        let system = ReducedSystem::new(&sums, &IcpMotion::Planar { normal: Vector3::z() }.basis(), 0.05);
        assert!(system.covariance(1e-6, 1.0).is_none());
        assert_eq!(system.conditioning(), 0.0);
    }
}
