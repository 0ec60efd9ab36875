//! The simulation's physical constants (`assets/head/physics.toml`), read with serde and
//! checked once.

use crate::face::FaceError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The built-in constants.
pub const BUILTIN_PHYSICS: &str = include_str!("../../../assets/head/physics.toml");

/// `physics.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Step and substeps.
    pub solver: Solver,
    /// The skin and the tissue beneath it.
    pub tissue: Tissue,
    /// Muscle contraction and coupling.
    pub muscles: Muscles,
    /// Eyelids.
    pub lids: Lids,
    /// Lips and teeth.
    pub mouth: Mouth,
    /// The tongue's pose.
    pub tongue: Tongue,
    /// Rollback.
    pub guard: Guard,
}

/// Step and substeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// The fixed step, milliseconds.
    pub step_ms: f32,
    /// Largest ω·h (natural frequency times substep) allowed for the `substep_percentile`
    /// share of the nodes.
    pub substep_accuracy: f32,
    /// Share of the nodes whose ω·h must stay below `substep_accuracy`.
    pub substep_percentile: f32,
    /// Fewest substeps per step.
    pub min_substeps: u32,
    /// Most substeps per step.
    pub max_substeps: u32,
    /// Viscous damping, per second.
    pub damping_per_s: f32,
    /// How far each Jacobi update goes from the prediction toward the node's own solve
    /// (at most 0.5 keeps every mode of the iteration from flipping sign).
    pub jacobi_relaxation: f32,
    /// Nodes farther than this along the skin from anything that moves them stay at rest.
    pub active_margin_mm: f32,
}

/// The skin and the tissue beneath it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tissue {
    /// Density, kg/m³.
    pub density_kg_m3: f32,
    /// Smallest depth used for masses and columns, millimetres.
    pub min_depth_mm: f32,
    /// Membrane stiffness of the edge springs, N/m.
    pub edge_n_per_m: f32,
    /// Membrane stiffness of the springs across faces, N/m.
    pub cross_n_per_m: f32,
    /// Strain beyond which the springs stiffen.
    pub stretch_threshold: f32,
    /// How much stiffer they become (full at twice the threshold).
    pub stretch_stiffening: f32,
    /// Stiffness factor under compression.
    pub compression_factor: f32,
    /// Column modulus against thickness change, Pa.
    pub normal_modulus_pa: f32,
    /// Column modulus against sliding over the bone, Pa.
    pub shear_modulus_pa: f32,
    /// The skin keeps at least this fraction of its rest depth off the bone.
    pub min_thickness: f32,
    /// Thickness grows as (rest area / area) to this power.
    pub volume_exponent: f32,
    /// ... within this range of the rest thickness.
    pub volume_range: [f32; 2],
    /// Shear factors by region name.
    #[serde(default)]
    pub shear_factor: BTreeMap<String, f32>,
}

/// Muscles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Muscles {
    /// Column modulus of the coupling between a muscle and its skin, Pa (times the weight).
    pub coupling_modulus_pa: f32,
    /// Share of the coupling a relaxed muscle keeps (it stiffens linearly to 1 at full
    /// contraction).
    pub relaxed_coupling: f32,
    /// Default shortening at contraction 1 (fraction of the length or of the radius).
    pub shortening: f32,
    /// Share of a segment's thickening that lifts the skin above it.
    pub bulge: f32,
    /// Per muscle (name without `_l`/`_r`).
    #[serde(default)]
    pub muscle: BTreeMap<String, MuscleParams>,
}

/// One muscle's constants.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleParams {
    /// Shortening at contraction 1.
    pub shortening: Option<f32>,
    /// Factor on the coupling modulus.
    pub coupling: Option<f32>,
    /// Sphincters: how far the enclosed skin is pushed out at contraction 1, millimetres.
    pub protrude_mm: Option<f32>,
}

/// Eyelids.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lids {
    /// Share of the gap the upper lid covers when closing.
    pub close_upper_share: f32,
    /// Levator palpebrae at 1 raises the upper margin by this share of the gap.
    pub levator_raise: f32,
    /// Orbicularis oculi palpebralis at 1 lowers the upper margin by this share.
    pub palpebral_upper: f32,
    /// ... and raises the lower one by this share.
    pub palpebral_lower: f32,
    /// Orbicularis oculi orbitalis at 1 (AU6: the cheek raised, the eye narrowed from below)
    /// lowers the upper margin by this share of the gap ...
    #[serde(default)]
    pub orbital_upper: f32,
    /// ... and raises the lower margin by this share.
    #[serde(default)]
    pub orbital_lower: f32,
    /// The upper lid follows this share of the gaze pitch.
    pub pitch_follow_upper: f32,
    /// The lower lid follows this share of the gaze pitch.
    pub pitch_follow_lower: f32,
    /// Column modulus of the lids' following, Pa.
    pub follow_modulus_pa: f32,
    /// The lids keep at least this far off the eyeball, millimetres.
    pub eyeball_clearance_mm: f32,
}

/// Lips and teeth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mouth {
    /// The lips keep this far in front of the teeth (or their rest distance if less), mm.
    pub teeth_clearance_mm: f32,
    /// Angular bins of the dental arch.
    pub arch_bins: u32,
    /// Lips in contact: a pair of the contact rows closer (upward) than this above its least
    /// separation is touching, mm.
    pub lip_contact_mm: f32,
    /// Touching lips hold together (moist skin pressed together does not slide): the share of
    /// the pair's sideways and front-back offset from its rest offset that each substep
    /// removes, in [0, 1]. 0: the lips only keep from crossing.
    pub lip_seal: f32,
    /// Below this jaw opening the touching lips are also pressed together (their upward
    /// separation reduced by the same share, fully at a closed jaw, fading to none here).
    pub lip_press_below_jaw: f32,
    /// Muscles that pull the closed lips apart (lip raisers and depressors), by name without
    /// the side (both sides' mean counts) or with it, and how strongly: the press is weakened
    /// by the sum of gain × contraction, and gone when that sum reaches its sealing strength.
    #[serde(default)]
    pub lip_parting: BTreeMap<String, f32>,
    /// How much orbicularis oris at 1 adds to the press's sealing strength (1 with the
    /// sphincter relaxed): a closing sphincter holds the lips together against the raisers.
    #[serde(default)]
    pub lip_press_sphincter: f32,
}

/// The tongue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tongue {
    /// How far `tongue_protrude` = 1 pushes the tip forward, millimetres.
    pub protrude_mm: f32,
    /// How short of the palate a raised tip or body stops, millimetres.
    pub contact_gap_mm: f32,
}

/// Rollback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Guard {
    /// A step leaving a node farther than this from rest is rolled back, millimetres.
    pub max_displacement_mm: f32,
    /// Controls that jumped by more than this are the ones relaxed.
    pub jump: f32,
    /// Rollback attempts before the step holds the last good state.
    pub retries: u32,
}

impl Physics {
    /// The built-in constants.
    pub fn builtin() -> Result<Physics, FaceError> {
        Physics::from_toml(BUILTIN_PHYSICS, "built-in physics.toml")
    }

    /// Parses and checks a constants file.
    pub fn from_toml(text: &str, source: &str) -> Result<Physics, FaceError> {
        let p: Physics = toml::from_str(text).map_err(|e| FaceError::Data {
            source_name: source.to_string(),
            message: e.message().trim().to_string(),
        })?;
        let mut problems = Vec::new();
        let mut positive = |name: &str, v: f32| {
            if !(v.is_finite() && v > 0.0) {
                problems.push(format!("{name} must be a positive number"));
            }
        };
        positive("solver.step_ms", p.solver.step_ms);
        positive("solver.substep_accuracy", p.solver.substep_accuracy);
        positive("tissue.density_kg_m3", p.tissue.density_kg_m3);
        positive("tissue.min_depth_mm", p.tissue.min_depth_mm);
        positive("tissue.edge_n_per_m", p.tissue.edge_n_per_m);
        positive("tissue.cross_n_per_m", p.tissue.cross_n_per_m);
        positive("tissue.normal_modulus_pa", p.tissue.normal_modulus_pa);
        positive("tissue.shear_modulus_pa", p.tissue.shear_modulus_pa);
        positive("tissue.stretch_threshold", p.tissue.stretch_threshold);
        positive("tissue.stretch_stiffening", p.tissue.stretch_stiffening);
        positive("tissue.compression_factor", p.tissue.compression_factor);
        positive("muscles.coupling_modulus_pa", p.muscles.coupling_modulus_pa);
        positive("lids.follow_modulus_pa", p.lids.follow_modulus_pa);
        positive("guard.max_displacement_mm", p.guard.max_displacement_mm);
        positive("guard.jump", p.guard.jump);
        for (name, v) in [
            ("lids.close_upper_share", p.lids.close_upper_share),
            ("lids.levator_raise", p.lids.levator_raise),
            ("lids.palpebral_upper", p.lids.palpebral_upper),
            ("lids.palpebral_lower", p.lids.palpebral_lower),
            ("lids.orbital_upper", p.lids.orbital_upper),
            ("lids.orbital_lower", p.lids.orbital_lower),
        ] {
            if !(0.0..=1.0).contains(&v) {
                problems.push(format!("{name} must be a share of the gap in [0, 1]"));
            }
        }
        if !(p.solver.jacobi_relaxation > 0.0 && p.solver.jacobi_relaxation <= 0.5) {
            problems.push("solver.jacobi_relaxation must be in (0, 0.5]".to_string());
        }
        if !(0.0..=1.0).contains(&p.muscles.relaxed_coupling) {
            problems.push("muscles.relaxed_coupling must be in [0, 1]".to_string());
        }
        if p.solver.min_substeps == 0 || p.solver.max_substeps < p.solver.min_substeps {
            problems.push("solver: need 1 <= min_substeps <= max_substeps".to_string());
        }
        if p.solver.max_substeps > 256 {
            problems.push("solver.max_substeps must be at most 256".to_string());
        }
        if !(p.tissue.min_thickness >= 0.0 && p.tissue.min_thickness < 1.0) {
            problems.push("tissue.min_thickness must be in [0, 1)".to_string());
        }
        let [lo, hi] = p.tissue.volume_range;
        if !(lo > 0.0 && lo <= 1.0 && hi >= 1.0 && hi.is_finite()) {
            problems.push("tissue.volume_range must be [lo <= 1, hi >= 1], lo > 0".to_string());
        }
        for name in p.tissue.shear_factor.keys() {
            if crate::face::Region::from_name(name).is_none() {
                problems.push(format!("tissue.shear_factor: unknown region `{name}`"));
            }
        }
        for (name, m) in &p.muscles.muscle {
            let known = crate::controls::Control::muscles().any(|c| {
                let n = c.name();
                n == name
                    || n.strip_suffix("_l") == Some(name.as_str())
                    || n.strip_suffix("_r") == Some(name.as_str())
            });
            if !known {
                problems.push(format!("muscles.muscle: unknown muscle `{name}`"));
            }
            if let Some(s) = m.shortening {
                if !(0.0..0.9).contains(&s) {
                    problems.push(format!("muscle `{name}`: shortening must be in [0, 0.9)"));
                }
            }
        }
        if p.mouth.arch_bins < 8 || p.mouth.arch_bins > 4096 {
            problems.push("mouth.arch_bins must be between 8 and 4096".to_string());
        }
        if !(p.mouth.lip_contact_mm >= 0.0 && p.mouth.lip_contact_mm <= 10.0) {
            problems.push("mouth.lip_contact_mm must be between 0 and 10".to_string());
        }
        if !(p.mouth.lip_seal >= 0.0 && p.mouth.lip_seal <= 1.0) {
            problems.push("mouth.lip_seal must be in [0, 1]".to_string());
        }
        if !(p.mouth.lip_press_below_jaw >= 0.0 && p.mouth.lip_press_below_jaw <= 1.0) {
            problems.push("mouth.lip_press_below_jaw must be in [0, 1]".to_string());
        }
        if !(p.mouth.lip_press_sphincter >= 0.0 && p.mouth.lip_press_sphincter.is_finite()) {
            problems.push("mouth.lip_press_sphincter must be zero or positive".to_string());
        }
        for (name, gain) in &p.mouth.lip_parting {
            if lip_parting_controls(name).is_empty() {
                problems.push(format!("mouth.lip_parting: unknown muscle `{name}`"));
            }
            if !(gain.is_finite() && *gain >= 0.0) {
                problems.push(format!(
                    "mouth.lip_parting: the gain of `{name}` must be zero or positive"
                ));
            }
        }
        if problems.is_empty() {
            Ok(p)
        } else {
            Err(FaceError::Data {
                source_name: source.to_string(),
                message: problems.join("; "),
            })
        }
    }

    /// The constants of one muscle control (looked up without its side suffix).
    pub fn muscle(&self, name: &str) -> MuscleParams {
        let base = name
            .strip_suffix("_l")
            .or_else(|| name.strip_suffix("_r"))
            .unwrap_or(name);
        self.muscles
            .muscle
            .get(name)
            .or_else(|| self.muscles.muscle.get(base))
            .cloned()
            .unwrap_or_default()
    }
}

/// The muscle controls a name in `mouth.lip_parting` stands for: the muscle itself, or both
/// sides of a paired muscle named without its side.
pub(crate) fn lip_parting_controls(name: &str) -> Vec<crate::controls::Control> {
    crate::controls::Control::muscles()
        .filter(|c| {
            let n = c.name();
            n == name || n.strip_suffix("_l") == Some(name) || n.strip_suffix("_r") == Some(name)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_constants_load_and_bad_ones_are_named() {
        let p = Physics::builtin().expect("built-in physics");
        assert_eq!(p.solver.step_ms, 25.0);
        assert!(p.muscle("zygomaticus_major_l").shortening.is_some());
        let text = BUILTIN_PHYSICS.replace("edge_n_per_m = ", "edge_n_per_m = -");
        let e = Physics::from_toml(&text, "mine.toml").expect_err("negative stiffness");
        assert!(e.to_string().contains("mine.toml") && e.to_string().contains("edge_n_per_m"));
        let text = BUILTIN_PHYSICS.replace(
            "[muscles.muscle.frontalis_medial]",
            "[muscles.muscle.frontalis_medail]",
        );
        let e = Physics::from_toml(&text, "x").expect_err("unknown muscle");
        assert!(e.to_string().contains("frontalis_medail"), "{e}");
        let e = Physics::from_toml("[solver]\nstep_ms = 25.0", "x").expect_err("incomplete");
        assert!(e.to_string().contains("missing field"), "{e}");
    }
}
