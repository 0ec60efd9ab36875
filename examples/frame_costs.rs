//! Where a frame's time goes on this adapter: renders the built-in head offscreen at a size
//! with each quality tier, and with variants of `high` that change one setting at a time
//! (samples, shadow technique, lights, lobes, subsurface, pores, lashes, internal
//! resolution), printing the wall time and the process's CPU time per frame, and how much of
//! it the submission and the readback took.
//!
//! `cargo run --release --example frame_costs -- [WxH] [frames]` (default 1280x720, 12). On a
//! software renderer the CPU time is the steadier figure on a machine that others share.

use std::time::{Duration, Instant};
use talking_head::render::*;

/// CPU time of this process (all threads, user + system), from /proc (Linux); zero elsewhere.
fn cpu_time() -> Duration {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return Duration::ZERO;
    };
    // Fields after the command name (which is in parentheses and may hold spaces).
    let Some(rest) = stat.rsplit(')').next() else {
        return Duration::ZERO;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
    // utime and stime are fields 14 and 15 of the whole line: 11 and 12 after the name.
    let t = ticks(11) + ticks(12);
    Duration::from_millis(t * 10)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let size = args.get(1).map(String::as_str).unwrap_or("1280x720");
    let (w, h) = size
        .split_once('x')
        .and_then(|(a, b)| Some((a.parse::<u32>().ok()?, b.parse::<u32>().ok()?)))
        .ok_or("size must be WIDTHxHEIGHT")?;
    let frames: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(12);

    let gpu = Gpu::new(&GpuOptions::from_env())?;
    println!("adapter: {}", gpu.describe());
    let look = Look::builtin()?;
    let model = talking_head::face::HeadModel::builtin()?;
    let head = face_adapter::head_mesh(&model);
    let (mut renderer, _) = Renderer::offscreen(&gpu, look.clone(), &head)?;
    let mut target = OffscreenTarget::new(&gpu.device, w, h)?;
    let view = View::new(Camera::framing(
        &head,
        CameraPreset::ThreeQuarter,
        &look.cameras,
    ));
    let skin = head.skin().ok_or("no skin")?;
    let moved = |t: f32| {
        let mut f = FrameState::rest().with_gaze(0.1 * t.sin(), 0.05);
        f.skin_positions = skin
            .positions
            .iter()
            .map(|p| *p + glam::Vec3::new(0.0, 0.0005 * (p.x * 200.0 + t).sin(), 0.0))
            .collect();
        f
    };
    let states = [moved(0.0), moved(1.0)];

    let high = look.quality.tiers[0].clone();
    let fast = look.quality.tiers.last().cloned().ok_or("no tiers")?;
    let mut cases: Vec<(String, QualityTier)> = look
        .quality
        .tiers
        .iter()
        .map(|t| (format!("tier {}", t.name), t.clone()))
        .collect();
    let variant_of = |base: &QualityTier, name: &str, f: &dyn Fn(&mut QualityTier)| {
        let mut t = base.clone();
        t.name = format!("{}/{name}", base.name);
        f(&mut t);
        (format!("{}, {name}", base.name), t)
    };
    let variant = |name: &str, f: &dyn Fn(&mut QualityTier)| variant_of(&high, name, f);
    cases.push(variant("msaa 1", &|t| t.msaa = 1));
    cases.push(variant("shadow pcf", &|t| t.shadow = ShadowTechnique::Pcf));
    cases.push(variant("shadow baked", &|t| {
        t.shadow = ShadowTechnique::Baked
    }));
    cases.push(variant("1 lobe", &|t| t.specular_lobes = 1));
    cases.push(variant("no subsurface", &|t| t.subsurface = false));
    cases.push(variant("no pores", &|t| t.pores = false));
    cases.push(variant("no lashes", &|t| t.lashes = false));
    cases.push(variant("2 lights", &|t| t.lights = 2));
    cases.push(variant("scale 0.5", &|t| t.scale = 0.5));
    cases.push(variant_of(&fast, "scale 1", &|t| t.scale = 1.0));
    cases.push(variant_of(&fast, "scale 0.75", &|t| t.scale = 0.75));
    cases.push(variant_of(&fast, "bilinear", &|t| {
        t.upscale = Upscale::Bilinear
    }));
    cases.push(variant_of(&fast, "pcf", &|t| {
        t.shadow = ShadowTechnique::Pcf
    }));
    cases.push(variant_of(&fast, "anisotropy 4", &|t| t.anisotropy = 4));
    cases.push(variant("anisotropy 1", &|t| t.anisotropy = 1));
    if let Some(only) = std::env::var_os("ONLY") {
        let only = only.to_string_lossy().to_string();
        cases.retain(|(label, _)| label.contains(&only));
    }

    println!(
        "{w}x{h}, {frames} frames each; per frame: wall, CPU (all threads), submit, read (wait + copy)"
    );
    for (label, tier) in cases {
        let t0 = Instant::now();
        renderer.set_quality(&gpu.device, &tier)?;
        let build = t0.elapsed();
        // Warm-up: the first frame at a size makes the attachments.
        for s in &states {
            renderer.render_image(&gpu, &mut target, s, &view)?;
        }
        let (mut submit, mut read) = (Duration::ZERO, Duration::ZERO);
        let cpu0 = cpu_time();
        let wall0 = Instant::now();
        for i in 0..frames {
            let t = Instant::now();
            renderer.submit_image(&gpu, &mut target, &states[i as usize % 2], &view)?;
            submit += t.elapsed();
            let t = Instant::now();
            target.read(&gpu.device)?;
            read += t.elapsed();
        }
        let wall = wall0.elapsed() / frames;
        let cpu = (cpu_time() - cpu0) / frames;
        println!(
            "{label:24} {:7.1} ms  CPU {:7.1} ms  submit {:6.1} ms  read {:6.1} ms  (pipelines {:.0} ms)",
            wall.as_secs_f64() * 1e3,
            cpu.as_secs_f64() * 1e3,
            submit.as_secs_f64() * 1e3 / frames as f64,
            read.as_secs_f64() * 1e3 / frames as f64,
            build.as_secs_f64() * 1e3,
        );
    }
    Ok(())
}
