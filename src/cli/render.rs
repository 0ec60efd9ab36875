//! `talking-head render --png FILE`: one still of the head, rendered offscreen: the face
//! simulated from rest under the expression's controls until it has settled, with the
//! expression's blush.

use anyhow::Context;
use glam::Vec3;
use std::path::PathBuf;
use std::sync::Arc;
use talking_head::emotion::{bodily::BodilySigns, BlendRule};
use talking_head::face::Simulator;
use talking_head::render::{
    face_adapter, is_software_adapter, Camera, CameraPreset, Gpu, GpuOptions, Look,
    OffscreenTarget, QualityChoice, RegionTint, Renderer, View, ViewMode,
};

/// Arguments of `talking-head render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Write the image to this PNG file.
    #[arg(long, value_name = "FILE")]
    png: PathBuf,
    /// The expression to show (a word, `a=..,e=..[,p=..]` or `r=..,w=..`), simulated from
    /// rest until the face has settled; `neutral` is the face at rest.
    #[arg(long, default_value = "neutral", allow_hyphen_values = true)]
    emotion: String,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_name = "WxH")]
    size: String,
    /// Camera preset: front, three-quarter or profile.
    #[arg(long, default_value = "front")]
    camera: String,
    /// Orbit from the preset: degrees around the vertical, toward the head's left.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_name = "DEG"
    )]
    yaw_deg: f32,
    /// Orbit from the preset: degrees up.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_name = "DEG"
    )]
    pitch_deg: f32,
    /// What to draw: shaded, wireframe, skull or muscles.
    #[arg(long, default_value = "shaded")]
    view: String,
    /// A glTF head (with its `landmarks.toml` beside it) instead of the built-in one.
    #[arg(long, value_name = "PATH")]
    asset: Option<PathBuf>,
    /// A look file (lights, materials, background) instead of the built-in one.
    #[arg(long, value_name = "FILE")]
    look: Option<PathBuf>,
    /// Quality tier: high (the full look), balanced, fast, or auto (the adapter's: fast on a
    /// software renderer, high on a GPU); tiers are defined in the look file.
    #[arg(long, default_value = "high", value_name = "TIER")]
    quality: String,
}

/// Parses `WIDTHxHEIGHT`.
fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = super::parse_size(s, "512x512")?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        anyhow::bail!("--size {w}x{h} is out of range: each side must be 16 to 8192 pixels");
    }
    Ok((w, h))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    // Everything the user typed is checked before the GPU is touched.
    let (width, height) = parse_size(&args.size)?;
    let preset: CameraPreset = args.camera.parse()?;
    let mode: ViewMode = args.view.parse()?;
    if !(args.yaw_deg.is_finite() && args.pitch_deg.is_finite()) {
        anyhow::bail!("--yaw-deg and --pitch-deg must be numbers of degrees");
    }
    let look = match &args.look {
        Some(path) => {
            let text = talking_head::limits::read_text_file(path).context("the look file")?;
            Look::from_toml(&text, &path.display().to_string())?
        }
        None => Look::builtin()?,
    };
    let quality: QualityChoice = args.quality.parse()?;
    // An unknown tier is named before anything is simulated.
    look.quality.resolve(&quality, false)?;
    let emotions = super::emotion_model()?;
    let point = emotions.parse_point(&args.emotion)?;
    let blend = emotions.blend(&point, BlendRule::default());
    let signs = BodilySigns::builtin(&emotions.lexicon)?;
    let model = Arc::new(super::head_model(args.asset.as_deref())?);
    let head = face_adapter::head_mesh(&model);
    let mut sim = Simulator::new(model.clone())?;
    let state = face_adapter::settle(&mut sim, &blend.controls, face_adapter::SETTLE_S);
    let mut frame = face_adapter::simulated_frame(&sim, &state)?;
    // A still shows the blush the expression settles to.
    let colour = Vec3::from_array(signs.blush.colour);
    let strengths = signs.blush.region_strength(signs.blush_target(&point));
    for (tint, strength) in frame.tint.iter_mut().zip(strengths) {
        *tint = RegionTint {
            color: colour,
            strength,
        };
    }

    let gpu = Gpu::new(&GpuOptions::from_env())?;
    let tier = look
        .quality
        .resolve(&quality, is_software_adapter(&gpu.adapter.get_info()))?
        .clone();
    let (mut renderer, warnings) = Renderer::offscreen(&gpu, look, &head)?;
    for w in warnings {
        super::warn(&w);
    }
    renderer.set_quality(&gpu.device, &tier)?;
    let mut target = OffscreenTarget::new(&gpu.device, width, height)?;
    let mut camera = Camera::framing(&head, preset, &renderer.look().cameras);
    camera.orbit(args.yaw_deg.to_radians(), args.pitch_deg.to_radians());
    let view = View::new(camera).with_mode(mode);
    let image = renderer.render_image(&gpu, &mut target, &frame, &view)?;
    image
        .save_with_format(&args.png, image::ImageFormat::Png)
        .with_context(|| format!("cannot write {}", args.png.display()))?;
    outln!(
        "wrote {} ({width}x{height}, {} after {:.1} s simulated, {} camera, {} view, {} quality, rendered on {})",
        args.png.display(),
        args.emotion,
        state.time_s,
        preset.name(),
        args.view,
        tier.name,
        gpu.describe()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_are_explained() {
        assert_eq!(parse_size("640x480").expect("ok"), (640, 480));
        assert!(parse_size("640")
            .expect_err("no x")
            .to_string()
            .contains("WIDTHxHEIGHT"));
        assert!(parse_size("0x10")
            .expect_err("zero")
            .to_string()
            .contains("out of range"));
        assert!(parse_size("axb").is_err());
    }
}
