//! Criterion benchmarks of the renderer: the time of one offscreen frame at 1280×720 with each
//! quality tier of the look (`render/frame_1280x720_<tier>`: prepare, shadow pass, main pass at
//! the tier's samples and internal resolution, resolve or upscale, readback) on whatever adapter
//! wgpu finds, and the CPU cost per frame of preparing the draw data (skin normals recomputed
//! from moved positions, lashes carried along, uniforms) and of interpolating between two
//! simulated frames, as the app does between 40 Hz steps.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use talking_head::render::*;

fn bench_head() -> HeadMesh {
    let model = talking_head::face::HeadModel::builtin().expect("built-in head");
    face_adapter::head_mesh(&model)
}

/// A frame with every skin vertex moved a little, so normals must be recomputed.
fn moved_frame(head: &HeadMesh, t: f32) -> FrameState {
    let skin = head.skin().expect("skin");
    let mut f = FrameState::rest().with_gaze(0.1 * t.sin(), 0.05);
    f.skin_positions = skin
        .positions
        .iter()
        .map(|p| *p + glam::Vec3::new(0.0, 0.0005 * (p.x * 200.0 + t).sin(), 0.0))
        .collect();
    f
}

fn draw_data(c: &mut Criterion) {
    let look = Look::builtin().expect("look");
    let head = bench_head();
    let prepared = PreparedHead::new(&head, &look).expect("head");
    let mut draw = DrawData::new(&prepared);
    let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
    let frames = [moved_frame(&head, 0.0), moved_frame(&head, 1.0)];
    let mut k = 0;
    c.bench_function("prepare_draw_data", |b| {
        b.iter(|| {
            k ^= 1;
            draw.update(
                &prepared,
                &look,
                black_box(&frames[k]),
                &view,
                [1280, 720],
                false,
            )
            .expect("update")
        })
    });
}

fn interpolate(c: &mut Criterion) {
    let head = bench_head();
    let (a, b) = (moved_frame(&head, 0.0), moved_frame(&head, 1.0));
    let mut out = FrameState::rest();
    let mut t = 0.0f32;
    c.bench_function("interpolate_frames", |bench| {
        bench.iter(|| {
            t = (t + 0.37) % 1.0;
            out.interpolate_into(black_box(&a), black_box(&b), t);
        })
    });
}

fn frame(c: &mut Criterion) {
    let gpu = match Gpu::new(&GpuOptions::from_env()) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("skipping the frame benchmark: {e}");
            return;
        }
    };
    eprintln!("rendering on {}", gpu.describe());
    let look = Look::builtin().expect("look");
    let head = bench_head();
    let (mut renderer, _) = Renderer::offscreen(&gpu, look.clone(), &head).expect("renderer");
    let mut target = OffscreenTarget::new(&gpu.device, 1280, 720).expect("target");
    let view = View::new(Camera::framing(
        &head,
        CameraPreset::ThreeQuarter,
        &look.cameras,
    ));
    let frames = [moved_frame(&head, 0.0), moved_frame(&head, 1.0)];
    let mut k = 0;
    let mut group = c.benchmark_group("render");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for tier in &look.quality.tiers {
        renderer
            .set_quality(&gpu.device, tier)
            .expect("the tier's pipelines");
        group.bench_function(format!("frame_1280x720_{}", tier.name), |b| {
            b.iter(|| {
                k ^= 1;
                renderer
                    .render_image(&gpu, &mut target, black_box(&frames[k]), &view)
                    .expect("frame")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, draw_data, interpolate, frame);
criterion_main!(benches);
