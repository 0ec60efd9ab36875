//! The look of the head as data: exposure, background, the three-point light rig, camera
//! presets and every material, read from `assets/render/look.toml` (compiled in) or from a
//! user's file of the same form.
//!
//! Main type: [`Look`], with one section struct per table of the file. Colours in the file are
//! sRGB in [0, 1] and angles in degrees; [`srgb_to_linear`] and the `_rad` helpers convert at
//! this edge.
//!
//! ```
//! use talking_head::render::Look;
//! let look = Look::builtin().unwrap();
//! assert_eq!(look.rig.lights.len(), 3);
//! assert!(look.rig.lights[0].shadow);
//! ```

use super::quality::QualityLook;
use super::RenderError;
use glam::Vec3;
use serde::Deserialize;

/// The built-in look file.
pub const BUILTIN_LOOK: &str = include_str!("../../assets/render/look.toml");

/// Everything about how the head is drawn that is not geometry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Look {
    /// Multiplier on all light before tone mapping.
    pub exposure: f32,
    /// The backdrop.
    pub background: BackgroundLook,
    /// Hemisphere ambient light.
    pub ambient: AmbientLook,
    /// The light rig.
    pub rig: RigLook,
    /// Camera presets.
    pub cameras: CameraLook,
    /// Skin material and its generated texture.
    pub skin: SkinLook,
    /// Eyes.
    pub eyes: EyeLook,
    /// Teeth and gums.
    pub teeth: TeethLook,
    /// Tongue.
    pub tongue: SurfaceLook,
    /// Eyelashes and eyebrow meshes.
    pub hair: HairLook,
    /// Skull and mandible in the debug views.
    pub bone: SurfaceLook,
    /// Darkening of the inner mouth.
    pub mouth: MouthLook,
    /// Debug view colours.
    pub debug: DebugLook,
    /// Quality tiers (`[quality]`); a look file without them gets the built-in ones.
    #[serde(default)]
    pub quality: QualityLook,
}

/// A vertical gradient with a vignette.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackgroundLook {
    /// Colour at the top.
    pub top_srgb: [f32; 3],
    /// Colour at the bottom.
    pub bottom_srgb: [f32; 3],
    /// Darkening toward the corners, 0 none.
    pub vignette: f32,
}

/// Light from the sky above and the floor below.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AmbientLook {
    /// Colour from above.
    pub sky_srgb: [f32; 3],
    /// Colour from below.
    pub ground_srgb: [f32; 3],
    /// Strength.
    pub intensity: f32,
}

/// The studio set-up.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigLook {
    /// Whether the rig turns with the camera.
    pub lights_follow_camera: bool,
    /// Edge of the shadow map in texels.
    pub shadow_map_size: u32,
    /// How soft shadows are: the key light's size over its distance (a penumbra grows by this
    /// much per metre between the shadow's caster and where it falls).
    pub shadow_softness: f32,
    /// Up to three lights (key, fill, rim); the first with `shadow` casts the shadow.
    pub lights: Vec<LightLook>,
}

/// One directional light.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightLook {
    /// Its role.
    pub name: String,
    /// Around the vertical from the camera's direction, positive toward the camera's right.
    pub azimuth_deg: f32,
    /// Up from the horizon.
    pub elevation_deg: f32,
    /// Colour.
    pub color_srgb: [f32; 3],
    /// Strength.
    pub intensity: f32,
    /// Whether it casts the shadow.
    pub shadow: bool,
}

impl LightLook {
    /// Unit direction toward the light for a camera straight in front (+Z), before the rig
    /// follows the camera.
    pub fn direction(&self) -> Vec3 {
        let (a, e) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        Vec3::new(a.sin() * e.cos(), e.sin(), a.cos() * e.cos())
    }
}

/// Camera presets and framing.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraLook {
    /// Vertical field of view.
    pub fov_y_deg: f32,
    /// Room around the face when framing (1 touches the edges).
    pub margin: f32,
    /// The front view.
    pub front: OrbitLook,
    /// The three-quarter view.
    pub three_quarter: OrbitLook,
    /// The side view.
    pub profile: OrbitLook,
}

/// A direction to look from.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitLook {
    /// Around the vertical, positive toward the head's left.
    pub yaw_deg: f32,
    /// Up from the horizon.
    pub pitch_deg: f32,
}

fn default_scatter_mm() -> f32 {
    1.5
}

/// Skin shading and its generated texture.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkinLook {
    /// Edge of the colour texture in texels.
    pub texture_size: u32,
    /// Base tone.
    pub base_srgb: [f32; 3],
    /// Large, soft variation of tone (fraction).
    pub blotches: f32,
    /// Fine speckle (fraction).
    pub speckle: f32,
    /// Wrap-around of the diffuse light.
    pub wrap: f32,
    /// Colour of light scattered under the skin.
    pub scatter_srgb: [f32; 3],
    /// Strength of light through thin parts.
    pub translucency: f32,
    /// Thickness at which thin parts stop glowing.
    pub thickness_mm: f32,
    /// How far red light scattered under the skin reaches into a shadow, millimetres: the
    /// width of the red fringe along a shadow's edge, however wide its penumbra. Looks written
    /// before it existed get 1.5.
    #[serde(default = "default_scatter_mm")]
    pub scatter_mm: f32,
    /// Roughness of the broad specular layer.
    pub roughness: f32,
    /// Reflectance at normal incidence.
    pub specular: f32,
    /// Depth of the pore bumps, millimetres (they are a millimetre across).
    pub pores: f32,
    /// Height above the neck's cut (its highest point) over which the neck fades into the
    /// backdrop, so that the cut, however ragged, never shows.
    pub neck_fade_mm: f32,
    /// The red of the lips.
    pub lips: LipsLook,
    /// Mucosa inside the mouth.
    pub inner_mouth: InnerMouthLook,
    /// Redder cheeks.
    pub cheeks: PatchLook,
    /// Redder nose tip.
    pub nose: PatchLook,
    /// Darker lids.
    pub lids: PatchLook,
    /// Painted eyebrows.
    pub brows: BrowsLook,
    /// The dark line of the lashes' roots along the lid margins.
    pub lash_line: LashLineLook,
    /// Painted short hair on the scalp.
    pub scalp: ScalpLook,
    /// Tintable regions.
    pub regions: RegionsLook,
    /// Folds and wrinkles where the simulated skin is compressed. Looks written before they
    /// existed get the built-in look's.
    #[serde(default)]
    pub folds: FoldsLook,
}

/// Folds and wrinkles where the skin is compressed: lines across the direction of compression,
/// as deep as the compression is strong, shading the skin through its normals (see
/// [`crate::render::SkinStrain`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoldsLook {
    /// Depth of a fold at full compression, millimetres (0: no folds).
    pub depth_mm: f32,
    /// Distance between neighbouring lines, millimetres.
    pub spacing_mm: f32,
    /// Compression (the fraction by which the skin is shortened) below which nothing folds ...
    pub compression_start: f32,
    /// ... and at which folds are at their full depth.
    pub compression_full: f32,
    /// How much the bottom of a fold is darkened (light reaches it less), 0 to 1.
    pub crease_shade: f32,
    /// How many times the compression is averaged over each vertex's neighbours, so that a
    /// fold's direction turns smoothly over the face.
    pub smoothing: u32,
    /// The steepest a fold's side tilts the surface, degrees: a bound on how far a fold can
    /// turn the skin from the light, however strongly the skin is compressed.
    #[serde(default = "default_fold_steepest_deg")]
    pub steepest_deg: f32,
    /// Within this distance of an eyeball's surface (the lids) the skin does not fold; the
    /// folds come in over as much again, millimetres.
    #[serde(default = "default_fold_lid_clearance_mm")]
    pub lid_clearance_mm: f32,
}

fn default_fold_lid_clearance_mm() -> f32 {
    4.0
}

fn default_fold_steepest_deg() -> f32 {
    30.0
}

impl Default for FoldsLook {
    fn default() -> Self {
        Self {
            depth_mm: 0.6,
            spacing_mm: 7.0,
            compression_start: 0.025,
            compression_full: 0.06,
            crease_shade: 0.35,
            smoothing: 12,
            steepest_deg: default_fold_steepest_deg(),
            lid_clearance_mm: default_fold_lid_clearance_mm(),
        }
    }
}

/// The lips' red.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LipsLook {
    /// Colour.
    pub color_srgb: [f32; 3],
    /// Height above the lip line at the middle.
    pub upper_height_mm: f32,
    /// Height below the lip line at the middle.
    pub lower_height_mm: f32,
    /// Reach past the mouth corners.
    pub corner_extra_mm: f32,
    /// Softness of the edge.
    pub edge_mm: f32,
    /// How much of the colour is laid on.
    pub strength: f32,
}

/// The inside of the mouth.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InnerMouthLook {
    /// Colour of the mucosa.
    pub color_srgb: [f32; 3],
    /// Depth behind the lip line where mucosa starts.
    pub depth_mm: f32,
}

/// A soft round patch of colour around landmarks.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatchLook {
    /// Colour.
    pub color_srgb: [f32; 3],
    /// Radius of the patch.
    pub radius_mm: f32,
    /// How much of the colour is laid on at the centre.
    pub strength: f32,
}

/// Painted eyebrows along `brow_inner` → `brow_outer`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrowsLook {
    /// Hair colour.
    pub color_srgb: [f32; 3],
    /// Coverage.
    pub strength: f32,
    /// Half height at the inner end.
    pub inner_half_mm: f32,
    /// Half height at the outer end.
    pub outer_half_mm: f32,
    /// Rise of the middle above the line between the ends.
    pub arch_mm: f32,
    /// Extension inward past the inner landmark.
    pub inner_extra_mm: f32,
}

/// The lid margins' darker line.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LashLineLook {
    /// Colour.
    pub color_srgb: [f32; 3],
    /// Coverage on the upper lid.
    pub upper_strength: f32,
    /// Coverage on the lower lid.
    pub lower_strength: f32,
    /// How far from the eyeball it reaches.
    pub width_mm: f32,
}

/// Short hair painted on the scalp.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScalpLook {
    /// Hair colour.
    pub color_srgb: [f32; 3],
    /// Coverage (0 leaves the head bald).
    pub strength: f32,
    /// Hairline height above the brows at the front.
    pub front_above_brow_mm: f32,
    /// Hairline height above the eyes at the temples.
    pub temple_above_eye_mm: f32,
    /// Hairline depth below the eyes at the back.
    pub nape_below_eye_mm: f32,
    /// Softness of the hairline.
    pub edge_mm: f32,
}

/// Sizes of the tintable regions.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionsLook {
    /// Radius of each cheek patch.
    pub cheeks_radius_mm: f32,
    /// Radius of the nose patch.
    pub nose_radius_mm: f32,
    /// Height of the forehead band above the brows.
    pub forehead_height_mm: f32,
}

/// The eyes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EyeLook {
    /// White of the eye.
    pub sclera_srgb: [f32; 3],
    /// Fine vessels toward the corners.
    pub vein_srgb: [f32; 3],
    /// Iris colour near the pupil.
    pub iris_inner_srgb: [f32; 3],
    /// Iris colour toward its rim.
    pub iris_outer_srgb: [f32; 3],
    /// The dark ring around the iris.
    pub limbus_srgb: [f32; 3],
    /// Iris radius.
    pub iris_radius_mm: f32,
    /// Pupil radius.
    pub pupil_radius_mm: f32,
    /// Roughness of the wet cornea.
    pub cornea_roughness: f32,
    /// Roughness of the sclera.
    pub sclera_roughness: f32,
}

/// A simple material.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceLook {
    /// Albedo.
    pub color_srgb: [f32; 3],
    /// Roughness.
    pub roughness: f32,
    /// Reflectance at normal incidence.
    pub specular: f32,
    /// Wrap-around of the diffuse light.
    pub wrap: f32,
}

impl SurfaceLook {
    /// The surface part of a richer look (teeth, hair), whose file tables keep these four keys
    /// beside their own.
    fn of(color_srgb: [f32; 3], roughness: f32, specular: f32, wrap: f32) -> SurfaceLook {
        SurfaceLook {
            color_srgb,
            roughness,
            specular,
            wrap,
        }
    }
}

/// Teeth: enamel, the gum above the crowns, the gaps between the teeth and the translucent
/// biting edge. Heights are measured from each row's biting edge at the midline, positions
/// across the face (`x`) from the midline.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeethLook {
    /// Enamel colour.
    pub color_srgb: [f32; 3],
    /// Roughness.
    pub roughness: f32,
    /// Reflectance at normal incidence.
    pub specular: f32,
    /// Wrap-around of the diffuse light.
    pub wrap: f32,
    /// Gum colour.
    pub gum_srgb: [f32; 3],
    /// Crown heights of the upper and lower front teeth: the gum begins this far from the
    /// biting edge.
    pub crown_mm: [f32; 2],
    /// Where one tooth ends and the next begins, upper and lower row: distances from the
    /// midline across the face (at most 8 each).
    pub upper_gaps_mm: Vec<f32>,
    /// As `upper_gaps_mm`, for the lower row.
    pub lower_gaps_mm: Vec<f32>,
    /// Half the width of a gap between two teeth.
    pub gap_mm: f32,
    /// Light left in the middle of a gap (fraction).
    pub gap_shade: f32,
    /// The biting edge is translucent over this height: it greys toward `edge_srgb`.
    pub edge_mm: f32,
    /// Colour of the translucent edge.
    pub edge_srgb: [f32; 3],
}

impl TeethLook {
    /// Its surface part (the enamel).
    pub fn surface(&self) -> SurfaceLook {
        SurfaceLook::of(self.color_srgb, self.roughness, self.specular, self.wrap)
    }
}

/// Eyelash and eyebrow cards.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HairLook {
    /// Colour.
    pub color_srgb: [f32; 3],
    /// Roughness.
    pub roughness: f32,
    /// Reflectance at normal incidence.
    pub specular: f32,
    /// Wrap-around of the diffuse light.
    pub wrap: f32,
    /// Hairs along one card (u from 0 to 1).
    pub strands: f32,
    /// How much thinner a hair is at its tip than at its root (0 not at all, 1 to nothing).
    pub tip_taper: f32,
}

impl HairLook {
    /// Its surface part.
    pub fn surface(&self) -> SurfaceLook {
        SurfaceLook::of(self.color_srgb, self.roughness, self.specular, self.wrap)
    }
}

/// How the inner mouth darkens.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MouthLook {
    /// Depth behind the lips where the light has fallen to about a third.
    pub falloff_mm: f32,
    /// The least light left deep inside.
    pub darkest: f32,
}

/// Debug view colours.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DebugLook {
    /// Wireframe lines.
    pub wire_srgb: [f32; 3],
    /// A relaxed muscle.
    pub relaxed_srgb: [f32; 3],
    /// A fully contracted muscle.
    pub contracted_srgb: [f32; 3],
}

impl Look {
    /// The look built into the program.
    pub fn builtin() -> Result<Look, RenderError> {
        Look::from_toml(BUILTIN_LOOK, "assets/render/look.toml")
    }

    /// Reads a look file; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Look, RenderError> {
        // Every number finite, every colour three components in [0, 1].
        let value: toml::Value = toml::from_str(text).map_err(|e| RenderError::BadLook {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        crate::limits::check_toml_numbers(&value).map_err(|bad| RenderError::BadLook {
            file: file.to_string(),
            message: bad.to_string(),
        })?;
        let mut look: Look = toml::from_str(text).map_err(|e| RenderError::BadLook {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        if look.quality.tiers.is_empty() && text != BUILTIN_LOOK {
            look.quality = Look::builtin()?.quality;
        }
        look.check().map_err(|message| RenderError::BadLook {
            file: file.to_string(),
            message,
        })?;
        Ok(look)
    }

    fn check(&self) -> Result<(), String> {
        if self.rig.lights.is_empty() || self.rig.lights.len() > 3 {
            return Err(format!(
                "the rig needs one to three lights, found {}",
                self.rig.lights.len()
            ));
        }
        if !(64..=8192).contains(&self.rig.shadow_map_size) {
            return Err("rig.shadow_map_size must be between 64 and 8192".into());
        }
        if !(16..=8192).contains(&self.skin.texture_size) {
            return Err("skin.texture_size must be between 16 and 8192".into());
        }
        if !(1.0..=120.0).contains(&self.cameras.fov_y_deg) {
            return Err("cameras.fov_y_deg must be between 1 and 120".into());
        }
        if self.cameras.margin.is_nan() || self.cameras.margin <= 0.1 {
            return Err("cameras.margin must be above 0.1".into());
        }
        if !(self.skin.scatter_mm >= 0.0 && self.skin.scatter_mm.is_finite()) {
            return Err("skin.scatter_mm must be zero or a positive number".into());
        }
        let f = &self.skin.folds;
        if !(f.depth_mm >= 0.0 && f.depth_mm <= 5.0) {
            return Err("skin.folds.depth_mm must be between 0 and 5".into());
        }
        if !(f.spacing_mm >= 0.5 && f.spacing_mm <= 50.0) {
            return Err("skin.folds.spacing_mm must be between 0.5 and 50".into());
        }
        if !(f.compression_start >= 0.0
            && f.compression_full > f.compression_start
            && f.compression_full <= 1.0)
        {
            return Err(
                "skin.folds: compression_start must be at least 0 and below compression_full, which is at most 1"
                    .into(),
            );
        }
        if f.smoothing > 64 {
            return Err("skin.folds.smoothing must be at most 64".into());
        }
        if !(f.lid_clearance_mm >= 0.0 && f.lid_clearance_mm <= 30.0) {
            return Err("skin.folds.lid_clearance_mm must be between 0 and 30".into());
        }
        if !(f.steepest_deg >= 0.0 && f.steepest_deg <= 80.0) {
            return Err("skin.folds.steepest_deg must be between 0 and 80".into());
        }
        if !(0.0..=1.0).contains(&f.crease_shade) {
            return Err("skin.folds.crease_shade must be between 0 and 1".into());
        }
        if !(self.exposure > 0.0 && self.exposure.is_finite()) {
            return Err("exposure must be a positive number".into());
        }
        self.quality.check()?;
        if !(self.eyes.pupil_radius_mm > 0.0
            && self.eyes.pupil_radius_mm < self.eyes.iris_radius_mm)
        {
            return Err("eyes.pupil_radius_mm must be positive and below iris_radius_mm".into());
        }
        Ok(())
    }
}

/// One sRGB channel in [0, 1] to linear light.
pub fn srgb_channel_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// One linear channel in [0, 1] to sRGB.
pub fn linear_channel_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// An sRGB colour to linear light.
pub fn srgb_to_linear(c: [f32; 3]) -> Vec3 {
    Vec3::new(
        srgb_channel_to_linear(c[0]),
        srgb_channel_to_linear(c[1]),
        srgb_channel_to_linear(c[2]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips() {
        for i in 0..=20 {
            let c = i as f32 / 20.0;
            assert!((linear_channel_to_srgb(srgb_channel_to_linear(c)) - c).abs() < 1e-5);
        }
        assert!((srgb_channel_to_linear(0.5) - 0.214).abs() < 0.001);
    }

    #[test]
    fn a_bad_look_file_names_the_problem() {
        let text = BUILTIN_LOOK.replace("exposure = 1.0", "exposure = -1.0");
        let err = Look::from_toml(&text, "mine.toml").expect_err("negative exposure");
        let msg = err.to_string();
        assert!(
            msg.contains("mine.toml") && msg.contains("exposure"),
            "{msg}"
        );
        let err = Look::from_toml("exposure = 1.0", "short.toml").expect_err("missing tables");
        assert!(err.to_string().contains("short.toml"));
    }

    #[test]
    fn a_look_without_scatter_mm_still_loads_and_a_negative_one_is_refused() {
        let line = "scatter_mm = 1.5\n";
        assert!(BUILTIN_LOOK.contains(line));
        let older = Look::from_toml(&BUILTIN_LOOK.replace(line, ""), "older.toml").expect("older");
        assert_eq!(older.skin.scatter_mm, 1.5);
        let text = BUILTIN_LOOK.replace(line, "scatter_mm = -2.0\n");
        let err = Look::from_toml(&text, "mine.toml").expect_err("negative scatter");
        assert!(err.to_string().contains("scatter_mm"), "{err}");
    }

    #[test]
    fn a_look_without_quality_tiers_gets_the_builtin_ones() {
        let builtin = Look::builtin().expect("look");
        let start = BUILTIN_LOOK.find("[quality]").expect("a [quality] table");
        let end = BUILTIN_LOOK[start..]
            .find("\n[debug]")
            .map(|e| start + e)
            .expect("[debug] after [quality]");
        let older = format!("{}{}", &BUILTIN_LOOK[..start], &BUILTIN_LOOK[end..]);
        assert!(!older.contains("[[quality.tiers]]"));
        let look = Look::from_toml(&older, "older.toml").expect("older look");
        assert_eq!(look.quality, builtin.quality);
        let bad = BUILTIN_LOOK.replace("software = \"fast\"", "software = \"turbo\"");
        let err = Look::from_toml(&bad, "mine.toml").expect_err("unknown tier");
        assert!(err.to_string().contains("turbo"), "{err}");
    }

    #[test]
    fn the_key_light_comes_from_the_cameras_left_and_above() {
        let look = Look::builtin().expect("look");
        let key = look.rig.lights[0].direction();
        assert!(key.x < 0.0 && key.y > 0.0 && key.z > 0.0, "{key:?}");
        let rim = look.rig.lights[2].direction();
        assert!(rim.z < 0.0, "the rim light is behind the head: {rim:?}");
    }
}
