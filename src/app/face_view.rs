//! The face in the central panel: a paint callback (a [`super::ui_painter::UiCallback`], run by
//! the app's egui painter inside eframe's render pass) that records the renderer's frame, and
//! the orbit/zoom camera driven by the mouse.
//!
//! The [`Renderer`] lives in egui-wgpu's callback resources (inserted once by
//! [`install_renderer`]); each frame the UI builds a [`FaceCallback`] holding that frame's
//! [`FrameState`], [`View`] and quality tier. Its `prepare` switches the renderer to the tier
//! and runs [`Renderer::prepare`] (CPU work, uploads, the shadow and scene passes into the
//! face image, in egui's command encoder; nothing when the frame is the one drawn last), and
//! its `paint` runs [`Renderer::paint`] (the face image, upscaled) into the window's pass, whose
//! viewport the painter has set to the callback's rectangle.

use crate::render::{
    Camera, CameraPreset, FrameState, HeadMesh, Look, QualityTier, Renderer, View, ViewMode,
};
use egui_wgpu::{CallbackResources, CallbackTrait, ScreenDescriptor};
use std::sync::Mutex;

/// What lives in egui-wgpu's callback resources: the renderer and the last error it gave.
pub struct FaceResources {
    /// The renderer, built for eframe's surface format, depth buffer and sample count.
    pub renderer: Renderer,
    /// The last error of `prepare` (shown in the status line), cleared by a good frame.
    pub last_error: Mutex<Option<String>>,
}

/// Puts the renderer into egui-wgpu's callback resources.
pub fn install_renderer(resources: &mut CallbackResources, renderer: Renderer) {
    resources.insert(FaceResources {
        renderer,
        last_error: Mutex::new(None),
    });
}

/// One frame of the face for the paint callback.
pub struct FaceCallback {
    /// What to draw.
    pub frame: FrameState,
    /// From where, and which view.
    pub view: View,
    /// The callback rectangle in pixels.
    pub viewport_px: [u32; 2],
    /// The quality tier to draw with.
    pub tier: QualityTier,
}

impl CallbackTrait for FaceCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(face) = resources.get_mut::<FaceResources>() {
            let result = face
                .renderer
                .set_quality(device, &self.tier)
                .and_then(|()| {
                    face.renderer.prepare(
                        device,
                        queue,
                        encoder,
                        &self.frame,
                        &self.view,
                        self.viewport_px,
                    )
                });
            if let Ok(mut e) = face.last_error.lock() {
                *e = result.err().map(|e| e.to_string());
            }
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(face) = resources.get::<FaceResources>() {
            let failed = face.last_error.lock().map(|e| e.is_some()).unwrap_or(true);
            if !failed {
                face.renderer.paint(pass);
            }
        }
    }
}

/// The camera the user moves: orbit by dragging, zoom by scrolling, reset to a preset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraControl {
    /// The camera now.
    pub camera: Camera,
    /// Where "reset" goes.
    pub home: Camera,
    /// The preset last chosen.
    pub preset: CameraPreset,
}

/// Radians of orbit per point dragged.
const ORBIT_RAD_PER_POINT: f32 = 0.008;
/// Zoom factor per point scrolled.
const ZOOM_PER_POINT: f32 = 0.998;

impl CameraControl {
    /// The camera framing `head` from `preset`.
    pub fn new(head: &HeadMesh, look: &Look, preset: CameraPreset) -> Self {
        let camera = Camera::framing(head, preset, &look.cameras);
        CameraControl {
            camera,
            home: camera,
            preset,
        }
    }

    /// Orbits for a drag of `delta` points (right turns the camera toward the head's left).
    pub fn drag(&mut self, delta: egui::Vec2) {
        self.camera.orbit(
            -delta.x * ORBIT_RAD_PER_POINT,
            delta.y * ORBIT_RAD_PER_POINT,
        );
    }

    /// Zooms for a scroll of `points` (positive: closer).
    pub fn scroll(&mut self, points: f32) {
        if points != 0.0 {
            self.camera.zoom(ZOOM_PER_POINT.powf(points));
        }
    }

    /// Back to the framing of the preset last chosen.
    pub fn reset(&mut self) {
        self.camera = self.home;
    }

    /// Turns to another preset, keeping the distance.
    pub fn set_preset(&mut self, preset: CameraPreset, look: &Look) {
        self.preset = preset;
        self.camera.set_preset(preset, &look.cameras);
    }
}

/// The renderer's view for the expert panel's debug choice.
pub fn view_mode(debug: crate::ui::DebugView) -> ViewMode {
    match debug {
        crate::ui::DebugView::Shaded => ViewMode::Shaded,
        crate::ui::DebugView::Wireframe => ViewMode::Wireframe,
        crate::ui::DebugView::Skull => ViewMode::Skull,
        crate::ui::DebugView::Muscles => ViewMode::Muscles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dragging_orbits_scrolling_zooms_and_reset_returns() {
        let head = crate::render::procedural_head();
        let look = Look::builtin().expect("look");
        let mut c = CameraControl::new(&head, &look, CameraPreset::Front);
        let home = c.camera;
        c.drag(egui::vec2(50.0, 0.0));
        assert!((c.camera.yaw_rad - home.yaw_rad).abs() > 0.3);
        c.scroll(100.0);
        assert!(c.camera.distance_m < home.distance_m);
        c.reset();
        assert_eq!(c.camera, home);
    }
}
