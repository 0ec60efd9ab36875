//! The face area in the middle of the window: the camera follows the pointer, the face is
//! painted through the renderer's paint callback (the face drawn last while nothing it was
//! drawn from changed), a line says why while there is no face, and the camera buttons lie
//! over it.

use super::blush::BLUSH_STEPS;
use super::{App, FaceKey};
use crate::app::face_view::{view_mode, CameraControl, FaceCallback};
use crate::face::HeadModel;
use crate::render::{face_adapter, Camera, CameraPreset, FrameState, Look, QualityTier, View};
use std::time::Duration;

impl App {
    /// The face and its camera. Returns whether the face is still moving.
    pub(super) fn face_ui(&mut self, ui: &mut egui::Ui) -> bool {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let look = self.look.clone();
        self.camera_input(ui, &response);
        let moving = self.face_moving();
        let blushing = self.update_blush();
        self.count_face_version(moving);
        let tier = self.quality.tier().cloned();
        let head = self.head.clone();
        let camera = self.camera.as_ref().map(|c| c.camera);
        match (head, camera, tier) {
            (Some(head), Some(camera), Some(tier)) if self.renderer_ready => {
                self.paint_face(ui, rect, &head, camera, tier);
            }
            _ => self.no_face_ui(ui, rect),
        }
        self.camera_buttons_ui(ui, rect, look.as_ref());
        moving || blushing
    }

    /// The camera follows the pointer over the face: a drag turns it, scrolling zooms, a
    /// double click resets it.
    fn camera_input(&mut self, ui: &egui::Ui, response: &egui::Response) {
        if let Some(camera) = &mut self.camera {
            if response.dragged() {
                camera.drag(response.drag_delta());
            }
            if response.hovered() {
                let scroll = ui.input(|i| i.smooth_scroll_delta.y);
                camera.scroll(scroll);
            }
            if response.double_clicked() {
                camera.reset();
            }
        }
    }

    /// Whether the face shown still moves: its controls short of the target, or the last step
    /// changed the controls or the skin.
    fn face_moving(&self) -> bool {
        let p = &self.shown;
        let target_gap = p.current.face.max_abs_diff(&p.target);
        let step_gap = p.previous.controls.max_abs_diff(&p.current.controls);
        let skin_gap = p
            .previous
            .nodes
            .iter()
            .zip(&p.current.nodes)
            .map(|(a, b)| a.distance_squared(*b))
            .fold(0.0f32, f32::max);
        target_gap > 1e-4 || step_gap > 1e-5 || skin_gap > 1e-10
    }

    /// A new state changes the face when it moves, and once more when it has stopped.
    fn count_face_version(&mut self, moving: bool) {
        let (seen, version, was_moving) = self.face_state;
        if self.shown.current.step != seen {
            let version = if moving || was_moving {
                version + 1
            } else {
                version
            };
            self.face_state = (self.shown.current.step, version, moving);
        }
    }

    /// Paints the face into `rect` through the renderer's paint callback: the face drawn last
    /// while nothing it was drawn from changed, else a new frame.
    fn paint_face(
        &mut self,
        ui: &egui::Ui,
        rect: egui::Rect,
        head: &HeadModel,
        camera: Camera,
        tier: QualityTier,
    ) {
        let ppp = ui.ctx().pixels_per_point();
        let px = [
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        ];
        let view = View::new(camera).with_mode(view_mode(self.expert.view));
        let key = FaceKey {
            version: self.face_state.1,
            camera,
            mode: view.mode,
            viewport: px,
            tier: self.quality.index(),
            // Steps of the blush too small to see do not draw the face again.
            blush: (self.blush.level.clamp(0.0, 1.0) * BLUSH_STEPS).round() as u32,
        };
        // A probe of the governor draws the face every frame, as a frame costs.
        let same = !self.quality.probing() && self.face.as_ref().is_some_and(|(k, _)| *k == key);
        let frame = if same {
            self.face.as_ref().map(|(_, f)| f.clone())
        } else {
            self.new_frame(head, key)
        };
        if let Some(frame) = frame {
            ui.painter()
                .add(crate::app::ui_painter::UiCallback::new_paint_callback(
                    rect,
                    FaceCallback {
                        frame,
                        view,
                        viewport_px: px,
                        tier,
                    },
                ));
        }
    }

    /// A new frame of the face: the shown states interpolated at the simulation's now, blushed,
    /// kept as the face drawn last under `key`.
    fn new_frame(&mut self, head: &HeadModel, key: FaceKey) -> Option<FrameState> {
        let dt = self.sim_config.dt();
        // The states' times count from the simulation's start.
        let now = self.sim.as_ref().map_or(Duration::ZERO, |s| s.now());
        let (controls, _) = self.shown.interpolate(now, dt, &mut self.nodes);
        match face_adapter::frame(head, &controls, Some(&self.nodes)) {
            Ok(mut frame) => {
                self.paint_blush(&mut frame);
                self.counts.faces += 1;
                self.face = Some((key, frame.clone()));
                Some(frame)
            }
            Err(e) => {
                self.notice(format!("face: {e}"));
                None
            }
        }
    }

    /// What the face area says while there is no face to draw.
    fn no_face_ui(&self, ui: &egui::Ui, rect: egui::Rect) {
        let text = if !self.errors.is_empty() {
            "the face cannot be shown (see the status line)"
        } else if self.loading.is_some() {
            "building the head..."
        } else if self.sim.is_some() {
            "the face is simulated; no renderer in this window"
        } else {
            "no face yet"
        };
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            text,
            egui::FontId::proportional(16.0),
            ui.visuals().weak_text_color(),
        );
    }

    /// Camera buttons over the face: the presets and Reset view.
    fn camera_buttons_ui(&mut self, ui: &mut egui::Ui, rect: egui::Rect, look: Option<&Look>) {
        if self.camera.is_none() {
            return;
        }
        let mut overlay = ui.new_child(
            egui::UiBuilder::new()
                .max_rect(rect.shrink(8.0))
                .layout(egui::Layout::left_to_right(egui::Align::Min)),
        );
        for preset in CameraPreset::ALL {
            if overlay.button(preset.name()).clicked() {
                if let (Some(mesh), Some(look)) = (&self.head_mesh, look) {
                    self.camera = Some(CameraControl::new(mesh, look, preset));
                }
            }
        }
        if overlay
            .button("Reset view")
            .on_hover_text("back to the preset's framing (or double-click the face)")
            .clicked()
        {
            if let Some(c) = &mut self.camera {
                c.reset();
            }
        }
    }
}
