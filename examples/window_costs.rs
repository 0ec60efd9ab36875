//! Where the app window's frame time goes: the whole window drawn headless at 1280×720 (as
//! `benches/app.rs` draws it), at each quality tier while the camera orbits (the face drawn
//! anew every frame), then with the face held (a repaint for the panels only). Prints the mean
//! per frame of the app's `ui`, tessellation, recording (uploads and the face's `prepare`) and
//! the wait for the GPU, and the process's CPU time per frame.
//!
//! `cargo run --release --example window_costs -- [frames]` (default 20).

use std::sync::Arc;
use std::time::{Duration, Instant};
use talking_head::app::headless::{FrameTimes, HeadlessWindow};
use talking_head::app::sim_thread::RealClock;
use talking_head::app::window::LoadedHead;
use talking_head::app::{face_stepper, App, Settings};
use talking_head::emotion::EmotionModel;
use talking_head::render::{Gpu, GpuOptions, Look, QualityChoice};

/// CPU time of this process (all threads), from /proc (Linux); zero elsewhere.
fn cpu_time() -> Duration {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return Duration::ZERO;
    };
    let Some(rest) = stat.rsplit(')').next() else {
        return Duration::ZERO;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
    Duration::from_millis((ticks(11) + ticks(12)) * 10)
}

fn measure(w: &mut HeadlessWindow, label: &str, frames: u32, orbit: bool) {
    let mut sum = FrameTimes::default();
    let cpu0 = cpu_time();
    let t0 = Instant::now();
    for _ in 0..frames {
        if orbit {
            w.orbit_face(2.0);
        }
        w.frame().expect("frame");
        let t = w.times();
        sum.ui += t.ui;
        sum.tessellate += t.tessellate;
        sum.record += t.record;
        sum.gpu += t.gpu;
    }
    let ms = |d: Duration| d.as_secs_f64() * 1e3 / frames as f64;
    println!(
        "{label:10} frame {:6.1} ms (CPU {:6.1} ms): ui {:5.1}, tessellate {:4.1}, record {:5.1}, GPU {:6.1}",
        ms(t0.elapsed()),
        ms(cpu_time() - cpu0),
        ms(sum.ui),
        ms(sum.tessellate),
        ms(sum.record),
        ms(sum.gpu),
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let frames: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let look = Look::builtin()?;
    let gpu = Gpu::new(&GpuOptions::from_env())?;
    println!("adapter: {}", gpu.describe());
    let mut app = App::new(
        EmotionModel::builtin()?,
        Settings::builtin()?,
        Arc::new(RealClock::new()),
        Box::new(face_stepper),
    );
    let joy = app.model().lexicon.lookup("joy")?.point;
    app.start_at(joy);
    let head = LoadedHead::builtin(&look)?;
    let tiers = look.quality.tiers.clone();
    let mut w = HeadlessWindow::new(app, head, look, gpu, [1280, 720])?;
    for _ in 0..3 {
        w.frame()?;
    }
    for tier in &tiers {
        w.app.set_quality(QualityChoice::Tier(tier.name.clone()))?;
        for _ in 0..2 {
            w.orbit_face(2.0);
            w.frame()?;
        }
        measure(&mut w, &tier.name, frames, true);
    }
    w.app.hold_face(true);
    for _ in 0..2 {
        w.frame()?;
    }
    measure(&mut w, "panels", frames, false);
    Ok(())
}
