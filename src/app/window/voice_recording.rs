//! The speech panel's voice recording row: a path field, "Open recording…" (the system's file
//! dialog, on its own thread so the window never waits) and "Play recording", which plays the
//! file with the face, the text box being its transcript.
//!
//! Where the system has no file dialog (no desktop portal on the session bus and no `zenity`),
//! "Open recording…" says so and points to the path field instead.

use super::App;
use std::path::PathBuf;
use std::sync::mpsc::TryRecvError;

/// The recordings the dialog offers.
const EXTENSIONS: &[&str] = &["wav", "flac", "mp3", "ogg", "oga"];

/// Whether a native file dialog can open here: a desktop portal (reached over the session
/// bus) or `zenity`.
pub fn file_dialog_available() -> bool {
    let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|v| !v.is_empty());
    let zenity = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("zenity").is_file()));
    bus || zenity
}

impl App {
    /// Plays the recording named in the path field with the face, the text box being its
    /// transcript (what "Play recording" does).
    pub fn play_recording(&mut self) {
        let path = PathBuf::from(self.speech_panel.recording_path.trim());
        if path.as_os_str().is_empty() {
            self.speech_panel.message =
                Some("Give the recording's path first (or use Open recording…).".into());
            return;
        }
        if !path.is_file() {
            self.speech_panel.message = Some(format!("There is no file {}.", path.display()));
            return;
        }
        self.start_speech(Some(path));
    }

    /// Opens the file dialog on its own thread (what "Open recording…" does).
    pub fn open_recording_dialog(&mut self) {
        if self.file_dialog.is_some() {
            return;
        }
        if !file_dialog_available() {
            self.speech_panel.message = Some(
                "This system has no file dialog (no desktop portal, no zenity): type the recording's path in the field and press Play recording."
                    .into(),
            );
            return;
        }
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        let spawned = std::thread::Builder::new()
            .name("file-dialog".into())
            .spawn(move || {
                let picked = rfd::FileDialog::new()
                    .set_title("Open a recording of the text")
                    .add_filter("recordings", EXTENSIONS)
                    .pick_file();
                let _ = tx.send(picked);
            });
        match spawned {
            Ok(_) => self.file_dialog = Some(rx),
            Err(e) => self.speech_panel.message = Some(format!("cannot open the file dialog: {e}")),
        }
    }

    /// Takes the dialog's answer when it has come: the file is played at once.
    fn poll_file_dialog(&mut self) {
        let Some(rx) = &self.file_dialog else {
            return;
        };
        match rx.try_recv() {
            Ok(Some(path)) => {
                self.file_dialog = None;
                self.speech_panel.recording_path = path.display().to_string();
                self.play_recording();
            }
            Ok(None) => {
                self.file_dialog = None;
                self.speech_panel.message = Some(
                    "No recording was chosen (if no dialog appeared, type the path in the field)."
                        .into(),
                );
            }
            Err(TryRecvError::Empty) => {}
            Err(TryRecvError::Disconnected) => {
                self.file_dialog = None;
                self.speech_panel.message = Some("The file dialog failed.".into());
            }
        }
    }

    /// The recording row of the speech panel.
    pub(super) fn voice_recording_ui(&mut self, ui: &mut egui::Ui) {
        self.poll_file_dialog();
        let speaking = self.is_speaking();
        ui.horizontal(|ui| {
            let label = ui.label("Recording");
            ui.add(
                egui::TextEdit::singleline(&mut self.speech_panel.recording_path)
                    .desired_width(260.0)
                    .hint_text("a WAV, FLAC, MP3 or Ogg file of the text above"),
            )
            .labelled_by(label.id);
            let waiting = self.file_dialog.is_some();
            if ui
                .add_enabled(!speaking && !waiting, egui::Button::new("Open recording…"))
                .on_hover_text("choose a recording of the text; the face speaks it, lip-synced")
                .clicked()
            {
                self.open_recording_dialog();
            }
            if ui
                .add_enabled(!speaking, egui::Button::new("Play recording"))
                .on_hover_text(
                    "play the recording in the field with the face; the text box is its transcript",
                )
                .clicked()
            {
                self.play_recording();
            }
            if waiting {
                ui.spinner();
            }
        });
    }
}
