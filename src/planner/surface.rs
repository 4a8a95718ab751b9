//! The surface a pusher meets at a border cell of the planner's index (section III-E): the
//! outward in-plane normal of the face there and its height, from the cloud's normals where it
//! has them (the "opposite surface"), otherwise from the line of the footprint's border.

use super::cell_normals::CellNormals;
use super::grid::LineFit;
use super::index::SliceIndex;
use nalgebra::Vector2;

/// The face a pusher meets at a border cell: outward unit normal (plane axes) and the mean
/// canonical height of the face's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BorderSurface {
    pub normal: Vector2<f64>,
    /// `None` when the face is only known from the footprint (no normals there): the pusher
    /// pushes at the contact's height.
    pub height: Option<f64>,
}


/// Mean resultant length of unit normals below which they do not describe one face (≈ 18° of
/// spread; a right-angled corner gives 0.71).
const MIN_NORMAL_AGREEMENT: f64 = 0.95;

/// The same over the fine radius, where a rounded end of 5 mm radius (the YCB spatula's handle)
/// spreads its normals by ±0.6 rad (0.94) and a right-angled corner still gives 0.71. A chosen
/// figure: an edge of 135° or more (0.92) counts as one face at that scale.
const MIN_CURVED_AGREEMENT: f64 = 0.9;

/// What the normals near a border point say.
enum FaceFit {
    /// Fewer than three points with in-plane normals.
    TooFew,
    /// Their mean resultant length is below the agreement asked for.
    Disagree,
    /// One face: mean unit normal (not yet oriented) and mean canonical height.
    Face { normal: Vector2<f64>, height: f64 },
}


impl SliceIndex {
    /// The surface a pusher meets near `at` (canonical): the opposite surface's normal when the
    /// cloud has one (points with in-plane normals), oriented outwards by the footprint,
    /// otherwise the footprint border's; `None` at corners and where no border is found. Normals
    /// that disagree over the normal radius are read again over half of it, so a rounded end (a
    /// handle's) keeps its face while a corner, which disagrees at any radius, has none.
    pub(super) fn surface_near(&self, at: &Vector2<f64>) -> Option<BorderSurface> {
        let border = self.border_normal(at);
        let fine = (0.5 * self.normal_radius()).max(1.5 * self.cell_size());
        let face = match self.face_normal(at, self.normal_radius(), MIN_NORMAL_AGREEMENT) {
            FaceFit::Disagree if fine < self.normal_radius() => self.face_normal(at, fine, MIN_CURVED_AGREEMENT),
            fit => fit,
        };
        match face {
            FaceFit::TooFew => border.map(|normal| BorderSurface { normal, height: None }),
            FaceFit::Disagree => None,
            // Estimated normals may point inwards; the footprint says which way is out.
            FaceFit::Face { normal, height } => {
                let normal = match border {
                    Some(b) if normal.dot(&b) < 0.0 => -normal,
                    _ => normal,
                };
                Some(BorderSurface { normal, height: Some(height) })
            }
        }
    }

    /// The mean in-plane normal and height of the points with normals within `radius` of `at`.
    fn face_normal(&self, at: &Vector2<f64>, radius: f64, min_agreement: f64) -> FaceFit {
        let half = self.cell_size() / 2.0;
        // A cell whose farthest corner is within the radius contributes all its points: its sums.
        let inside = (radius * radius) * (1.0 - 1e-12);
        let mut total = CellNormals::default();
        for (c, centre) in self.grid().cells_near_centred(*at, radius) {
            let points = self.points_in(c);
            let off = (centre - at).abs();
            // Empty cells, and cells wholly beyond the radius, add nothing.
            if points.is_empty() || (off.add_scalar(-half)).sup(&Vector2::zeros()).norm_squared() > radius * radius {
                continue;
            }
            if off.add_scalar(half).norm_squared() < inside {
                total.merge(&CellNormals::of(points));
                continue;
            }
            for point in points.iter().filter(|p| (p.uv - at).norm_squared() <= radius * radius) {
                total.add(point);
            }
        }
        let CellNormals { sum, height, count } = total;
        if count < 3 {
            FaceFit::TooFew
        } else if sum.norm() / (count as f64) < min_agreement {
            // Normals that disagree (a corner, an edge between faces) define no face to push.
            FaceFit::Disagree
        } else {
            FaceFit::Face { normal: sum.normalize(), height: height / count as f64 }
        }
    }

    /// The outward normal of the footprint's border near `at`: perpendicular to the line fitted to
    /// the border cells in the normal radius, pointing away from the footprint cells there; `None`
    /// where the border is not straight.
    fn border_normal(&self, at: &Vector2<f64>) -> Option<Vector2<f64>> {
        let (mut inward, mut inside, mut total) = (Vector2::zeros(), 0usize, 0usize);
        let mut edge = LineFit::default();
        for (c, centre) in self.grid().cells_near_centred(*at, self.normal_radius()) {
            total += 1;
            if self.in_footprint(c) {
                inward += centre - at;
                inside += 1;
                if self.on_border_line(c) {
                    edge.add(&(centre - at));
                }
            }
        }
        if inside == 0 || inside == total {
            return None;
        }
        let along = edge.direction()?;
        let normal = crate::geometry::perp(&along);
        Some(if normal.dot(&inward) > 0.0 { -normal } else { normal })
    }
}
