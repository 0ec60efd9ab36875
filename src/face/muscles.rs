//! The facial muscles as geometry, after Kähler, Haber and Seidel (2001): linear and sheet
//! muscles as chains of segments from an origin on the bone to an insertion in the skin,
//! sphincters as closed loops around a centre, each with the skin it moves.
//!
//! The layout is data (`assets/head/muscles.toml`): every point is a weighted mean of
//! landmarks plus an offset in millimetres (scaled with the head), placed on a layer: `bone`
//! (the skull or mandible beneath the nearest skin point), `skin` (a fraction of the tissue
//! depth beneath the skin) or `free` (as given, for points deep in the head such as the back of
//! the orbit). The points in between follow the face: each is put back beneath the skin at a
//! depth blended between its ends. So the layout refits to any head with the same landmarks.
//! Left muscles are written once and mirrored to the right.
//!
//! A skin node's influence weight for a linear or sheet muscle is a raised cosine of its
//! distance from the nearest fibre, times a ramp along the fibre (nothing near the origin, full
//! at the insertion, fading past it), in the spirit of Waters' linear muscle (REFERENCE §9);
//! for a sphincter, the raised cosine of its distance from the loop. Each influence records the
//! fibre segment the node is coupled to.
//!
//! Main types: [`Muscle`], [`MuscleKind`], [`Fibre`], [`Influence`], and [`MuscleLayout`]
//! (the parsed file).
//!
//! ```
//! use talking_head::controls::Control;
//! use talking_head::face::HeadModel;
//! let head = HeadModel::builtin().unwrap();
//! let zyg = head.muscle(Control::ZygomaticusMajorL).unwrap();
//! assert_eq!(zyg.fibres.len(), 1);
//! assert!(!zyg.influence.is_empty());
//! ```

use super::bones::{Bone, Bones};
use super::geometry::{closest_point_on_triangle, Bvh};
use super::regions::{Region, Regions};
use super::skin::Skin;
use super::FaceError;
use crate::controls::{Control, Side};
use crate::curves::{raised_cosine, smoothstep};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The built-in muscle layout.
pub const BUILTIN_MUSCLES: &str = include_str!("../../assets/head/muscles.toml");

/// The three kinds of muscle of Kähler et al.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuscleKind {
    /// One chain of segments from origin to insertion; contracts toward the origin.
    Linear,
    /// Parallel fibres side by side; contracts along them.
    Sheet,
    /// A closed loop; contracts toward its centre.
    Sphincter,
}

/// One fibre: a chain of points. Segment `i` runs from `points[i]` to `points[i + 1]`; a closed
/// fibre also has a segment from the last point back to the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fibre {
    /// Points along the fibre, head frame, metres. For linear and sheet muscles the first is
    /// the origin and the last the insertion.
    pub points: Vec<Vec3>,
    /// Whether the chain closes on itself (sphincters).
    pub closed: bool,
}

impl Fibre {
    /// Number of segments.
    pub fn segment_count(&self) -> usize {
        if self.closed {
            self.points.len()
        } else {
            self.points.len().saturating_sub(1)
        }
    }

    /// Segment `i` as its two end points.
    pub fn segment(&self, i: usize) -> (Vec3, Vec3) {
        let n = self.points.len();
        (self.points[i], self.points[(i + 1) % n])
    }

    /// Length of the chain, metres.
    pub fn length(&self) -> f32 {
        (0..self.segment_count())
            .map(|i| {
                let (a, b) = self.segment(i);
                a.distance(b)
            })
            .sum()
    }
}

/// How strongly a muscle moves one skin node, and where the node is coupled to it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Influence {
    /// The skin node.
    pub node: u32,
    /// Weight in (0, 1].
    pub weight: f32,
    /// The fibre the node is coupled to.
    pub fibre: u16,
    /// The segment of that fibre.
    pub segment: u16,
    /// Where along the segment (0 at its start, 1 at its end) the node's nearest point lies.
    pub t: f32,
}

/// One muscle of the inventory, as geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Muscle {
    /// Its control (a muscle of [`Control::muscles`]); serialised by name.
    #[serde(with = "control_by_name")]
    pub control: Control,
    /// Linear, sheet or sphincter.
    pub kind: MuscleKind,
    /// The bone the origins sit on (`None` for sphincters, which have no bony origin here).
    pub bone: Option<Bone>,
    /// The fibres.
    pub fibres: Vec<Fibre>,
    /// The point a sphincter contracts toward.
    pub centre: Option<Vec3>,
    /// Rest radius of the segments (their ellipsoids' short axes), metres.
    pub radius_m: f32,
    /// The skin it moves, by node.
    pub influence: Vec<Influence>,
}

/// Serde for a [`Control`] as its snake_case name.
mod control_by_name {
    use crate::controls::Control;
    use serde::{de, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(c: &Control, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(c.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Control, D::Error> {
        let name = String::deserialize(d)?;
        Control::from_name(&name)
            .ok_or_else(|| de::Error::custom(format!("unknown face control `{name}`")))
    }
}

/// Where a point of the layout is placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layer {
    /// On the bone beneath the nearest skin point.
    Bone,
    /// Beneath the nearest skin point, at `depth` (a fraction of the tissue depth).
    Skin,
    /// As given.
    Free,
}

/// A point of the layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Landmarks and their weights (normalised).
    pub at: BTreeMap<String, f32>,
    /// Offset in millimetres on a head of the reference size, scaled with the head.
    #[serde(default)]
    pub offset_mm: [f32; 3],
    /// The layer; default `bone` for origins, `skin` for insertions and loops, `free` for
    /// centres and via points.
    #[serde(default)]
    pub layer: Option<Layer>,
    /// For the skin layer: fraction of the tissue depth beneath the skin.
    #[serde(default)]
    pub depth: Option<f32>,
}

/// One point, or the two ends of a line (sheet muscles).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PointOrLine {
    /// A single point.
    Point(PointSpec),
    /// A line between two points, along which a sheet's fibres are spread.
    Line([PointSpec; 2]),
}

/// One muscle in `muscles.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// The control's name; `_l` muscles are mirrored to `_r` unless `mirror = false`.
    pub name: String,
    /// Linear, sheet or sphincter.
    pub kind: MuscleKind,
    /// Linear and sheet: origin (a line for sheets).
    #[serde(default)]
    pub origin: Option<PointOrLine>,
    /// Linear and sheet: insertion (a line for sheets).
    #[serde(default)]
    pub insertion: Option<PointOrLine>,
    /// Linear: points the fibre passes through between origin and insertion.
    #[serde(default)]
    pub via: Vec<PointSpec>,
    /// Sheet: number of fibres.
    #[serde(default)]
    pub fibres: Option<u32>,
    /// Sphincter: the centre it contracts toward.
    #[serde(default)]
    pub centre: Option<PointSpec>,
    /// Sphincter: points the loop passes through, in order around it.
    #[serde(default, rename = "loop")]
    pub loop_points: Vec<PointSpec>,
    /// A midline muscle whose fibres, written for the left side, are mirrored to the right too.
    #[serde(default)]
    pub bilateral: bool,
    /// Whether a `_l` muscle gets a mirrored `_r` twin (default true).
    #[serde(default)]
    pub mirror: Option<bool>,
    /// Segments per fibre (loop: around the loop).
    #[serde(default)]
    pub segments: Option<u32>,
    /// Sphincter: depth of the loop, a fraction of the tissue depth.
    #[serde(default)]
    pub loop_depth: Option<f32>,
    /// Sphincter: whether the skin inside the loop (seen along its axis, within `fill_depth_mm`
    /// of its plane) moves fully, as the lips inside the orbicularis oris do; otherwise only a
    /// band around the loop moves.
    #[serde(default)]
    pub fill: bool,
    /// Sphincter: how far from the loop's plane filled skin may lie, millimetres.
    #[serde(default)]
    pub fill_depth_mm: Option<f32>,
    /// Segment radius, millimetres.
    #[serde(default)]
    pub radius_mm: Option<f32>,
    /// Influence: half-width around the fibres, millimetres.
    #[serde(default)]
    pub width_mm: Option<f32>,
    /// Influence: how far past the insertion it reaches, millimetres.
    #[serde(default)]
    pub reach_mm: Option<f32>,
    /// Influence: fraction of the fibre from the origin before it starts.
    #[serde(default)]
    pub start: Option<f32>,
    /// Influence: only these regions (default: all but the eye sockets and the mouth's inside).
    #[serde(default)]
    pub regions: Option<Vec<String>>,
    /// Influence: never these regions.
    #[serde(default)]
    pub exclude: Vec<String>,
}

/// Defaults for every muscle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Defaults {
    /// Segments per linear or sheet fibre.
    pub segments: u32,
    /// Segments around a sphincter.
    pub loop_segments: u32,
    /// Insertion depth, fraction of the tissue depth.
    pub insertion_depth: f32,
    /// Loop depth, fraction of the tissue depth.
    pub loop_depth: f32,
    /// Segment radius, millimetres.
    pub radius_mm: f32,
    /// Influence half-width, millimetres.
    pub width_mm: f32,
    /// Influence reach past the insertion, millimetres.
    pub reach_mm: f32,
    /// Fraction of the fibre from the origin where influence starts.
    pub start: f32,
    /// How far across the midline a one-sided muscle may reach, millimetres.
    pub midline_mm: f32,
    /// How far from a filled sphincter's plane its filled skin may lie, millimetres.
    pub fill_depth_mm: f32,
}

/// `muscles.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleLayout {
    /// Defaults.
    pub defaults: Defaults,
    /// The muscles (left ones only where mirrored).
    pub muscle: Vec<MuscleSpec>,
}

impl MuscleLayout {
    /// The layout compiled into the program.
    pub fn builtin() -> Result<MuscleLayout, FaceError> {
        MuscleLayout::from_toml(BUILTIN_MUSCLES, "built-in muscles.toml")
    }

    /// Parses a layout and checks that it describes exactly the inventory's muscles.
    pub fn from_toml(text: &str, source: &str) -> Result<MuscleLayout, FaceError> {
        let layout: MuscleLayout = toml::from_str(text).map_err(|e| FaceError::Data {
            source_name: source.to_string(),
            message: e.message().trim().to_string(),
        })?;
        let mut problems = Vec::new();
        let mut seen = Vec::new();
        for spec in layout.expanded() {
            match Control::from_name(&spec.name) {
                Some(c) if c.is_muscle() => {
                    if seen.contains(&c) {
                        problems.push(format!("muscle `{}` is described twice", spec.name));
                    }
                    seen.push(c);
                }
                _ => problems.push(format!("`{}` is not a muscle of the inventory", spec.name)),
            }
            let ok = match spec.kind {
                MuscleKind::Linear => {
                    matches!(spec.origin, Some(PointOrLine::Point(_)))
                        && matches!(spec.insertion, Some(PointOrLine::Point(_)))
                }
                MuscleKind::Sheet => {
                    spec.origin.is_some() && spec.insertion.is_some() && spec.via.is_empty()
                }
                MuscleKind::Sphincter => spec.centre.is_some() && spec.loop_points.len() >= 3,
            };
            if !ok {
                problems.push(format!(
                    "muscle `{}`: a linear muscle needs one origin and one insertion, a sheet \
                     an origin and an insertion (points or lines), a sphincter a centre and at \
                     least three loop points",
                    spec.name
                ));
            }
            for r in spec.regions.iter().flatten().chain(&spec.exclude) {
                if Region::from_name(r).is_none() {
                    problems.push(format!("muscle `{}`: unknown region `{r}`", spec.name));
                }
            }
        }
        let missing: Vec<&str> = Control::muscles()
            .filter(|c| !seen.contains(c))
            .map(|c| c.name())
            .collect();
        if !missing.is_empty() {
            problems.push(format!("no layout for {}", missing.join(", ")));
        }
        if problems.is_empty() {
            Ok(layout)
        } else {
            Err(FaceError::Data {
                source_name: source.to_string(),
                message: problems.join("; "),
            })
        }
    }

    /// Every muscle, with the mirrored right-hand twins added.
    pub fn expanded(&self) -> Vec<MuscleSpec> {
        let mut out = Vec::new();
        for spec in &self.muscle {
            out.push(spec.clone());
            if spec.name.ends_with("_l") && spec.mirror.unwrap_or(true) {
                out.push(spec.mirrored());
            }
        }
        out
    }

    /// Every landmark the layout names.
    pub fn landmark_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .expanded()
            .iter()
            .flat_map(|s| {
                s.points()
                    .flat_map(|p| p.at.keys().cloned())
                    .collect::<Vec<_>>()
            })
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

fn mirror_name(name: &str) -> String {
    if let Some(s) = name.strip_suffix("_l") {
        format!("{s}_r")
    } else if let Some(s) = name.strip_suffix("_r") {
        format!("{s}_l")
    } else {
        name.to_string()
    }
}

impl PointSpec {
    fn mirrored(&self) -> PointSpec {
        PointSpec {
            at: self.at.iter().map(|(k, w)| (mirror_name(k), *w)).collect(),
            offset_mm: [-self.offset_mm[0], self.offset_mm[1], self.offset_mm[2]],
            layer: self.layer,
            depth: self.depth,
        }
    }
}

impl PointOrLine {
    fn mirrored(&self) -> PointOrLine {
        match self {
            PointOrLine::Point(p) => PointOrLine::Point(p.mirrored()),
            PointOrLine::Line([a, b]) => PointOrLine::Line([a.mirrored(), b.mirrored()]),
        }
    }

    fn ends(&self) -> [&PointSpec; 2] {
        match self {
            PointOrLine::Point(p) => [p, p],
            PointOrLine::Line([a, b]) => [a, b],
        }
    }
}

impl MuscleSpec {
    fn mirrored(&self) -> MuscleSpec {
        MuscleSpec {
            name: mirror_name(&self.name),
            origin: self.origin.as_ref().map(PointOrLine::mirrored),
            insertion: self.insertion.as_ref().map(PointOrLine::mirrored),
            via: self.via.iter().map(PointSpec::mirrored).collect(),
            centre: self.centre.as_ref().map(PointSpec::mirrored),
            loop_points: self.loop_points.iter().map(PointSpec::mirrored).collect(),
            regions: self
                .regions
                .as_ref()
                .map(|r| r.iter().map(|n| mirror_name(n)).collect()),
            exclude: self.exclude.iter().map(|n| mirror_name(n)).collect(),
            ..self.clone()
        }
    }

    fn points(&self) -> impl Iterator<Item = &PointSpec> {
        self.origin
            .iter()
            .flat_map(|o| o.ends())
            .chain(self.insertion.iter().flat_map(|o| o.ends()))
            .chain(self.via.iter())
            .chain(self.centre.iter())
            .chain(self.loop_points.iter())
    }
}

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
    let (lo, hi) = super::geometry::bounds(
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
