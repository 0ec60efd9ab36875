//! Criterion benchmarks of the desktop app:
//!
//! - `app/window_frame_1280x720_<tier>`: one whole frame of the app window at 1280×720 (egui's
//!   panels, the disc, the expert sliders, the face through its paint callback drawn anew at
//!   the quality tier, egui-wgpu's draw) into an offscreen target like the window's surface,
//!   waiting until the GPU has finished; on a machine without a GPU that is Mesa's software
//!   renderer. Nothing is presented. The face is drawn anew every frame (a new simulation
//!   state each time, as while it moves).
//! - `app/window_frame_1280x720_<tier>_speaking`: the same on the tier the automatic choice
//!   gives this adapter, while the face speaks (the synthesis worker busy beside the window).
//! - `app/window_frame_1280x720_panels_only`: the same frame when no new state has come (a
//!   repaint for the panels): the face is shown as drawn before.
//! - `app/sim_step_period`: the simulation thread on the real clock with the real simulator:
//!   each iteration is one step, so the time is the step period (25 ms when on schedule); the
//!   jitter (lateness of each wake-up behind its deadline, late wake-ups, dropped steps) is
//!   printed for every sample.

use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::Arc;
use std::time::{Duration, Instant};
use talking_head::app::headless::HeadlessWindow;
use talking_head::app::sim_thread::{RealClock, SimConfig, SimThread};
use talking_head::app::speech::silent_audio;
use talking_head::app::window::LoadedHead;
use talking_head::app::{face_stepper, App, Settings};
use talking_head::emotion::EmotionModel;
use talking_head::render::{Gpu, GpuOptions, Look, QualityChoice};

/// What the face says while the speaking frames are measured: sentence after sentence, so the
/// synthesis worker stays busy.
const SPEECH: &str = "Hello! I can speak, and I can show how I feel. Today the weather is fine, \
    and I would like to go for a walk in the park. Would you like to come with me? We could \
    take the long way round, past the river and the old mill, and be back before dark.";

fn window_frame(c: &mut Criterion) {
    let look = Look::builtin().expect("look");
    let gpu = match Gpu::new(&GpuOptions::from_env()) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("app/window_frame_1280x720 skipped: {e}");
            return;
        }
    };
    eprintln!("rendering on {}", gpu.describe());
    let mut app = App::new(
        EmotionModel::builtin().expect("emotions"),
        Settings::builtin().expect("settings"),
        Arc::new(RealClock::new()),
        Box::new(face_stepper),
    );
    let head = LoadedHead::builtin(&look).expect("head");
    let joy = app.model().lexicon.lookup("joy").expect("joy").point;
    app.start_at(joy);
    let tiers = look.quality.tiers.clone();
    let mut w = HeadlessWindow::new(app, head, look, gpu, [1280, 720]).expect("window");
    // Fonts, textures and pipelines warm up in the first frames.
    for _ in 0..3 {
        w.frame().expect("frame");
    }
    let mut group = c.benchmark_group("app");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for tier in &tiers {
        w.app
            .set_quality(QualityChoice::Tier(tier.name.clone()))
            .expect("tier");
        for _ in 0..2 {
            w.frame().expect("frame");
        }
        group.bench_function(format!("window_frame_1280x720_{}", tier.name), |b| {
            b.iter(|| {
                // The user orbits the camera: the face is drawn anew every frame.
                w.orbit_face(2.0);
                w.frame().expect("frame")
            })
        });
    }
    // Speaking on the tier the automatic choice gives this adapter: the "tts" worker
    // synthesizes sentence after sentence beside the window (audio to a silent sink on the
    // wall clock), the face drawn anew every frame.
    w.app.set_quality(QualityChoice::Auto).expect("auto");
    let auto = w.app.quality().tier().expect("a tier").name.clone();
    w.app
        .set_quality(QualityChoice::Tier(auto.clone()))
        .expect("the automatic tier");
    w.app.set_audio_opener(silent_audio());
    w.app.speech_panel.text = SPEECH.into();
    w.app.speak();
    for _ in 0..2 {
        w.frame().expect("frame");
    }
    group.bench_function(format!("window_frame_1280x720_{auto}_speaking"), |b| {
        b.iter(|| {
            if !w.app.is_speaking() {
                w.app.speak();
            }
            w.orbit_face(2.0);
            w.frame().expect("frame")
        })
    });
    w.app.stop_speaking();
    // The face stands still (the state shown is held): a repaint for the panels only.
    w.app.hold_face(true);
    for _ in 0..2 {
        w.frame().expect("frame");
    }
    group.bench_function("window_frame_1280x720_panels_only", |b| {
        b.iter(|| w.frame().expect("frame"))
    });
    group.finish();
}

fn sim_period(c: &mut Criterion) {
    let mut group = c.benchmark_group("app");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("sim_step_period", |b| {
        b.iter_custom(|iters| {
            let head = Arc::new(talking_head::face::HeadModel::builtin().expect("head"));
            let mut sim = SimThread::spawn(
                face_stepper(&head).expect("simulation"),
                Arc::new(RealClock::new()),
                SimConfig::default(),
            )
            .expect("sim");
            // Time from the first step to the last: iters periods of 25 ms if on schedule.
            let _ = sim.wait_for_step(1, Duration::from_secs(10));
            let start = Instant::now();
            let _ = sim.wait_for_step(iters + 1, Duration::from_secs(600));
            let elapsed = start.elapsed();
            let stats = sim.latest().stats;
            eprintln!(
                "  {} steps: wake-up lateness mean {:.3} ms, max {:.3} ms; {} late wake-ups, {} dropped; step {:.3} ms mean, {:.3} ms max",
                stats.steps,
                1e3 * stats.mean_lateness_s(),
                1e3 * stats.lateness_max_s,
                stats.late_wakes,
                stats.dropped,
                1e3 * stats.mean_step_s(),
                1e3 * stats.step_time_max_s
            );
            elapsed
        })
    });
    group.finish();
}

criterion_group!(benches, window_frame, sim_period);
criterion_main!(benches);
