//! The app's egui frame run in an egui context of its own and painted by [`UiPainter`] from
//! inside the frame of the context eframe runs (the "outer" one), which draws nothing but that
//! one paint callback over the window.
//!
//! eframe always draws its context's output with egui-wgpu's renderer, whose shader a software
//! rasteriser pays for many times over at every pixel of the panels (see
//! [`super::ui_painter`]); eframe offers no way to give it another. So the window keeps eframe
//! for all it does well (the window, the surface, input, clipboard, screenshots, the event
//! loop) and hands its input to the inner context, the inner context's output back to it:
//! what the app asks of the platform (cursor, copied text, IME, opened links), its viewport
//! commands (closing, screenshots, the title) and its repaint requests, from any thread.
//!
//! Main items: [`NestedUi`] ([`NestedUi::show`] each outer frame) and [`install_painter`].

use super::ui_painter::{UiPainter, UiTarget};
use egui::epaint::ClippedPrimitive;
use egui_wgpu::{CallbackResources, CallbackTrait, ScreenDescriptor};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Longer than this, a repaint delay means "not at all" (egui's own is `Duration::MAX`).
const NEVER: Duration = Duration::from_secs(3600);

/// Puts a [`UiPainter`] for passes of `target` into egui-wgpu's callback resources, where the
/// outer frame's paint callback finds it.
pub fn install_painter(resources: &mut CallbackResources, device: &wgpu::Device, target: UiTarget) {
    resources.insert(UiPainter::new(device, target));
}

/// The inner egui context and the texture changes it made that are not painted yet.
pub struct NestedUi {
    ctx: egui::Context,
    /// The outer context whose repaints the inner one's requests wake.
    wired_to: Option<egui::Context>,
    /// Texture changes in the order made, until a frame paints them (eframe skips painting a
    /// frame now and then, e.g. while the window is minimized; the font atlas must not be lost).
    pending: Arc<Mutex<Vec<egui::TexturesDelta>>>,
}

impl Default for NestedUi {
    fn default() -> Self {
        NestedUi::new()
    }
}

impl NestedUi {
    /// A fresh inner context.
    pub fn new() -> NestedUi {
        NestedUi {
            ctx: egui::Context::default(),
            wired_to: None,
            pending: Arc::new(Mutex::new(Vec::new())),
        }
    }

    /// The inner context (the one the app's `ui` sees).
    pub fn context(&self) -> &egui::Context {
        &self.ctx
    }

    /// Runs one inner frame with the input of `outer`'s frame, passes its requests on to the
    /// outer context, and adds the paint callback that draws it over the whole of `outer`.
    pub fn show(&mut self, outer: &mut egui::Ui, draw: impl FnMut(&mut egui::Ui)) {
        let octx = outer.ctx().clone();
        if self.wired_to.as_ref() != Some(&octx) {
            // The outer context zooms nothing of its own (the inner one zooms the app).
            octx.options_mut(|o| o.zoom_with_keyboard = false);
            // Requests made between frames (a screenshot's callback, another thread) wake the
            // window through this; those made during a frame come back in its output below, as
            // eframe itself schedules its frames.
            let wake = octx.clone();
            self.ctx
                .set_request_repaint_callback(move |info| wake.request_repaint_after(info.delay));
            self.wired_to = Some(octx.clone());
        }
        let raw = octx.input(|i| i.raw.clone());
        let mut out = self.ctx.run_ui(raw, draw);
        let mut platform = std::mem::take(&mut out.platform_output);
        // The inner context ran its own extra passes already.
        platform.request_discard_reasons.clear();
        platform.num_completed_passes = 0;
        octx.output_mut(|o| o.append(platform));
        if let Some(v) = out.viewport_output.remove(&egui::ViewportId::ROOT) {
            for command in v.commands {
                octx.send_viewport_cmd(command);
            }
            if v.repaint_delay < NEVER {
                octx.request_repaint_after(v.repaint_delay);
            }
        }
        let ppp = out.pixels_per_point;
        let prims = self.ctx.tessellate(std::mem::take(&mut out.shapes), ppp);
        if let Ok(mut p) = self.pending.lock() {
            p.push(std::mem::take(&mut out.textures_delta));
        }
        let rect = octx.viewport_rect();
        outer.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            NestedFrame {
                prims,
                pixels_per_point: ppp,
                pending: Arc::clone(&self.pending),
            },
        ));
    }
}

/// One inner frame, painted from inside the outer frame's pass.
struct NestedFrame {
    prims: Vec<ClippedPrimitive>,
    pixels_per_point: f32,
    pending: Arc<Mutex<Vec<egui::TexturesDelta>>>,
}

impl NestedFrame {
    fn screen(&self, size_in_pixels: [u32; 2]) -> ScreenDescriptor {
        ScreenDescriptor {
            size_in_pixels,
            pixels_per_point: self.pixels_per_point,
        }
    }
}

impl CallbackTrait for NestedFrame {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        // Out of the resources while it runs, as the callbacks it runs need them.
        let Some(mut painter) = resources.remove::<UiPainter>() else {
            return Vec::new();
        };
        let deltas = self
            .pending
            .lock()
            .map(|mut p| std::mem::take(&mut *p))
            .unwrap_or_default();
        for d in &deltas {
            painter.update_textures(device, queue, d);
        }
        let screen = self.screen(screen.size_in_pixels);
        let buffers = painter.prepare(device, queue, encoder, &self.prims, &screen, resources);
        resources.insert(painter);
        buffers
    }

    fn paint(
        &self,
        info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(painter) = resources.get::<UiPainter>() {
            painter.paint(
                pass,
                &self.prims,
                &self.screen(info.screen_size_px),
                resources,
            );
        }
    }
}
