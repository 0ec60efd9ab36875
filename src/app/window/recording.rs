//! Recording from the window: Record starts a [`RecordJob`] (the text box with the emotion
//! and voice chosen, into a new file of the record folder), its progress shows beside the
//! button, and Cancel stops it.

use super::App;
use crate::app::record::{next_output, RecordJob, RecordRequest, RecordStatus};
use std::sync::Arc;

impl App {
    /// The recording under way or last made.
    pub fn recording(&self) -> Option<&RecordJob> {
        self.record.as_ref()
    }

    /// Records the text box's text with the current emotion and voice into a new file in
    /// [`App::record_folder`] (what the Record button does).
    pub fn record(&mut self) {
        self.record_message = None;
        if self.record.as_ref().is_some_and(|r| r.is_active()) {
            return;
        }
        if self.speech_panel.text.trim().is_empty() {
            self.record_message =
                Some("There is nothing to record: type some text in the box first.".into());
            return;
        }
        let Some(head) = self.head.clone() else {
            self.record_message = Some("The face is not ready yet; try again in a moment.".into());
            return;
        };
        let request = RecordRequest {
            text: self.speech_panel.text.clone(),
            emotion: self.emotion.point,
            voice: self.speech_panel.voice.clone(),
            out: next_output(&self.record_folder),
            settings: self.record_settings.clone(),
        };
        match RecordJob::start(request, Arc::clone(&self.model), head) {
            Ok(job) => self.record = Some(job),
            Err(e) => self.record_message = Some(e),
        }
    }

    /// Cancels the recording under way.
    pub fn cancel_recording(&mut self) {
        if let Some(r) = &self.record {
            r.cancel();
        }
    }

    /// The Record button, its progress and its outcome.
    pub(super) fn record_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let active = self.record.as_ref().is_some_and(|r| r.is_active());
            if ui
                .add_enabled(!active && self.head.is_some(), egui::Button::new("Record"))
                .on_hover_text(format!(
                    "record the text with this emotion and voice into a video in {} ({}x{}, {} fps)",
                    self.record_folder.display(),
                    self.record_settings.width,
                    self.record_settings.height,
                    self.record_settings.fps
                ))
                .clicked()
            {
                self.record();
            }
            if let Some(job) = &self.record {
                match job.status() {
                    RecordStatus::Planning => {
                        ui.spinner();
                        ui.label("recording: synthesizing and planning…");
                    }
                    RecordStatus::Rendering => {
                        let (done, total) = job.progress();
                        let share = done as f32 / total.max(1) as f32;
                        ui.add(
                            egui::ProgressBar::new(share)
                                .desired_width(200.0)
                                .text(format!("{done}/{total} frames")),
                        );
                    }
                    RecordStatus::Done { path, note } => {
                        ui.label(format!("saved {}", path.display()));
                        if let Some(n) = note {
                            ui.small(n);
                        }
                    }
                    RecordStatus::Cancelled => {
                        ui.label("recording cancelled; nothing was written");
                    }
                    RecordStatus::Failed(e) => {
                        ui.colored_label(ui.visuals().error_fg_color, format!("recording: {e}"));
                    }
                }
                if active && ui.button("Cancel").clicked() {
                    job.cancel();
                }
            }
            if let Some(m) = &self.record_message {
                ui.colored_label(ui.visuals().warn_fg_color, m);
            }
        });
    }
}
