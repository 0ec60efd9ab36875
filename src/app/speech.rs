//! Speaking in the app: the "tts" worker that turns the text box into speech and a face
//! time-line, sentence by sentence, without ever blocking the UI.
//!
//! [`SpeechJob::start`] spawns the worker. It reads the input's form from its first tag
//! ([`InputFormat::detect`]: SSML, EmotionML, MaryXML or plain text), opens the voice
//! ([`open_voice`], which falls back to the formant voice when a diphone database is not
//! installed) and the audio output, then for each sentence:
//!
//! 1. takes the emotion in force *now* ([`Mood`], shared with the UI): if it changed since the
//!    last sentence, the input is read again with it and the sentences already spoken skipped,
//!    so the voice changes from the next sentence on;
//! 2. synthesizes the sentence and plans its animation ([`Animator`] over an [`Utterance`] of
//!    that one sentence, idle emotion the emotion in force, the user's blending rule);
//! 3. hands the animation to the simulation thread ([`SimCommand::SpeechPart`]) and the samples
//!    to the audio queue; the first sentence is preceded by the animation's lead-in as silence
//!    ([`SimCommand::Speak`] carries the audio clock, that lead and the output's latency, so
//!    the face shows what the listener hears, not what the device has taken), so the mouth anticipates
//!    the first phone exactly as in `animate` and `record`, and the last is followed by the
//!    animation's settling tail as silence, so the clock (which counts only samples played)
//!    runs on until the face has come to rest.
//!
//! With a voice recording ([`SpeechRequest::recording`]) the worker instead reads the file,
//! aligns it with the text box as its transcript (`crate::align`), reads the speaker's
//! accents from it, and plays it as one part, the face's time-line on the recording's own.
//!
//! The next sentence is synthesized only when less than [`AHEAD_S`] of audio is left in the
//! queue, so a new emotion reaches the voice at the next sentence, not several later.
//! [`SpeechJob::stop`] cancels: the worker stops feeding the queue and closes the output, and
//! the simulation thread drops the utterance at its next step.

use super::sim_thread::{SimCommand, SpeechPart, SpeechStart};
use crate::align::prosody::{self, F0Track};
use crate::align::Aligner;
use crate::animation::{AnimationConfig, Animator, Utterance};
use crate::audio::decode::read_audio;
use crate::audio::ring::StreamWriter;
use crate::audio::{AudioError, Output, Pace};
use crate::controls::FaceControls;
use crate::emotion::{BlendRule, EmotionModel, EmotionPoint};
use crate::speech::document::Document;
use crate::speech::frontend::{sentence_documents, SentenceDocuments};
use crate::speech::input::InputFormat;
use crate::speech::synth::open::open_voice;
use crate::speech::synth::Synthesizer;
use crate::speech::voice::VoiceProsody;
use crate::speech::SpeechBudget;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::SyncSender;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The next sentence is synthesized when less than this much audio is queued, seconds.
pub const AHEAD_S: f64 = 0.4;

/// Seconds of audio the queue to the device holds.
const QUEUE_S: usize = 4;

/// The note when the sound device goes away mid-utterance.
pub const DEVICE_LOST_NOTE: &str = "the sound device went away: the face goes on speaking silently";

/// Opens the audio output for one utterance: (sample rate, queue capacity in samples) → the
/// output and the writer that feeds it.
pub type AudioOpener =
    Arc<dyn Fn(u32, usize) -> Result<(Output, StreamWriter), AudioError> + Send + Sync>;

/// The default device; without one, a silent output that consumes the samples in real time,
/// so the face is clocked by the wall clock (and waits, as with a device, if synthesis falls
/// behind).
pub fn default_audio() -> AudioOpener {
    Arc::new(|rate, capacity| {
        Output::open_default(rate, capacity)
            .or_else(|_| Output::mock(rate, Pace::RealTime, capacity))
    })
}

/// A silent output at real-time pace (tests, and machines without sound).
pub fn silent_audio() -> AudioOpener {
    Arc::new(|rate, capacity| Output::mock(rate, Pace::RealTime, capacity))
}

/// The emotion in force, as the UI last set it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mood {
    /// The point on the disc.
    pub point: EmotionPoint,
    /// Its blended expression (no expert overrides).
    pub blend: FaceControls,
    /// The rule that blended it.
    pub rule: BlendRule,
}

/// Where an utterance is.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeechStatus {
    /// Opening the voice, synthesizing the first sentence.
    Synthesizing,
    /// Playing: the last sentence handed to the audio is `sentence`.
    Speaking {
        /// The sentence being synthesized or played last, from 1.
        sentence: usize,
    },
    /// Everything was played.
    Finished,
    /// Stopped by the user.
    Stopped,
    /// It failed; the reason, for the user.
    Failed(String),
}

/// What the worker tells the UI.
#[derive(Debug, Clone)]
struct Shared {
    status: SpeechStatus,
    notes: Vec<String>,
    /// The emotion each sentence handed to the audio was synthesized with.
    planned: Vec<EmotionPoint>,
}

/// What an utterance needs.
pub struct SpeechRequest {
    /// Which utterance (increasing over the app's life).
    pub id: u64,
    /// The text box's text.
    pub text: String,
    /// The voice's name.
    pub voice: String,
    /// The seed of blinks and glances.
    pub seed: u64,
    /// A voice recording of the text to play instead of our voice (the text is its
    /// transcript): the face speaks it, lip-synced from the alignment.
    pub recording: Option<std::path::PathBuf>,
}

/// A running (or finished) utterance, held by the UI.
pub struct SpeechJob {
    id: u64,
    cancel: Arc<AtomicBool>,
    shared: Arc<Mutex<Shared>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for SpeechJob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpeechJob")
            .field("id", &self.id)
            .field("status", &self.status())
            .finish()
    }
}

impl SpeechJob {
    /// Starts the "tts" worker for `request`. The simulation thread gets the utterance over
    /// `sim`; `mood` is read before each sentence.
    pub fn start(
        request: SpeechRequest,
        mood: Arc<Mutex<Mood>>,
        model: Arc<EmotionModel>,
        sim: SyncSender<SimCommand>,
        audio: AudioOpener,
    ) -> Result<SpeechJob, String> {
        let cancel = Arc::new(AtomicBool::new(false));
        let shared = Arc::new(Mutex::new(Shared {
            status: SpeechStatus::Synthesizing,
            notes: Vec::new(),
            planned: Vec::new(),
        }));
        let id = request.id;
        let worker = Worker {
            request,
            mood,
            model,
            sim,
            audio,
            cancel: Arc::clone(&cancel),
            shared: Arc::clone(&shared),
        };
        let thread = std::thread::Builder::new()
            .name("tts".into())
            .spawn(move || worker.run())
            .map_err(|e| format!("cannot start the speech thread: {e}"))?;
        Ok(SpeechJob {
            id,
            cancel,
            shared,
            thread: Some(thread),
        })
    }

    /// The utterance's id.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Where it is.
    pub fn status(&self) -> SpeechStatus {
        self.shared
            .lock()
            .map(|s| s.status.clone())
            .unwrap_or_else(|_| SpeechStatus::Failed("the speech thread failed".into()))
    }

    /// Notes for the user (voice fallback, front-end warnings).
    pub fn notes(&self) -> Vec<String> {
        self.shared
            .lock()
            .map(|s| s.notes.clone())
            .unwrap_or_default()
    }

    /// The emotion each sentence so far was synthesized (and its face planned) with, in order.
    pub fn sentence_emotions(&self) -> Vec<EmotionPoint> {
        self.shared
            .lock()
            .map(|s| s.planned.clone())
            .unwrap_or_default()
    }

    /// Whether it is still synthesizing or playing.
    pub fn is_active(&self) -> bool {
        matches!(
            self.status(),
            SpeechStatus::Synthesizing | SpeechStatus::Speaking { .. }
        )
    }

    /// Asks the worker to stop (it does within a few milliseconds; never waits here).
    pub fn stop(&self) {
        self.cancel.store(true, Ordering::Release);
    }
}

impl Drop for SpeechJob {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Release);
        // The worker notices the cancel within a few milliseconds; it is not joined here, so
        // the UI never waits for it.
        drop(self.thread.take());
    }
}

struct Worker {
    request: SpeechRequest,
    mood: Arc<Mutex<Mood>>,
    model: Arc<EmotionModel>,
    sim: SyncSender<SimCommand>,
    audio: AudioOpener,
    cancel: Arc<AtomicBool>,
    shared: Arc<Mutex<Shared>>,
}

impl Worker {
    fn set(&self, status: SpeechStatus) {
        if let Ok(mut s) = self.shared.lock() {
            // A stop is final.
            if s.status != SpeechStatus::Stopped {
                s.status = status;
            }
        }
    }

    fn note(&self, note: String) {
        let note = crate::limits::tidy_message(&note);
        if let Ok(mut s) = self.shared.lock() {
            if !s.notes.contains(&note) {
                s.notes.push(note);
            }
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Acquire)
    }

    fn mood(&self) -> Mood {
        self.mood.lock().map(|m| *m).unwrap_or(Mood {
            point: EmotionPoint::NEUTRAL,
            blend: FaceControls::neutral(),
            rule: BlendRule::Continuous,
        })
    }

    fn run(self) {
        let outcome = self.speak();
        let status = match outcome {
            Ok(()) if self.cancelled() => SpeechStatus::Stopped,
            Ok(()) => SpeechStatus::Finished,
            Err(_) if self.cancelled() => SpeechStatus::Stopped,
            Err(e) => SpeechStatus::Failed(e),
        };
        if status == SpeechStatus::Stopped {
            if let Ok(mut s) = self.shared.lock() {
                s.status = SpeechStatus::Stopped;
            }
        } else {
            self.set(status);
        }
    }

    fn speak(&self) -> Result<(), String> {
        let text = self.request.text.as_str();
        if text.trim().is_empty() {
            return Err("there is nothing to say: type some text first".into());
        }
        crate::limits::check_text_size(text, "the text").map_err(|e| e.to_string())?;
        if let Some(path) = &self.request.recording {
            return self.speak_recording(path, text);
        }
        let format = InputFormat::detect(text);
        let (voice, prosody) = self.open_voice()?;
        let rate = voice.sample_rate();
        let mood = self.mood();
        let docs =
            sentence_documents(text, format, &mood.point, &prosody).map_err(|e| e.to_string())?;
        let mut sentences = Sentences {
            text,
            format,
            prosody,
            mood,
            docs,
            consumed: 0,
        };
        let mut played = Played {
            rate,
            ms_per_sample: 1000.0 / f64::from(rate),
            output: None,
            spoken: 0,
            start_samples: 0,
            tail_ms: 0.0,
        };
        let mut budget = SpeechBudget::default();
        loop {
            if self.cancelled() {
                return Ok(());
            }
            self.wait_for_queue(&played);
            let Some(doc) = sentences.next(self.mood())? else {
                break;
            };
            self.speak_sentence(
                &doc,
                sentences.mood,
                voice.as_ref(),
                &mut budget,
                &mut played,
            )?;
        }
        self.play_out(played)
    }

    /// Opens the voice asked for (noting a fallback and the voice's warnings) and its pitch
    /// lines for the front end.
    fn open_voice(&self) -> Result<(Box<dyn Synthesizer>, VoiceProsody), String> {
        let opened = open_voice(&self.request.voice).map_err(|e| e.to_string())?;
        if let Some(n) = &opened.note {
            self.note(n.clone());
        }
        for w in &opened.warnings {
            self.note(format!("voice {}: {w}", opened.name()));
        }
        let prosody = VoiceProsody::builtin(opened.name()).map_err(|e| e.to_string())?;
        Ok((opened.voice, prosody))
    }

    /// Before the next sentence: wait until the queue runs low, so it takes the emotion in
    /// force when it is about to be heard.
    fn wait_for_queue(&self, played: &Played) {
        if let Some((o, _)) = &played.output {
            self.check_device(o);
        }
        if let Some((_, w)) = &played.output {
            let low = (AHEAD_S * f64::from(played.rate)) as usize;
            while w.pending() > low && !self.cancelled() {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
    }

    /// One sentence: synthesized, its animation planned with the emotion in force `mood`, the
    /// output opened for the first (the animation's lead-in first, as silence), the animation
    /// handed to the simulation thread and the samples to the audio queue. A sentence with
    /// no segments is skipped.
    fn speak_sentence(
        &self,
        doc: &Document,
        mood: Mood,
        voice: &dyn Synthesizer,
        budget: &mut SpeechBudget,
        played: &mut Played,
    ) -> Result<(), String> {
        for w in &doc.warnings {
            self.note(w.clone());
        }
        let segments = doc.segments();
        budget.admit(&segments).map_err(|e| e.to_string())?;
        let pcm = voice.synthesize(&segments).map_err(|e| e.to_string())?;
        let utterance = Utterance::new(std::slice::from_ref(doc), played.rate);
        if utterance.segments.is_empty() {
            return Ok(());
        }
        let mut samples = pcm.samples;
        samples.resize(utterance.samples, 0.0);
        // Before and after speech the face shows the emotion chosen on the disc (a MaryXML
        // document's own emotions show while it is spoken).
        let config = AnimationConfig {
            idle: mood.point,
            seed: self.request.seed.wrapping_add(played.spoken as u64 * 7919),
            rule: mood.rule,
            ..AnimationConfig::default()
        };
        let animator =
            Arc::new(Animator::new(&utterance, &config, &self.model).map_err(|e| e.to_string())?);
        if played.output.is_none() {
            played.output = Some(self.open_output(&animator, played)?);
        }
        played.tail_ms = (animator.duration_ms() - animator.audio_ms()).max(0.0);
        let part = SpeechPart {
            start_ms: played.start_samples as f64 * played.ms_per_sample,
            animator,
            base: mood.blend,
            base_activation: mood.point.activation,
        };
        self.send(SimCommand::SpeechPart(self.request.id, Box::new(part)))?;
        played.spoken += 1;
        played.start_samples += samples.len();
        if let Ok(mut s) = self.shared.lock() {
            s.planned.push(mood.point);
        }
        self.set(SpeechStatus::Speaking {
            sentence: played.spoken,
        });
        if let Some((_, w)) = &mut played.output {
            w.push_all(&samples, &self.cancel);
        }
        Ok(())
    }

    /// Opens the audio output for the utterance, tells the simulation thread that speech
    /// starts (its clock, the first animation's lead-in, the output's latency) and queues the
    /// lead-in's silence.
    fn open_output(
        &self,
        animator: &Animator,
        played: &Played,
    ) -> Result<(Output, StreamWriter), String> {
        let rate = played.rate;
        let (o, mut w) = (self.audio)(rate, rate as usize * QUEUE_S)
            .map_err(|e| format!("cannot play the speech: {e}"))?;
        let lead_ms = -animator.start_ms().min(0.0);
        let timing = o.timing();
        let start = SpeechStart {
            id: self.request.id,
            clock: Arc::new(o.clock()),
            lead_ms,
            latency_ms: timing.latency.as_secs_f64() * 1000.0,
            block_ms: timing.block.as_secs_f64() * 1000.0,
        };
        self.send(SimCommand::Speak(start))?;
        let lead = vec![0.0f32; (lead_ms / played.ms_per_sample).round() as usize];
        w.push_all(&lead, &self.cancel);
        Ok((o, w))
    }

    /// The utterance's end: the simulation told, the face's settling tail queued as silence,
    /// and the stream played out (or stopped).
    fn play_out(&self, played: Played) -> Result<(), String> {
        let Some((o, mut w)) = played.output else {
            return Err("there is nothing to say: the text has no words".into());
        };
        self.send(SimCommand::SpeechEnd(self.request.id))?;
        // The face's settling tail plays over silence, so the clock runs on through it.
        let tail = vec![0.0f32; (played.tail_ms / played.ms_per_sample).round() as usize];
        w.push_all(&tail, &self.cancel);
        // Dropping the writer ends the stream; wait for it to play out (or a stop).
        drop(w);
        while !o.is_done() && !self.cancelled() {
            self.check_device(&o);
            std::thread::sleep(Duration::from_millis(10));
        }
        drop(o);
        Ok(())
    }

    /// Says so once when the sound device went away: the face goes on, silently, on the
    /// wall clock (the output plays the rest of the stream without it).
    fn check_device(&self, o: &Output) {
        if o.device_lost() {
            self.note(DEVICE_LOST_NOTE.into());
        }
    }

    /// Plays a voice recording with the face: aligned with its transcript `text`, the
    /// speaker's accents read from it, the whole recording one part of the utterance.
    fn speak_recording(&self, path: &std::path::Path, text: &str) -> Result<(), String> {
        let recording = read_audio(path).map_err(|e| e.to_string())?;
        let mono = recording.mono();
        let aligner = Aligner::open(&self.request.voice).map_err(|e| e.to_string())?;
        for n in &aligner.notes {
            self.note(n.clone());
        }
        let mut alignment = aligner
            .align(&mono, text)
            .map_err(|e| format!("cannot align the recording with the text: {e}"))?;
        for n in &alignment.notes {
            self.note(n.clone());
        }
        if self.cancelled() {
            return Ok(());
        }
        let f0 =
            F0Track::new(&mono).map_err(|e| format!("cannot track the recording's pitch: {e}"))?;
        prosody::apply(&mut alignment, &f0);
        let mood = self.mood();
        alignment.show_emotion(mood.point);
        let rate = mono.sample_rate;
        let utterance = Utterance::new(&alignment.documents, rate);
        let config = AnimationConfig {
            idle: mood.point,
            seed: self.request.seed,
            rule: mood.rule,
            ..AnimationConfig::default()
        };
        let animator =
            Arc::new(Animator::new(&utterance, &config, &self.model).map_err(|e| e.to_string())?);
        let (o, mut w) = (self.audio)(rate, rate as usize * QUEUE_S)
            .map_err(|e| format!("cannot play the recording: {e}"))?;
        let ms_per_sample = 1000.0 / f64::from(rate);
        let lead_ms = -animator.start_ms().min(0.0);
        let tail_ms = (animator.duration_ms() - animator.audio_ms()).max(0.0);
        let timing = o.timing();
        self.send(SimCommand::Speak(SpeechStart {
            id: self.request.id,
            clock: Arc::new(o.clock()),
            lead_ms,
            latency_ms: timing.latency.as_secs_f64() * 1000.0,
            block_ms: timing.block.as_secs_f64() * 1000.0,
        }))?;
        w.push_all(
            &vec![0.0f32; (lead_ms / ms_per_sample).round() as usize],
            &self.cancel,
        );
        self.send(SimCommand::SpeechPart(
            self.request.id,
            Box::new(SpeechPart {
                start_ms: 0.0,
                animator,
                base: mood.blend,
                base_activation: mood.point.activation,
            }),
        ))?;
        if let Ok(mut s) = self.shared.lock() {
            s.planned.push(mood.point);
        }
        self.set(SpeechStatus::Speaking { sentence: 1 });
        w.push_all(&mono.samples, &self.cancel);
        self.send(SimCommand::SpeechEnd(self.request.id))?;
        w.push_all(
            &vec![0.0f32; (tail_ms / ms_per_sample).round() as usize],
            &self.cancel,
        );
        drop(w);
        while !o.is_done() && !self.cancelled() {
            std::thread::sleep(Duration::from_millis(10));
        }
        Ok(())
    }

    fn send(&self, c: SimCommand) -> Result<(), String> {
        self.sim
            .send(c)
            .map_err(|_| "the face simulation has stopped".to_string())
    }
}

/// The input's sentences, read with the emotion in force: when it changes (and the input is
/// not MaryXML, whose emotions are its own), the input is read again with the new emotion and
/// the sentences already taken are skipped, so the voice changes from the next sentence on.
struct Sentences<'a> {
    text: &'a str,
    format: InputFormat,
    prosody: VoiceProsody,
    /// The emotion the sentences are read with.
    mood: Mood,
    docs: SentenceDocuments,
    /// Sentences taken so far.
    consumed: usize,
}

impl Sentences<'_> {
    /// The next sentence, read with `now` (the emotion in force) if it changed.
    fn next(&mut self, now: Mood) -> Result<Option<Document>, String> {
        if now != self.mood && self.format != InputFormat::MaryXml {
            self.mood = now;
            self.docs = sentence_documents(self.text, self.format, &self.mood.point, &self.prosody)
                .map_err(|e| e.to_string())?;
            for _ in 0..self.consumed {
                self.docs.next();
            }
        }
        let Some(doc) = self.docs.next() else {
            return Ok(None);
        };
        self.consumed += 1;
        Ok(Some(doc))
    }
}

/// What has been played of an utterance so far.
struct Played {
    /// The voice's sample rate, Hz.
    rate: u32,
    ms_per_sample: f64,
    /// The output and its queue, opened with the first sentence.
    output: Option<(Output, StreamWriter)>,
    /// Sentences spoken.
    spoken: usize,
    /// Where the next sentence starts on the utterance, samples.
    start_samples: usize,
    /// The last sentence's animation tail after its audio, ms.
    tail_ms: f64,
}
