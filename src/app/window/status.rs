//! The status line on top of the window: the simulation's rate and lateness, the frame time,
//! the Quality choice, the graphics adapter, and the notices and errors (each notice once),
//! among them a lost GPU device.

use super::App;
use crate::render::QualityChoice;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Frame timing for the status line.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct FrameTimer {
    last: Option<Duration>,
    mean_s: f64,
}

impl FrameTimer {
    pub(super) fn tick(&mut self, now: Duration) {
        if let Some(last) = self.last {
            let dt = now.saturating_sub(last).as_secs_f64();
            if dt > 1.0 {
                // The window stood still: start the mean again.
                self.mean_s = 0.0;
                self.last = Some(now);
                return;
            }
            self.mean_s = if self.mean_s == 0.0 {
                dt
            } else {
                0.9 * self.mean_s + 0.1 * dt
            };
        }
        self.last = Some(now);
    }
}

/// Label of the Quality choice in the status line (for screen readers and tests).
pub const QUALITY_LABEL: &str = "Quality";

impl App {
    /// Adds a line the status bar shows (each notice once, however often it is given).
    pub fn notice(&mut self, text: impl Into<String>) {
        let text = text.into();
        if !self.notices.contains(&text) {
            self.notices.push(text);
        }
    }

    /// Names the graphics adapter in the status line.
    pub fn set_adapter(&mut self, adapter: String) {
        self.adapter = adapter;
    }

    /// An error the status line shows (and standard error).
    pub(super) fn error(&mut self, e: String) {
        eprintln!("error: {e}");
        self.errors.push(e);
    }

    /// Where the GPU device's lost callback reports (the reason); the window then stops
    /// drawing the face and says so, while speech and recording go on.
    pub fn gpu_lost_signal(&self) -> Arc<Mutex<Option<String>>> {
        Arc::clone(&self.gpu_lost)
    }

    /// Whether the GPU device was lost: the face is then no longer drawn, and a notice says so.
    pub(super) fn check_gpu(&mut self) {
        let lost = self.gpu_lost.lock().ok().and_then(|mut l| l.take());
        if let Some(reason) = lost {
            self.renderer_ready = false;
            self.notice(format!(
                "the graphics device was lost ({reason}): the face cannot be drawn until the app is restarted; speaking and recording still work"
            ));
        }
    }

    /// The status line. Returns whether something is still loading.
    pub(super) fn status_ui(&mut self, ui: &mut egui::Ui) -> bool {
        let loading = self.loading.is_some();
        if self.screenshot.is_some() {
            // Timings, the adapter and the machine's devices differ from run to run and machine
            // to machine; the screenshot shows a fixed line instead.
            egui::Panel::top("status").show(ui, |ui| {
                ui.label(if loading {
                    "building the head..."
                } else {
                    "screenshot"
                });
            });
            return loading;
        }
        egui::Panel::top("status").show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                let s = self.shown.stats;
                let elapsed = self.shown.current.time.as_secs_f64();
                if self.sim.is_some() && elapsed > 0.0 {
                    ui.label(format!(
                        "sim {:.1} Hz, step {:.2} ms, late {:.2} ms mean / {:.1} max, dropped {}",
                        s.steps as f64 / elapsed,
                        1e3 * s.mean_step_s(),
                        1e3 * s.mean_lateness_s(),
                        1e3 * s.lateness_max_s,
                        s.dropped
                    ));
                } else if loading {
                    ui.label("building the head...");
                }
                if self.frames.mean_s > 0.0 {
                    ui.separator();
                    ui.label(format!(
                        "frame {:.1} ms ({:.0} fps)",
                        1e3 * self.frames.mean_s,
                        1.0 / self.frames.mean_s
                    ));
                }
                ui.separator();
                self.quality_ui(ui);
                if !self.adapter.is_empty() {
                    ui.separator();
                    ui.label(&self.adapter);
                }
                for n in &self.notices {
                    ui.separator();
                    ui.label(n);
                }
                for e in &self.errors {
                    ui.separator();
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
            });
        });
        loading
    }

    /// The Quality choice and the tier in force.
    fn quality_ui(&mut self, ui: &mut egui::Ui) {
        let label = ui.label(QUALITY_LABEL);
        let current = self.quality.choice().clone();
        let mut chosen = current.clone();
        let names: Vec<(String, String)> = self
            .quality
            .look()
            .tiers
            .iter()
            .map(|t| (t.name.clone(), t.summary.clone()))
            .collect();
        egui::ComboBox::from_id_salt("quality")
            .selected_text(current.to_string())
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut chosen, QualityChoice::Auto, "auto")
                    .on_hover_text(
                        "the fastest readable tier on a software renderer, high on a GPU; \
                         stepped down when frames are too slow and up when there is time",
                    );
                for (name, summary) in &names {
                    ui.selectable_value(&mut chosen, QualityChoice::Tier(name.clone()), name)
                        .on_hover_text(summary);
                }
            })
            .response
            .labelled_by(label.id);
        if chosen != current {
            if let Err(e) = self.set_quality(chosen) {
                self.notice(format!("quality: {e}"));
            }
        }
        ui.label(self.quality.status());
    }
}
