//! The whole app window drawn without a window, the way the app's window draws into its
//! surface: an outer egui context standing in for eframe's, the app's frame in its own inner
//! context ([`NestedUi`]), painted with the face's paint callback by the app's painter from
//! inside the outer frame, which egui-wgpu's renderer draws into an offscreen colour target
//! (no depth, as the window has none). Benchmarks time it and tests count its frames and read
//! its pixels; nothing is presented. A test fixture (feature `test-support`).
//!
//! ```no_run
//! use std::sync::Arc;
//! use talking_head::app::{headless::HeadlessWindow, window::LoadedHead, App, Settings};
//! use talking_head::app::sim_thread::RealClock;
//! use talking_head::render::{Gpu, GpuOptions, Look};
//! let look = Look::builtin().unwrap();
//! let app = App::new(
//!     talking_head::emotion::EmotionModel::builtin().unwrap(),
//!     Settings::builtin().unwrap(),
//!     Arc::new(RealClock::new()),
//!     Box::new(talking_head::app::face_stepper),
//! );
//! let gpu = Gpu::new(&GpuOptions::from_env()).unwrap();
//! let head = LoadedHead::builtin(&look).unwrap();
//! let mut w = HeadlessWindow::new(app, head, look, gpu, [1280, 720]).unwrap();
//! w.frame().unwrap();
//! ```

use super::face_view::install_renderer;
use super::nested::{install_painter, NestedUi};
use super::ui_painter::UiTarget;
use super::window::{App, LoadedHead};
use crate::render::{Gpu, Look, OffscreenTarget, RenderError, Renderer, TargetFormat};
use std::time::{Duration, Instant};

/// What eframe's surface is on X11 with Mesa: egui-wgpu prefers a non-sRGB format (its
/// shader then works in gamma space, without a conversion per pixel).
const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Where the last frame's time went.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameTimes {
    /// The app's `ui` (egui's layout and the app's own work, the face's CPU side included) and
    /// the tessellation of its shapes, in its own context.
    pub ui: Duration,
    /// Tessellating the outer frame's shapes (the one paint callback).
    pub tessellate: Duration,
    /// Uploads, the paint callbacks' `prepare` and recording the pass.
    pub record: Duration,
    /// Waiting for the GPU (on a software renderer, the rasterising itself).
    pub gpu: Duration,
}

/// The app, an egui context and an offscreen target standing in for the window's surface.
pub struct HeadlessWindow {
    /// The app being drawn.
    pub app: App,
    gpu: Gpu,
    /// The context eframe would run.
    ctx: egui::Context,
    /// The app's own context inside it.
    nested: NestedUi,
    egui: egui_wgpu::Renderer,
    color: OffscreenTarget,
    size_px: [u32; 2],
    start: Instant,
    repaint_after: Option<Duration>,
    times: FrameTimes,
    /// Input for the next frame.
    events: Vec<egui::Event>,
    /// Where the pointer holds the face, while dragging.
    drag: Option<egui::Pos2>,
}

impl HeadlessWindow {
    /// Sets the app up with its head on `gpu`, in a "window" of `size_px` pixels (one pixel a
    /// point, one sample a pixel, as the app runs on a software renderer).
    pub fn new(
        mut app: App,
        head: LoadedHead,
        look: Look,
        gpu: Gpu,
        size_px: [u32; 2],
    ) -> Result<HeadlessWindow, RenderError> {
        if size_px[0] < 16 || size_px[1] < 16 {
            return Err(RenderError::BadArgument(format!(
                "window size {}x{} is too small",
                size_px[0], size_px[1]
            )));
        }
        let target = TargetFormat {
            color: COLOR,
            depth: None,
            samples: 1,
        };
        let renderer = Renderer::new(&gpu.device, &gpu.queue, target, look.clone())?;
        let mut egui = egui_wgpu::Renderer::new(
            &gpu.device,
            COLOR,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                // As the app sets eframe up (see `app::run`).
                dithering: super::DITHERING,
                predictable_texture_filtering: false,
            },
        );
        install_renderer(&mut egui.callback_resources, renderer);
        install_painter(
            &mut egui.callback_resources,
            &gpu.device,
            UiTarget {
                color: COLOR,
                depth: None,
                samples: 1,
            },
        );
        app.set_look(look);
        app.set_software_renderer(crate::render::is_software_adapter(&gpu.adapter.get_info()));
        app.attach_head(
            head,
            Some((&gpu.device, &gpu.queue, &mut egui.callback_resources)),
        );
        let color = OffscreenTarget::with_format(&gpu.device, size_px[0], size_px[1], COLOR)?;
        Ok(HeadlessWindow {
            app,
            gpu,
            ctx: egui::Context::default(),
            nested: NestedUi::new(),
            egui,
            color,
            size_px,
            start: Instant::now(),
            repaint_after: Some(Duration::ZERO),
            times: FrameTimes::default(),
            events: Vec::new(),
            drag: None,
        })
    }

    /// Where the last frame's time went.
    pub fn times(&self) -> FrameTimes {
        self.times
    }

    /// The last frame's pixels (RGBA8 as the window's surface holds them: gamma-encoded).
    pub fn read_image(&mut self) -> Result<image::RgbaImage, RenderError> {
        self.color.read_now(&self.gpu.device, &self.gpu.queue)
    }

    /// Moves the pointer to `pos` (points) in the next frame, pressing nothing.
    pub fn move_pointer(&mut self, pos: egui::Pos2) {
        self.events.push(egui::Event::PointerMoved(pos));
    }

    /// Drags across the face by `dx` points in the next frame, as a user orbiting the camera
    /// does (the first call presses the button in the face's area, between the side panels).
    pub fn orbit_face(&mut self, dx: f32) {
        let settings = &self.app.settings().window;
        let left = settings.emotion_panel_width;
        let right = self.size_px[0] as f32 - settings.expert_panel_width;
        let at = match self.drag {
            Some(p) => p + egui::vec2(dx, 0.0),
            None => {
                let p = egui::pos2(0.5 * (left + right), 0.4 * self.size_px[1] as f32);
                self.events.push(egui::Event::PointerMoved(p));
                self.events.push(egui::Event::PointerButton {
                    pos: p,
                    button: egui::PointerButton::Primary,
                    pressed: true,
                    modifiers: egui::Modifiers::NONE,
                });
                p + egui::vec2(dx, 0.0)
            }
        };
        self.events.push(egui::Event::PointerMoved(at));
        self.drag = Some(at);
    }

    /// When the last frame asked for the next one: `Some(Duration::ZERO)` at once, `None`
    /// not at all (only input would wake a real window), otherwise after that long.
    pub fn repaint_after(&self) -> Option<Duration> {
        self.repaint_after
    }

    /// Runs and draws one whole frame and waits until the GPU has finished it.
    pub fn frame(&mut self) -> Result<(), RenderError> {
        let size = egui::vec2(self.size_px[0] as f32, self.size_px[1] as f32);
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
            time: Some(self.start.elapsed().as_secs_f64()),
            events: std::mem::take(&mut self.events),
            ..Default::default()
        };
        let app = &mut self.app;
        let nested = &mut self.nested;
        let t0 = Instant::now();
        let out = self.ctx.run_ui(raw, |ui| nested.show(ui, |ui| app.ui(ui)));
        let t1 = Instant::now();
        self.repaint_after = out
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.repaint_delay)
            .filter(|d| *d < Duration::from_secs(3600));
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        for (id, deltas) in &out.textures_delta.set {
            for delta in deltas {
                self.egui.update_texture(device, queue, *id, delta);
            }
        }
        let prims = self.ctx.tessellate(out.shapes, out.pixels_per_point);
        let t2 = Instant::now();
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: self.size_px,
            pixels_per_point: out.pixels_per_point,
        };
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("window frame"),
        });
        let extra = self
            .egui
            .update_buffers(device, queue, &mut encoder, &prims, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("window"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: self.color.view(),
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                        depth_slice: None,
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.egui.render(&mut pass, &prims, &screen);
        }
        queue.submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        let t3 = Instant::now();
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| RenderError::Gpu {
                what: "the window frame".into(),
                message: e.to_string(),
            })?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu {
                what: "the window frame".into(),
                message: e.to_string(),
            });
        }
        self.times = FrameTimes {
            ui: t1 - t0,
            tessellate: t2 - t1,
            record: t3 - t2,
            gpu: t3.elapsed(),
        };
        for id in &out.textures_delta.free {
            self.egui.free_texture(id);
        }
        Ok(())
    }
}
