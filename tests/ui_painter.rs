//! The app's own egui painter against egui-wgpu's renderer, pixel for pixel: the same egui
//! frame (panels, text, widgets, a rounded frame, an image with nearest and linear filtering,
//! a clipped scroll area) drawn by both into the same kind of target, on whatever adapter wgpu
//! finds (Mesa's lavapipe on CI). And the whole window, drawn the way the app draws it (its
//! frame in a context of its own, painted from inside the outer one), shows its panels.
#![cfg(feature = "app")]

use std::sync::Arc;
use talking_head::app::headless::HeadlessWindow;
use talking_head::app::sim_thread::RealClock;
use talking_head::app::ui_painter::{UiPainter, UiTarget};
use talking_head::app::window::LoadedHead;
use talking_head::app::{face_stepper, App, Settings};
use talking_head::emotion::EmotionModel;
use talking_head::render::{image_difference, Gpu, GpuOptions, Look, OffscreenTarget};

const SIZE: [u32; 2] = [640, 400];
/// Frames drawn of the sample.
const FRAMES: usize = 4;

/// A frame with a bit of everything egui draws.
fn sample_ui(
    ui: &mut egui::Ui,
    image: &egui::TextureHandle,
    sharp: &egui::TextureHandle,
    frame: usize,
) {
    egui::Panel::top("status").show(ui, |ui| {
        // Changes every frame, as the app's status line does.
        ui.label(format!(
            "frame {frame}: {:.1} ms",
            20.0 + frame as f32 * 3.7
        ));
    });
    egui::Panel::left("left").exact_size(180.0).show(ui, |ui| {
        ui.heading("Emotion");
        ui.label("Pick a point on the disc, or type a word.");
        let mut v = 0.35_f32;
        ui.add(egui::Slider::new(&mut v, 0.0..=1.0).text("power"));
        let mut on = true;
        ui.checkbox(&mut on, "blink");
        let _ = ui.button("Speak");
        let mut text = "joy, with a little fear".to_string();
        ui.text_edit_singleline(&mut text);
    });
    egui::CentralPanel::default().show(ui, |ui| {
        egui::Frame::group(ui.style())
            .corner_radius(8.0)
            .show(ui, |ui| {
                ui.label(egui::RichText::new("A rounded frame").size(20.0).strong());
                ui.add(egui::Image::new(image).fit_to_exact_size(egui::vec2(200.0, 60.0)));
                ui.add(egui::Image::new(sharp).fit_to_exact_size(egui::vec2(200.0, 60.0)));
            });
        egui::ScrollArea::vertical()
            .max_height(80.0)
            .show(ui, |ui| {
                for i in 0..30 {
                    ui.label(format!(
                        "line {i}: the quick brown fox jumps over the lazy dog"
                    ));
                }
            });
        let (rect, _) = ui.allocate_exact_size(egui::vec2(120.0, 120.0), egui::Sense::hover());
        // A shape that moves from frame to frame.
        ui.painter().circle(
            rect.center() + egui::vec2(6.0 * frame as f32, 0.0),
            55.0,
            egui::Color32::from_rgba_unmultiplied(200, 120, 40, 128),
            egui::Stroke::new(2.0, egui::Color32::WHITE),
        );
    });
}

/// A small gradient image, to be stretched (so filtering shows).
fn gradient() -> egui::ColorImage {
    let (w, h) = (16, 6);
    let mut pixels = Vec::new();
    for y in 0..h {
        for x in 0..w {
            pixels.push(egui::Color32::from_rgb(
                (x * 16) as u8,
                (y * 40) as u8,
                255 - (x * 16) as u8,
            ));
        }
    }
    egui::ColorImage::new([w, h], pixels)
}

/// Runs the sample frames at `ppp`, the app's painter drawing every one of them (so that its
/// cache of the panels is drawn again where they change), and egui-wgpu's renderer the last:
/// both images of the last frame, (egui-wgpu's, the app's).
fn draw_both(
    gpu: &Gpu,
    format: wgpu::TextureFormat,
    ppp: f32,
) -> (image::RgbaImage, image::RgbaImage) {
    let ctx = egui::Context::default();
    let image = ctx.load_texture("gradient", gradient(), egui::TextureOptions::LINEAR);
    let sharp = ctx.load_texture("sharp", gradient(), egui::TextureOptions::NEAREST);
    let points = egui::vec2(SIZE[0] as f32 / ppp, SIZE[1] as f32 / ppp);
    let device = &gpu.device;
    let queue = &gpu.queue;
    let pass_into = |target: &OffscreenTarget, encoder: &mut wgpu::CommandEncoder| {
        encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ui test"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target.view(),
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.1,
                            g: 0.2,
                            b: 0.3,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime()
    };
    let mut ours = UiPainter::new(
        device,
        UiTarget {
            color: format,
            depth: None,
            samples: 1,
        },
    );
    let mut resources = egui_wgpu::CallbackResources::default();
    let mut target =
        OffscreenTarget::with_format(device, SIZE[0], SIZE[1], format).expect("target");
    let mut deltas = Vec::new();
    let mut last = None;
    // Frames whose layout settles and whose status line and shape change; every frame's
    // texture changes are kept (the first uploads the font atlas and the images).
    for frame in 0..FRAMES {
        let mut raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, points)),
            ..Default::default()
        };
        raw.viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .native_pixels_per_point = Some(ppp);
        let mut out = ctx.run_ui(raw, |ui| sample_ui(ui, &image, &sharp, frame));
        let delta = std::mem::take(&mut out.textures_delta);
        let prims = ctx.tessellate(out.shapes.clone(), out.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: SIZE,
            pixels_per_point: out.pixels_per_point,
        };
        ours.update_textures(device, queue, &delta);
        let mut encoder = device.create_command_encoder(&Default::default());
        let extra = ours.prepare(device, queue, &mut encoder, &prims, &screen, &mut resources);
        {
            let mut pass = pass_into(&target, &mut encoder);
            ours.paint(&mut pass, &prims, &screen, &resources);
        }
        queue.submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        deltas.push(delta);
        last = Some(out);
    }
    let b = target.read_now(device, queue).expect("the painter's image");
    let (frames, pixels) = ours.cache_draws();
    assert!(
        frames >= FRAMES as u64 - 1 && pixels < (FRAMES as u64 + 2) * u64::from(SIZE[0] * SIZE[1]),
        "the cache of the panels was drawn {frames} times over {pixels} pixels in {FRAMES} frames"
    );
    let Some(out) = last else {
        panic!("no frame ran");
    };
    assert!((out.pixels_per_point - ppp).abs() < 1e-6);
    let prims = ctx.tessellate(out.shapes, out.pixels_per_point);
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: SIZE,
        pixels_per_point: out.pixels_per_point,
    };

    let mut theirs = egui_wgpu::Renderer::new(
        device,
        format,
        egui_wgpu::RendererOptions {
            msaa_samples: 1,
            depth_stencil_format: None,
            dithering: false,
            predictable_texture_filtering: false,
        },
    );
    for d in &deltas {
        for (id, list) in &d.set {
            for delta in list {
                theirs.update_texture(device, queue, *id, delta);
            }
        }
    }
    let mut target =
        OffscreenTarget::with_format(device, SIZE[0], SIZE[1], format).expect("target");
    let mut encoder = device.create_command_encoder(&Default::default());
    let extra = theirs.update_buffers(device, queue, &mut encoder, &prims, &screen);
    {
        let mut pass = pass_into(&target, &mut encoder);
        theirs.render(&mut pass, &prims, &screen);
    }
    queue.submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
    let a = target.read_now(device, queue).expect("egui-wgpu's image");

    (a, b)
}

/// Pixels unlike the clear colour and the panels' fill: text, widgets, the image.
fn detail_fraction(img: &image::RgbaImage) -> f64 {
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_insert(0usize) += 1;
    }
    let mut by_count: Vec<usize> = counts.values().copied().collect();
    by_count.sort_unstable_by(|a, b| b.cmp(a));
    let common: usize = by_count.iter().take(3).sum();
    1.0 - common as f64 / img.pixels().len() as f64
}

#[test]
fn the_apps_painter_draws_what_egui_wgpu_draws() {
    let gpu = Gpu::new(&GpuOptions::from_env()).expect("a wgpu adapter (lavapipe on CI)");
    for format in [
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    ] {
        for ppp in [1.0, 1.5] {
            let (theirs, ours) = draw_both(&gpu, format, ppp);
            let detail = detail_fraction(&theirs);
            assert!(
                detail > 0.05,
                "{format:?} at {ppp}: the sample frame drew too little to compare ({detail:.3})"
            );
            let d = image_difference(&theirs, &ours, 2).expect("same size");
            println!(
                "{format:?} at {ppp} points a pixel: mean {:.4}, over 2 steps {:.5}, max {} (detail {detail:.3})",
                d.mean_abs, d.differing_fraction, d.max_abs
            );
            assert!(
                d.within(0.05, 0.001),
                "{format:?} at {ppp}: the painter's image differs from egui-wgpu's: {d:?}"
            );
        }
    }
}

#[test]
fn the_window_drawn_as_the_app_draws_it_shows_its_panels_and_face() {
    let look = Look::builtin().expect("look");
    let gpu = Gpu::new(&GpuOptions::from_env()).expect("a wgpu adapter (lavapipe on CI)");
    let app = App::new(
        EmotionModel::builtin().expect("model"),
        Settings::builtin().expect("settings"),
        Arc::new(RealClock::new()),
        Box::new(face_stepper),
    );
    let settings = app.settings().window;
    let head = LoadedHead::builtin(&look).expect("head");
    let mut w = HeadlessWindow::new(app, head, look, gpu, [1280, 720]).expect("window");
    for _ in 0..4 {
        w.frame().expect("frame");
    }
    let img = w.read_image().expect("pixels");
    let left = settings.emotion_panel_width as u32;
    let right = 1280 - settings.expert_panel_width as u32;
    // The panels: mostly their fill, with text and widgets on it.
    let panel = image::imageops::crop_imm(&img, 0, 40, left, 600).to_image();
    let detail = detail_fraction(&panel);
    assert!(
        (0.02..0.6).contains(&detail),
        "the emotion panel shows {detail:.3} of its pixels as text or widgets"
    );
    let expert = image::imageops::crop_imm(&img, right, 40, 1280 - right, 600).to_image();
    let detail = detail_fraction(&expert);
    assert!(
        (0.02..0.6).contains(&detail),
        "the expert panel shows {detail:.3} of its pixels as text or widgets"
    );
    // The face between them: skin-coloured pixels (redder than blue, not dark) at the centre.
    let cx = (left + right) / 2;
    let face = image::imageops::crop_imm(&img, cx - 60, 200, 120, 120).to_image();
    let skin = face
        .pixels()
        .filter(|p| p.0[0] > 90 && p.0[0] as i32 > p.0[2] as i32 + 15)
        .count();
    assert!(
        skin > face.pixels().len() / 2,
        "the face's centre shows {skin} skin-coloured pixels of {}",
        face.pixels().len()
    );
}
