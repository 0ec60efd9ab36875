//! The app's window: the emotion panel on the left, the expert panel on the right, the face in
//! the middle, a status line on top, and under the face the speech panel (a text box, the
//! voice, Speak and Stop). [`App`] is the eframe application; its [`App::ui`] is the
//! whole window and runs in egui_kittest too (without a GPU the face area says so).
//!
//! This file holds the [`App`]'s state, the window's layout ([`App::ui`]) and when the next
//! frame is due; each part of the window is a file of its own under `window/`:
//! `face_area.rs` (the face and its camera), `speaking.rs` (the speech panel and the "tts"
//! worker's mood), `voice_recording.rs` (playing a recording of the text), `recording.rs`
//! (Record, Cancel, progress), `blush.rs`, `screenshot.rs`, `loading.rs` (the "head-load"
//! thread and attaching the head) and `status.rs` (the status line, notices and errors).

mod blush;
mod face_area;
mod loading;
mod recording;
mod screenshot;
mod speaking;
mod status;
mod voice_recording;

use super::face_view::CameraControl;
use super::nested::NestedUi;
use super::quality::{FaceQuality, Step};
use super::record::{default_output_folder, RecordJob};
use super::settings::Settings;
use super::sim_thread::{Clock, FaceStepper, Published, SimCommand, SimConfig, SimThread};
use super::speech::{default_audio, AudioOpener, Mood, SpeechJob};
use super::AppError;
use crate::controls::FaceControls;
use crate::emotion::bodily::{BlushFollower, BodilySigns};
use crate::emotion::{Blend, EmotionModel, EmotionPoint};
use crate::face::HeadModel;
use crate::record::pipeline::RecordSettings;
use crate::render::{Camera, FrameState, HeadMesh, Look, QualityChoice, RenderError, ViewMode};
use crate::ui::{EmotionPanel, ExpertPanel};
use glam::Vec3;
use screenshot::ScreenshotState;
use status::FrameTimer;
use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub use loading::LoadedHead;
pub use screenshot::ScreenshotJob;
pub use speaking::{SpeechPanel, SPEECH_TEXT_LABEL};
pub use status::QUALITY_LABEL;
pub use voice_recording::file_dialog_available;

/// Builds the thing that moves the skin for a head (or says why it cannot).
pub type StepperFactory =
    Box<dyn Fn(&Arc<HeadModel>) -> Result<Box<dyn FaceStepper>, crate::face::FaceError>>;

/// How long after a simulation state is due the window looks for it (it is published a
/// moment after its step).
const STATE_MARGIN: Duration = Duration::from_micros(1500);

/// How often the window looks again while the head loads or a video records.
const SLOW_POLL: Duration = Duration::from_millis(100);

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
}

/// The app as eframe runs it: its frame in an egui context of its own, painted by the app's
/// own painter from inside eframe's (see [`super::nested`]).
pub struct WindowApp {
    /// The app.
    pub app: App,
    nested: NestedUi,
}

impl WindowApp {
    /// `app` in a window.
    pub fn new(app: App) -> WindowApp {
        WindowApp {
            app,
            nested: NestedUi::new(),
        }
    }
}

impl eframe::App for WindowApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let app = &mut self.app;
        app.poll_loading(frame.wgpu_render_state());
        self.nested.show(ui, |ui| app.ui(ui));
    }
}
