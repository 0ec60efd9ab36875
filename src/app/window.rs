//! The app's window: the emotion panel on the left, the expert panel on the right, the face in
//! the middle, a status line on top, and under the face the speech panel (a text box, the
//! voice, Speak and Stop). [`App`] is the eframe application; its [`App::ui`] is the
//! whole window and runs in egui_kittest too (without a GPU the face area says so).

mod voice_recording;

use super::face_view::{view_mode, CameraControl, FaceCallback, FaceResources};
use super::quality::{FaceQuality, Step};
use super::record::{default_output_folder, next_output, RecordJob, RecordRequest, RecordStatus};
use super::settings::Settings;
use super::sim_thread::{Clock, FaceStepper, Published, SimCommand, SimConfig, SimThread};
use super::speech::{default_audio, AudioOpener, Mood, SpeechJob, SpeechRequest, SpeechStatus};
use super::AppError;
use crate::controls::FaceControls;
use crate::emotion::bodily::{BlushFollower, BodilySigns};
use crate::emotion::{Blend, EmotionModel, EmotionPoint};
use crate::face::HeadModel;
use crate::record::pipeline::RecordSettings;
use crate::render::{
    face_adapter, Camera, CameraPreset, FrameState, HeadMesh, Look, PreparedHead, QualityChoice,
    QualityTier, RegionTint, RenderError, View, ViewMode,
};
use crate::speech::voice::{VoiceProsody, DEFAULT_VOICE};
use crate::ui::{EmotionPanel, ExpertPanel};
use glam::Vec3;
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::Duration;
pub use voice_recording::file_dialog_available;

/// The head, ready for the simulation and the renderer (made on the "head-load" thread).
pub struct LoadedHead {
    /// The anatomical head the simulation moves.
    pub model: Arc<HeadModel>,
    /// Its meshes for the renderer.
    pub mesh: HeadMesh,
    /// Baked light and painted skin, ready to upload.
    pub prepared: PreparedHead,
    /// Landmarks the renderer missed.
    pub warnings: Vec<String>,
}

impl LoadedHead {
    /// Builds the built-in head and prepares it for the renderer with `look` (the slow part:
    /// light is baked by ray casting).
    pub fn builtin(look: &Look) -> Result<LoadedHead, AppError> {
        let model = Arc::new(HeadModel::builtin()?);
        let mesh = face_adapter::head_mesh(&model);
        let prepared = PreparedHead::new(&mesh, look)?;
        Ok(LoadedHead {
            model,
            mesh,
            prepared,
            warnings: Vec::new(),
        })
    }
}

/// Builds the thing that moves the skin for a head (or says why it cannot).
pub type StepperFactory =
    Box<dyn Fn(&Arc<HeadModel>) -> Result<Box<dyn FaceStepper>, crate::face::FaceError>>;

/// A screenshot the app takes of its whole window once the face has settled, then closes.
#[derive(Debug, Clone)]
pub struct ScreenshotJob {
    /// The PNG to write.
    pub path: PathBuf,
    /// What happened: `Ok` once written, `Err` with the reason.
    pub result: Arc<Mutex<Option<Result<(), String>>>>,
}

#[derive(Debug, Default)]
struct ScreenshotState {
    settled_frames: u32,
    requested: bool,
}

/// Frame timing for the status line.
#[derive(Debug, Clone, Copy, Default)]
struct FrameTimer {
    last: Option<Duration>,
    mean_s: f64,
}

impl FrameTimer {
    fn tick(&mut self, now: Duration) {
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

/// How long after a simulation state is due the window looks for it (it is published a
/// moment after its step).
const STATE_MARGIN: Duration = Duration::from_micros(1500);

/// Steps of the blush level (0-1) that draw the face anew: finer than 8-bit colour shows.
const BLUSH_STEPS: f32 = 1024.0;

/// How often the window looks again while the head loads or a video records.
const SLOW_POLL: Duration = Duration::from_millis(100);

/// Label of the Quality choice in the status line (for screen readers and tests).
pub const QUALITY_LABEL: &str = "Quality";

/// What the face was last drawn from: while it stays the same, the window shows the face it
/// drew (a repaint for a panel does not draw the face again).
#[derive(Debug, Clone, Copy, PartialEq)]
struct FaceKey {
    /// Counts the simulation states that changed the face.
    version: u64,
    camera: Camera,
    mode: ViewMode,
    viewport: [u32; 2],
    tier: usize,
    blush: u32,
}

/// The desktop app.
pub struct App {
    model: Arc<EmotionModel>,
    /// The emotion the user chose.
    pub emotion: EmotionPanel,
    /// Overrides and debug views.
    pub expert: ExpertPanel,
    blend: Blend,
    sent: Option<FaceControls>,
    sim_config: SimConfig,
    clock: Arc<dyn Clock>,
    sim: Option<SimThread>,
    make_stepper: StepperFactory,
    head: Option<Arc<HeadModel>>,
    loading: Option<Receiver<Result<LoadedHead, AppError>>>,
    look: Option<Look>,
    head_mesh: Option<HeadMesh>,
    camera: Option<CameraControl>,
    renderer_ready: bool,
    nodes: Vec<Vec3>,
    shown: Published,
    notices: Vec<String>,
    errors: Vec<String>,
    adapter: String,
    frames: FrameTimer,
    screenshot: Option<(ScreenshotJob, ScreenshotState)>,
    settings: Settings,
    _audio: Option<crate::audio::Output>,
    /// Blushing rules (`emotions/bodily.toml`) and the blush level shown.
    bodily: Option<BodilySigns>,
    blush: BlushFollower,
    blush_at: Option<Duration>,
    /// The speech panel.
    pub speech_panel: SpeechPanel,
    speech: Option<SpeechJob>,
    speech_ids: u64,
    mood: Arc<Mutex<Mood>>,
    audio: AudioOpener,
    /// How the Record button records (size, frame rate, camera; the voice is the panel's).
    pub record_settings: RecordSettings,
    /// Where recordings go.
    pub record_folder: PathBuf,
    record: Option<RecordJob>,
    record_message: Option<String>,
    /// Set (with the reason) by the GPU device's lost callback.
    gpu_lost: Arc<Mutex<Option<String>>>,
    /// The "Open recording…" file dialog under way, on its own thread.
    file_dialog: Option<Receiver<Option<PathBuf>>>,
    /// The quality tier, its governor and the pacing of frames.
    quality: FaceQuality,
    /// The face drawn last and what it was drawn from.
    face: Option<(FaceKey, FrameState)>,
    /// Frames run and faces drawn anew, since the start.
    counts: FrameCounts,
    /// Whether the face moved (or something was busy) in the last frame.
    animating: bool,
    /// Keep showing the state shown (see [`App::hold_face`]).
    hold_face: bool,
    /// The newest simulation step seen, the face's version (counts the states that changed
    /// it), and whether the face was moving at the last change.
    face_state: (u64, u64, bool),
}

/// How many frames the window ran and how many of them drew the face anew.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameCounts {
    /// Frames (egui passes) run.
    pub frames: u64,
    /// Frames that drew the face anew (the others showed the face drawn before).
    pub faces: u64,
}

impl App {
    /// An app around an emotion model and a clock. The face arrives later: from
    /// [`App::load_head_in_background`] (with a renderer) or [`App::start_simulation`].
    pub fn new(
        model: EmotionModel,
        settings: Settings,
        clock: Arc<dyn Clock>,
        make_stepper: StepperFactory,
    ) -> App {
        let emotion = EmotionPanel::default();
        let blend = model.blend(&emotion.point, emotion.effective_rule());
        let mood = Mood {
            point: emotion.point,
            blend: blend.controls,
            rule: emotion.effective_rule(),
        };
        let look = Look::builtin().ok();
        let tiers = look.as_ref().map(|l| l.quality.clone()).unwrap_or_default();
        let mut notices = Vec::new();
        let (quality, problem) = FaceQuality::new(tiers, &settings.render, false, clock.now());
        if let Some(p) = problem {
            notices.push(format!("quality: {p}; using auto"));
        }
        App {
            model: Arc::new(model),
            emotion,
            expert: ExpertPanel::default(),
            blend,
            sent: None,
            sim_config: settings.sim_config(),
            clock,
            sim: None,
            make_stepper,
            head: None,
            loading: None,
            look,
            head_mesh: None,
            camera: None,
            renderer_ready: false,
            gpu_lost: Arc::new(Mutex::new(None)),
            nodes: Vec::new(),
            shown: Published::default(),
            notices,
            errors: Vec::new(),
            adapter: String::new(),
            frames: FrameTimer::default(),
            screenshot: None,
            bodily: None,
            blush: BlushFollower::default(),
            blush_at: None,
            settings,
            _audio: None,
            speech_panel: SpeechPanel::default(),
            speech: None,
            speech_ids: 0,
            mood: Arc::new(Mutex::new(mood)),
            audio: default_audio(),
            record_settings: RecordSettings::default(),
            record_folder: default_output_folder(),
            record: None,
            record_message: None,
            quality,
            face: None,
            counts: FrameCounts::default(),
            animating: true,
            hold_face: false,
            face_state: (0, 0, true),
            file_dialog: None,
        }
        .with_bodily_signs()
    }

    fn with_bodily_signs(mut self) -> App {
        match BodilySigns::builtin(&self.model.lexicon) {
            Ok(signs) => self.bodily = Some(signs),
            Err(e) => self.notices.push(format!("no blushing: {e}")),
        }
        self
    }

    /// Fades the blush toward the chosen emotion's. Returns whether it is still changing.
    fn update_blush(&mut self) -> bool {
        let Some(signs) = &self.bodily else {
            return false;
        };
        let now = self.clock.now();
        let dt = self
            .blush_at
            .map(|t| now.saturating_sub(t).as_secs_f32())
            .unwrap_or(0.0)
            .min(0.5);
        self.blush_at = Some(now);
        let target = signs.blush_target(&self.emotion.point);
        let level = self.blush.update(target, dt, &signs.blush);
        (target - level).abs() > 0.005
    }

    /// Paints the blush level shown into `frame`'s skin tints.
    fn paint_blush(&self, frame: &mut FrameState) {
        let Some(signs) = &self.bodily else {
            return;
        };
        let c = signs.blush.colour;
        let strengths = signs.blush.region_strength(self.blush.level);
        for (tint, strength) in frame.tint.iter_mut().zip(strengths) {
            *tint = RegionTint {
                color: Vec3::new(c[0], c[1], c[2]),
                strength,
            };
        }
    }

    /// The blush level shown (0-1).
    pub fn blush_level(&self) -> f32 {
        self.blush.level
    }

    /// The emotion data.
    pub fn model(&self) -> &EmotionModel {
        &self.model
    }

    /// The blend of the chosen point, as last computed.
    pub fn blend(&self) -> &Blend {
        &self.blend
    }

    /// Starts at `point`: the face takes its expression at once, without a transition.
    pub fn start_at(&mut self, point: EmotionPoint) {
        self.emotion.point = point.clamped();
        self.refresh_target(true);
    }

    /// Starts the simulation thread for `head` (the face is drawn once a renderer has it).
    pub fn start_simulation(&mut self, head: Arc<HeadModel>) -> Result<(), AppError> {
        let stepper = match (self.make_stepper)(&head) {
            Ok(s) => s,
            Err(e) => {
                self.notice(format!("no simulation ({e}): the skin stays at rest"));
                super::rest_stepper(&head)
            }
        };
        let mut sim = SimThread::spawn(stepper, Arc::clone(&self.clock), self.sim_config)?;
        // The face breathes by the rules of `emotions/bodily.toml`, as in recordings.
        if let Some(signs) = &self.bodily {
            sim.send(SimCommand::Breathing(Some(Arc::new(
                signs.breathing.clone(),
            ))));
        }
        sim.set_activation(self.emotion.point.activation);
        self.sim = Some(sim);
        self.head = Some(head);
        self.sent = None;
        self.refresh_target(true);
        Ok(())
    }

    /// The simulation thread, once started.
    pub fn sim(&mut self) -> Option<&mut SimThread> {
        self.sim.as_mut()
    }

    /// The look (lights, cameras, quality tiers) the face is framed and drawn with.
    pub fn set_look(&mut self, look: Look) {
        self.quality
            .set_look(look.quality.clone(), self.clock.now());
        self.look = Some(look);
    }

    /// Says whether the window's adapter is a software renderer; on auto quality the tier
    /// starts from that adapter's (the software tier, or `high` on a GPU).
    pub fn set_software_renderer(&mut self, software: bool) {
        self.quality.set_software(software, self.clock.now());
    }

    /// Chooses the quality: auto (the governor moves the tier with the frame time) or a tier,
    /// kept as chosen (what the status line's Quality choice does).
    pub fn set_quality(&mut self, choice: QualityChoice) -> Result<(), RenderError> {
        self.quality.choose(choice, self.clock.now())
    }

    /// The quality: the choice and the tier in force.
    pub fn quality(&self) -> &FaceQuality {
        &self.quality
    }

    /// Frames run and faces drawn since the start.
    pub fn frame_counts(&self) -> FrameCounts {
        self.counts
    }

    /// The settings the app runs with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// While held, the window keeps showing the simulation state it shows now (benchmarks
    /// measure what a repaint for the panels alone costs).
    pub fn hold_face(&mut self, hold: bool) {
        self.hold_face = hold;
    }

    /// Builds the head on a "head-load" thread, so the window opens at once.
    pub fn load_head_in_background(&mut self, look: Look) -> Result<(), AppError> {
        self.look = Some(look.clone());
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        std::thread::Builder::new()
            .name("head-load".into())
            .spawn(move || {
                let _ = tx.send(LoadedHead::builtin(&look));
            })
            .map_err(|source| AppError::ThreadStart {
                name: "head-load",
                source,
            })?;
        self.loading = Some(rx);
        Ok(())
    }

    /// Adds a line the status bar shows (each notice once, however often it is given).
    pub fn notice(&mut self, text: impl Into<String>) {
        let text = text.into();
        if !self.notices.contains(&text) {
            self.notices.push(text);
        }
    }

    /// Keeps the audio output open for the app's lifetime.
    pub fn set_audio(&mut self, output: crate::audio::Output) {
        self._audio = Some(output);
    }

    /// How utterances are played: the default device (falling back to a silent output paced
    /// by the wall clock), or e.g. [`super::speech::silent_audio`] in tests.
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
    fn record_ui(&mut self, ui: &mut egui::Ui) {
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

    /// Whether an utterance is being synthesized or played (the face may still be finishing
    /// its last sentence's tail after this turns false).
    pub fn is_speaking(&self) -> bool {
        self.speech.as_ref().is_some_and(|j| j.is_active())
    }

    /// Shares the emotion in force with the speech worker and the breathing.
    fn update_mood(&mut self) {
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
    fn speech_ui(&mut self, ui: &mut egui::Ui) {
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

    /// Names the graphics adapter in the status line.
    pub fn set_adapter(&mut self, adapter: String) {
        self.adapter = adapter;
    }

    /// Takes a screenshot once the face has settled, then closes the window.
    pub fn set_screenshot(&mut self, job: ScreenshotJob) {
        self.screenshot = Some((job, ScreenshotState::default()));
    }

    /// Blends the chosen point, applies the overrides and sends the result to the simulation
    /// when it changed (`jump`: without easing).
    fn refresh_target(&mut self, jump: bool) {
        self.blend = self
            .model
            .blend(&self.emotion.point, self.emotion.effective_rule());
        let target = self.expert.apply(&self.blend.controls);
        if let Some(sim) = &mut self.sim {
            if jump {
                sim.send(SimCommand::Jump(target));
                self.sent = Some(target);
            } else if self.sent != Some(target) {
                sim.send(SimCommand::Target(target));
                self.sent = Some(target);
            } else {
                sim.flush();
            }
        }
    }

    /// The controls the face is moving toward.
    pub fn target(&self) -> FaceControls {
        self.expert.apply(&self.blend.controls)
    }

    fn poll_loading(&mut self, render_state: Option<&egui_wgpu::RenderState>) {
        let Some(rx) = &self.loading else {
            return;
        };
        let loaded = match rx.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => Err(AppError::ThreadStopped("head-load")),
        };
        self.loading = None;
        match loaded {
            Ok(l) => match render_state {
                Some(rs) => {
                    let mut renderer = rs.renderer.write();
                    self.attach_head(
                        l,
                        Some((&rs.device, &rs.queue, &mut renderer.callback_resources)),
                    );
                }
                None => self.attach_head(l, None),
            },
            Err(e) => self.error(format!("cannot build the head: {e}")),
        }
    }

    /// Gives the app its head: uploads it to the renderer in `gpu`'s callback resources (when
    /// given), frames the camera and starts the simulation thread.
    pub fn attach_head(
        &mut self,
        loaded: LoadedHead,
        gpu: Option<(
            &wgpu::Device,
            &wgpu::Queue,
            &mut egui_wgpu::CallbackResources,
        )>,
    ) {
        for w in &loaded.warnings {
            self.notice(format!("head: {w}"));
        }
        if let Some((device, queue, resources)) = gpu {
            if let Some(face) = resources.get_mut::<FaceResources>() {
                match face
                    .renderer
                    .set_prepared_head(device, queue, loaded.prepared)
                {
                    Ok(warnings) => {
                        for w in warnings {
                            self.notice(format!("render: {w}"));
                        }
                        self.renderer_ready = true;
                    }
                    Err(e) => self.error(format!("cannot upload the head: {e}")),
                }
            }
        }
        self.camera = self
            .look
            .as_ref()
            .map(|look| CameraControl::new(&loaded.mesh, look, CameraPreset::Front));
        self.head_mesh = Some(loaded.mesh);
        if let Err(e) = self.start_simulation(loaded.model) {
            self.error(e.to_string());
        }
    }

    fn error(&mut self, e: String) {
        eprintln!("error: {e}");
        self.errors.push(e);
    }

    /// Where the GPU device's lost callback reports (the reason); the window then stops
    /// drawing the face and says so, while speech and recording go on.
    pub fn gpu_lost_signal(&self) -> Arc<Mutex<Option<String>>> {
        Arc::clone(&self.gpu_lost)
    }

    fn check_gpu(&mut self) {
        let lost = self.gpu_lost.lock().ok().and_then(|mut l| l.take());
        if let Some(reason) = lost {
            self.renderer_ready = false;
            self.notice(format!(
                "the graphics device was lost ({reason}): the face cannot be drawn until the app is restarted; speaking and recording still work"
            ));
        }
    }

    /// The whole window.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let now = self.clock.now();
        self.frames.tick(now);
        self.counts.frames += 1;
        if let Some(step) = self.quality.frame_started(now, self.animating) {
            let what = match step {
                Step::Down => "frames were too slow",
                Step::Up => "there is time to spare",
            };
            if let Some(t) = self.quality.tier() {
                eprintln!("note: quality {} ({what})", t.name);
            }
        }
        self.check_gpu();
        if let Some(sim) = self.sim.as_mut().filter(|_| !self.hold_face) {
            self.shown.clone_from(sim.latest());
        }
        let busy = self.status_ui(ui);

        egui::Panel::left("emotion")
            .resizable(false)
            .exact_size(self.settings.window.emotion_panel_width)
            .show(ui, |ui| {
                ui.heading("Emotion");
                let blend = self.blend.clone();
                if self.emotion.ui(ui, &self.model, &blend) {
                    self.refresh_target(false);
                }
            });
        egui::Panel::right("expert")
            .resizable(false)
            .exact_size(self.settings.window.expert_panel_width)
            .show(ui, |ui| {
                ui.heading("Expert");
                let blended = self.blend.controls;
                if self.expert.ui(ui, &blended) {
                    self.refresh_target(false);
                }
            });
        self.refresh_target(false);
        self.update_mood();
        egui::Panel::bottom("speech").show(ui, |ui| self.speech_ui(ui));
        let moving = egui::CentralPanel::no_frame()
            .show(ui, |ui| self.face_ui(ui))
            .inner;
        self.screenshot_step(ui.ctx(), moving);
        self.schedule_repaint(ui.ctx(), moving, busy);
    }

    /// Asks for the next frame: when the next simulation state is due while the face moves
    /// (the face cannot change before; the window never draws faster than the simulation
    /// publishes, and the display's own rate caps it too), at once for a probe of the
    /// governor, now and then while something loads or records, and not at all while nothing
    /// moves (input wakes the window).
    fn schedule_repaint(&mut self, ctx: &egui::Context, moving: bool, busy: bool) {
        let recording = self.record.as_ref().is_some_and(|r| r.is_active());
        // The simulation has not yet taken the last target sent: the face is about to move.
        let pending = self.sent.is_some_and(|t| t != self.shown.target);
        let animate = moving || pending || self.is_speaking();
        self.animating = animate;
        let now = self.clock.now();
        let next_state = match &self.sim {
            Some(sim) if animate => {
                let due = sim.step_due(self.shown.current.step + 1) + STATE_MARGIN;
                // A state overdue by more than a step: look again soon.
                Some(due.max(now + STATE_MARGIN))
            }
            _ if busy || recording => Some(now + SLOW_POLL),
            _ => None,
        };
        let probing = animate && self.quality.probing();
        match self.quality.pacer.next(now, probing, next_state) {
            Some(d) if d.is_zero() => ctx.request_repaint(),
            Some(d) => ctx.request_repaint_after(d),
            None => {}
        }
    }

    /// The status line. Returns whether something is still loading.
    fn status_ui(&mut self, ui: &mut egui::Ui) -> bool {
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

    /// The face and its camera. Returns whether the face is still moving.
    fn face_ui(&mut self, ui: &mut egui::Ui) -> bool {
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
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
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

    fn screenshot_step(&mut self, ctx: &egui::Context, moving: bool) {
        let ready = self.renderer_ready && self.sim.is_some();
        // The face has had time to settle after its start (the simulation from rest takes
        // about a second); past 6 s it is taken even if the skin still trembles.
        let sim_time = self.shown.current.time;
        let old_enough = sim_time >= Duration::from_secs(3);
        let overdue = sim_time >= Duration::from_secs(6);
        let Some((job, state)) = &mut self.screenshot else {
            return;
        };
        if let Ok(r) = job.result.lock() {
            if r.is_some() {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                return;
            }
        }
        if !ready || state.requested {
            return;
        }
        if !old_enough {
            ctx.request_repaint();
            return;
        }
        // A few frames with the face at rest, so what is shown is the settled face.
        if moving {
            state.settled_frames = 0;
        } else {
            state.settled_frames += 1;
        }
        if state.settled_frames < 3 && !overdue {
            ctx.request_repaint();
            return;
        }
        state.requested = true;
        let path = job.path.clone();
        let result = Arc::clone(&job.result);
        let ctx2 = ctx.clone();
        ctx.request_screenshot(move |image| {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let outcome = match image::RgbaImage::from_raw(w as u32, h as u32, bytes) {
                Some(img) => img
                    .save(&path)
                    .map_err(|e| format!("cannot write {}: {e}", path.display())),
                None => Err("the screenshot has the wrong size".to_string()),
            };
            if let Ok(mut r) = result.lock() {
                *r = Some(outcome);
            }
            ctx2.request_repaint();
        });
    }
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.poll_loading(frame.wgpu_render_state());
        App::ui(self, ui);
    }
}
