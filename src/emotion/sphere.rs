//! The paper's proposed extension to three dimensions (section 6): "project the individual
//! emotions onto the sphere's surface and interpolate between expressions on the surface of the
//! sphere. This would permit interpolation between more than two expressions. The resulting
//! expression is then projected back to the desired distance from the origin."
//!
//! Each basic expression's point `(a, e, p)` gives a direction on the unit sphere. A target
//! direction's weights come from the basics' directions by modified Shepard interpolation on
//! the sphere (Franke and Nielson): a basic at angle θ from the target weighs
//! `((ρ - θ)₊ / (ρ θ))²`, normalised, where the reach ρ is at least 90° and wide enough that every
//! direction has basics well inside it ([`SphereMesh::new`] checks that the basics surround the
//! centre). The weights are non-negative, sum to 1, are 1 at a basic's own direction (and flat
//! there), and change smoothly everywhere else, so a small move of the point never swings the
//! face. (Barycentric weights on the directions' convex hull, tried first, swing fast inside
//! thin hull triangles: sadness, fear and tired lie almost on one great circle, and there a step
//! of power by 1 moved a muscle by a tenth.) Each basic is scaled by `R / R_i` (the ratios of
//! the three-dimensional radii), like equation 11, and antagonistic muscles are resolved by the
//! angle-weighted equation 14, as in the continuous two-dimensional rule.
//!
//! Two basics whose directions nearly coincide cannot be told apart by direction: anger
//! (34, -35.6, 20) and hate (60, -60, 30) are 2.9° apart, so any interpolation exact at both
//! would swing from one face to the other over 2.9° (a step of power by 1 would move a muscle
//! by a third of the way). Directions closer than [`MERGE_DEG`] are therefore one vertex of the
//! mesh (their mean direction), and that vertex's share is split between them by their angle on
//! the disc, as the two-dimensional rule does (ω does not depend on power). Within a small cap
//! around the vertex (reaching just past its members) the vertex alone counts, so each member
//! is still exact at its own point; over a band outside the cap its weight eases into the
//! interpolation's.
//!
//! Interpolation on the sphere alone does not reduce to the two-dimensional rule at power 0: the
//! basics do not lie in the power-0 plane (fear has power -79.4, disgust +30), so the plane cuts
//! through regions that mix in other basics, and the radius is measured in three dimensions.
//! The blender's sphere rule ([`super::BlendRule::Sphere`]) therefore mixes it with the
//! continuous rule at the point's activation and evaluation, by |power| / 100: the face is the
//! continuous rule's at power 0, this mesh's at power ±100, and continuous in between. Both
//! agree at each basic's own point, so the mixture is still exact there.

use super::expressions::BasicExpression;
use glam::DVec3;

/// Directions of basics closer than this (degrees) are one vertex of the mesh.
pub const MERGE_DEG: f64 = 8.0;
/// Past its farthest member, a merged vertex alone counts within this much more (degrees)...
const CAP_MARGIN_DEG: f64 = 0.3;
/// ... and its weight eases into the triangles' over this band beyond (degrees).
const CAP_BAND_DEG: f64 = 6.0;

/// One vertex of the mesh: a basic, or several whose directions nearly coincide.
#[derive(Debug, Clone)]
struct Vertex {
    dir: DVec3,
    /// The basics (indices), sorted by their angle on the disc.
    members: Vec<usize>,
    /// The members' angles on the disc, degrees, unwrapped to increase.
    omega_deg: Vec<f64>,
    /// Angle within which the vertex alone counts (radians; 0 for a single basic).
    cap: f64,
}

/// The basic-expression directions on the sphere, ready to interpolate between.
#[derive(Debug, Clone)]
pub struct SphereMesh {
    radii: Vec<f64>,
    vertices: Vec<Vertex>,
    /// The Shepard weights' reach, radians.
    reach: f64,
    /// The largest angle from any direction to its nearest vertex, radians.
    cover: f64,
    /// Problems found while triangulating (e.g. directions that do not surround the centre).
    pub warnings: Vec<String>,
}

fn omega_deg(v: DVec3) -> f64 {
    v.y.atan2(v.x).to_degrees().rem_euclid(360.0)
}

impl SphereMesh {
    /// Triangulates the directions of `basics` (in their order).
    pub fn new(basics: &[BasicExpression]) -> Self {
        let mut dirs = Vec::with_capacity(basics.len());
        let mut radii = Vec::with_capacity(basics.len());
        for b in basics {
            let v = DVec3::new(b.point.activation, b.point.evaluation, b.point.power);
            let r = v.length();
            radii.push(r);
            dirs.push(if r > 0.0 { v / r } else { DVec3::X });
        }
        // Merge directions that nearly coincide (greedily, in order).
        let merge = MERGE_DEG.to_radians();
        let mut vertices: Vec<Vertex> = Vec::new();
        for (i, &d) in dirs.iter().enumerate() {
            match vertices
                .iter_mut()
                .find(|v| v.members.iter().any(|&m| dirs[m].angle_between(d) < merge))
            {
                Some(v) => v.members.push(i),
                None => vertices.push(Vertex {
                    dir: d,
                    members: vec![i],
                    omega_deg: Vec::new(),
                    cap: 0.0,
                }),
            }
        }
        for v in &mut vertices {
            let mean: DVec3 = v.members.iter().map(|&m| dirs[m]).sum();
            v.dir = mean.normalize_or(dirs[v.members[0]]);
            let mut by_angle: Vec<(f64, usize)> =
                v.members.iter().map(|&m| (omega_deg(dirs[m]), m)).collect();
            by_angle.sort_by(|a, b| a.0.total_cmp(&b.0));
            // Unwrap: members lie within a few degrees of each other on the disc.
            for k in 1..by_angle.len() {
                while by_angle[k].0 - by_angle[k - 1].0 > 180.0 {
                    by_angle[k].0 -= 360.0;
                }
            }
            v.members = by_angle.iter().map(|x| x.1).collect();
            v.omega_deg = by_angle.iter().map(|x| x.0).collect();
            if v.members.len() > 1 {
                let far = v
                    .members
                    .iter()
                    .map(|&m| dirs[m].angle_between(v.dir))
                    .fold(0.0, f64::max);
                v.cap = far + CAP_MARGIN_DEG.to_radians();
            }
        }
        // How far any direction is from its nearest vertex (over a dense even spread of
        // directions): the reach must cover that with room to spare.
        let samples = 4000usize;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut cover = 0.0f64;
        for k in 0..samples {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / samples as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            let d = DVec3::new(r * a.cos(), r * a.sin(), z);
            let nearest = vertices
                .iter()
                .map(|v| d.angle_between(v.dir))
                .fold(f64::INFINITY, f64::min);
            cover = cover.max(nearest);
        }
        let mut warnings = Vec::new();
        if basics.len() >= 2 && cover > std::f64::consts::FRAC_PI_2 {
            warnings.push(format!(
                "the basic expressions' directions do not surround the centre of the space \
                 (some directions are {:.0}° from the nearest); those use the nearest ones",
                cover.to_degrees()
            ));
        }
        let reach = (1.5 * cover).clamp(std::f64::consts::FRAC_PI_2, std::f64::consts::PI);
        Self {
            radii,
            vertices,
            reach,
            cover,
            warnings,
        }
    }

    /// The largest angle from any direction to its nearest basic (merged ones as one),
    /// degrees.
    pub fn cover_deg(&self) -> f64 {
        self.cover.to_degrees()
    }

    /// Groups of basics whose directions nearly coincide and share one vertex of the mesh.
    pub fn merged(&self) -> Vec<Vec<usize>> {
        self.vertices
            .iter()
            .filter(|v| v.members.len() > 1)
            .map(|v| v.members.clone())
            .collect()
    }

    /// The three-dimensional radius of each basic's point.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// The vertices' weights for a direction (unit): modified Shepard on the sphere, 1 at a
    /// vertex's own direction.
    fn vertex_weights(&self, direction: DVec3) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity(self.vertices.len());
        for (i, v) in self.vertices.iter().enumerate() {
            let theta = direction.angle_between(v.dir);
            if theta < 1e-9 {
                return vec![(i, 1.0)];
            }
            if theta < self.reach {
                let w = (self.reach - theta) / (self.reach * theta);
                out.push((i, w * w));
            }
        }
        if out.is_empty() {
            // Farther than the reach from everything (basics that do not surround the centre):
            // the nearest vertex.
            let nearest = (0..self.vertices.len()).min_by(|&a, &b| {
                direction
                    .angle_between(self.vertices[a].dir)
                    .total_cmp(&direction.angle_between(self.vertices[b].dir))
            });
            return nearest.map(|i| vec![(i, 1.0)]).unwrap_or_default();
        }
        let sum: f64 = out.iter().map(|(_, w)| w).sum();
        // Round-off leaves weights like 1e-17 next to a vertex's own direction; drop them so a
        // basic is reproduced exactly (the change is far below anything visible).
        out.retain(|(_, w)| w / sum >= 1e-9);
        let sum: f64 = out.iter().map(|(_, w)| w).sum();
        for (_, w) in out.iter_mut() {
            *w /= sum;
        }
        out
    }

    /// How a merged vertex's share splits between its members for a direction: by the
    /// direction's angle on the disc, between the members' angles (each exact within a zone of
    /// a quarter of the gap to its neighbour, at most 1°), evenly where the direction has no
    /// angle on the disc (straight along the power axis).
    fn split(&self, v: &Vertex, direction: DVec3) -> Vec<(usize, f64)> {
        let k = v.members.len();
        if k == 1 {
            return vec![(v.members[0], 1.0)];
        }
        let first = v.omega_deg[0];
        let mut target = omega_deg(direction);
        // The target's angle, unwrapped next to the members'.
        while target - first > 180.0 {
            target -= 360.0;
        }
        while first - target > 180.0 {
            target += 360.0;
        }
        let zone = |i: usize| -> f64 {
            let gap_prev = if i > 0 {
                v.omega_deg[i] - v.omega_deg[i - 1]
            } else {
                f64::INFINITY
            };
            let gap_next = if i + 1 < k {
                v.omega_deg[i + 1] - v.omega_deg[i]
            } else {
                f64::INFINITY
            };
            1.0f64.min(gap_prev / 4.0).min(gap_next / 4.0)
        };
        let mut by_angle = vec![0.0; k];
        if target <= v.omega_deg[0] + zone(0) {
            by_angle[0] = 1.0;
        } else if target >= v.omega_deg[k - 1] - zone(k - 1) {
            by_angle[k - 1] = 1.0;
        } else {
            for i in 0..k - 1 {
                let (lo, hi) = (v.omega_deg[i] + zone(i), v.omega_deg[i + 1] - zone(i + 1));
                if target <= hi {
                    let t = ((target - lo) / (hi - lo).max(1e-12)).clamp(0.0, 1.0);
                    by_angle[i] = 1.0 - t;
                    by_angle[i + 1] = t;
                    break;
                }
            }
        }
        // Near the power axis the disc's angle means nothing: share evenly there.
        let disc = (direction.x * direction.x + direction.y * direction.y).sqrt();
        let s = (disc / 0.2).clamp(0.0, 1.0);
        let even = 1.0 / k as f64;
        v.members
            .iter()
            .zip(by_angle)
            .map(|(&m, a)| (m, even + (a - even) * s))
            .collect()
    }

    /// The basics and weights for a direction (need not be normalised): positive weights
    /// summing to 1.
    pub fn weights(&self, direction: DVec3) -> Vec<(usize, f64)> {
        let d = direction.normalize_or(DVec3::X);
        let mut per_vertex = self.vertex_weights(d);
        // Within a merged vertex's cap it alone counts; over the band beyond, its weight
        // eases into the triangles'.
        for (vi, v) in self.vertices.iter().enumerate() {
            if v.members.len() < 2 {
                continue;
            }
            let angle = d.angle_between(v.dir);
            let band = CAP_BAND_DEG.to_radians();
            let alone = 1.0 - ((angle - v.cap) / band).clamp(0.0, 1.0);
            let alone = alone * alone * (3.0 - 2.0 * alone);
            if alone > 0.0 {
                for (j, w) in per_vertex.iter_mut() {
                    *w *= 1.0 - alone;
                    if *j == vi {
                        *w += alone;
                    }
                }
                if !per_vertex.iter().any(|(j, _)| *j == vi) {
                    per_vertex.push((vi, alone));
                }
            }
        }
        let mut out: Vec<(usize, f64)> = Vec::new();
        for (vi, w) in per_vertex {
            if w <= 0.0 {
                continue;
            }
            for (m, s) in self.split(&self.vertices[vi], d) {
                if s * w > 1e-12 {
                    match out.iter_mut().find(|(i, _)| *i == m) {
                        Some((_, x)) => *x += s * w,
                        None => out.push((m, s * w)),
                    }
                }
            }
        }
        let sum: f64 = out.iter().map(|(_, w)| w).sum();
        if sum > 0.0 {
            for (_, w) in out.iter_mut() {
                *w /= sum;
            }
        }
        out.sort_by_key(|&(i, _)| i);
        out
    }
}
