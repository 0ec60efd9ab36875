//! Per-vertex light transport baked once from the rest head: ambient occlusion (how much of the
//! sky a point sees) and thickness (how far light travels through the skin behind a point, for
//! the translucency of ears, nostrils and lids).
//!
//! Main types: [`bake_vertices`], which casts a fixed, deterministic set of rays from every
//! vertex in parallel through the head's bounding-volume hierarchy ([`Bvh`], the face's), and
//! [`triangle_soup`], which gives it the triangles of an indexed mesh.
//!
//! ```
//! use glam::Vec3;
//! use talking_head::render::bake::{triangle_soup, Bvh};
//! // One triangle in the plane z = 1, a ray along +Z hits it at distance 1.
//! let p = [Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.0)];
//! let bvh = Bvh::from_soup(&triangle_soup(&p, &[0, 1, 2]));
//! let t = bvh.first_hit(Vec3::ZERO, Vec3::Z, 10.0).unwrap().t;
//! assert!((t - 1.0).abs() < 1e-6);
//! ```

pub use crate::face::geometry::Bvh;
use glam::Vec3;
use rayon::prelude::*;

/// What was baked for one vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexBake {
    /// Fraction of the cosine-weighted hemisphere that sees the sky, in [0, 1].
    pub ambient: f32,
    /// Distance through the surface behind the vertex, metres (capped at `max_thickness_m`).
    pub thickness_m: f32,
}

/// Settings of [`bake_vertices`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BakeSettings {
    /// Rays per vertex for ambient occlusion.
    pub rays: usize,
    /// How far an occluder counts, metres.
    pub occlusion_range_m: f32,
    /// Thickness beyond this counts as solid, metres.
    pub max_thickness_m: f32,
}

impl Default for BakeSettings {
    fn default() -> Self {
        BakeSettings {
            rays: 24,
            occlusion_range_m: 0.03,
            max_thickness_m: 0.03,
        }
    }
}

/// Bakes ambient occlusion against `occluders` and thickness against `solid` for every vertex
/// (`positions` with unit `normals`). The ray pattern is fixed, so the result is
/// deterministic.
pub fn bake_vertices(
    positions: &[Vec3],
    normals: &[Vec3],
    occluders: &Bvh,
    solid: &Bvh,
    settings: BakeSettings,
) -> Vec<VertexBake> {
    let rays = settings.rays.max(1);
    // A Fibonacci spiral over the unit disc, lifted to the hemisphere: cosine-weighted.
    let pattern: Vec<Vec3> = (0..rays)
        .map(|i| {
            let r = ((i as f32 + 0.5) / rays as f32).sqrt();
            let phi = i as f32 * 2.399_963_3;
            let (s, c) = phi.sin_cos();
            Vec3::new(r * c, r * s, (1.0 - r * r).max(0.0).sqrt())
        })
        .collect();
    let eps = 2e-4;
    positions
        .par_iter()
        .zip(normals.par_iter())
        .with_min_len(64)
        .map(|(p, n)| {
            let n = if n.is_normalized() { *n } else { Vec3::Z };
            let (t, b) = n.any_orthonormal_pair();
            let origin = *p + n * eps;
            let mut open = 0usize;
            for d in &pattern {
                let dir = (t * d.x + b * d.y + n * d.z).normalize_or(n);
                if occluders
                    .first_hit(origin, dir, settings.occlusion_range_m)
                    .is_none()
                {
                    open += 1;
                }
            }
            let thickness_m = solid
                .first_hit(*p - n * eps, -n, settings.max_thickness_m)
                .map_or(settings.max_thickness_m, |hit| hit.t);
            VertexBake {
                ambient: open as f32 / rays as f32,
                thickness_m,
            }
        })
        .collect()
}

/// The triangles of an indexed mesh, as a soup.
pub fn triangle_soup(positions: &[Vec3], indices: &[u32]) -> Vec<[Vec3; 3]> {
    indices
        .chunks_exact(3)
        .filter_map(|t| {
            Some([
                *positions.get(t[0] as usize)?,
                *positions.get(t[1] as usize)?,
                *positions.get(t[2] as usize)?,
            ])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(z: f32, half: f32, n: usize) -> Vec<[Vec3; 3]> {
        crate::face::geometry::test_shapes::grids(&[z], half, n)
    }

    #[test]
    fn a_roof_occludes_and_thin_sheets_are_thin() {
        // A vertex on a floor under a low roof sees less sky than one in the open.
        let roof = Bvh::from_soup(&grid(0.01, 0.05, 4));
        let none = Bvh::from_soup(&[]);
        let p = [Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)];
        let n = [Vec3::Z, Vec3::Z];
        let out = bake_vertices(&p, &n, &roof, &none, BakeSettings::default());
        assert!(out[0].ambient < 0.5, "{:?}", out[0]);
        assert_eq!(out[1].ambient, 1.0);
        // A sheet 4 mm behind the surface gives a thickness of 4 mm.
        let back = Bvh::from_soup(&grid(-0.004, 0.05, 4));
        let out = bake_vertices(&p[..1], &n[..1], &none, &back, BakeSettings::default());
        assert!((out[0].thickness_m - 0.004).abs() < 5e-4, "{:?}", out[0]);
    }
}
