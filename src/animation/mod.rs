//! Speech-driven animation: a MaryXML document (the front end's [`Document`]) becomes a
//! time-line of [`FaceControls`] that, played through the simulation next to the audio, moves
//! the lips in sync, gestures with the prosody and carries the emotion.
//!
//! The channels, each its own module:
//!
//! - [`visemes`]: visemes as data (`assets/visemes.toml`) and Cohen-Massaro coarticulation
//!   with the normalised sum over nearby segments, plus the bilabial closure guarantee.
//! - [`behaviour`]: nonverbal behaviour (brows and nods on accents, blinks, gaze, question
//!   brows), seeded, modulated by the emotion; parameters in `assets/behaviour.toml`.
//! - [`emotion_track`]: the emotion spans as smooth expression transitions, idle before and
//!   after.
//! - [`combine`]: the documented rules by which they meet (lip sync wins on the mouth).
//!
//! [`Utterance`] places the sentences on the audio's sample grid; [`Animator`] evaluates the
//! combined controls at any time; [`Timeline`] samples it every [`STEP_MS`] (the simulation's
//! 40 Hz step); [`clock::Playback`] reads an audio clock so the face follows the sound even
//! when frames are dropped.
//!
//! ```
//! use talking_head::animation::{Animator, AnimationConfig, Utterance};
//! use talking_head::controls::Control;
//! use talking_head::emotion::{EmotionModel, EmotionPoint};
//! use talking_head::speech::{frontend::process, input::InputFormat, voice::VoiceProsody};
//! let voice = VoiceProsody::builtin("kal").unwrap();
//! let doc = process("Papa bought a map.", InputFormat::Text, &EmotionPoint::NEUTRAL, &voice).unwrap();
//! let model = EmotionModel::builtin().unwrap();
//! let animator = Animator::new(&Utterance::new(&[doc], 16_000), &AnimationConfig::default(), &model).unwrap();
//! let timeline = animator.timeline();
//! assert_eq!(timeline.step_ms, 25.0);
//! assert!(timeline.frames.iter().any(|f| f.controls.get(Control::JawOpen) > 0.3));
//! ```

pub mod behaviour;
pub mod clock;
pub mod combine;
pub mod emotion_track;
pub mod rng;
mod utterance;
pub mod visemes;

pub use utterance::{Accent, PhraseInfo, SentenceInfo, Utterance};

use crate::controls::FaceControls;
use crate::emotion::{BlendRule, EmotionModel, EmotionPoint};
use crate::speech::document::Document;
use crate::speech::Phone;
use behaviour::{Behaviour, BehaviourParams};
use combine::Channels;
use emotion_track::EmotionTrack;
use std::sync::Arc;
use visemes::{LipSync, VisemeTable};

/// The simulation step and the time-line's sampling interval, ms (40 Hz).
pub const STEP_MS: f64 = 25.0;

/// What can go wrong building an animation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnimationError {
    /// A data file (visemes, behaviour) is malformed.
    #[error("{file}: {message}")]
    Data {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A setting that cannot be used.
    #[error("{0}")]
    BadValue(String),
}

/// Choices for one animation.
#[derive(Debug, Clone)]
pub struct AnimationConfig {
    /// The emotion shown before and after speech.
    pub idle: EmotionPoint,
    /// The seed of every random choice (blinks, nods, glances).
    pub seed: u64,
    /// The blending rule for expressions.
    pub rule: BlendRule,
    /// Viseme table (the built-in one by default).
    pub visemes: Option<Arc<VisemeTable>>,
    /// Behaviour parameters (the built-in ones by default).
    pub behaviour: Option<Arc<BehaviourParams>>,
}

impl Default for AnimationConfig {
    fn default() -> Self {
        Self {
            idle: EmotionPoint::NEUTRAL,
            seed: 1,
            rule: BlendRule::Continuous,
            visemes: None,
            behaviour: None,
        }
    }
}

/// One step of a time-line.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Time from the start of the audio, ms: the instant the frame's face is meant for. Played
    /// through the simulation, these controls drive the step that *ends* at `t_ms` (the state
    /// at `t_ms`), as everywhere in the program.
    pub t_ms: f64,
    /// The phone under way (None in silence outside the utterance).
    pub phone: Option<Phone>,
    /// The controls.
    pub controls: FaceControls,
}

/// The controls sampled every `step_ms`, from a lead-in before the audio to a tail after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// Sampling interval, ms.
    pub step_ms: f64,
    /// The audio's length, ms.
    pub audio_ms: f64,
    /// The frames, at multiples of `step_ms` (the first ones, before the audio, negative).
    pub frames: Vec<Frame>,
}

/// An utterance's animation, evaluable at any time.
#[derive(Debug, Clone)]
pub struct Animator {
    utterance: Utterance,
    lips: LipSync,
    behaviour: Behaviour,
    emotion: EmotionTrack,
    params: Arc<BehaviourParams>,
    /// (start, end) of spoken stretches (runs of non-pause segments), ms.
    speech: Vec<(f64, f64)>,
}

impl Animator {
    /// Plans the animation of an utterance.
    pub fn new(
        utterance: &Utterance,
        config: &AnimationConfig,
        model: &EmotionModel,
    ) -> Result<Animator, AnimationError> {
        if !config.idle.is_finite() {
            return Err(AnimationError::BadValue(format!(
                "the idle emotion {} has a coordinate that is not a finite number",
                config.idle
            )));
        }
        let table = match &config.visemes {
            Some(t) => t.clone(),
            None => VisemeTable::builtin()?,
        };
        let params = match &config.behaviour {
            Some(p) => p.clone(),
            None => BehaviourParams::builtin()?,
        };
        let lips = LipSync::new(table, &utterance.segments);
        let emotion = EmotionTrack::new(
            &utterance.emotion_spans,
            config.idle,
            utterance.duration_ms,
            params.emotion.transition_ms,
            model,
            config.rule,
        );
        let behaviour = Behaviour::plan(utterance, &emotion, params.clone(), config.seed);
        let mut speech: Vec<(f64, f64)> = Vec::new();
        for s in utterance.segments.iter().filter(|s| s.phone != Phone::Pau) {
            match speech.last_mut() {
                Some(last) if (s.start_ms - last.1).abs() < 1e-6 => last.1 = s.end_ms(),
                _ => speech.push((s.start_ms, s.end_ms())),
            }
        }
        Ok(Animator {
            utterance: utterance.clone(),
            lips,
            behaviour,
            emotion,
            params,
            speech,
        })
    }

    /// Documents spoken one after another at a sample rate, animated.
    pub fn of_documents(
        documents: &[Document],
        sample_rate: u32,
        config: &AnimationConfig,
        model: &EmotionModel,
    ) -> Result<Animator, AnimationError> {
        Animator::new(&Utterance::new(documents, sample_rate), config, model)
    }

    /// The utterance animated.
    pub fn utterance(&self) -> &Utterance {
        &self.utterance
    }

    /// The planned gestures.
    pub fn behaviour(&self) -> &Behaviour {
        &self.behaviour
    }

    /// The emotion track.
    pub fn emotion(&self) -> &EmotionTrack {
        &self.emotion
    }

    /// Lip sync.
    pub fn lips(&self) -> &LipSync {
        &self.lips
    }

    /// The audio's length, ms.
    pub fn audio_ms(&self) -> f64 {
        self.utterance.duration_ms
    }

    /// When the time-line starts, ms (negative: before the audio, so the mouth can anticipate
    /// the first phone).
    pub fn start_ms(&self) -> f64 {
        -self.params.combine.lead_in_ms
    }

    /// When the time-line ends: the audio plus the settling tail, ms.
    pub fn duration_ms(&self) -> f64 {
        self.utterance.duration_ms + self.params.combine.tail_ms
    }

    /// How much the mouth is speaking at t, 0-1.
    pub fn speech_weight(&self, t: f64) -> f32 {
        let fade = self.params.combine.speech_fade_ms;
        let i = self.speech.partition_point(|s| s.1 < t - fade);
        self.speech[i..]
            .iter()
            .take_while(|s| s.0 <= t + fade)
            .map(|&(a, b)| {
                let d = if t < a {
                    a - t
                } else if t > b {
                    t - b
                } else {
                    0.0
                };
                crate::curves::raised_cosine(d, fade) as f32
            })
            .fold(0.0, f32::max)
    }

    /// Every channel at t, before combination (and before the response leads: see
    /// [`Animator::sample`]).
    pub fn channels(&self, t: f64) -> Channels {
        let emotion = self.emotion.point_at(t);
        Channels {
            expression: self.emotion.controls_at(t),
            lips: self.lips.sample_full(t),
            behaviour: self.behaviour.sample(t, &emotion),
            speech: self.speech_weight(t),
        }
    }

    /// The face's controls at t (ms from the start of the audio): the channels combined, with
    /// the controls of each response channel of the viseme table (jaw, lips, corners) taken
    /// from the combinations at `t + rise_lead` and `t + fall_lead` instead, so that the
    /// simulated skin, which follows a control moving away from rest and one coming back
    /// with different delays, shows the mouth of t at t: each control takes whichever of the
    /// two makes its move the one due (the one farther from rest when the rise leads more,
    /// the nearer otherwise). Whole combinations are shifted (lip sync, the expression's
    /// share, the speech weight and the closure holds together). The closures' holds are
    /// applied once more over the result, each held control's approach to its limit timed
    /// by the lead of that move and its leaving by the other's
    /// ([`visemes::LipSync::hold_control`]), so a /p/ closes and releases where its hold says
    /// whichever way the controls it holds are moving.
    pub fn sample(&self, t: f64) -> FaceControls {
        self.sample_adjusted(t, &|_| {})
    }

    /// [`Animator::sample`] with the channels changed by `adjust` before every combination
    /// (the app shifts the expression when the user picks another emotion mid-sentence).
    pub fn sample_adjusted(&self, t: f64, adjust: &dyn Fn(&mut Channels)) -> FaceControls {
        let t = if t.is_finite() { t } else { 0.0 };
        let at = |t: f64| {
            let mut ch = self.channels(t);
            adjust(&mut ch);
            self.combine(&ch)
        };
        let mut out = at(t);
        let rest = FaceControls::neutral();
        for channel in &self.lips.table().channels {
            let (rise, fall) = (channel.rise_lead_ms, channel.fall_lead_ms);
            if rise == 0.0 && fall == 0.0 {
                continue;
            }
            // A control takes its move away from rest from the face `rise` ms later and its
            // move back from the face `fall` ms later: of the two, the one farther from rest
            // when rising leads more (that move is then the earlier), the nearer when falling
            // does.
            let early = at(t + rise);
            let late = if fall == rise { early } else { at(t + fall) };
            for &c in &channel.controls {
                let r = rest.get(c);
                let (a, b) = (early.get(c), late.get(c));
                let a_farther = (a - r).abs() >= (b - r).abs();
                out.set(c, if a_farther == (rise >= fall) { a } else { b });
            }
            // The closures' holds, each side timed by the lead of the move it asks for.
            for &c in &channel.controls {
                self.lips.hold_control(&mut out, c, t, rise, fall);
            }
        }
        out
    }

    /// Channels combined by this animation's rules (for callers that change a channel first,
    /// as the app does with the expression when the user picks another emotion mid-sentence).
    pub fn combine(&self, channels: &Channels) -> FaceControls {
        combine::combine(channels, self.lips.table(), &self.params.combine)
    }

    /// The phone under way at t.
    pub fn phone_at(&self, t: f64) -> Option<Phone> {
        self.lips.phone_at(t)
    }

    /// The time-line: one frame every [`STEP_MS`] on the audio's time-line (t = 0 is its first
    /// sample), from the lead-in before it through the end of the tail.
    pub fn timeline(&self) -> Timeline {
        let first = -((-self.start_ms()) / STEP_MS).ceil() as i64;
        let last = (self.duration_ms() / STEP_MS).ceil() as i64;
        let frames = (first..=last)
            .map(|k| {
                let t = k as f64 * STEP_MS;
                Frame {
                    t_ms: t,
                    phone: self.phone_at(t),
                    controls: self.sample(t),
                }
            })
            .collect();
        Timeline {
            step_ms: STEP_MS,
            audio_ms: self.audio_ms(),
            frames,
        }
    }
}
