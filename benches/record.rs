//! Criterion benchmarks of offline recording: one second of video (a script of silence, the face
//! breathing and blinking) at 30 fps through the whole pipeline (simulation steps,
//! interpolation, offscreen rendering with readback, writing the output; the stages overlap),
//! on whatever adapter wgpu finds (the software renderer on a machine without a GPU):
//!
//! - `record/one_second_1280x720_30fps_png`: the default quality (`high`), PNG frames;
//! - `record/one_second_640x360_30fps_fast_mp4`: the `fast` tier into an MP4 (ffmpeg);
//! - `record/one_second_1280x720_30fps_balanced_mp4`: the `balanced` tier into an MP4.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;
use talking_head::emotion::EmotionModel;
use talking_head::face::{HeadModel, Simulator};
use talking_head::record::encode::{ffmpeg_available, Sink};
use talking_head::record::pipeline::{render_plan, FrameRenderer, Plan, RecordSettings};
use talking_head::record::progress::Progress;
use talking_head::record::script::Script;
use talking_head::render::QualityChoice;

fn one_second(c: &mut Criterion) {
    let model = EmotionModel::builtin().expect("emotions");
    let base = RecordSettings {
        voice: Some("formant".into()),
        lead_in_ms: 0.0,
        tail_ms: 0.0,
        settle_s: 0.2,
        ..RecordSettings::default()
    };
    let script = Script::parse("[[part]]\npause_ms = 1000\n", "bench").expect("script");
    let plan = Plan::new(&script, &base, &model).expect("plan");
    let head = Arc::new(HeadModel::builtin().expect("head"));
    let dir = std::env::temp_dir().join(format!("th-bench-record-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let cases = [
        (
            "one_second_1280x720_30fps_png",
            1280,
            720,
            "high",
            dir.join("frames"),
        ),
        (
            "one_second_640x360_30fps_fast_mp4",
            640,
            360,
            "fast",
            dir.join("fast.mp4"),
        ),
        (
            "one_second_1280x720_30fps_balanced_mp4",
            1280,
            720,
            "balanced",
            dir.join("balanced.mp4"),
        ),
    ];
    let mut group = c.benchmark_group("record");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(30));
    for (name, width, height, tier, out) in cases {
        if out.extension().is_some() && !ffmpeg_available() {
            eprintln!("no ffmpeg: skipping record/{name}");
            continue;
        }
        let settings = RecordSettings {
            width,
            height,
            quality: QualityChoice::Tier(tier.into()),
            ..base.clone()
        };
        let mut sim = Simulator::new(head.clone()).expect("simulator");
        let mut frames = match FrameRenderer::new(head.clone(), &settings) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("no renderer ({e}): skipping the recording benchmarks");
                return;
            }
        };
        group.bench_function(name, |b| {
            b.iter(|| record(&plan, &settings, &mut sim, &mut frames, &out))
        });
        let _ = std::fs::remove_dir_all(&out);
        let _ = std::fs::remove_file(&out);
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

fn record(
    plan: &Plan,
    settings: &RecordSettings,
    sim: &mut Simulator,
    frames: &mut FrameRenderer,
    out: &Path,
) {
    let _ = std::fs::remove_file(out);
    let _ = std::fs::remove_dir_all(out);
    let sink = Sink::open(out, settings.width, settings.height, 30, &plan.audio).expect("sink");
    let mut progress = Progress::new(30, true);
    render_plan(plan, settings, sim, frames, sink, &mut progress, &|| false).expect("recording");
}

criterion_group!(benches, one_second);
criterion_main!(benches);
