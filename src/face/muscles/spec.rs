//! The muscle layout as `assets/head/muscles.toml` states it: each muscle's kind, its points
//! (weighted landmarks, an offset in millimetres, a layer), its segments and the reach of its
//! influence, with the defaults; left muscles are written once and mirrored to the right
//! ([`MuscleLayout::expanded`]). Reading checks that the layout describes exactly the
//! inventory's muscles; placing it on a head is `fit.rs`'s work.

use super::MuscleKind;
use crate::controls::Control;
use crate::face::regions::Region;
use crate::face::FaceError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The built-in muscle layout.
pub const BUILTIN_MUSCLES: &str = include_str!("../../../assets/head/muscles.toml");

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
    pub(super) fn mirrored(&self) -> PointSpec {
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

    pub(super) fn ends(&self) -> [&PointSpec; 2] {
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
