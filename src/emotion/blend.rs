//! Expression blending: the paper's equations 10-14, which turn any point of the
//! activation-evaluation disc into muscle contractions.
//!
//! A point close in angle to a basic expression (within the scaling tolerance) belongs to that
//! basic's class and is that expression scaled by the ratio of the radii (equations 10-11;
//! anxiety and panic fear are fear scaled by 25.3/46.8 and 63.4/46.8). Any other point lies
//! between two neighbouring basics around the disc (wrapping at 0°/360°); both are scaled to the
//! point's radius and interpolated by angle (equations 12-13). Muscles of an antagonistic class
//! (Table 3) are resolved by equation 14: the class's net contraction goes to the stronger side.
//!
//! Three rules are offered:
//!
//! - [`BlendRule::Paper`] is equation 14 exactly as printed: the class sums `S+`, `S-` and the
//!   muscle's share add the two scaled expressions without angular weights, and the angular
//!   weights of equation 13 are the raw `(ω - ω1)/(ω2 - ω1)`. Antagonistic muscles therefore jump
//!   where a point leaves a basic's scaling zone (the sum suddenly includes the other basic at
//!   full weight).
//! - [`BlendRule::Continuous`] (the default) weights both expressions in equation 14 by the same
//!   angular weights as equation 13, and measures those weights on the arc between the two
//!   scaling zones rather than between the two basics' angles: the weight of the second basic
//!   is `(ω - (ω1 + t1)) / ((ω2 - t2) - (ω1 + t1))`, where `t` are the zones' half-widths. The
//!   result is then continuous everywhere on the disc, including across the zones' edges, and
//!   equals the scaled basic inside each zone. With the default 1° tolerance its weights differ
//!   from the raw ones by a few hundredths (upset: 0.298 for anger instead of 0.322).
//!
//! - [`BlendRule::Sphere`] is the paper's proposed extension to three dimensions (section 6):
//!   interpolation on the sphere of the basics' activation-evaluation-power directions between
//!   up to three basics, scaled to the point's three-dimensional radius (see [`super::sphere`]),
//!   mixed with the continuous rule by |power| / 100 so that at power 0 it is the continuous
//!   rule: the face never jumps when power leaves 0.
//!
//! A zone's half-width is the configured tolerance, but never more than a quarter of the gap to
//! either neighbour, so zones never touch (anger at 313.7° and disgust at 315° are 1.3° apart).
//!
//! The paper rule uses the paper's six basics only; the continuous and sphere rules also use the
//! extension basics of `emotions/basics.toml` (`extended = true`: relaxed and tired), which fill
//! the passive half of the disc where the paper's six leave a 180° gap between joy and sadness.
//!
//! ```
//! use talking_head::emotion::{BlendRule, EmotionModel, EmotionPoint};
//! use talking_head::controls::Control;
//! let model = EmotionModel::builtin().unwrap();
//! let upset = model.blend(&EmotionPoint::new(25.0, -50.0, 0.0), BlendRule::Continuous);
//! let names: Vec<_> = upset.basics.iter().map(|b| b.name.as_str()).collect();
//! assert_eq!(names, ["fear", "anger"]);
//! assert!(upset.controls[Control::CorrugatorL] > 0.0);
//! ```

use super::expressions::{Antagonists, BasicExpression};
use super::space::{ccw_distance_deg, EmotionPoint, Polar, AXIS_MAX};
use super::sphere::SphereMesh;
use crate::controls::{Control, FaceControls};
use serde::Serialize;

/// Which form of equation 14 (and of the angular weights) to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BlendRule {
    /// Equations 13-14 exactly as printed in the paper.
    Paper,
    /// Equation 14 weighted by angle, with weights measured between the scaling zones:
    /// continuous everywhere. The default.
    #[default]
    Continuous,
    /// Interpolation on the sphere of activation-evaluation-power directions (section 6),
    /// reducing to the continuous rule at power 0.
    Sphere,
}

impl BlendRule {
    /// The rule's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            BlendRule::Paper => "paper",
            BlendRule::Continuous => "continuous",
            BlendRule::Sphere => "sphere",
        }
    }
}

impl std::str::FromStr for BlendRule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "paper" => Ok(BlendRule::Paper),
            "continuous" => Ok(BlendRule::Continuous),
            "sphere" => Ok(BlendRule::Sphere),
            other => Err(format!(
                "unknown blending rule `{other}`; the rules are `paper`, `continuous` and `sphere`"
            )),
        }
    }
}

/// How a blend was formed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum BlendMethod {
    /// The centre of the disc: the neutral face.
    Neutral,
    /// Equations 10-11: one basic scaled to the point's intensity.
    Scaled,
    /// Equations 12-14: two neighbouring basics interpolated.
    Interpolated,
    /// The sphere rule: up to three basics interpolated on the sphere.
    Spherical,
}

/// One generating basic of a blend and its share.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BasicWeight {
    /// The basic expression's name.
    pub name: String,
    /// Its angular weight in equation 13 (1 for a scaled basic).
    pub weight: f64,
    /// The intensity ratio `r_new / r_basic` it is scaled by.
    pub scale: f64,
}

/// The result of blending: the face for one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Blend {
    /// The point, clamped into the space.
    pub point: EmotionPoint,
    /// Its polar form.
    pub polar: Polar,
    /// The rule used.
    pub rule: BlendRule,
    /// Scaled, interpolated or neutral.
    pub method: BlendMethod,
    /// The generating basics (none, one or two) with their weights.
    pub basics: Vec<BasicWeight>,
    /// The blended expression.
    pub controls: FaceControls,
}

/// The basics, antagonists and tolerance that blending needs, prepared once.
#[derive(Debug, Clone)]
pub struct Blender {
    basics: Vec<BasicExpression>,
    antagonists: Antagonists,
    /// The paper's six basics around the disc.
    paper: Ring,
    /// Every basic around the disc.
    full: Ring,
    sphere: SphereMesh,
    tolerance_deg: f64,
}

/// Basics around the disc (indices into `Blender::basics`, sorted by angle) with the effective
/// half-width of each one's scaling zone.
#[derive(Debug, Clone)]
struct Ring {
    members: Vec<usize>,
    zones_deg: Vec<f64>,
}

impl Ring {
    fn new(basics: &[BasicExpression], members: Vec<usize>, tolerance_deg: f64) -> Self {
        let n = members.len();
        let zones_deg = (0..n)
            .map(|k| {
                if n < 2 {
                    return tolerance_deg;
                }
                let w = |i: usize| basics[members[i]].polar.omega_deg;
                let gap_prev = ccw_distance_deg(w((k + n - 1) % n), w(k));
                let gap_next = ccw_distance_deg(w(k), w((k + 1) % n));
                tolerance_deg.min(gap_prev / 4.0).min(gap_next / 4.0)
            })
            .collect();
        Self { members, zones_deg }
    }
}

/// The default scaling tolerance in degrees.
pub const DEFAULT_TOLERANCE_DEG: f64 = 1.0;

impl Blender {
    /// Prepares blending over `basics` (at least one) with a scaling tolerance.
    pub fn new(basics: Vec<BasicExpression>, antagonists: Antagonists, tolerance_deg: f64) -> Self {
        let mut basics = basics;
        basics.sort_by(|a, b| a.polar.omega_deg.total_cmp(&b.polar.omega_deg));
        let tolerance_deg = if tolerance_deg.is_finite() {
            tolerance_deg.max(0.0)
        } else {
            DEFAULT_TOLERANCE_DEG
        };
        let mut paper_members: Vec<usize> =
            (0..basics.len()).filter(|&i| !basics[i].extended).collect();
        if paper_members.is_empty() {
            paper_members = (0..basics.len()).collect();
        }
        let paper = Ring::new(&basics, paper_members, tolerance_deg);
        let full = Ring::new(&basics, (0..basics.len()).collect(), tolerance_deg);
        let sphere = SphereMesh::new(&basics);
        Self {
            basics,
            antagonists,
            paper,
            full,
            sphere,
            tolerance_deg,
        }
    }

    /// The basics, sorted by angle.
    pub fn basics(&self) -> &[BasicExpression] {
        &self.basics
    }

    /// The antagonist classes.
    pub fn antagonists(&self) -> &Antagonists {
        &self.antagonists
    }

    /// The configured scaling tolerance in degrees.
    pub fn tolerance_deg(&self) -> f64 {
        self.tolerance_deg
    }

    /// The effective half-width of a basic's scaling zone under a two-dimensional rule, in
    /// degrees (`None` for an unknown basic, a basic the rule does not use, or the sphere rule).
    pub fn zone_deg(&self, rule: BlendRule, basic: &str) -> Option<f64> {
        let ring = match rule {
            BlendRule::Paper => &self.paper,
            BlendRule::Continuous => &self.full,
            BlendRule::Sphere => return None,
        };
        ring.members
            .iter()
            .position(|&i| self.basics[i].name == basic)
            .map(|k| ring.zones_deg[k])
    }

    /// The names of the basics a rule blends, in the order it uses them.
    pub fn basics_of(&self, rule: BlendRule) -> Vec<&str> {
        let members: Vec<usize> = match rule {
            BlendRule::Paper => self.paper.members.clone(),
            BlendRule::Continuous | BlendRule::Sphere => self.full.members.clone(),
        };
        members
            .iter()
            .map(|&i| self.basics[i].name.as_str())
            .collect()
    }

    /// The triangulated sphere the sphere rule interpolates on.
    pub fn sphere(&self) -> &SphereMesh {
        &self.sphere
    }

    /// The expression for a point under a rule. Never fails: the point is clamped into the
    /// space, and every value into its control's range.
    pub fn blend(&self, point: &EmotionPoint, rule: BlendRule) -> Blend {
        let point = point.clamped();
        let polar = point.polar();
        let neutral = Blend {
            point,
            polar,
            rule,
            method: BlendMethod::Neutral,
            basics: Vec::new(),
            controls: FaceControls::neutral(),
        };
        if self.basics.is_empty() {
            return neutral;
        }
        // The sphere rule measures its radius in three dimensions: a point straight along the
        // power axis is not the centre.
        if rule == BlendRule::Sphere {
            return self.blend_sphere(neutral);
        }
        if polar.r <= 1e-9 {
            return neutral;
        }
        let ring = match rule {
            BlendRule::Paper => &self.paper,
            BlendRule::Continuous | BlendRule::Sphere => &self.full,
        };
        let n = ring.members.len();
        let basic = |k: usize| &self.basics[ring.members[k]];
        // Scaling zone (equations 10-11)?
        for k in 0..n {
            let b = basic(k);
            let d = ccw_distance_deg(b.polar.omega_deg, polar.omega_deg);
            let d = d.min(360.0 - d);
            if n == 1 || d <= ring.zones_deg[k] {
                let scale = polar.r / b.polar.r;
                return Blend {
                    method: BlendMethod::Scaled,
                    basics: vec![BasicWeight {
                        name: b.name.clone(),
                        weight: 1.0,
                        scale,
                    }],
                    controls: scaled(&b.controls, scale),
                    ..neutral
                };
            }
        }
        // Neighbours around the circle: the last basic at or before ω, and the next one.
        let k1 = (0..n)
            .rev()
            .find(|&k| basic(k).polar.omega_deg <= polar.omega_deg)
            .unwrap_or(n - 1);
        let k2 = (k1 + 1) % n;
        let (b1, b2) = (basic(k1), basic(k2));
        let span = ccw_distance_deg(b1.polar.omega_deg, b2.polar.omega_deg);
        let x = ccw_distance_deg(b1.polar.omega_deg, polar.omega_deg);
        let w2 = match rule {
            BlendRule::Paper => x / span,
            _ => {
                let (t1, t2) = (ring.zones_deg[k1], ring.zones_deg[k2]);
                ((x - t1) / (span - t1 - t2)).clamp(0.0, 1.0)
            }
        };
        let w1 = 1.0 - w2;
        let s1 = polar.r / b1.polar.r;
        let s2 = polar.r / b2.polar.r;
        let v1 = |m: Control| s1 * f64::from(b1.controls.get(m));
        let v2 = |m: Control| s2 * f64::from(b2.controls.get(m));

        // Equation 13 for every control; equation 14 then overrides the antagonistic muscles.
        let mut controls = FaceControls::neutral();
        for &m in Control::ALL {
            controls.set(m, (w1 * v1(m) + w2 * v2(m)) as f32);
        }
        let class_value = |m: Control| match rule {
            BlendRule::Paper => v1(m) + v2(m),
            _ => w1 * v1(m) + w2 * v2(m),
        };
        for (m, v) in self.antagonists.resolve(class_value) {
            controls.set(m, v as f32);
        }
        Blend {
            method: BlendMethod::Interpolated,
            basics: vec![
                BasicWeight {
                    name: b1.name.clone(),
                    weight: w1,
                    scale: s1,
                },
                BasicWeight {
                    name: b2.name.clone(),
                    weight: w2,
                    scale: s2,
                },
            ],
            controls,
            ..neutral
        }
    }

    /// The sphere rule (see [`super::sphere`]): on the plane of power 0 it is the continuous
    /// rule, at power ±100 pure interpolation on the sphere, and in between a mixture of the
    /// two weighted by |power| / 100, so that the face is a continuous function of activation,
    /// evaluation and power together (the window switches to this rule as soon as power leaves
    /// 0). Both parts are sums of scaled basics, so the mixture is one as well; antagonistic
    /// muscles are resolved on it by the angle-weighted equation 14.
    fn blend_sphere(&self, neutral: Blend) -> Blend {
        let p = neutral.point;
        let t = (p.power.abs() / AXIS_MAX).clamp(0.0, 1.0);
        // (basic index, weight, scale) of the disc's part and of the sphere's.
        let mut flat_parts: Vec<(usize, f64, f64)> = Vec::new();
        let mut sphere_parts: Vec<(usize, f64, f64)> = Vec::new();
        if t < 1.0 && (p.activation != 0.0 || p.evaluation != 0.0) {
            let flat = self.blend(
                &EmotionPoint::new(p.activation, p.evaluation, 0.0),
                BlendRule::Continuous,
            );
            for b in &flat.basics {
                if let Some(i) = self.basics.iter().position(|x| x.name == b.name) {
                    flat_parts.push((i, (1.0 - t) * b.weight, b.scale));
                }
            }
        }
        let v = glam::DVec3::new(p.activation, p.evaluation, p.power);
        // The space is the ball of radius 100 in this rule.
        let radius = v.length().min(AXIS_MAX);
        if t > 0.0 && radius > 1e-9 {
            let radii = self.sphere.radii();
            for (i, w) in self.sphere.weights(v) {
                sphere_parts.push((i, t * w, radius / radii[i].max(1e-9)));
            }
        }
        if flat_parts.is_empty() && sphere_parts.is_empty() {
            return neutral;
        }
        // On the sphere a basic scaled past its own intensity saturates at each control's
        // range before it is mixed (so that far out, where the scales reach 2, antagonists
        // pushing against each other do not swing with every step of power); the disc's part is
        // the continuous rule as it is.
        let value = |m: Control| -> f64 {
            let flat: f64 = flat_parts
                .iter()
                .map(|&(i, w, s)| w * s * f64::from(self.basics[i].controls.get(m)))
                .sum();
            let sphere: f64 = sphere_parts
                .iter()
                .map(|&(i, w, s)| {
                    let scaled = s * f64::from(self.basics[i].controls.get(m));
                    w * f64::from(m.clamp(scaled as f32))
                })
                .sum();
            flat + sphere
        };
        // The generating basics: weights added, scales their mean by weight.
        let mut parts: Vec<(usize, f64, f64)> = Vec::new();
        for &(i, w, s) in flat_parts.iter().chain(&sphere_parts) {
            if w <= 0.0 {
                continue;
            }
            match parts.iter_mut().find(|(j, _, _)| *j == i) {
                Some((_, w0, s0)) => {
                    let ws = *w0 * *s0 + w * s;
                    *w0 += w;
                    *s0 = ws / *w0;
                }
                None => parts.push((i, w, s)),
            }
        }
        let mut controls = FaceControls::neutral();
        for &m in Control::ALL {
            controls.set(m, value(m) as f32);
        }
        for (m, v) in self.antagonists.resolve(value) {
            controls.set(m, v as f32);
        }
        let method = match parts.len() {
            1 => BlendMethod::Scaled,
            _ if t == 0.0 => BlendMethod::Interpolated,
            _ => BlendMethod::Spherical,
        };
        Blend {
            method,
            basics: parts
                .iter()
                .map(|&(i, w, s)| BasicWeight {
                    name: self.basics[i].name.clone(),
                    weight: w,
                    scale: s,
                })
                .collect(),
            controls,
            ..neutral
        }
    }
}

/// An expression scaled by `scale` (equation 11), clamped to each control's range.
fn scaled(controls: &FaceControls, scale: f64) -> FaceControls {
    let mut out = FaceControls::neutral();
    for (c, v) in controls.iter() {
        out.set(c, (scale * f64::from(v)) as f32);
    }
    out
}
