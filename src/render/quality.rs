//! Quality tiers: what the renderer may leave out or simplify to draw a frame faster, as data
//! (the `[quality]` table of `assets/render/look.toml`), and the automatic choice of a tier for
//! an adapter.
//!
//! A [`QualityTier`] sets the MSAA samples, the internal resolution of the face (drawn smaller,
//! then upscaled), how the key light's shadow is found ([`ShadowTechnique`]), how many lights
//! and specular lobes are summed, and whether the subsurface terms, the pore bumps and the
//! lash and brow pass are drawn. Tiers are listed from the best look to the fastest; the
//! window's frame-time governor moves along that list. [`QualityLook::automatic`] picks the
//! tier to start on: the software tier on a CPU adapter (Mesa's llvmpipe / lavapipe,
//! Microsoft's WARP, SwiftShader), the GPU tier (`high`) otherwise.
//!
//! ```
//! use talking_head::render::{Look, QualityChoice};
//! let look = Look::builtin().unwrap();
//! let q = &look.quality;
//! assert_eq!(q.tiers[0].name, "high");
//! let choice: QualityChoice = "fast".parse().unwrap();
//! assert_eq!(q.resolve(&choice, true).unwrap().name, "fast");
//! assert_eq!(q.resolve(&QualityChoice::Auto, false).unwrap().name, "high");
//! ```

use super::RenderError;
use serde::Deserialize;

/// How the key light's shadow is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShadowTechnique {
    /// A blocker search over the widest penumbra and a wide filter: penumbrae widen with the
    /// distance from their caster (the full look; 80 shadow-map reads a pixel).
    Soft,
    /// A fixed, smooth filter of a few bilinear comparisons on the tier's shadow map: every
    /// shadow edge equally soft, 9 reads a pixel.
    Pcf,
    /// No shadow map: only the ambient occlusion baked into the head at start-up.
    Baked,
}

impl ShadowTechnique {
    /// The shaders' code for it (`SHADOW_TECHNIQUE`).
    pub fn code(self) -> u32 {
        match self {
            ShadowTechnique::Baked => 0,
            ShadowTechnique::Pcf => 1,
            ShadowTechnique::Soft => 2,
        }
    }
}

/// How the face, drawn at a lower internal resolution, is brought up to its size on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Upscale {
    /// One bilinear read a pixel: soft.
    Bilinear,
    /// Catmull-Rom (bicubic) from five bilinear reads a pixel: keeps edges and the eyes sharp.
    CatmullRom,
}

/// One quality tier.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityTier {
    /// Its name (`high`, `balanced`, `fast`).
    pub name: String,
    /// What it is for, in a few words (shown in the window's Quality choice).
    pub summary: String,
    /// Samples per pixel of the face: 1 or 4.
    pub msaa: u32,
    /// The face's internal resolution over its size on screen, 0.25 to 1.
    pub scale: f32,
    /// How the face is upscaled when `scale` is below 1.
    pub upscale: Upscale,
    /// Texture filtering of the skin's paint: samples along the slope of a surface seen at a
    /// grazing angle (1: plain trilinear filtering, the cheapest on a software renderer).
    pub anisotropy: u16,
    /// The key light's shadow.
    pub shadow: ShadowTechnique,
    /// Edge of the shadow map, texels (default: the rig's `shadow_map_size`; unused with
    /// [`ShadowTechnique::Baked`]).
    #[serde(default)]
    pub shadow_map_size: Option<u32>,
    /// Lights summed, of the rig's (key, fill, rim: the first ones are kept).
    pub lights: u32,
    /// Specular lobes of the skin: 2 (a broad layer and a tighter sheen) or 1 (the broad one).
    pub specular_lobes: u32,
    /// The skin's subsurface terms: red bleed past the terminator and into shadow edges,
    /// warm light scattered into shadows, light through thin parts.
    pub subsurface: bool,
    /// Fine pore bumps on the skin (and the bumps of teeth and tongue).
    pub pores: bool,
    /// The eyelash and eyebrow cards.
    pub lashes: bool,
}

impl QualityTier {
    fn check(&self) -> Result<(), String> {
        let n = &self.name;
        if n.is_empty() || n == "auto" {
            return Err(format!("a quality tier may not be called `{n}`"));
        }
        if !matches!(self.msaa, 1 | 4) {
            return Err(format!("quality tier `{n}`: msaa = {} (1 or 4)", self.msaa));
        }
        if !(self.scale.is_finite() && (0.25..=1.0).contains(&self.scale)) {
            return Err(format!(
                "quality tier `{n}`: scale = {} (0.25 to 1)",
                self.scale
            ));
        }
        if !matches!(self.anisotropy, 1 | 2 | 4 | 8 | 16) {
            return Err(format!(
                "quality tier `{n}`: anisotropy = {} (1, 2, 4, 8 or 16)",
                self.anisotropy
            ));
        }
        if let Some(size) = self.shadow_map_size {
            if !(64..=8192).contains(&size) {
                return Err(format!(
                    "quality tier `{n}`: shadow_map_size = {size} (64 to 8192)"
                ));
            }
        }
        if !(1..=3).contains(&self.lights) {
            return Err(format!(
                "quality tier `{n}`: lights = {} (1 to 3)",
                self.lights
            ));
        }
        if !(1..=2).contains(&self.specular_lobes) {
            return Err(format!(
                "quality tier `{n}`: specular_lobes = {} (1 or 2)",
                self.specular_lobes
            ));
        }
        Ok(())
    }

    /// The shaders' pipeline-overridable constants for this tier (see `shaders/common.wgsl`).
    pub fn shader_constants(&self) -> [(&'static str, f64); 5] {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        [
            ("SHADOW_TECHNIQUE", self.shadow.code() as f64),
            ("LIGHT_COUNT", self.lights as f64),
            ("SPECULAR_LOBES", self.specular_lobes as f64),
            ("SUBSURFACE", flag(self.subsurface)),
            ("PORES", flag(self.pores)),
        ]
    }

    /// The size the face is drawn at for `viewport_px` on screen.
    pub fn internal_size(&self, viewport_px: [u32; 2]) -> [u32; 2] {
        viewport_px.map(|v| ((v as f32 * self.scale).round() as u32).clamp(1, v.max(1)))
    }
}

/// The `[quality]` table: the tiers and which one each kind of adapter starts on.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityLook {
    /// The tier a software renderer starts on: the fastest that keeps the face clearly
    /// readable.
    pub software: String,
    /// The tier a GPU starts on.
    pub gpu: String,
    /// The tiers, from the best look to the fastest.
    pub tiers: Vec<QualityTier>,
}

impl QualityLook {
    pub(crate) fn check(&self) -> Result<(), String> {
        if self.tiers.is_empty() {
            return Err("[quality] needs at least one tier".into());
        }
        for (i, t) in self.tiers.iter().enumerate() {
            t.check()?;
            if self.tiers[..i].iter().any(|u| u.name == t.name) {
                return Err(format!("quality tier `{}` is listed twice", t.name));
            }
        }
        for (key, name) in [("software", &self.software), ("gpu", &self.gpu)] {
            if self.tier(name).is_none() {
                return Err(format!(
                    "quality.{key} = \"{name}\" is not one of the tiers ({})",
                    self.names().join(", ")
                ));
            }
        }
        Ok(())
    }

    /// The tier called `name`.
    pub fn tier(&self, name: &str) -> Option<&QualityTier> {
        self.tiers.iter().find(|t| t.name == name)
    }

    /// Position of the tier called `name` in the list (0: the best).
    pub fn index(&self, name: &str) -> Option<usize> {
        self.tiers.iter().position(|t| t.name == name)
    }

    /// The tiers' names, best first.
    pub fn names(&self) -> Vec<&str> {
        self.tiers.iter().map(|t| t.name.as_str()).collect()
    }

    /// The tier an adapter starts on: the software tier on a software renderer, the GPU tier
    /// otherwise.
    pub fn automatic(&self, software: bool) -> Option<&QualityTier> {
        let name = if software { &self.software } else { &self.gpu };
        // `check` made sure both name tiers.
        self.tier(name).or(self.tiers.first())
    }

    /// The tier a choice means on an adapter that is (or is not) a software renderer.
    pub fn resolve(
        &self,
        choice: &QualityChoice,
        software: bool,
    ) -> Result<&QualityTier, RenderError> {
        match choice {
            QualityChoice::Auto => self
                .automatic(software)
                .ok_or_else(|| RenderError::BadArgument("the look has no quality tiers".into())),
            QualityChoice::Tier(name) => self.tier(name).ok_or_else(|| {
                RenderError::BadArgument(format!(
                    "quality `{name}` is not one of auto, {}",
                    self.names().join(", ")
                ))
            }),
        }
    }
}

/// A quality the user asks for: automatic, or a named tier.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum QualityChoice {
    /// The adapter's tier at start (see [`QualityLook::automatic`]); in the window the
    /// governor may then move it.
    #[default]
    Auto,
    /// This tier, always.
    Tier(String),
}

impl std::str::FromStr for QualityChoice {
    type Err = RenderError;

    /// `auto` or a tier's name (checked against the look's tiers by
    /// [`QualityLook::resolve`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        if s.is_empty() {
            return Err(RenderError::BadArgument(
                "an empty quality: use auto or a tier's name (high, balanced, fast)".into(),
            ));
        }
        if s.eq_ignore_ascii_case("auto") {
            Ok(QualityChoice::Auto)
        } else {
            Ok(QualityChoice::Tier(s.to_ascii_lowercase()))
        }
    }
}

impl std::fmt::Display for QualityChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            QualityChoice::Auto => f.write_str("auto"),
            QualityChoice::Tier(n) => f.write_str(n),
        }
    }
}

/// Names by which software renderers introduce themselves, lower case: Mesa's llvmpipe (its
/// Vulkan driver is lavapipe) and softpipe, Microsoft's WARP ("Basic Render Driver"), Google's
/// SwiftShader.
const SOFTWARE_NAMES: [&str; 6] = [
    "llvmpipe",
    "lavapipe",
    "softpipe",
    "swiftshader",
    "basic render driver",
    "warp",
];

/// Whether an adapter is a software renderer (its "GPU" work runs on the CPU): wgpu says so
/// (`DeviceType::Cpu`), or its name or driver is one of the known software renderers (some
/// report themselves as another kind).
pub fn is_software_adapter(info: &wgpu::AdapterInfo) -> bool {
    if info.device_type == wgpu::DeviceType::Cpu {
        return true;
    }
    let text = format!("{} {} {}", info.name, info.driver, info.driver_info).to_lowercase();
    SOFTWARE_NAMES.iter().any(|n| {
        // "warp" must be a word of its own, not a part of another name.
        if *n == "warp" {
            text.split(|c: char| !c.is_ascii_alphanumeric())
                .any(|w| w == "warp")
        } else {
            text.contains(n)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Look;

    fn info(name: &str, driver: &str, device_type: wgpu::DeviceType) -> wgpu::AdapterInfo {
        let mut info = wgpu::AdapterInfo::new(device_type, wgpu::Backend::Vulkan);
        info.name = name.into();
        info.driver = driver.into();
        info
    }

    #[test]
    fn software_adapters_start_on_the_software_tier_and_gpus_on_high() {
        let look = Look::builtin().expect("look");
        let q = &look.quality;
        let cpu = [
            info(
                "llvmpipe (LLVM 15.0.6, 256 bits)",
                "llvmpipe",
                wgpu::DeviceType::Cpu,
            ),
            // Some report another kind; the name gives them away.
            info("Microsoft Basic Render Driver", "", wgpu::DeviceType::Other),
            info(
                "SwiftShader Device (Subzero)",
                "SwiftShader driver",
                wgpu::DeviceType::Other,
            ),
            info("WARP", "", wgpu::DeviceType::IntegratedGpu),
        ];
        for a in &cpu {
            assert!(is_software_adapter(a), "{}", a.name);
            let tier = q
                .resolve(&QualityChoice::Auto, is_software_adapter(a))
                .expect("tier");
            assert_eq!(tier.name, q.software, "{}", a.name);
            assert_ne!(tier.name, "high");
        }
        let gpus = [
            info(
                "NVIDIA GeForce RTX 3060",
                "NVIDIA",
                wgpu::DeviceType::DiscreteGpu,
            ),
            info(
                "AMD Radeon Graphics (RADV RENOIR)",
                "radv",
                wgpu::DeviceType::IntegratedGpu,
            ),
            // "warp" inside another word is not WARP.
            info("Warpspeed 9000", "", wgpu::DeviceType::DiscreteGpu),
        ];
        for a in &gpus {
            assert!(!is_software_adapter(a), "{}", a.name);
            let tier = q.resolve(&QualityChoice::Auto, false).expect("tier");
            assert_eq!(tier.name, "high");
        }
        // The software tier is the fastest one that is still meant to be looked at: drawn
        // with fewer pixels or cheaper shading than high.
        let soft = q.automatic(true).expect("a software tier");
        let high = q.automatic(false).expect("a GPU tier");
        assert!(soft.scale < high.scale || soft.msaa < high.msaa);
    }

    #[test]
    fn choices_parse_and_unknown_tiers_are_named() {
        let look = Look::builtin().expect("look");
        let q = &look.quality;
        assert_eq!(
            "AUTO".parse::<QualityChoice>().expect("auto"),
            QualityChoice::Auto
        );
        let c: QualityChoice = " Balanced ".parse().expect("balanced");
        assert_eq!(q.resolve(&c, false).expect("tier").name, "balanced");
        let err = q
            .resolve(&"ultra".parse().expect("parses"), true)
            .expect_err("no such tier")
            .to_string();
        assert!(err.contains("ultra") && err.contains("fast"), "{err}");
        assert!("".parse::<QualityChoice>().is_err());
    }

    #[test]
    fn the_builtin_tiers_go_from_the_full_look_to_the_fastest() {
        let look = Look::builtin().expect("look");
        let q = &look.quality;
        assert_eq!(q.names(), ["high", "balanced", "fast"]);
        let high = &q.tiers[0];
        assert_eq!(high.msaa, 4);
        assert_eq!(high.scale, 1.0);
        assert_eq!(high.shadow, ShadowTechnique::Soft);
        assert_eq!(high.lights, 3);
        assert!(high.subsurface && high.pores && high.lashes);
        // Each tier draws no more pixels than the one before.
        for w in q.tiers.windows(2) {
            let px = |t: &QualityTier| t.scale * t.scale * t.msaa as f32;
            assert!(px(&w[1]) <= px(&w[0]), "{} after {}", w[1].name, w[0].name);
        }
    }

    #[test]
    fn bad_tiers_are_refused_with_the_reason() {
        let mut q = Look::builtin().expect("look").quality;
        q.tiers[1].msaa = 2;
        assert!(q.check().expect_err("msaa 2").contains("msaa"));
        let mut q = Look::builtin().expect("look").quality;
        q.tiers[2].scale = 0.0;
        assert!(q.check().expect_err("scale 0").contains("scale"));
        let mut q = Look::builtin().expect("look").quality;
        q.software = "turbo".into();
        assert!(q.check().expect_err("unknown").contains("turbo"));
        let mut q = Look::builtin().expect("look").quality;
        q.tiers[1].name = "high".into();
        assert!(q.check().expect_err("twice").contains("twice"));
    }

    #[test]
    fn the_internal_size_scales_the_viewport() {
        let look = Look::builtin().expect("look");
        let mut t = look.quality.tiers[0].clone();
        assert_eq!(t.internal_size([640, 360]), [640, 360]);
        t.scale = 0.5;
        assert_eq!(t.internal_size([641, 360]), [321, 180]);
        assert_eq!(t.internal_size([1, 1]), [1, 1]);
    }
}
