//! The anatomy data file (`assets/head/anatomy.toml`): the soft-tissue depth table, how the
//! skin is divided into regions, which skin the mandible carries, and the ranges that the jaw,
//! eye and head controls map to; plus the rigid motions those controls produce.
//!
//! Main types: [`Anatomy`] (the file), [`TissuePoint`], [`JointLimits`], and [`Hinge`], the
//! mandible's rotation axis with [`Hinge::jaw_transform`].
//!
//! ```
//! use talking_head::face::anatomy::Anatomy;
//! let a = Anatomy::builtin().unwrap();
//! assert_eq!(a.tissue.point.len(), 21);
//! assert!(a.tissue.point.iter().any(|p| p.name == "nasion" && p.depth_mm == 6.5));
//! ```

use super::FaceError;
use crate::controls::{Control, FaceControls};
use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The built-in anatomy file.
pub const BUILTIN_ANATOMY: &str = include_str!("../../assets/head/anatomy.toml");

/// `anatomy.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Anatomy {
    /// Eye-centre distance for which the millimetre values hold; other heads scale them.
    pub reference_eye_distance_mm: f32,
    /// The tissue-depth table and how it is applied.
    pub tissue: Tissue,
    /// Region parameters.
    pub regions: RegionParams,
    /// Mandible weight parameters.
    pub mandible: MandibleParams,
    /// Ranges of the non-muscle controls.
    pub joints: JointLimits,
}

/// Soft-tissue depths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tissue {
    /// Where the numbers come from.
    pub source: String,
    /// Bone points stay this far inside a near far surface (thin tissue).
    pub far_surface_margin_mm: f32,
    /// ... and at least this fraction of the tissue's thickness deep.
    pub min_fraction_of_thickness: f32,
    /// Depth used inside the mouth.
    pub mouth_interior_mm: f32,
    /// Over bone, how fast the depth may grow along the skin (millimetres per millimetre).
    pub max_depth_slope: f32,
    /// The table.
    pub point: Vec<TissuePoint>,
}

/// One entry of the tissue-depth table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TissuePoint {
    /// The table's name for the point.
    pub name: String,
    /// Landmarks where it applies (both sides for paired points).
    pub landmarks: Vec<String>,
    /// Tissue depth, millimetres.
    pub depth_mm: f32,
}

/// How the skin is divided into regions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionParams {
    /// Reach of the upper lid above its margin, eye radii (along the surface).
    pub upper_lid_reach: f32,
    /// Reach of the lower lid below its margin, eye radii.
    pub lower_lid_reach: f32,
    /// Largest distance of a lid node from the eye centre, eye radii.
    pub lid_max_distance: f32,
    /// Reach of the upper lip, as a fraction of the way from the lips' contact to the subnasale.
    pub upper_lip_reach: f32,
    /// Reach of the lower lip, as a fraction of the way to the chin-lip fold.
    pub lower_lip_reach: f32,
    /// How far beyond the mouth corners (sideways) the lips reach.
    pub lip_beyond_corner_mm: f32,
    /// How far the lips reach into the mouth from where they meet, along the surface, mm, near
    /// the mouth corners: the lips' inner (wet) side at the corners, which moves with the lips
    /// (a smile carries the corners up and back) rather than lying on the bone like the rest of
    /// the mouth's inside. 0 leaves all of the inside to the mouth.
    #[serde(default)]
    pub inner_lip_mm: f32,
    /// How far from a mouth corner (straight-line, mm) the lips' inner side belongs to the lips;
    /// toward the middle it stays with the mouth's inside, whose firm hold on the jaw and skull
    /// brings the lips together as the jaw closes.
    #[serde(default)]
    pub inner_lip_corner_mm: f32,
    /// Seed landmarks of each region grown by distance along the surface.
    pub seeds: BTreeMap<String, Vec<String>>,
}

/// Which skin the mandible carries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MandibleParams {
    /// Within this distance of the lips' contact rows, their sides alone decide.
    pub mouth_near_mm: f32,
    /// Beyond this distance, the plane through hinge and mouth corners alone decides.
    pub mouth_far_mm: f32,
    /// Over this distance from a mouth corner the lips' weights ease to one half.
    pub corner_band_mm: f32,
    /// Width of the transition below the plane through hinge and mouth corners.
    pub cheek_band_mm: f32,
    /// Width of the fade below the jaw line.
    pub neck_band_mm: f32,
    /// Width of the fade behind the ramus.
    pub back_band_mm: f32,
}

/// What the jaw, eye and head controls map to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimits {
    /// Mandible rotation at `jaw_open` = 1.
    pub jaw_open_max_deg: f32,
    /// Forward shift at `jaw_protrude` = 1.
    pub jaw_protrude_max_mm: f32,
    /// Backward shift at `jaw_protrude` = -1.
    pub jaw_retrude_max_mm: f32,
    /// Sideways shift at `jaw_lateral` = ±1.
    pub jaw_lateral_max_mm: f32,
    /// Gaze yaw at `eye_yaw` = ±1.
    pub eye_yaw_max_deg: f32,
    /// Gaze pitch at `eye_pitch` = 1.
    pub eye_pitch_up_max_deg: f32,
    /// Gaze pitch at `eye_pitch` = -1.
    pub eye_pitch_down_max_deg: f32,
    /// Head pitch at `head_pitch` = ±1.
    pub head_pitch_max_deg: f32,
    /// Head yaw at `head_yaw` = ±1.
    pub head_yaw_max_deg: f32,
    /// Head roll at `head_roll` = ±1.
    pub head_roll_max_deg: f32,
}

impl Anatomy {
    /// The file compiled into the program.
    pub fn builtin() -> Result<Anatomy, FaceError> {
        Anatomy::from_toml(BUILTIN_ANATOMY, "built-in anatomy.toml")
    }

    /// Parses and checks an anatomy file.
    pub fn from_toml(text: &str, source: &str) -> Result<Anatomy, FaceError> {
        let a: Anatomy = toml::from_str(text).map_err(|e| FaceError::Data {
            source_name: source.to_string(),
            message: e.message().trim().to_string(),
        })?;
        let mut problems = Vec::new();
        if a.reference_eye_distance_mm.is_nan() || a.reference_eye_distance_mm <= 0.0 {
            problems.push("reference_eye_distance_mm must be positive".to_string());
        }
        for p in &a.tissue.point {
            if !(p.depth_mm > 0.0 && p.depth_mm < 60.0) {
                problems.push(format!(
                    "tissue depth `{}` is not between 0 and 60 mm",
                    p.name
                ));
            }
            if p.landmarks.is_empty() {
                problems.push(format!("tissue depth `{}` names no landmark", p.name));
            }
        }
        if a.tissue.point.is_empty() {
            problems.push("the tissue-depth table is empty".to_string());
        }
        for name in a.regions.seeds.keys() {
            if super::regions::Region::from_name(name).is_none() {
                problems.push(format!("unknown region `{name}` in regions.seeds"));
            }
        }
        let j = a.joints;
        for (name, v) in [
            ("jaw_open_max_deg", j.jaw_open_max_deg),
            ("eye_yaw_max_deg", j.eye_yaw_max_deg),
            ("head_yaw_max_deg", j.head_yaw_max_deg),
        ] {
            if !(0.0..=90.0).contains(&v) {
                problems.push(format!("{name} must be between 0 and 90 degrees"));
            }
        }
        if problems.is_empty() {
            Ok(a)
        } else {
            Err(FaceError::Data {
                source_name: source.to_string(),
                message: problems.join("; "),
            })
        }
    }

    /// Every landmark this file names.
    pub fn landmark_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self
            .tissue
            .point
            .iter()
            .flat_map(|p| p.landmarks.iter().map(String::as_str))
            .chain(self.regions.seeds.values().flatten().map(String::as_str))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

/// The mandible's hinge: the axis through both jaw joints (condyles).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hinge {
    /// The head's left jaw joint, metres.
    pub left: Vec3,
    /// The head's right jaw joint, metres.
    pub right: Vec3,
}

impl Hinge {
    /// Unit axis from the right joint to the left one (about +X).
    pub fn axis(&self) -> Vec3 {
        (self.left - self.right).normalize_or(Vec3::X)
    }

    /// Midpoint between the joints.
    pub fn centre(&self) -> Vec3 {
        0.5 * (self.left + self.right)
    }

    /// The mandible's rigid motion (head frame): opening rotates the chin down about the hinge
    /// by `open_rad`; then the jaw shifts by `shift_m` (+Z forward, +X toward the head's left).
    pub fn transform(&self, open_rad: f32, shift_m: Vec3) -> Affine3A {
        let c = self.centre();
        Affine3A::from_translation(shift_m + c)
            * Affine3A::from_quat(Quat::from_axis_angle(self.axis(), open_rad))
            * Affine3A::from_translation(-c)
    }

    /// The mandible's rigid motion for the jaw controls, with the ranges of `limits`.
    pub fn jaw_transform(&self, controls: &FaceControls, limits: &JointLimits) -> Affine3A {
        let open = controls.get(Control::JawOpen) * limits.jaw_open_max_deg.to_radians();
        let p = controls.get(Control::JawProtrude);
        let fwd_mm = if p >= 0.0 {
            p * limits.jaw_protrude_max_mm
        } else {
            p * limits.jaw_retrude_max_mm
        };
        let side_mm = controls.get(Control::JawLateral) * limits.jaw_lateral_max_mm;
        self.transform(open, Vec3::new(side_mm, 0.0, fwd_mm) * 1e-3)
    }
}

impl JointLimits {
    /// The gaze rotation of both eyes for the eye controls: yaw toward the head's left (+X) and
    /// pitch up (+Y), applied to the rest gaze +Z.
    pub fn eye_rotation(&self, controls: &FaceControls) -> Quat {
        let yaw = controls.get(Control::EyeYaw) * self.eye_yaw_max_deg.to_radians();
        let p = controls.get(Control::EyePitch);
        let pitch = if p >= 0.0 {
            p * self.eye_pitch_up_max_deg
        } else {
            p * self.eye_pitch_down_max_deg
        }
        .to_radians();
        Quat::from_rotation_y(yaw) * Quat::from_rotation_x(-pitch)
    }

    /// The whole head's rotation about its pivot for the head controls: pitch up, yaw toward
    /// its left, roll toward its left shoulder.
    pub fn head_rotation(&self, controls: &FaceControls) -> Quat {
        let pitch = controls.get(Control::HeadPitch) * self.head_pitch_max_deg.to_radians();
        let yaw = controls.get(Control::HeadYaw) * self.head_yaw_max_deg.to_radians();
        let roll = controls.get(Control::HeadRoll) * self.head_roll_max_deg.to_radians();
        Quat::from_rotation_y(yaw) * Quat::from_rotation_x(-pitch) * Quat::from_rotation_z(-roll)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jaw_opening_moves_the_chin_down_and_keeps_the_hinge() {
        let h = Hinge {
            left: Vec3::new(0.05, 0.0, 0.0),
            right: Vec3::new(-0.05, 0.0, 0.0),
        };
        let limits = Anatomy::builtin().expect("anatomy").joints;
        let c = FaceControls::neutral().with(Control::JawOpen, 1.0);
        let t = h.jaw_transform(&c, &limits);
        let chin = t.transform_point3(Vec3::new(0.0, -0.05, 0.09));
        assert!(
            chin.y < -0.08 && chin.z < 0.09,
            "chin moves down and back: {chin}"
        );
        assert!(t.transform_point3(h.left).distance(h.left) < 1e-6);
        let c = FaceControls::neutral().with(Control::JawProtrude, 1.0);
        let d = h.jaw_transform(&c, &limits).transform_point3(Vec3::ZERO);
        assert!((d.z - 0.008).abs() < 1e-6);
    }

    #[test]
    fn gaze_and_head_turn_toward_the_left_for_positive_values() {
        let l = Anatomy::builtin().expect("anatomy").joints;
        let c = FaceControls::neutral().with(Control::EyeYaw, 1.0);
        assert!((l.eye_rotation(&c) * Vec3::Z).x > 0.5);
        let c = FaceControls::neutral().with(Control::EyePitch, 1.0);
        assert!((l.eye_rotation(&c) * Vec3::Z).y > 0.3);
        let c = FaceControls::neutral().with(Control::HeadYaw, 1.0);
        assert!((l.head_rotation(&c) * Vec3::Z).x > 0.5);
        let c = FaceControls::neutral().with(Control::HeadRoll, 1.0);
        assert!(
            (l.head_rotation(&c) * Vec3::Y).x > 0.2,
            "top of the head toward +X"
        );
    }

    #[test]
    fn bad_files_are_reported() {
        let text = BUILTIN_ANATOMY.replace("depth_mm = 6.5", "depth_mm = -1.0");
        let e = Anatomy::from_toml(&text, "x").expect_err("negative depth");
        assert!(e.to_string().contains("nasion"), "{e}");
        let e = Anatomy::from_toml("reference_eye_distance_mm = 62.0", "x").expect_err("short");
        assert!(e.to_string().contains("missing field"), "{e}");
    }
}
