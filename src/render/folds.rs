//! Folds and wrinkles from the skin's compression.
//!
//! Where the simulated skin is compressed it folds: lines across the direction of compression
//! (forehead lines above a raised brow, crow's feet beside a smiling eye, the nasolabial fold
//! beside a raised cheek). [`SkinStrain`] measures, every frame, how much each vertex's
//! neighbourhood is shortened and along which direction: the edges around it at rest and now
//! give a compression tensor `Σ c·u uᵀ` (c: how much shorter the edge is, u: its rest direction),
//! smoothed once over the neighbours; its largest eigenvalue is the compression, its
//! eigenvector the direction. The skin shader turns these into a height field of lines across
//! that direction, laid out on the rest surface (along the nearest of a few fixed directions of
//! the head, blended, so the lines do not crowd where the direction turns; faded to their mean
//! where they would come closer than two pixels), and perturbs the normals with it, by a
//! bounded angle (see `shaders/skin.wgsl`); how deep, how dense and how steep the lines are is
//! in `[skin.folds]` of the look.
//!
//! Nothing here knows about expressions: every blend and every speech frame gets the folds
//! its muscles make.
//!
//! ```
//! use glam::Vec3;
//! use talking_head::render::SkinStrain;
//! // A strip of two triangles, squeezed along x to 80 %.
//! let rest = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
//! let strain = SkinStrain::new(&[0, 1, 2, 0, 2, 3], &rest, &[]);
//! let squeezed: Vec<Vec3> = rest.iter().map(|p| Vec3::new(p.x * 0.8, p.y, p.z)).collect();
//! let mut out = Vec::new();
//! strain.compute(&squeezed, &mut out);
//! assert!(out.iter().all(|f| f[3] > 0.05 && f[0].abs() > 0.9));
//! ```

use glam::Vec3;
use std::collections::HashMap;

/// Compression of a deforming mesh's vertices, from its edges.
#[derive(Debug, Clone)]
pub struct SkinStrain {
    /// Welded group of each vertex.
    group_of: Vec<u32>,
    /// A vertex of each group (they all sit at the same place).
    representative: Vec<u32>,
    /// Edges between groups, each once.
    edges: Vec<[u32; 2]>,
    /// Rest length of each edge.
    rest_length: Vec<f32>,
    /// Rest direction of each edge (unit).
    rest_direction: Vec<Vec3>,
    /// How many edges meet at each group.
    degree: Vec<u32>,
    /// How many times the tensor is averaged with the neighbours'.
    smoothing: u32,
}

/// A symmetric 3×3 tensor: xx, yy, zz, xy, xz, yz.
type Sym = [f32; 6];

fn outer(u: Vec3, c: f32) -> Sym {
    [
        c * u.x * u.x,
        c * u.y * u.y,
        c * u.z * u.z,
        c * u.x * u.y,
        c * u.x * u.z,
        c * u.y * u.z,
    ]
}

fn times(t: &Sym, v: Vec3) -> Vec3 {
    Vec3::new(
        t[0] * v.x + t[3] * v.y + t[4] * v.z,
        t[3] * v.x + t[1] * v.y + t[5] * v.z,
        t[4] * v.x + t[5] * v.y + t[2] * v.z,
    )
}

/// The largest eigenvalue and its unit eigenvector (power iteration from the largest
/// diagonal axis; the tensor is positive semi-definite).
fn principal(t: &Sym) -> (f32, Vec3) {
    let mut v = if t[0] >= t[1] && t[0] >= t[2] {
        Vec3::X
    } else if t[1] >= t[2] {
        Vec3::Y
    } else {
        Vec3::Z
    };
    for _ in 0..8 {
        let w = times(t, v);
        let l = w.length();
        if l <= 1e-12 {
            return (0.0, v);
        }
        v = w / l;
    }
    (v.dot(times(t, v)).max(0.0), v)
}

impl SkinStrain {
    /// Builds the edge list from a triangle list and the rest positions; `weld` ids (one per
    /// vertex, the same for the copies of a point split at a UV seam) join vertices, or, when
    /// empty, vertices at the same rest position are joined.
    pub fn new(indices: &[u32], rest_positions: &[Vec3], weld: &[u32]) -> Self {
        Self::smoothed(indices, rest_positions, weld, 1)
    }

    /// As [`SkinStrain::new`], with the compression tensor averaged with the neighbours'
    /// `smoothing` times (a fold spans several triangles; its direction should not turn from
    /// one vertex to the next).
    pub fn smoothed(
        indices: &[u32],
        rest_positions: &[Vec3],
        weld: &[u32],
        smoothing: u32,
    ) -> Self {
        let n = rest_positions.len();
        let mut group_of = vec![0u32; n];
        let mut representative = Vec::new();
        if weld.len() == n {
            let mut groups: HashMap<u32, u32> = HashMap::with_capacity(n);
            for (v, w) in weld.iter().enumerate() {
                let next = groups.len() as u32;
                let g = *groups.entry(*w).or_insert(next);
                if g == next {
                    representative.push(v as u32);
                }
                group_of[v] = g;
            }
        } else {
            let mut groups: HashMap<[u32; 3], u32> = HashMap::with_capacity(n);
            for (v, p) in rest_positions.iter().enumerate() {
                let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
                let next = groups.len() as u32;
                let g = *groups.entry(key).or_insert(next);
                if g == next {
                    representative.push(v as u32);
                }
                group_of[v] = g;
            }
        }
        let mut seen: HashMap<[u32; 2], ()> = HashMap::new();
        let mut edges = Vec::new();
        for tri in indices.chunks_exact(3) {
            for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                let (Some(&ga), Some(&gb)) = (group_of.get(a as usize), group_of.get(b as usize))
                else {
                    continue;
                };
                if ga == gb {
                    continue;
                }
                let key = [ga.min(gb), ga.max(gb)];
                if seen.insert(key, ()).is_none() {
                    edges.push(key);
                }
            }
        }
        let mut rest_length = Vec::with_capacity(edges.len());
        let mut rest_direction = Vec::with_capacity(edges.len());
        let mut degree = vec![0u32; representative.len()];
        for e in &edges {
            let d = rest_positions[representative[e[1] as usize] as usize]
                - rest_positions[representative[e[0] as usize] as usize];
            let l = d.length();
            rest_length.push(l);
            rest_direction.push(if l > 0.0 { d / l } else { Vec3::ZERO });
            degree[e[0] as usize] += 1;
            degree[e[1] as usize] += 1;
        }
        Self {
            group_of,
            representative,
            edges,
            rest_length,
            rest_direction,
            degree,
            smoothing,
        }
    }

    /// The compression of every vertex for `positions` (same count and order as the rest
    /// positions): `[direction (unit, rest frame), compression]`, the compression being the
    /// largest fraction by which the neighbourhood is shortened along one direction (0 at
    /// rest or where it is stretched).
    pub fn compute(&self, positions: &[Vec3], out: &mut Vec<[f32; 4]>) {
        let groups = self.representative.len();
        let mut tensor: Vec<Sym> = vec![[0.0; 6]; groups];
        for (k, e) in self.edges.iter().enumerate() {
            let (a, b) = (
                self.representative[e[0] as usize] as usize,
                self.representative[e[1] as usize] as usize,
            );
            let (Some(pa), Some(pb)) = (positions.get(a), positions.get(b)) else {
                continue;
            };
            let l0 = self.rest_length[k];
            if l0 <= 0.0 {
                continue;
            }
            let c = (1.0 - (*pb - *pa).length() / l0).max(0.0);
            if !(c > 0.0 && c.is_finite()) {
                continue;
            }
            let t = outer(self.rest_direction[k], c);
            for g in [e[0] as usize, e[1] as usize] {
                for (x, y) in tensor[g].iter_mut().zip(t) {
                    *x += y;
                }
            }
        }
        // Mean over the edges at each vertex, then over the neighbours (the mesh's triangles
        // are a few millimetres; a fold spans several).
        for (t, &d) in tensor.iter_mut().zip(&self.degree) {
            let s = 1.0 / d.max(1) as f32;
            for x in t.iter_mut() {
                *x *= s;
            }
        }
        let mut smooth = tensor.clone();
        for _ in 0..self.smoothing {
            smooth.clone_from(&tensor);
            for e in &self.edges {
                let (a, b) = (e[0] as usize, e[1] as usize);
                for i in 0..6 {
                    smooth[a][i] += tensor[b][i];
                    smooth[b][i] += tensor[a][i];
                }
            }
            for (t, &d) in smooth.iter_mut().zip(&self.degree) {
                let s = 1.0 / (1 + d) as f32;
                for x in t.iter_mut() {
                    *x *= s;
                }
            }
            std::mem::swap(&mut smooth, &mut tensor);
        }
        let per_group: Vec<[f32; 4]> = tensor
            .iter()
            .map(|t| {
                let (c, mut v) = principal(t);
                // One sign for every vertex, so that neighbours' directions do not cancel
                // when interpolated (the lines do not depend on it).
                if v.dot(Vec3::new(0.577, 0.577, 0.577)) < 0.0 {
                    v = -v;
                }
                [v.x, v.y, v.z, c]
            })
            .collect();
        out.clear();
        out.extend(self.group_of.iter().map(|&g| per_group[g as usize]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat grid in the XY plane, `n` by `n` squares of side 1.
    fn grid(n: u32) -> (Vec<Vec3>, Vec<u32>) {
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                p.push(Vec3::new(i as f32, j as f32, 0.0));
            }
        }
        let mut idx = Vec::new();
        let w = n + 1;
        for j in 0..n {
            for i in 0..n {
                let a = j * w + i;
                idx.extend([a, a + 1, a + w + 1, a, a + w + 1, a + w]);
            }
        }
        (p, idx)
    }

    #[test]
    fn rest_and_stretch_give_no_compression() {
        let (p, idx) = grid(4);
        let s = SkinStrain::new(&idx, &p, &[]);
        let mut out = Vec::new();
        s.compute(&p, &mut out);
        assert!(out.iter().all(|f| f[3] == 0.0));
        let stretched: Vec<Vec3> = p.iter().map(|q| *q * 1.2).collect();
        s.compute(&stretched, &mut out);
        assert!(out.iter().all(|f| f[3] == 0.0));
    }

    #[test]
    fn squeezing_along_y_gives_a_y_direction_and_grows_with_the_squeeze() {
        let (p, idx) = grid(4);
        let s = SkinStrain::new(&idx, &p, &[]);
        let mut light = Vec::new();
        let mut hard = Vec::new();
        let squeeze =
            |k: f32| -> Vec<Vec3> { p.iter().map(|q| Vec3::new(q.x, q.y * k, q.z)).collect() };
        s.compute(&squeeze(0.9), &mut light);
        s.compute(&squeeze(0.7), &mut hard);
        for (a, b) in light.iter().zip(&hard) {
            assert!(a[1].abs() > 0.95, "{a:?}");
            assert!(b[3] > a[3] && a[3] > 0.0, "{a:?} {b:?}");
        }
    }

    #[test]
    fn welded_copies_get_the_same_compression() {
        let (mut p, mut idx) = grid(2);
        // Split vertex 4 (the middle) into a copy used by the last two triangles.
        p.push(p[4]);
        let copy = (p.len() - 1) as u32;
        let n = idx.len();
        for i in &mut idx[n - 6..] {
            if *i == 4 {
                *i = copy;
            }
        }
        let mut weld: Vec<u32> = (0..p.len() as u32).collect();
        weld[copy as usize] = 4;
        let s = SkinStrain::new(&idx, &p, &weld);
        let squeezed: Vec<Vec3> = p.iter().map(|q| Vec3::new(q.x * 0.8, q.y, q.z)).collect();
        let mut out = Vec::new();
        s.compute(&squeezed, &mut out);
        assert_eq!(out[4], out[copy as usize]);
    }
}
