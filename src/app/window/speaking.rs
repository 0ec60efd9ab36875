//! The speech panel (the voice, Speak and Stop, what the "tts" worker is doing, the text box,
//! and under it the voice recording and Record rows) and what it starts: a
//! [`SpeechJob`] on the "tts" worker, which reads the emotion in force (its [`Mood`]) before
//! every sentence.

use super::App;
use crate::app::speech::{AudioOpener, Mood, SpeechJob, SpeechRequest, SpeechStatus};
use crate::speech::voice::{VoiceProsody, DEFAULT_VOICE};
use std::path::PathBuf;
use std::sync::Arc;

/// The speech panel's state: what the user typed and chose.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeechPanel {
    /// The text box (plain text, or SSML / EmotionML / MaryXML when it starts with a tag).
    pub text: String,
    /// The voice's name (one of [`VoiceProsody::known`]).
    pub voice: String,
    /// A message about the last request (e.g. that there was nothing to say).
    pub message: Option<String>,
    /// The path of a voice recording of the text, to play with the face.
    pub recording_path: String,
}

impl Default for SpeechPanel {
    fn default() -> Self {
        Self {
            text: "Hello! I can speak, and I can show how I feel.".into(),
            voice: DEFAULT_VOICE.into(),
            message: None,
            recording_path: String::new(),
        }
    }
}

/// Label of the speech text box (for screen readers and tests).
pub const SPEECH_TEXT_LABEL: &str = "Text to speak";

impl App {
    /// Keeps the audio output open for the app's lifetime.
    pub fn set_audio(&mut self, output: crate::audio::Output) {
        self._audio = Some(output);
    }

    /// How utterances are played: the default device (falling back to a silent output paced
    /// by the wall clock), or e.g. [`crate::app::speech::silent_audio`] in tests.
    pub fn set_audio_opener(&mut self, audio: AudioOpener) {
        self.audio = audio;
    }

    /// The utterance under way or last spoken.
    pub fn speech(&self) -> Option<&SpeechJob> {
        self.speech.as_ref()
    }

    /// Speaks the text box with the current emotion and voice (what the Speak button does).
    pub fn speak(&mut self) {
        self.start_speech(None);
    }

    /// Speaks the text box, or plays `recording` with the text box as its transcript.
    pub(super) fn start_speech(&mut self, recording: Option<PathBuf>) {
        self.stop_speaking();
        self.speech_panel.message = None;
        if self.speech_panel.text.trim().is_empty() {
            self.speech_panel.message =
                Some("There is nothing to say: type some text in the box first.".into());
            return;
        }
        self.update_mood();
        let Some(sim) = &self.sim else {
            self.speech_panel.message =
                Some("The face is not ready yet; try again in a moment.".into());
            return;
        };
        self.speech_ids += 1;
        let request = SpeechRequest {
            id: self.speech_ids,
            text: self.speech_panel.text.clone(),
            voice: self.speech_panel.voice.clone(),
            seed: self.speech_ids,
            recording,
        };
        match SpeechJob::start(
            request,
            Arc::clone(&self.mood),
            Arc::clone(&self.model),
            sim.speech_sender(),
            Arc::clone(&self.audio),
        ) {
            Ok(job) => self.speech = Some(job),
            Err(e) => self.speech_panel.message = Some(e),
        }
    }

    /// Stops the utterance under way (what the Stop button does).
    pub fn stop_speaking(&mut self) {
        if let Some(job) = &self.speech {
            job.stop();
            if let Some(sim) = &self.sim {
                sim.stop_speech(job.id());
            }
        }
    }

    /// Whether an utterance is being synthesized or played (the face may still be finishing
    /// its last sentence's tail after this turns false).
    pub fn is_speaking(&self) -> bool {
        self.speech.as_ref().is_some_and(|j| j.is_active())
    }

    /// Shares the emotion in force with the speech worker and the breathing.
    pub(super) fn update_mood(&mut self) {
        let mood = Mood {
            point: self.emotion.point,
            blend: self.blend.controls,
            rule: self.emotion.effective_rule(),
        };
        if let Ok(mut m) = self.mood.lock() {
            *m = mood;
        }
        if let Some(sim) = &self.sim {
            sim.set_activation(mood.point.activation);
        }
    }

    /// The speech panel: voice, Speak, Stop, what is happening, and the text box.
    pub(super) fn speech_ui(&mut self, ui: &mut egui::Ui) {
        let status = self.speech.as_ref().map(|j| (j.status(), j.notes()));
        ui.horizontal(|ui| {
            ui.label("Voice");
            egui::ComboBox::from_id_salt("voice")
                .selected_text(self.speech_panel.voice.clone())
                .show_ui(ui, |ui| {
                    for name in VoiceProsody::known() {
                        ui.selectable_value(&mut self.speech_panel.voice, name.to_string(), name);
                    }
                })
                .response
                .on_hover_text(
                    "kal and ked are diphone voices (Debian's festvox-kallpc16k, festvox-kdlpc16k);                      without them the formant voice speaks",
                );
            let speaking = self.is_speaking();
            if ui
                .add_enabled(!speaking, egui::Button::new("Speak"))
                .on_hover_text("speak the text with the emotion chosen on the disc")
                .clicked()
            {
                self.speak();
            }
            if ui
                .add_enabled(speaking, egui::Button::new("Stop"))
                .clicked()
            {
                self.stop_speaking();
            }
            match &status {
                Some((SpeechStatus::Synthesizing, _)) => {
                    ui.spinner();
                    ui.label("synthesizing…");
                }
                Some((SpeechStatus::Speaking { sentence }, _)) => {
                    ui.label(format!("speaking (sentence {sentence})"));
                }
                Some((SpeechStatus::Stopped, _)) => {
                    ui.label("stopped");
                }
                Some((SpeechStatus::Failed(e), _)) => {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                Some((SpeechStatus::Finished, _)) | None => {}
            }
            if let Some(m) = &self.speech_panel.message {
                ui.colored_label(ui.visuals().warn_fg_color, m);
            }
        });
        if let Some((_, notes)) = &status {
            for n in notes {
                ui.small(n);
            }
        }
        let label = ui.label(SPEECH_TEXT_LABEL);
        ui.add(
            egui::TextEdit::multiline(&mut self.speech_panel.text)
                .desired_rows(3)
                .desired_width(f32::INFINITY)
                .hint_text("Type what the face should say. SSML or EmotionML: start with the tag."),
        )
        .labelled_by(label.id);
        self.voice_recording_ui(ui);
        self.record_ui(ui);
    }
}
