//! Geometry the head model is built with: triangle meshes, a bounding-volume hierarchy for ray
//! and nearest-point queries, generalised winding numbers (is a point inside a closed or nearly
//! closed surface?), and shortest paths over a mesh's edge graph.
//!
//! Main types: [`TriMesh`] (positions, normals, UVs, triangles), [`Bvh`] (ray casts, closest
//! points and inside tests over a triangle soup; also the renderer's, whose light bake casts
//! its rays through it), [`Graph`] (a mesh's vertex adjacency with edge lengths, and
//! Dijkstra over it), and the free functions [`winding_number`] and [`closest_point_on_triangle`].
//!
//! ```
//! use glam::Vec3;
//! use talking_head::face::geometry::{winding_number, Bvh};
//! // A tetrahedron around the origin, counter-clockwise seen from outside.
//! let p = [Vec3::new(1.0, 1.0, 1.0), Vec3::new(-1.0, -1.0, 1.0), Vec3::new(-1.0, 1.0, -1.0), Vec3::new(1.0, -1.0, -1.0)];
//! let tris = [[0, 1, 3], [0, 2, 1], [0, 3, 2], [1, 2, 3]];
//! assert!((winding_number(&p, &tris, Vec3::ZERO) - 1.0).abs() < 1e-4);
//! assert!(winding_number(&p, &tris, Vec3::splat(3.0)).abs() < 1e-4);
//! let bvh = Bvh::new(&p, &tris);
//! let hit = bvh.first_hit(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 10.0).unwrap();
//! assert!((hit.t - 4.0).abs() < 1e-5); // the top edge of the tetrahedron is at z = 1
//! ```

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A triangle mesh in the head frame (metres). Triangles are counter-clockwise seen from
/// outside; `normals` and `uvs` are per vertex (`uvs` may be empty).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriMesh {
    /// Vertex positions, metres.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, pointing out of the surface.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per vertex, or empty.
    pub uvs: Vec<Vec2>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from positions and triangles, with area-weighted vertex normals.
    pub fn from_triangles(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> TriMesh {
        let normals = vertex_normals(&positions, &triangles);
        TriMesh {
            positions,
            normals,
            uvs: Vec::new(),
            triangles,
        }
    }

    /// Smallest and largest corner of the box around the vertices (zero for an empty mesh).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        bounds(&self.positions)
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Total surface area, square metres.
    pub fn area(&self) -> f32 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }
}

/// Smallest and largest corner of the box around some points (zero when there are none).
pub fn bounds(points: &[Vec3]) -> (Vec3, Vec3) {
    if points.is_empty() {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    points.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// Area-weighted unit vertex normals (zero for vertices no triangle uses).
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for &[a, b, c] in triangles {
        let (pa, pb, pc) = (
            positions[a as usize],
            positions[b as usize],
            positions[c as usize],
        );
        let n = (pb - pa).cross(pc - pa);
        acc[a as usize] += n;
        acc[b as usize] += n;
        acc[c as usize] += n;
    }
    acc.into_iter().map(|n| n.normalize_or_zero()).collect()
}

/// The point of triangle `abc` nearest to `p`, with its barycentric coordinates
/// (Ericson, *Real-Time Collision Detection*, 5.1.5).
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, Vec3) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Vec3::X);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Vec3::Y);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, Vec3::new(1.0 - v, v, 0.0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Vec3::Z);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, Vec3::new(1.0 - w, 0.0, w));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, Vec3::new(0.0, 1.0 - w, w));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Vec3::new(1.0 - v - w, v, w))
}

/// Generalised winding number of `p` with respect to a triangle surface (Jacobson et al. 2013):
/// about 1 inside a closed, outward-oriented surface, about 0 outside, and in between near
/// holes. Computed in `f64` from the solid angles of the triangles (Van Oosterom & Strackee).
pub fn winding_number(positions: &[Vec3], triangles: &[[u32; 3]], p: Vec3) -> f32 {
    let p = p.as_dvec3();
    let mut sum = 0.0f64;
    for &[a, b, c] in triangles {
        let a = positions[a as usize].as_dvec3() - p;
        let b = positions[b as usize].as_dvec3() - p;
        let c = positions[c as usize].as_dvec3() - p;
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let det = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        sum += 2.0 * det.atan2(den);
    }
    (sum / (4.0 * std::f64::consts::PI)) as f32
}

/// Where a ray met a triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance along the (unit) ray direction.
    pub t: f32,
    /// Index of the triangle in the soup the hierarchy was built from.
    pub triangle: u32,
}

/// The nearest point of a surface to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// The point on the surface.
    pub point: Vec3,
    /// Its distance to the query point.
    pub distance: f32,
    /// Index of the triangle it lies on.
    pub triangle: u32,
    /// Barycentric coordinates of the point in that triangle.
    pub barycentric: Vec3,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first item; inner node: index of the right child (the left child follows).
    start_or_right: u32,
    /// Leaf: item count; inner node: 0.
    count: u32,
}

/// Triangles per leaf.
const LEAF: usize = 4;

/// A bounding-volume hierarchy over the triangles of a mesh (or a soup of them), for first-hit
/// ray casts, crossing counts and nearest-point queries. Built once (median split along the
/// longest axis); a query allocates nothing.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle corners, in leaf order.
    tris: Vec<[Vec3; 3]>,
    /// Original index of each triangle in `tris`.
    ids: Vec<u32>,
}

impl Bvh {
    /// Builds the hierarchy over `triangles` of `positions`.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Bvh {
        Bvh::build(
            triangles
                .iter()
                .enumerate()
                .map(|(i, &[a, b, c])| {
                    (
                        [
                            positions[a as usize],
                            positions[b as usize],
                            positions[c as usize],
                        ],
                        i as u32,
                    )
                })
                .collect(),
        )
    }

    /// Builds the hierarchy over a soup of triangles given by their corners; a hit's
    /// `triangle` is the index into `triangles`.
    pub fn from_soup(triangles: &[[Vec3; 3]]) -> Bvh {
        Bvh::build(
            triangles
                .iter()
                .enumerate()
                .map(|(i, t)| (*t, i as u32))
                .collect(),
        )
    }

    fn build(mut items: Vec<([Vec3; 3], u32)>) -> Bvh {
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF + 1);
        if !items.is_empty() {
            let n = items.len();
            build(&mut nodes, &mut items, 0, n);
        }
        let (tris, ids) = items.into_iter().unzip();
        Bvh { nodes, tris, ids }
    }

    /// The nearest triangle that a ray from `origin` along the unit vector `dir` meets at a
    /// distance in `(0, t_max)`.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<RayHit> {
        self.first_hit_filtered(origin, dir, t_max, |_| true)
    }

    /// Like [`Bvh::first_hit`], but only triangles for which `accept` is true count.
    pub fn first_hit_filtered(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        accept: impl Fn(u32) -> bool,
    ) -> Option<RayHit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = dir.recip();
        let mut best: Option<RayHit> = None;
        let mut limit = t_max;
        let mut stack = Stack::root();
        while let Some(i) = stack.pop() {
            let node = self.nodes[i as usize];
            if !slab(node.lo, node.hi, origin, inv, limit) {
                continue;
            }
            if node.count > 0 {
                let first = node.start_or_right as usize;
                for k in first..first + node.count as usize {
                    if let Some(t) = intersect(&self.tris[k], origin, dir) {
                        if t < limit && accept(self.ids[k]) {
                            limit = t;
                            best = Some(RayHit {
                                t,
                                triangle: self.ids[k],
                            });
                        }
                    }
                }
            } else {
                stack.push(node.start_or_right);
                stack.push(i + 1);
            }
        }
        best
    }

    /// How many triangles a ray from `origin` along `dir` crosses.
    pub fn count_hits(&self, origin: Vec3, dir: Vec3) -> usize {
        if self.nodes.is_empty() {
            return 0;
        }
        let inv = dir.recip();
        let mut count = 0;
        let mut stack = Stack::root();
        while let Some(i) = stack.pop() {
            let node = self.nodes[i as usize];
            if !slab(node.lo, node.hi, origin, inv, f32::INFINITY) {
                continue;
            }
            if node.count > 0 {
                let first = node.start_or_right as usize;
                count += self.tris[first..first + node.count as usize]
                    .iter()
                    .filter(|t| intersect_strict(t, origin, dir).is_some())
                    .count();
            } else {
                stack.push(node.start_or_right);
                stack.push(i + 1);
            }
        }
        count
    }

    /// Whether `p` is inside a closed surface, by the parity of ray crossings, in three
    /// directions that vote (so that a ray grazing an edge cannot decide alone).
    pub fn contains(&self, p: Vec3) -> bool {
        const DIRS: [Vec3; 3] = [
            Vec3::new(0.267_261_24, 0.534_522_5, 0.801_783_7),
            Vec3::new(
                -std::f32::consts::FRAC_1_SQRT_2,
                0.0,
                std::f32::consts::FRAC_1_SQRT_2,
            ),
            Vec3::new(0.408_248_3, -0.816_496_6, -0.408_248_3),
        ];
        DIRS.iter()
            .filter(|d| self.count_hits(p, **d) % 2 == 1)
            .count()
            >= 2
    }

    /// The point of the surface nearest to `p`.
    pub fn nearest(&self, p: Vec3) -> Option<Nearest> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best: Option<Nearest> = None;
        let mut best_d2 = f32::INFINITY;
        let mut stack = Stack::root();
        while let Some(i) = stack.pop() {
            let node = self.nodes[i as usize];
            let q = p.clamp(node.lo, node.hi);
            if q.distance_squared(p) >= best_d2 {
                continue;
            }
            if node.count > 0 {
                let first = node.start_or_right as usize;
                for k in first..first + node.count as usize {
                    let [a, b, c] = self.tris[k];
                    let (point, bary) = closest_point_on_triangle(p, a, b, c);
                    let d2 = point.distance_squared(p);
                    if d2 < best_d2 {
                        best_d2 = d2;
                        best = Some(Nearest {
                            point,
                            distance: d2.sqrt(),
                            triangle: self.ids[k],
                            barycentric: bary,
                        });
                    }
                }
            } else {
                // Visit the nearer child first.
                let left = self.nodes[i as usize + 1];
                let right = self.nodes[node.start_or_right as usize];
                let dl = p.clamp(left.lo, left.hi).distance_squared(p);
                let dr = p.clamp(right.lo, right.hi).distance_squared(p);
                if dl < dr {
                    stack.push(node.start_or_right);
                    stack.push(i + 1);
                } else {
                    stack.push(i + 1);
                    stack.push(node.start_or_right);
                }
            }
        }
        best
    }
}

/// A traversal's stack of nodes to visit, on the stack frame: a median split is at most 32
/// levels deep for any `u32` count of triangles, and a depth-first walk that pushes both
/// children holds at most one pending node per level plus one.
struct Stack {
    nodes: [u32; 64],
    len: usize,
}

impl Stack {
    /// A stack holding the root.
    fn root() -> Stack {
        Stack {
            nodes: [0; 64],
            len: 1,
        }
    }

    fn push(&mut self, node: u32) {
        // Never full (see above); a full stack would skip the node rather than panic.
        if let Some(slot) = self.nodes.get_mut(self.len) {
            *slot = node;
            self.len += 1;
        }
    }

    fn pop(&mut self) -> Option<u32> {
        self.len = self.len.checked_sub(1)?;
        Some(self.nodes[self.len])
    }
}

fn build(nodes: &mut Vec<Node>, items: &mut [([Vec3; 3], u32)], start: usize, end: usize) {
    let (lo, hi) = items[start..end].iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), (t, _)| {
            (
                lo.min(t[0]).min(t[1]).min(t[2]),
                hi.max(t[0]).max(t[1]).max(t[2]),
            )
        },
    );
    let index = nodes.len();
    nodes.push(Node {
        lo,
        hi,
        start_or_right: start as u32,
        count: (end - start) as u32,
    });
    if end - start <= LEAF {
        return;
    }
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = (start + end) / 2;
    let centroid = |t: &([Vec3; 3], u32)| (t.0[0][axis] + t.0[1][axis] + t.0[2][axis]) / 3.0;
    items[start..end].select_nth_unstable_by(mid - start, |a, b| {
        centroid(a)
            .partial_cmp(&centroid(b))
            .unwrap_or(Ordering::Equal)
    });
    build(nodes, items, start, mid);
    let right = nodes.len() as u32;
    build(nodes, items, mid, end);
    nodes[index].start_or_right = right;
    nodes[index].count = 0;
}

fn slab(lo: Vec3, hi: Vec3, origin: Vec3, inv: Vec3, t_max: f32) -> bool {
    let t1 = (lo - origin) * inv;
    let t2 = (hi - origin) * inv;
    let tmin = t1.min(t2).max_element().max(0.0);
    let tmax = t1.max(t2).min_element().min(t_max);
    tmin <= tmax
}

/// Möller-Trumbore, both faces, with a small tolerance so that rays along shared edges hit.
fn intersect(tri: &[Vec3; 3], origin: Vec3, dir: Vec3) -> Option<f32> {
    intersect_eps(tri, origin, dir, 1e-6)
}

/// Möller-Trumbore without tolerance (for counting crossings).
fn intersect_strict(tri: &[Vec3; 3], origin: Vec3, dir: Vec3) -> Option<f32> {
    intersect_eps(tri, origin, dir, 0.0)
}

fn intersect_eps(tri: &[Vec3; 3], origin: Vec3, dir: Vec3, eps: f32) -> Option<f32> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-14 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = origin - tri[0];
    let u = tv.dot(pv) * inv;
    if !(-eps..=1.0 + eps).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = dir.dot(qv) * inv;
    if v < -eps || u + v > 1.0 + eps {
        return None;
    }
    let t = e2.dot(qv) * inv;
    (t > 0.0).then_some(t)
}

/// A mesh's vertex adjacency as a compressed row list, with Euclidean edge lengths.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Graph {
    /// `neighbors[start[v]..start[v + 1]]` are the neighbours of vertex `v`.
    pub start: Vec<u32>,
    /// Neighbour lists, concatenated.
    pub neighbors: Vec<u32>,
    /// Length of the edge to each neighbour, metres.
    pub lengths: Vec<f32>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    d: f32,
    v: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: BinaryHeap is a max-heap and we want the smallest distance.
        other
            .d
            .partial_cmp(&self.d)
            .unwrap_or(Ordering::Equal)
            .then_with(|| other.v.cmp(&self.v))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Graph {
    /// The graph of the unique edges `edges` over `positions`.
    pub fn from_edges(positions: &[Vec3], edges: &[[u32; 2]]) -> Graph {
        let n = positions.len();
        let mut count = vec![0u32; n + 1];
        for &[a, b] in edges {
            count[a as usize + 1] += 1;
            count[b as usize + 1] += 1;
        }
        for v in 0..n {
            count[v + 1] += count[v];
        }
        let start = count.clone();
        let mut fill = count;
        let mut neighbors = vec![0u32; 2 * edges.len()];
        let mut lengths = vec![0f32; 2 * edges.len()];
        for &[a, b] in edges {
            let len = positions[a as usize].distance(positions[b as usize]);
            for (x, y) in [(a, b), (b, a)] {
                let k = fill[x as usize] as usize;
                neighbors[k] = y;
                lengths[k] = len;
                fill[x as usize] += 1;
            }
        }
        Graph {
            start,
            neighbors,
            lengths,
        }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Whether the graph has no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The neighbours of `v` with the lengths of the edges to them.
    pub fn neighbors(&self, v: u32) -> impl Iterator<Item = (u32, f32)> + '_ {
        let (a, b) = (
            self.start[v as usize] as usize,
            self.start[v as usize + 1] as usize,
        );
        self.neighbors[a..b]
            .iter()
            .copied()
            .zip(self.lengths[a..b].iter().copied())
    }

    /// Shortest distances from the nearest of `sources` along edges, never entering vertices
    /// where `blocked` is true (sources themselves may be blocked). Returns the distance of
    /// every vertex (infinite where unreachable) and the source each was reached from.
    pub fn distances(&self, sources: &[u32], blocked: &[bool]) -> (Vec<f32>, Vec<u32>) {
        let n = self.len();
        let mut dist = vec![f32::INFINITY; n];
        let mut from = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            if (s as usize) < n {
                dist[s as usize] = 0.0;
                from[s as usize] = s;
                heap.push(Entry { d: 0.0, v: s });
            }
        }
        while let Some(Entry { d, v }) = heap.pop() {
            if d > dist[v as usize] {
                continue;
            }
            for (u, len) in self.neighbors(v) {
                if blocked.get(u as usize).copied().unwrap_or(false) {
                    continue;
                }
                let nd = d + len;
                if nd < dist[u as usize] {
                    dist[u as usize] = nd;
                    from[u as usize] = from[v as usize];
                    heap.push(Entry { d: nd, v: u });
                }
            }
        }
        (dist, from)
    }

    /// For every vertex, the least over all vertices `u` (not blocked) of
    /// `start[u] + slope * distance(u, v)` along edges between unblocked vertices: `start`
    /// lowered so that it rises by at most `slope` per metre along the surface.
    pub fn limit_slope(&self, start: &[f32], slope: f32, blocked: &[bool]) -> Vec<f32> {
        let n = self.len();
        let mut out: Vec<f32> = (0..n)
            .map(|v| start.get(v).copied().unwrap_or(0.0))
            .collect();
        let mut heap: BinaryHeap<Entry> = (0..n)
            .filter(|&v| !blocked.get(v).copied().unwrap_or(false))
            .map(|v| Entry {
                d: out[v],
                v: v as u32,
            })
            .collect();
        while let Some(Entry { d, v }) = heap.pop() {
            if d > out[v as usize] {
                continue;
            }
            for (u, len) in self.neighbors(v) {
                if blocked.get(u as usize).copied().unwrap_or(false) {
                    continue;
                }
                let nd = d + slope * len;
                if nd < out[u as usize] {
                    out[u as usize] = nd;
                    heap.push(Entry { d: nd, v: u });
                }
            }
        }
        out
    }

    /// The shortest path from `a` to `b` (both included) that enters no blocked vertex other
    /// than `b`, or `None` when there is none.
    pub fn shortest_path(&self, a: u32, b: u32, blocked: &[bool]) -> Option<Vec<u32>> {
        let n = self.len();
        if a as usize >= n || b as usize >= n {
            return None;
        }
        let mut dist = vec![f32::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[a as usize] = 0.0;
        heap.push(Entry { d: 0.0, v: a });
        while let Some(Entry { d, v }) = heap.pop() {
            if v == b {
                break;
            }
            if d > dist[v as usize] {
                continue;
            }
            for (u, len) in self.neighbors(v) {
                if u != b && blocked.get(u as usize).copied().unwrap_or(false) {
                    continue;
                }
                let nd = d + len;
                if nd < dist[u as usize] {
                    dist[u as usize] = nd;
                    prev[u as usize] = v;
                    heap.push(Entry { d: nd, v: u });
                }
            }
        }
        if !dist[b as usize].is_finite() {
            return None;
        }
        let mut path = vec![b];
        let mut v = b;
        while v != a {
            v = prev[v as usize];
            path.push(v);
        }
        path.reverse();
        Some(path)
    }

    /// Connected components of the vertices that are not blocked: a component id per vertex
    /// (`u32::MAX` for blocked ones) and the number of components.
    pub fn components(&self, blocked: &[bool]) -> (Vec<u32>, u32) {
        let n = self.len();
        let mut id = vec![u32::MAX; n];
        let mut next = 0u32;
        let mut stack = Vec::new();
        for s in 0..n {
            if id[s] != u32::MAX || blocked.get(s).copied().unwrap_or(false) {
                continue;
            }
            id[s] = next;
            stack.push(s as u32);
            while let Some(v) = stack.pop() {
                for (u, _) in self.neighbors(v) {
                    let ui = u as usize;
                    if id[ui] == u32::MAX && !blocked.get(ui).copied().unwrap_or(false) {
                        id[ui] = next;
                        stack.push(u);
                    }
                }
            }
            next += 1;
        }
        (id, next)
    }
}

/// The face's regions and muscles shape their weights with the shared cubic step.
pub use crate::curves::smoothstep;

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let p: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    (i & 1) as f32 * 2.0 - 1.0,
                    ((i >> 1) & 1) as f32 * 2.0 - 1.0,
                    ((i >> 2) & 1) as f32 * 2.0 - 1.0,
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        let mut t = Vec::new();
        for [a, b, c, d] in quads {
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
        (p, t)
    }

    #[test]
    fn cube_is_outward_and_winding_numbers_tell_inside() {
        let (p, t) = cube();
        let n = vertex_normals(&p, &t);
        for (pi, ni) in p.iter().zip(&n) {
            assert!(pi.dot(*ni) > 0.0, "normals point out");
        }
        assert!((winding_number(&p, &t, Vec3::new(0.3, -0.2, 0.5)) - 1.0).abs() < 1e-4);
        assert!(winding_number(&p, &t, Vec3::new(1.5, 0.0, 0.0)).abs() < 1e-4);
    }

    #[test]
    fn bvh_agrees_with_brute_force() {
        let (p, t) = cube();
        let bvh = Bvh::new(&p, &t);
        let hit = bvh
            .first_hit(Vec3::new(0.2, 0.1, -5.0), Vec3::Z, 100.0)
            .expect("hit");
        assert!((hit.t - 4.0).abs() < 1e-5);
        // From inside, the ray meets the far face.
        let hit = bvh.first_hit(Vec3::ZERO, Vec3::X, 100.0).expect("hit");
        assert!((hit.t - 1.0).abs() < 1e-5);
        for q in [
            Vec3::new(3.0, 0.2, 0.1),
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::splat(2.0),
        ] {
            let near = bvh.nearest(q).expect("nearest");
            let brute = (0..t.len())
                .map(|k| {
                    let [a, b, c] = t[k];
                    closest_point_on_triangle(q, p[a as usize], p[b as usize], p[c as usize])
                        .0
                        .distance(q)
                })
                .fold(f32::INFINITY, f32::min);
            assert!((near.distance - brute).abs() < 1e-6);
        }
    }

    #[test]
    fn a_soups_first_hits_agree_with_brute_force() {
        let tris = test_shapes::grids(&[0.5, 1.5], 1.0, 8);
        let bvh = Bvh::from_soup(&tris);
        for k in 0..50 {
            let x = (k as f32 * 0.37).sin() * 1.2;
            let y = (k as f32 * 0.73).cos() * 1.2;
            let origin = Vec3::new(x, y, 0.0);
            let dir = Vec3::new(0.1 * (k as f32).sin(), 0.05, 1.0).normalize();
            let brute = tris
                .iter()
                .enumerate()
                .filter_map(|(i, t)| intersect(t, origin, dir).map(|d| (d, i as u32)))
                .fold(
                    (f32::INFINITY, u32::MAX),
                    |a, b| if b.0 < a.0 { b } else { a },
                );
            match bvh.first_hit(origin, dir, 100.0) {
                Some(hit) => {
                    assert!(
                        (brute.0 - hit.t).abs() < 1e-5,
                        "ray {k}: {brute:?} vs {hit:?}"
                    );
                    let [a, b, c] = tris[hit.triangle as usize];
                    let on = origin + dir * hit.t;
                    assert!(closest_point_on_triangle(on, a, b, c).0.distance(on) < 1e-5);
                }
                None => assert!(brute.0.is_infinite(), "ray {k}: missed {brute:?}"),
            }
        }
        assert!(Bvh::from_soup(&[])
            .first_hit(Vec3::ZERO, Vec3::Z, 1.0)
            .is_none());
        // A hit beyond t_max does not count.
        assert!(bvh.first_hit(Vec3::ZERO, Vec3::Z, 0.4).is_none());
    }

    #[test]
    fn paths_and_components() {
        // A square with a diagonal: 0-1-2-3-0 and 0-2.
        let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let g = Graph::from_edges(&p, &[[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]);
        let none = [false; 4];
        assert_eq!(g.shortest_path(1, 3, &none).map(|p| p.len()), Some(3));
        let (d, _) = g.distances(&[0], &none);
        assert!((d[2] - 2f32.sqrt()).abs() < 1e-6);
        let (id, n) = g.components(&[true, false, true, false]);
        assert_eq!(n, 2);
        assert_ne!(id[1], id[3]);
        assert_eq!(g.shortest_path(1, 3, &[true, false, true, false]), None);
    }
}

/// Shapes the tests of this crate build hierarchies over.
#[cfg(test)]
pub(crate) mod test_shapes {
    use glam::Vec3;

    /// Grids of `n`×`n` squares spanning ±`half` in x and y, one at each height of `zs`, as a
    /// soup of triangles.
    pub(crate) fn grids(zs: &[f32], half: f32, n: usize) -> Vec<[Vec3; 3]> {
        let mut out = Vec::new();
        let step = 2.0 * half / n as f32;
        for &z in zs {
            for i in 0..n {
                for j in 0..n {
                    let x0 = -half + i as f32 * step;
                    let y0 = -half + j as f32 * step;
                    let a = Vec3::new(x0, y0, z);
                    let b = Vec3::new(x0 + step, y0, z);
                    let c = Vec3::new(x0 + step, y0 + step, z);
                    let d = Vec3::new(x0, y0 + step, z);
                    out.push([a, b, c]);
                    out.push([a, c, d]);
                }
            }
        }
        out
    }
}
