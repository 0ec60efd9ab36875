//! Placing the muscle layout on a head: every point of the layout put on the bone, beneath
//! the skin or where it is given (`Fit`), the fibres between them following the face, the
//! sphincters' closed loops, and each muscle's influence on the skin nodes near it
//! (`build`).

use super::spec::{Defaults, Layer, MuscleLayout, MuscleSpec, PointSpec};
use super::{Fibre, Influence, Muscle, MuscleKind};
use crate::controls::{Control, Side};
use crate::curves::{raised_cosine, smoothstep};
use crate::face::bones::{Bone, Bones};
use crate::face::geometry::{closest_point_on_triangle, Bvh};
use crate::face::regions::{Region, Regions};
use crate::face::skin::Skin;
use crate::face::FaceError;
use glam::Vec3;
use std::collections::BTreeMap;

/// What the muscles are fitted to.
pub(crate) struct Fit<'a> {
    pub skin: &'a Skin,
    pub regions: &'a Regions,
    pub bones: &'a Bones,
    pub landmarks: &'a BTreeMap<String, Vec3>,
    pub scale: f32,
    /// The skin's triangles on the face's surface (not the inside of the mouth or the eye
    /// sockets), which layout points are placed on, and a hierarchy over them.
    pub surface: &'a [[u32; 3]],
    pub bvh: &'a Bvh,
}

/// A point placed on the head, with what is needed to blend between placed points.
#[derive(Debug, Clone, Copy)]
struct Placed {
    /// Final position.
    pos: Vec3,
    /// The point on the skin surface it hangs beneath (for free points: the raw point).
    surface: Vec3,
    /// Fraction of the tissue depth beneath the skin (1 for bone).
    frac: f32,
    /// Whether it hangs beneath the skin (bone or skin layer).
    snapped: bool,
    /// Mandible weight where it was snapped.
    jaw: f32,
}

impl Fit<'_> {
    fn raw(&self, spec: &PointSpec) -> Result<Vec3, FaceError> {
        let mut sum = Vec3::ZERO;
        let mut wsum = 0.0;
        for (name, w) in &spec.at {
            let p = self.landmarks.get(name).ok_or_else(|| {
                FaceError::Geometry(format!(
                    "the muscle layout names landmark `{name}`, which is missing"
                ))
            })?;
            sum += *p * *w;
            wsum += *w;
        }
        if wsum.is_nan() || wsum <= 0.0 {
            return Err(FaceError::Geometry(
                "a point of the muscle layout has no positive landmark weights".into(),
            ));
        }
        Ok(sum / wsum + Vec3::from(spec.offset_mm) * 1e-3 * self.scale)
    }

    /// The point of the face's surface nearest to `q`: position, normal, tissue depth, anchor
    /// and mandible weight, blended over the triangle it lies on.
    fn on_skin(&self, q: Vec3) -> (Vec3, Vec3, f32, Vec3, f32) {
        let skin = self.skin;
        match self.bvh.nearest(q) {
            Some(near) => {
                let tri = self.surface[near.triangle as usize];
                let b = near.barycentric;
                let mix = |f: &dyn Fn(usize) -> Vec3| {
                    f(tri[0] as usize) * b.x + f(tri[1] as usize) * b.y + f(tri[2] as usize) * b.z
                };
                let mixs = |f: &dyn Fn(usize) -> f32| {
                    f(tri[0] as usize) * b.x + f(tri[1] as usize) * b.y + f(tri[2] as usize) * b.z
                };
                let normal = mix(&|v| skin.rest_normals[v]).normalize_or_zero();
                let depth = mixs(&|v| self.bones.depth_m[v]);
                let anchor = mix(&|v| self.bones.anchors[v]);
                let jaw = mixs(&|v| self.regions.mandible_weight[v]);
                let _ = closest_point_on_triangle; // the hierarchy already used it
                (near.point, normal, depth, anchor, jaw)
            }
            None => (q, Vec3::ZERO, 0.0, q, 0.0),
        }
    }

    fn place(
        &self,
        spec: &PointSpec,
        default: Layer,
        default_depth: f32,
    ) -> Result<Placed, FaceError> {
        let raw = self.raw(spec)?;
        let layer = spec.layer.unwrap_or(default);
        Ok(match layer {
            Layer::Free => Placed {
                pos: raw,
                surface: raw,
                frac: 0.0,
                snapped: false,
                jaw: 0.0,
            },
            Layer::Bone => {
                let (s, _, _, anchor, jaw) = self.on_skin(raw);
                Placed {
                    pos: anchor,
                    surface: s,
                    frac: 1.0,
                    snapped: true,
                    jaw,
                }
            }
            Layer::Skin => {
                let frac = spec.depth.unwrap_or(default_depth);
                let (s, n, d, _, jaw) = self.on_skin(raw);
                Placed {
                    pos: s - n * d * frac,
                    surface: s,
                    frac,
                    snapped: true,
                    jaw,
                }
            }
        })
    }

    /// A point between two placed points, following the face when both hang beneath it.
    fn between(&self, a: &Placed, b: &Placed, s: f32) -> Vec3 {
        if a.snapped && b.snapped {
            let (surf, n, d, _, _) = self.on_skin(a.surface.lerp(b.surface, s));
            let frac = a.frac + (b.frac - a.frac) * s;
            surf - n * d * frac
        } else {
            a.pos.lerp(b.pos, s)
        }
    }

    fn chain(&self, stops: &[Placed], segments: u32) -> Fibre {
        let legs = stops.len() - 1;
        let per_leg = (segments as usize / legs).max(1);
        let mut points = vec![stops[0].pos];
        for k in 0..legs {
            for j in 1..=per_leg {
                let s = j as f32 / per_leg as f32;
                points.push(if j == per_leg {
                    stops[k + 1].pos
                } else {
                    self.between(&stops[k], &stops[k + 1], s)
                });
            }
        }
        Fibre {
            points,
            closed: false,
        }
    }
}

fn lerp_spec(a: &PointSpec, b: &PointSpec, t: f32) -> PointSpec {
    let mut at: BTreeMap<String, f32> = BTreeMap::new();
    let (wa, wb): (f32, f32) = (a.at.values().sum(), b.at.values().sum());
    for (k, w) in &a.at {
        *at.entry(k.clone()).or_default() += (1.0 - t) * w / wa.max(1e-9);
    }
    for (k, w) in &b.at {
        *at.entry(k.clone()).or_default() += t * w / wb.max(1e-9);
    }
    let o = |i: usize| a.offset_mm[i] + (b.offset_mm[i] - a.offset_mm[i]) * t;
    PointSpec {
        at,
        offset_mm: [o(0), o(1), o(2)],
        layer: a.layer,
        depth: a.depth,
    }
}

/// Builds every muscle of the layout on a head.
pub(crate) fn build(layout: &MuscleLayout, fit: &Fit) -> Result<Vec<Muscle>, FaceError> {
    let specs = layout.expanded();
    let d = &layout.defaults;
    let mut muscles = Vec::with_capacity(specs.len());
    for spec in &specs {
        let control = Control::from_name(&spec.name).ok_or_else(|| {
            FaceError::Geometry(format!("`{}` is not a muscle of the inventory", spec.name))
        })?;
        let segments = spec.segments.unwrap_or(match spec.kind {
            MuscleKind::Sphincter => d.loop_segments,
            _ => d.segments,
        });
        let mut fibres = Vec::new();
        let mut centre = None;
        let mut jaw = Vec::new();
        match spec.kind {
            MuscleKind::Linear | MuscleKind::Sheet => {
                let (Some(origin), Some(insertion)) = (&spec.origin, &spec.insertion) else {
                    return Err(FaceError::Geometry(format!(
                        "muscle `{}` lacks an origin or insertion",
                        spec.name
                    )));
                };
                let count = if spec.kind == MuscleKind::Sheet {
                    spec.fibres.unwrap_or(3).max(1)
                } else {
                    1
                };
                let [o0, o1] = origin.ends();
                let [i0, i1] = insertion.ends();
                let mut sides = vec![false];
                if spec.bilateral {
                    sides.push(true);
                }
                for mirrored in sides {
                    for f in 0..count {
                        let t = if count == 1 {
                            0.5
                        } else {
                            f as f32 / (count - 1) as f32
                        };
                        let mut o = lerp_spec(o0, o1, t);
                        let mut i = lerp_spec(i0, i1, t);
                        let mut via = spec.via.clone();
                        if mirrored {
                            o = o.mirrored();
                            i = i.mirrored();
                            via = via.iter().map(PointSpec::mirrored).collect();
                        }
                        let mut stops = vec![fit.place(&o, Layer::Bone, 1.0)?];
                        for v in &via {
                            stops.push(fit.place(v, Layer::Free, 0.0)?);
                        }
                        stops.push(fit.place(&i, Layer::Skin, d.insertion_depth)?);
                        jaw.push(stops[0].jaw);
                        fibres.push(fit.chain(&stops, segments));
                    }
                }
            }
            MuscleKind::Sphincter => {
                let c = spec.centre.as_ref().ok_or_else(|| {
                    FaceError::Geometry(format!("sphincter `{}` lacks a centre", spec.name))
                })?;
                centre = Some(fit.place(c, Layer::Free, 0.0)?.pos);
                let stops: Vec<Placed> = spec
                    .loop_points
                    .iter()
                    .map(|p| fit.place(p, Layer::Skin, spec.loop_depth.unwrap_or(d.loop_depth)))
                    .collect::<Result<_, _>>()?;
                fibres.push(closed_loop(fit, &stops, segments as usize));
            }
        }
        let bone = match spec.kind {
            MuscleKind::Sphincter => None,
            _ => {
                let mean = jaw.iter().sum::<f32>() / jaw.len().max(1) as f32;
                Some(if mean >= 0.5 {
                    Bone::Mandible
                } else {
                    Bone::Skull
                })
            }
        };
        muscles.push(Muscle {
            control,
            kind: spec.kind,
            bone,
            fibres,
            centre,
            radius_m: spec.radius_mm.unwrap_or(d.radius_mm) * 1e-3 * fit.scale,
            influence: Vec::new(),
        });
    }
    for (spec, m) in specs.iter().zip(muscles.iter_mut()) {
        m.influence = influence(spec, m, d, fit)?;
    }
    // Inventory order.
    muscles.sort_by_key(|m| m.control.index());
    Ok(muscles)
}

/// A closed Catmull-Rom loop through the placed points, put back beneath the skin.
fn closed_loop(fit: &Fit, stops: &[Placed], segments: usize) -> Fibre {
    let k = stops.len();
    let segments = segments.max(k);
    let mut points = Vec::with_capacity(segments);
    for j in 0..segments {
        let u = j as f32 * k as f32 / segments as f32;
        let i = u.floor() as usize % k;
        let t = u - u.floor();
        let p0 = stops[(i + k - 1) % k];
        let p1 = stops[i];
        let p2 = stops[(i + 1) % k];
        let p3 = stops[(i + 2) % k];
        let cr = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| {
            let t2 = t * t;
            let t3 = t2 * t;
            0.5 * ((2.0 * b)
                + (c - a) * t
                + (2.0 * a - 5.0 * b + 4.0 * c - d) * t2
                + (3.0 * b - a - 3.0 * c + d) * t3)
        };
        let surf = cr(p0.surface, p1.surface, p2.surface, p3.surface);
        let frac = p1.frac + (p2.frac - p1.frac) * t;
        let (s, n, d, _, _) = fit.on_skin(surf);
        points.push(s - n * d * frac);
    }
    Fibre {
        points,
        closed: true,
    }
}

/// The area a sphincter's loop encloses, seen along its axis, near its plane.
struct LoopArea {
    centre: Vec3,
    axis: Vec3,
    u: Vec3,
    v: Vec3,
    polygon: Vec<(f32, f32)>,
    depth: f32,
}

impl LoopArea {
    fn new(centre: Vec3, points: &[Vec3], depth: f32) -> LoopArea {
        let n = points.len();
        let axis = (0..n)
            .map(|i| (points[i] - centre).cross(points[(i + 1) % n] - centre))
            .sum::<Vec3>()
            .normalize_or(Vec3::Z);
        let u = axis.any_orthonormal_vector();
        let v = axis.cross(u);
        let polygon = points
            .iter()
            .map(|p| ((*p - centre).dot(u), (*p - centre).dot(v)))
            .collect();
        LoopArea {
            centre,
            axis,
            u,
            v,
            polygon,
            depth,
        }
    }

    /// Whether `q` projects inside the loop and lies within `depth` of the plane through the
    /// centre.
    fn contains(&self, q: Vec3) -> bool {
        let d = q - self.centre;
        let (x, y) = (d.dot(self.u), d.dot(self.v));
        if d.dot(self.axis).abs() > self.depth {
            return false;
        }
        // Crossing number.
        let mut inside = false;
        let n = self.polygon.len();
        for i in 0..n {
            let (xa, ya) = self.polygon[i];
            let (xb, yb) = self.polygon[(i + 1) % n];
            if (ya > y) != (yb > y) && x < xa + (y - ya) / (yb - ya) * (xb - xa) {
                inside = !inside;
            }
        }
        inside
    }
}

/// The nearest point of a fibre to `q`: (segment, t on it, distance, fraction of the chain's
/// length from its start, how far past the chain's end along its last direction).
fn nearest_on_fibre(f: &Fibre, length: f32, q: Vec3) -> (usize, f32, f32, f32, f32) {
    let total = length.max(1e-9);
    let mut best = (0usize, 0.0f32, f32::INFINITY, 0.0f32, 0.0f32);
    let mut run = 0.0;
    for i in 0..f.segment_count() {
        let (a, b) = f.segment(i);
        let ab = b - a;
        let len2 = ab.length_squared().max(1e-18);
        let t = ((q - a).dot(ab) / len2).clamp(0.0, 1.0);
        let d = q.distance(a + ab * t);
        if d < best.2 {
            best = (i, t, d, (run + t * len2.sqrt()) / total, 0.0);
        }
        run += len2.sqrt();
    }
    if !f.closed && best.0 + 1 == f.segment_count() && best.1 >= 1.0 {
        let (a, b) = f.segment(best.0);
        let dir = (b - a).normalize_or_zero();
        let past = (q - b).dot(dir);
        if past > 0.0 {
            best.4 = past;
            best.2 = (q.distance_squared(b) - past * past).max(0.0).sqrt();
        }
    }
    best
}

fn influence(
    spec: &MuscleSpec,
    m: &Muscle,
    d: &Defaults,
    fit: &Fit,
) -> Result<Vec<Influence>, FaceError> {
    let scale = fit.scale;
    let width = spec.width_mm.unwrap_or(d.width_mm) * 1e-3 * scale;
    let reach = spec.reach_mm.unwrap_or(d.reach_mm) * 1e-3 * scale;
    let start = spec.start.unwrap_or(d.start);
    let midline = d.midline_mm * 1e-3 * scale;
    let allowed: Vec<Region> = match &spec.regions {
        Some(list) => list.iter().filter_map(|n| Region::from_name(n)).collect(),
        None => Region::ALL
            .iter()
            .copied()
            .filter(|r| {
                !matches!(
                    r,
                    Region::EyeSocketL | Region::EyeSocketR | Region::MouthInterior
                )
            })
            .collect(),
    };
    let excluded: Vec<Region> = spec
        .exclude
        .iter()
        .filter_map(|n| Region::from_name(n))
        .collect();
    let side = m.control.info().side;
    let skin = fit.skin;
    // Only nodes near the muscle can be reached.
    let (lo, hi) = crate::face::geometry::bounds(
        &m.fibres
            .iter()
            .flat_map(|f| f.points.iter().copied())
            .collect::<Vec<_>>(),
    );
    let pad = Vec3::splat(width + reach);
    let (lo, hi) = (lo - pad, hi + pad);
    let lengths: Vec<f32> = m.fibres.iter().map(Fibre::length).collect();
    let filled = match (m.kind, spec.fill, m.centre, m.fibres.first()) {
        (MuscleKind::Sphincter, true, Some(c), Some(f)) => Some(LoopArea::new(
            c,
            &f.points,
            spec.fill_depth_mm.unwrap_or(d.fill_depth_mm) * 1e-3 * scale,
        )),
        _ => None,
    };
    let mut out = Vec::new();
    for (node, &q) in skin.rest_positions.iter().enumerate() {
        if q.cmplt(lo).any() || q.cmpgt(hi).any() {
            continue;
        }
        let region = fit.regions.labels[node];
        // The mouth corners belong to both lips: a muscle reaches them unless it leaves out
        // both lips.
        let ok = if fit.regions.lips.corners.contains(&(node as u32)) {
            [Region::UpperLip, Region::LowerLip]
                .iter()
                .any(|r| allowed.contains(r) && !excluded.contains(r))
        } else {
            allowed.contains(&region) && !excluded.contains(&region)
        };
        if !ok {
            continue;
        }
        match side {
            Side::Left if q.x < -midline => continue,
            Side::Right if q.x > midline => continue,
            _ => {}
        }
        let mut best: Option<Influence> = None;
        for (fi, f) in m.fibres.iter().enumerate() {
            let (seg, t, dist, frac, past) = nearest_on_fibre(f, lengths[fi], q);
            let along = if m.kind == MuscleKind::Sphincter {
                1.0
            } else if past > 0.0 {
                1.0 - smoothstep(0.0, reach, past)
            } else {
                smoothstep(start, 1.0, frac)
            };
            let inside = filled.as_ref().is_some_and(|a| a.contains(q));
            let w = if inside {
                1.0
            } else {
                along * raised_cosine(dist, width)
            };
            if w > 0.01 && best.is_none_or(|b| w > b.weight) {
                best = Some(Influence {
                    node: node as u32,
                    weight: w,
                    fibre: fi as u16,
                    segment: seg as u16,
                    t,
                });
            }
        }
        out.extend(best);
    }
    if out.is_empty() {
        return Err(FaceError::Geometry(format!(
            "muscle `{}` reaches no skin (check its layout)",
            m.control
        )));
    }
    Ok(out)
}
