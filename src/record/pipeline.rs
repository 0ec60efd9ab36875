//! The offline recording pipeline: script → speech and face time-line → 40 Hz simulation →
//! frames interpolated at the video's rate → rendered offscreen → the output.
//!
//! Everything is computed from the input alone (seeded behaviour, fixed steps, no clocks), so
//! the same input gives the same frames and the same audio.
//!
//! The time-line: a short lead-in of silence (the face anticipates the first phone and settles),
//! then the parts of the script one after another (each part's speech, then its pause), then a
//! tail in which the face comes to rest. Each text part is animated by its own
//! [`Animator`] whose idle emotion is the emotion in force; at the joins between parts the
//! controls cross-fade over [`JOIN_MS`] so a change of emotion between parts is a smooth
//! transition, not a jump. Breathing ([`crate::emotion::bodily`]) follows the activation and
//! takes its in-breaths in the pauses; the blush follows the emotion with its own rise and fade.

use super::encode::Sink;
use super::progress::Progress;
use super::schedule::{frame_count, frame_time, SIM_STEP_S};
use super::script::Script;
use super::RecordError;
use crate::animation::{AnimationConfig, Animator, Utterance};
use crate::controls::{Control, FaceControls};
use crate::emotion::bodily::{BlushFollower, BodilySigns, BreathPlan};
use crate::emotion::{EmotionModel, EmotionPoint};
use crate::face::{FaceState, HeadModel, Simulator};
use crate::render::{
    face_adapter, is_software_adapter, Camera, CameraPreset, FrameState, Gpu, GpuOptions, Look,
    OffscreenTarget, QualityChoice, RegionTint, Renderer, View,
};
use crate::speech::document::Document;
use crate::speech::frontend::sentence_documents;
use crate::speech::input::InputFormat;
use crate::speech::synth::open::open_voice;
use crate::speech::synth::Pcm;
use crate::speech::voice::VoiceProsody;
use crate::speech::SpeechBudget;
use glam::Vec3;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Cross-fade between the face of one part and the next, ms.
pub const JOIN_MS: f64 = 400.0;

/// How a recording is made.
#[derive(Debug, Clone)]
pub struct RecordSettings {
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Frames per second.
    pub fps: u32,
    /// The camera.
    pub camera: CameraPreset,
    /// A flat background colour (sRGB 0-1), or the look's gradient.
    pub background: Option<[f32; 3]>,
    /// The voice (a script's own voice is used when this is `None`; default `kal`).
    pub voice: Option<String>,
    /// Seed of every random choice (blinks, glances).
    pub seed: u64,
    /// Silence before the first part, ms.
    pub lead_in_ms: f64,
    /// Time after the last part for the face to come to rest, ms.
    pub tail_ms: f64,
    /// Simulated time before the first frame, in which the face settles into its first
    /// expression, seconds.
    pub settle_s: f64,
    /// The quality tier (default `high`: a video is made once and watched many times); the
    /// frames are deterministic for a given tier.
    pub quality: QualityChoice,
}

impl Default for RecordSettings {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            fps: 30,
            camera: CameraPreset::Front,
            background: None,
            voice: None,
            seed: 1,
            lead_in_ms: 300.0,
            tail_ms: 600.0,
            settle_s: 1.0,
            quality: QualityChoice::Tier("high".into()),
        }
    }
}

impl RecordSettings {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Result<(), RecordError> {
        if !(16..=7680).contains(&self.width) || !(16..=4320).contains(&self.height) {
            return Err(RecordError::BadOption(format!(
                "size {}x{} is out of range (16x16 to 7680x4320)",
                self.width, self.height
            )));
        }
        if self.width % 2 == 1 || self.height % 2 == 1 {
            return Err(RecordError::BadOption(format!(
                "size {}x{}: width and height must be even for H.264 video",
                self.width, self.height
            )));
        }
        if !(1..=120).contains(&self.fps) {
            return Err(RecordError::BadOption(format!(
                "--fps {} is out of range (1 to 120)",
                self.fps
            )));
        }
        let look = Look::builtin().map_err(|e| RecordError::Render(e.to_string()))?;
        look.quality
            .resolve(&self.quality, false)
            .map_err(|e| RecordError::BadOption(e.to_string()))?;
        for (name, v, max) in [
            ("lead-in", self.lead_in_ms, 10_000.0),
            ("tail", self.tail_ms, 10_000.0),
            ("settle", self.settle_s * 1000.0, 10_000.0),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(RecordError::BadOption(format!(
                    "{name} time {v} is out of range"
                )));
            }
        }
        Ok(())
    }
}

/// One stretch of the time-line.
struct PartPlan {
    start_ms: f64,
    animator: Animator,
}

/// A recording planned: its audio and the face's controls over time.
pub struct Plan {
    /// The whole audio.
    pub audio: Pcm,
    /// Its length, ms.
    pub duration_ms: f64,
    /// Notes for the user (voice fallback, warnings of the front end).
    pub notes: Vec<String>,
    /// The file whose sound the output carries, untouched, instead of `audio` (a recording
    /// the face speaks; `audio` then holds its mono mix).
    pub soundtrack: Option<std::path::PathBuf>,
    parts: Vec<PartPlan>,
    breaths: BreathPlan,
    signs: BodilySigns,
}

fn format_of(name: Option<&str>) -> Result<InputFormat, RecordError> {
    match name.unwrap_or("text") {
        "text" => Ok(InputFormat::Text),
        "ssml" => Ok(InputFormat::Ssml),
        "emotionml" => Ok(InputFormat::EmotionMl),
        other => Err(RecordError::BadOption(format!(
            "input `{other}` is not one of text, ssml, emotionml"
        ))),
    }
}

fn silence(samples: usize) -> Vec<f32> {
    vec![0.0; samples]
}

impl Plan {
    /// The number of video frames at `fps` that cover the plan's audio (within one frame).
    pub fn frame_count(&self, fps: u32) -> u64 {
        frame_count(self.duration_ms / 1000.0, fps)
    }

    /// Plans a script: the speech synthesized, the face's time-line laid out.
    pub fn new(
        script: &Script,
        settings: &RecordSettings,
        model: &EmotionModel,
    ) -> Result<Plan, RecordError> {
        settings.validate()?;
        let voice_name = settings
            .voice
            .clone()
            .or_else(|| script.voice.clone())
            .unwrap_or_else(|| crate::speech::voice::DEFAULT_VOICE.to_string());
        let opened = open_voice(&voice_name)?;
        let mut notes: Vec<String> = opened.note.iter().cloned().collect();
        notes.extend(opened.warnings.iter().map(|w| format!("voice: {w}")));
        let prosody = VoiceProsody::builtin(opened.name())?;
        let voice = opened.voice;
        let rate = voice.sample_rate();
        let signs = BodilySigns::builtin(&model.lexicon)
            .map_err(|e| RecordError::Internal(e.to_string()))?;

        let ms_to_samples = |ms: f64| (ms * f64::from(rate) / 1000.0).round().max(0.0) as usize;
        let samples_to_ms = |n: usize| n as f64 * 1000.0 / f64::from(rate);
        let mut audio = silence(ms_to_samples(settings.lead_in_ms));
        let mut emotion = match &script.emotion {
            Some(e) => model
                .parse_point(e)
                .map_err(|e| RecordError::BadOption(e.to_string()))?,
            None => EmotionPoint::NEUTRAL,
        };
        let mut parts: Vec<PartPlan> = Vec::new();
        let mut speech: Vec<(f64, f64)> = Vec::new();
        let mut budget = SpeechBudget::default();
        for (i, part) in script.parts.iter().enumerate() {
            if let Some(e) = &part.emotion {
                emotion = model
                    .parse_point(e)
                    .map_err(|err| RecordError::BadOption(format!("part {}: {err}", i + 1)))?;
            }
            let start_ms = samples_to_ms(audio.len());
            let text = part.text.as_deref().map(str::trim).unwrap_or("");
            let docs: Vec<Document> = if text.is_empty() {
                Vec::new()
            } else {
                let format = format_of(part.input.as_deref())?;
                sentence_documents(text, format, &emotion, &prosody)?.collect()
            };
            for d in &docs {
                notes.extend(d.warnings.iter().cloned());
                budget.admit(&d.segments())?;
            }
            if let Some(p) = part.pause_ms {
                budget.admit_pause(p)?;
            }
            let utterance = Utterance::new(&docs, rate);
            // The speech, sentence by sentence, exactly as long as the utterance says.
            let mut spoken: Vec<f32> = Vec::with_capacity(utterance.samples);
            for d in &docs {
                let pcm = voice.synthesize(&d.segments())?;
                spoken.extend_from_slice(&pcm.samples);
            }
            spoken.resize(utterance.samples, 0.0);
            for s in &utterance.sentences {
                for p in &s.phrases {
                    speech.push((start_ms + p.start_ms, start_ms + p.end_ms));
                }
            }
            audio.extend_from_slice(&spoken);
            if let Some(p) = part.pause_ms {
                audio.extend(silence(ms_to_samples(p)));
            }
            let config = AnimationConfig {
                idle: emotion,
                seed: settings.seed.wrapping_add(i as u64 * 7919),
                ..AnimationConfig::default()
            };
            let animator = Animator::new(&utterance, &config, model)
                .map_err(|e| RecordError::Internal(e.to_string()))?;
            parts.push(PartPlan { start_ms, animator });
        }
        if speech.is_empty() {
            notes.push("there is nothing to say: the input has no words".into());
        }
        audio.extend(silence(ms_to_samples(settings.tail_ms)));
        let duration_ms = samples_to_ms(audio.len());
        speech.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut plan = Plan {
            audio: Pcm {
                sample_rate: rate,
                samples: audio,
            },
            duration_ms,
            notes,
            soundtrack: None,
            parts,
            breaths: BreathPlan::default(),
            signs,
        };
        plan.plan_breathing(&speech, settings.settle_s);
        Ok(plan)
    }

    /// Plans a recording of a voice recording that the face speaks: `utterance` is the
    /// recording's alignment on its own time-line (`audio`, its mono mix, lasts exactly as
    /// long), `idle` the emotion shown. No lead-in or tail is added: the video lasts as long
    /// as the recording, whose file (`soundtrack`) is the video's sound.
    pub fn for_recording(
        utterance: &Utterance,
        audio: Pcm,
        soundtrack: &std::path::Path,
        idle: EmotionPoint,
        settings: &RecordSettings,
        model: &EmotionModel,
    ) -> Result<Plan, RecordError> {
        settings.validate()?;
        let signs = BodilySigns::builtin(&model.lexicon)
            .map_err(|e| RecordError::Internal(e.to_string()))?;
        let config = AnimationConfig {
            idle,
            seed: settings.seed,
            ..AnimationConfig::default()
        };
        let animator = Animator::new(utterance, &config, model)
            .map_err(|e| RecordError::Internal(e.to_string()))?;
        let speech: Vec<(f64, f64)> = utterance
            .sentences
            .iter()
            .flat_map(|s| s.phrases.iter().map(|p| (p.start_ms, p.end_ms)))
            .collect();
        let mut plan = Plan {
            duration_ms: audio.duration_ms(),
            audio,
            notes: Vec::new(),
            soundtrack: Some(soundtrack.to_path_buf()),
            parts: vec![PartPlan {
                start_ms: 0.0,
                animator,
            }],
            breaths: BreathPlan::default(),
            signs,
        };
        plan.plan_breathing(&speech, settings.settle_s);
        Ok(plan)
    }

    /// Breaths for the whole time-line, taken in the pauses between the `speech` stretches
    /// (ms), at the rate of the activation shown.
    fn plan_breathing(&mut self, speech: &[(f64, f64)], settle_s: f64) {
        let breaths = {
            let activation = |t_s: f64| self.emotion_at(t_s * 1000.0).activation;
            BreathPlan::new(
                &self.signs.breathing,
                self.duration_ms / 1000.0 + settle_s + 1.0,
                &speech
                    .iter()
                    .map(|(s, e)| (s / 1000.0, e / 1000.0))
                    .collect::<Vec<_>>(),
                &activation,
            )
        };
        self.breaths = breaths;
    }

    /// Which part's animator speaks at `t_ms`, and the one before it.
    fn part_at(&self, t_ms: f64) -> Option<usize> {
        if self.parts.is_empty() {
            return None;
        }
        let i = self.parts.partition_point(|p| p.start_ms <= t_ms);
        Some(i.saturating_sub(1))
    }

    /// The emotion shown at `t_ms`.
    pub fn emotion_at(&self, t_ms: f64) -> EmotionPoint {
        match self.part_at(t_ms) {
            Some(i) => {
                let p = &self.parts[i];
                p.animator.emotion().point_at(t_ms - p.start_ms)
            }
            None => EmotionPoint::NEUTRAL,
        }
    }

    /// The face's controls at `t_ms` (before breathing).
    pub fn controls_at(&self, t_ms: f64) -> FaceControls {
        let Some(i) = self.part_at(t_ms) else {
            return FaceControls::neutral();
        };
        let p = &self.parts[i];
        let here = p.animator.sample(t_ms - p.start_ms);
        // Cross-fade from the previous part's face over the start of this one.
        if i > 0 && t_ms - p.start_ms < JOIN_MS {
            let q = &self.parts[i - 1];
            let before = q.animator.sample(t_ms - q.start_ms);
            let x = ((t_ms - p.start_ms) / JOIN_MS).clamp(0.0, 1.0);
            let w = (x * x * (3.0 - 2.0 * x)) as f32;
            let mut out = FaceControls::neutral();
            for &c in Control::ALL {
                out.set(c, before.get(c) * (1.0 - w) + here.get(c) * w);
            }
            return out;
        }
        here
    }

    /// The controls the simulation gets at `t_ms`: the face's plus breathing. `t_ms` may be
    /// negative (the settling before the first frame); the breath plan starts there.
    pub fn sim_controls_at(&self, t_ms: f64, settle_s: f64) -> FaceControls {
        let mut c = self.controls_at(t_ms.max(0.0));
        let volume = self.breaths.volume(t_ms / 1000.0 + settle_s);
        let a = self.emotion_at(t_ms.max(0.0)).activation;
        self.signs.breathing.apply(volume, a, &mut c);
        c
    }

    /// The bodily-signs rules in use.
    pub fn signs(&self) -> &BodilySigns {
        &self.signs
    }

    /// When the head breathes in (seconds on the recording's time-line, from its first frame).
    pub fn inhales_during(&self, start_s: f64, end_s: f64, settle_s: f64) -> bool {
        self.breaths
            .inhales_during(start_s + settle_s, end_s + settle_s)
    }
}

/// Where the time went.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timing {
    /// Planning: front end, synthesis, animation.
    pub plan: Duration,
    /// Simulation steps.
    pub simulate: Duration,
    /// Rendering and reading back frames.
    pub render: Duration,
    /// Writing frames to the output (on its own thread, overlapping the rest).
    pub encode: Duration,
    /// The whole frame loop, wall clock: simulation, rendering, readback and encoding overlap,
    /// so this is less than their sum.
    pub frames: Duration,
}

/// What a finished recording reports.
#[derive(Debug, Clone)]
pub struct RecordReport {
    /// Frames written.
    pub frames: u64,
    /// Audio length, seconds.
    pub audio_s: f64,
    /// Notes for the user.
    pub notes: Vec<String>,
    /// Where the time went.
    pub timing: Timing,
    /// The graphics adapter.
    pub adapter: String,
}

/// The renderer side of a recording, reusable between recordings. It keeps two offscreen
/// targets so that frame n + 1 renders while frame n is read back.
pub struct FrameRenderer {
    gpu: Gpu,
    renderer: Renderer,
    targets: [OffscreenTarget; 2],
    /// Which target the next frame goes into.
    next: usize,
    /// Whether a submitted frame waits in the other target.
    pending: bool,
    view: View,
    model: Arc<HeadModel>,
}

impl FrameRenderer {
    /// A renderer of `settings.width`×`settings.height` frames of `model` at the settings'
    /// quality tier.
    pub fn new(model: Arc<HeadModel>, settings: &RecordSettings) -> Result<Self, RecordError> {
        let render_err = |e: crate::render::RenderError| RecordError::Render(e.to_string());
        let mut look = Look::builtin().map_err(render_err)?;
        if let Some(bg) = settings.background {
            look.background.top_srgb = bg;
            look.background.bottom_srgb = bg;
            look.background.vignette = 0.0;
        }
        // An unknown tier is named before the GPU is opened.
        look.quality
            .resolve(&settings.quality, false)
            .map_err(|e| RecordError::BadOption(e.to_string()))?;
        let head = face_adapter::head_mesh(&model);
        let gpu = Gpu::new(&GpuOptions::from_env()).map_err(render_err)?;
        let tier = look
            .quality
            .resolve(
                &settings.quality,
                is_software_adapter(&gpu.adapter.get_info()),
            )
            .map_err(render_err)?
            .clone();
        let (mut renderer, _warnings) =
            Renderer::offscreen(&gpu, look, &head).map_err(render_err)?;
        renderer
            .set_quality(&gpu.device, &tier)
            .map_err(render_err)?;
        let target = || {
            OffscreenTarget::new(&gpu.device, settings.width, settings.height).map_err(render_err)
        };
        let targets = [target()?, target()?];
        let camera = Camera::framing(&head, settings.camera, &renderer.look().cameras);
        Ok(Self {
            gpu,
            renderer,
            targets,
            next: 0,
            pending: false,
            view: View::new(camera),
            model,
        })
    }

    /// The adapter, in words.
    pub fn describe(&self) -> String {
        self.gpu.describe()
    }

    /// The quality tier the frames are drawn with.
    pub fn quality(&self) -> &str {
        &self.renderer.quality().name
    }

    /// The draw state of a simulation state with a blush level.
    pub fn frame_state(
        &self,
        state: &FaceState,
        blush: f32,
        signs: &BodilySigns,
    ) -> Result<FrameState, RecordError> {
        let mut f = face_adapter::frame(&self.model, &state.controls, Some(&state.skin))
            .map_err(|e| RecordError::Render(e.to_string()))?;
        let strength = signs.blush.region_strength(blush);
        let c = signs.blush.colour;
        for (tint, s) in f.tint.iter_mut().zip(strength) {
            *tint = RegionTint {
                color: Vec3::new(c[0], c[1], c[2]),
                strength: s,
            };
        }
        Ok(f)
    }

    /// Renders one frame to RGBA8 and waits for it (a frame submitted with
    /// [`FrameRenderer::submit`] and not yet read is read first and dropped).
    pub fn render(&mut self, frame: &FrameState) -> Result<Vec<u8>, RecordError> {
        let mut out = Vec::new();
        self.submit(frame, None)?;
        self.finish(&mut out)?;
        Ok(out)
    }

    /// Submits `frame` for rendering without waiting for it; when an earlier frame was
    /// submitted, reads that one back into `previous` (tightly packed RGBA8) while this one
    /// renders. Returns whether `previous` was filled.
    pub fn submit(
        &mut self,
        frame: &FrameState,
        previous: Option<&mut Vec<u8>>,
    ) -> Result<bool, RecordError> {
        let render_err = |e: crate::render::RenderError| RecordError::Render(e.to_string());
        let k = self.next;
        self.renderer
            .submit_image(&self.gpu, &mut self.targets[k], frame, &self.view)
            .map_err(render_err)?;
        self.next = 1 - k;
        let had = std::mem::replace(&mut self.pending, true);
        if !had {
            return Ok(false);
        }
        match previous {
            Some(out) => {
                self.targets[1 - k]
                    .read_into(&self.gpu.device, out)
                    .map_err(render_err)?;
                Ok(true)
            }
            None => {
                let mut scratch = Vec::new();
                self.targets[1 - k]
                    .read_into(&self.gpu.device, &mut scratch)
                    .map_err(render_err)?;
                Ok(false)
            }
        }
    }

    /// Reads back the last frame submitted into `out`. Returns whether there was one.
    pub fn finish(&mut self, out: &mut Vec<u8>) -> Result<bool, RecordError> {
        if !std::mem::replace(&mut self.pending, false) {
            return Ok(false);
        }
        let last = 1 - self.next;
        self.targets[last]
            .read_into(&self.gpu.device, out)
            .map_err(|e| RecordError::Render(e.to_string()))?;
        Ok(true)
    }
}

/// Renders a planned recording into `sink`. `cancel` is polled between frames: when it
/// returns true the recording stops with [`RecordError::Cancelled`] and the sink, dropped
/// unfinished, removes its partial output.
///
/// The stages overlap: while frame n + 1 is simulated and renders, frame n is read back, and
/// an "encode" thread writes the frames before it to the output, so the slowest stage sets the
/// pace. The frames themselves do not depend on the overlap.
pub fn render_plan(
    plan: &Plan,
    settings: &RecordSettings,
    sim: &mut Simulator,
    frames_out: &mut FrameRenderer,
    sink: Sink,
    progress: &mut Progress,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<(RecordReport, Option<String>), RecordError> {
    let mut timing = Timing::default();
    let frames = plan.frame_count(settings.fps);
    let step_ms = SIM_STEP_S * 1000.0;
    let settle_steps = (settings.settle_s / SIM_STEP_S).round() as u64;

    // Every state carries the time it represents (`FaceState::time_s`, on the recording's
    // time-line): the end of its step. The step that ends at T is driven by the controls of T,
    // as in `animate` and the app, so a state and the controls of its time belong together.
    // Settle into the first expression before the first frame: from rest at -settle_s to the
    // state at 0.
    let t0 = Instant::now();
    let mut state = sim.rest_state();
    state.time_s = -(settle_steps as f64) * SIM_STEP_S;
    for k in 0..settle_steps {
        let t_end = (k as f64 + 1.0 - settle_steps as f64) * step_ms;
        let c = plan.sim_controls_at(t_end, settings.settle_s);
        sim.step(&mut state, &c);
    }
    timing.simulate += t0.elapsed();

    // `cur` is the state at k · 25 ms, `nxt` the one at (k + 1) · 25 ms.
    let rules = &plan.signs().blush;
    let mut blush = BlushFollower {
        level: plan.signs().blush_target(&plan.emotion_at(0.0)),
    };
    let mut k = 0u64;
    let mut cur = state;
    let mut blush_cur = blush.level;
    let t0 = Instant::now();
    let mut nxt = cur.clone();
    sim.step(&mut nxt, &plan.sim_controls_at(step_ms, settings.settle_s));
    let mut blush_nxt = blush.update(
        plan.signs().blush_target(&plan.emotion_at(step_ms)),
        SIM_STEP_S as f32,
        rules,
    );
    timing.simulate += t0.elapsed();

    let loop_start = Instant::now();
    // Frames read back go to the encode thread through a short queue; emptied buffers come
    // back to be filled again.
    let (to_encoder, frames_in) = std::sync::mpsc::sync_channel::<Vec<u8>>(2);
    let (recycle, buffers) = std::sync::mpsc::channel::<Vec<u8>>();
    let result = std::thread::scope(|scope| -> Result<Option<String>, RecordError> {
        let encoder = std::thread::Builder::new()
            .name("encode".into())
            .spawn_scoped(scope, move || -> (Result<Sink, RecordError>, Duration) {
                let mut sink = sink;
                let mut busy = Duration::ZERO;
                for rgba in frames_in {
                    let t0 = Instant::now();
                    // An interrupt reaches ffmpeg too (the terminal signals the whole process
                    // group), so a failed write after a cancel is the cancel, not an encoder
                    // fault.
                    if let Err(e) = sink.push_frame(&rgba) {
                        let e = if cancel() { RecordError::Cancelled } else { e };
                        return (Err(e), busy);
                    }
                    busy += t0.elapsed();
                    let _ = recycle.send(rgba);
                }
                (Ok(sink), busy)
            })
            .map_err(|e| RecordError::Render(format!("cannot start the encode thread: {e}")))?;
        let send = |rgba: Vec<u8>| -> bool { to_encoder.send(rgba).is_ok() };
        let mut produced = || -> Result<(), RecordError> {
            for i in 0..frames {
                if cancel() {
                    return Err(RecordError::Cancelled);
                }
                let ft = frame_time(i, settings.fps);
                let t0 = Instant::now();
                while k < ft.step {
                    k += 1;
                    cur = nxt.clone();
                    blush_cur = blush_nxt;
                    let t = k as f64 * step_ms;
                    sim.step(
                        &mut nxt,
                        &plan.sim_controls_at(t + step_ms, settings.settle_s),
                    );
                    blush_nxt = blush.update(
                        plan.signs().blush_target(&plan.emotion_at(t + step_ms)),
                        SIM_STEP_S as f32,
                        rules,
                    );
                }
                timing.simulate += t0.elapsed();
                debug_assert!((cur.time_s - ft.step as f64 * SIM_STEP_S).abs() < 1e-6);
                let t0 = Instant::now();
                let a = frames_out.frame_state(&cur, blush_cur, plan.signs())?;
                let b = frames_out.frame_state(&nxt, blush_nxt, plan.signs())?;
                let f = FrameState::interpolate(&a, &b, ft.alpha);
                let mut previous = buffers.try_recv().unwrap_or_default();
                let filled = frames_out.submit(&f, Some(&mut previous))?;
                timing.render += t0.elapsed();
                if filled {
                    if !send(previous) {
                        // The encode thread stopped: its error is reported below.
                        return Ok(());
                    }
                    progress.update(i);
                }
            }
            let t0 = Instant::now();
            let mut last = buffers.try_recv().unwrap_or_default();
            if frames_out.finish(&mut last)? {
                timing.render += t0.elapsed();
                if send(last) {
                    progress.update(frames);
                }
            }
            Ok(())
        };
        let produced = produced();
        drop(to_encoder);
        let (sink, busy) = encoder
            .join()
            .map_err(|_| RecordError::Render("the encode thread panicked".into()))?;
        timing.encode += busy;
        // A failure of the producer comes first (it may be the cancel that made the encoder
        // fail); the encoder's own failure next.
        produced?;
        let sink = sink?;
        progress.finish();
        if cancel() {
            return Err(RecordError::Cancelled);
        }
        let t0 = Instant::now();
        let note = sink.finish()?;
        timing.encode += t0.elapsed();
        Ok(note)
    });
    timing.frames = loop_start.elapsed();
    let note = result?;
    Ok((
        RecordReport {
            frames,
            audio_s: plan.duration_ms / 1000.0,
            notes: plan.notes.clone(),
            timing,
            adapter: frames_out.describe(),
        },
        note,
    ))
}
