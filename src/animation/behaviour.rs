//! Nonverbal behaviour planned from an utterance's structure: brow raises on pitch accents
//! (stronger on the nuclear accent), head nods on accents, spontaneous blinks at the rates of
//! REFERENCE §11 and voluntary ones at phrase boundaries, glances away at phrase starts and back
//! to the listener at the end of questions, brows rising with a question's final rise.
//!
//! [`Behaviour::plan`] draws every choice from a seeded [`SplitMix64`] once, so the same
//! utterance and seed give the same gestures; [`Behaviour::sample`] evaluates them at any
//! time. The emotion in force scales the gestures (active emotions move more, passive ones
//! less), makes blinks more or less frequent, and sad ones look down.
//! Parameters come from `assets/behaviour.toml` ([`BehaviourParams`]).

use super::emotion_track::EmotionTrack;
use super::rng::SplitMix64;
use super::utterance::{Accent, PhraseInfo, SentenceInfo, Utterance};
use super::AnimationError;
use crate::curves::raised_cosine;
use crate::emotion::EmotionPoint;
use serde::Deserialize;
use std::sync::{Arc, OnceLock};

/// The built-in behaviour parameters' text.
pub const BUILTIN_BEHAVIOUR: &str = include_str!("../../assets/behaviour.toml");

/// Brow raises.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct BrowParams {
    pub accent: f32,
    pub nuclear: f32,
    pub lead_ms: f64,
    pub rise_ms: f64,
    pub hold_ms: f64,
    pub fall_ms: f64,
    pub question_rise: f32,
}

/// Head nods.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct NodParams {
    pub probability: f64,
    pub accent: f32,
    pub nuclear: f32,
    pub down_ms: f64,
    pub up_ms: f64,
}

/// Blinks.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct BlinkParams {
    pub rest_per_min: f64,
    pub speaking_per_min: f64,
    pub min_interval_ms: f64,
    pub close_ms: f64,
    pub closed_ms: f64,
    pub open_ms: f64,
    pub boundary_probability: f64,
}

/// Gaze.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct GazeParams {
    pub away_probability: f64,
    pub away_yaw: f32,
    pub away_pitch: f32,
    pub away_ms: f64,
    pub shift_ms: f64,
    pub head_follow: f32,
    pub question_forward_ms: f64,
}

/// How emotion shapes the face over time and modulates behaviour.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct EmotionParams {
    pub transition_ms: f64,
    pub activation_gain: f64,
    pub min_gain: f64,
    pub max_gain: f64,
    pub blink_activation_gain: f64,
    pub sad_look_down: f32,
    pub sad_head_down: f32,
}

/// How the channels meet (see [`super::combine`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct CombineParams {
    pub expression_share: f32,
    pub rounding_narrows: f32,
    pub speech_fade_ms: f64,
    pub lead_in_ms: f64,
    pub tail_ms: f64,
}

/// Everything in `assets/behaviour.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct BehaviourParams {
    pub brows: BrowParams,
    pub nods: NodParams,
    pub blinks: BlinkParams,
    pub gaze: GazeParams,
    pub emotion: EmotionParams,
    pub combine: CombineParams,
}

impl BehaviourParams {
    /// The built-in parameters (parsed once).
    pub fn builtin() -> Result<Arc<BehaviourParams>, AnimationError> {
        static P: OnceLock<Result<Arc<BehaviourParams>, AnimationError>> = OnceLock::new();
        P.get_or_init(|| {
            BehaviourParams::from_toml(BUILTIN_BEHAVIOUR, "assets/behaviour.toml").map(Arc::new)
        })
        .clone()
    }

    /// Reads parameters; `origin` names the file in errors. Times must be positive, chances
    /// in [0, 1], rates positive.
    pub fn from_toml(text: &str, origin: &str) -> Result<BehaviourParams, AnimationError> {
        let bad = |message: String| AnimationError::Data {
            file: origin.to_string(),
            message,
        };
        let p: BehaviourParams = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
        let times = [
            ("brows.rise_ms", p.brows.rise_ms),
            ("brows.fall_ms", p.brows.fall_ms),
            ("nods.down_ms", p.nods.down_ms),
            ("nods.up_ms", p.nods.up_ms),
            ("blinks.close_ms", p.blinks.close_ms),
            ("blinks.open_ms", p.blinks.open_ms),
            ("blinks.min_interval_ms", p.blinks.min_interval_ms),
            ("gaze.shift_ms", p.gaze.shift_ms),
            ("gaze.away_ms", p.gaze.away_ms),
            ("emotion.transition_ms", p.emotion.transition_ms),
            ("combine.speech_fade_ms", p.combine.speech_fade_ms),
            ("blinks.rest_per_min", p.blinks.rest_per_min),
            ("blinks.speaking_per_min", p.blinks.speaking_per_min),
        ];
        for (name, v) in times {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(format!("{name} = {v} must be a positive number")));
            }
        }
        let others = [
            ("brows.hold_ms", p.brows.hold_ms),
            ("blinks.closed_ms", p.blinks.closed_ms),
            ("gaze.question_forward_ms", p.gaze.question_forward_ms),
            ("combine.tail_ms", p.combine.tail_ms),
            ("combine.lead_in_ms", p.combine.lead_in_ms),
            ("brows.lead_ms", p.brows.lead_ms),
        ];
        for (name, v) in others {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(format!("{name} = {v} must be a number ≥ 0")));
            }
        }
        for (name, v) in [
            ("nods.probability", p.nods.probability),
            ("blinks.boundary_probability", p.blinks.boundary_probability),
            ("gaze.away_probability", p.gaze.away_probability),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(bad(format!("{name} = {v} must be a chance in [0, 1]")));
            }
        }
        if !(p.emotion.min_gain > 0.0 && p.emotion.min_gain <= p.emotion.max_gain) {
            return Err(bad(format!(
                "emotion.min_gain = {} and max_gain = {} must satisfy 0 < min ≤ max",
                p.emotion.min_gain, p.emotion.max_gain
            )));
        }
        Ok(p)
    }

    /// The movement gain for an emotion: active emotions move more, passive ones less.
    pub fn gain(&self, e: &EmotionPoint) -> f32 {
        let g = 1.0 + self.emotion.activation_gain * e.activation / 100.0;
        g.clamp(self.emotion.min_gain, self.emotion.max_gain) as f32
    }

    /// How far a sad emotion looks down, in [0, 1] (× the look-down amplitudes).
    pub fn sadness(&self, e: &EmotionPoint) -> f32 {
        let neg = (-e.evaluation / 100.0).clamp(0.0, 1.0);
        let calm = 1.0 - (e.activation / 100.0).clamp(0.0, 1.0);
        (neg * calm) as f32
    }
}

/// A pulse: rises from `onset` over `rise`, holds for `hold`, falls over `fall`; peak 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    /// When it starts rising, ms.
    pub onset_ms: f64,
    /// Rise time.
    pub rise_ms: f64,
    /// Hold at the peak.
    pub hold_ms: f64,
    /// Fall time.
    pub fall_ms: f64,
    /// Peak value.
    pub amplitude: f32,
}

impl Pulse {
    /// Its value at t.
    pub fn at(&self, t: f64) -> f32 {
        let x = t - self.onset_ms;
        let peak = self.rise_ms + self.hold_ms;
        let shape = if x <= 0.0 {
            0.0
        } else if x < self.rise_ms {
            1.0 - raised_cosine(x, self.rise_ms)
        } else if x <= peak {
            1.0
        } else {
            raised_cosine(x - peak, self.fall_ms)
        };
        self.amplitude * shape as f32
    }

    /// When it is over.
    pub fn end_ms(&self) -> f64 {
        self.onset_ms + self.rise_ms + self.hold_ms + self.fall_ms
    }
}

/// A fixation: from `at_ms` the eyes move (over the shift time) to yaw/pitch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixation {
    /// When the shift starts.
    pub at_ms: f64,
    /// eye_yaw.
    pub yaw: f32,
    /// eye_pitch.
    pub pitch: f32,
}

/// What behaviour contributes at one instant (offsets on top of the expression).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BehaviourSample {
    /// Frontalis raise (both parts, both sides), 0-1.
    pub brow_raise: f32,
    /// Lid closure of a blink, 0-1.
    pub blink: f32,
    /// eye_yaw.
    pub eye_yaw: f32,
    /// eye_pitch.
    pub eye_pitch: f32,
    /// head_pitch.
    pub head_pitch: f32,
    /// head_yaw.
    pub head_yaw: f32,
}

/// The planned gestures of one utterance.
#[derive(Debug, Clone)]
pub struct Behaviour {
    /// Brow raises on accents.
    pub brows: Vec<Pulse>,
    /// Brow raises with questions' final rises.
    pub question_brows: Vec<Pulse>,
    /// Nods (amplitude positive: head down).
    pub nods: Vec<Pulse>,
    /// Blinks (peak 1).
    pub blinks: Vec<Pulse>,
    /// Gaze fixations in time order (the first at time 0, on the listener).
    pub fixations: Vec<Fixation>,
    /// Stretches (start, end) during which the gaze must be on the listener (question ends).
    pub forward: Vec<(f64, f64)>,
    params: Arc<BehaviourParams>,
}

/// The gestures planned so far, sentence by sentence, phrase by phrase.
struct Gestures<'a> {
    p: &'a BehaviourParams,
    emotion: &'a EmotionTrack,
    brows: Vec<Pulse>,
    question_brows: Vec<Pulse>,
    nods: Vec<Pulse>,
    /// Times of the blinks at phrase boundaries.
    voluntary: Vec<f64>,
    fixations: Vec<Fixation>,
    forward: Vec<(f64, f64)>,
}

impl Gestures<'_> {
    /// The end of a question: from its nuclear rise (or the last stretch) on, the gaze is on
    /// the listener, and a rising end raises the brows with the pitch. Returns where that
    /// stretch starts, if the sentence is a question.
    fn question_end(&mut self, s: &SentenceInfo) -> Option<f64> {
        let p = self.p;
        if !s.kind.is_question() {
            return None;
        }
        let last_accent = s
            .phrases
            .iter()
            .rev()
            .find_map(|ph| ph.accents.last())
            .map(|a| a.syllable_start_ms);
        let from = (s.speech_end_ms - p.gaze.question_forward_ms)
            .min(last_accent.unwrap_or(f64::INFINITY))
            .max(s.start_ms);
        self.forward.push((from, s.end_ms + p.gaze.shift_ms));
        if let Some(last) = s.phrases.iter().rev().find(|ph| ph.end_ms > ph.start_ms) {
            if last.rises() {
                let rise_from = last_accent.unwrap_or(from).max(last.start_ms);
                let gain = p.gain(&self.emotion.point_at(rise_from));
                self.question_brows.push(Pulse {
                    onset_ms: rise_from,
                    rise_ms: (last.end_ms - rise_from).max(p.brows.rise_ms),
                    hold_ms: last.pause_ms.min(200.0),
                    fall_ms: p.brows.fall_ms,
                    amplitude: p.brows.question_rise * gain,
                });
            }
        }
        Some(from)
    }

    /// An accent: a brow raise, and a nod on the nuclear accent (on others by chance).
    fn accent(&mut self, a: &Accent, rng: &mut SplitMix64) {
        let p = self.p;
        let gain = p.gain(&self.emotion.point_at(a.syllable_start_ms));
        let amp = if a.nuclear {
            p.brows.nuclear
        } else {
            p.brows.accent
        };
        self.brows.push(Pulse {
            onset_ms: a.syllable_start_ms - p.brows.lead_ms,
            rise_ms: p.brows.rise_ms,
            hold_ms: p.brows.hold_ms,
            fall_ms: p.brows.fall_ms,
            amplitude: amp * gain,
        });
        let nod = a.nuclear || rng.chance(p.nods.probability);
        if nod {
            let amp = if a.nuclear {
                p.nods.nuclear
            } else {
                p.nods.accent
            };
            self.nods.push(Pulse {
                onset_ms: a.nucleus_start_ms - p.nods.down_ms,
                rise_ms: p.nods.down_ms,
                hold_ms: 0.0,
                fall_ms: p.nods.up_ms,
                amplitude: amp * gain,
            });
        }
    }

    /// A glance away at the phrase start, back to the listener after a while; never into a
    /// question's end.
    fn glance(&mut self, ph: &PhraseInfo, question_from: Option<f64>, rng: &mut SplitMix64) {
        let p = self.p;
        if ph.end_ms > ph.start_ms && rng.chance(p.gaze.away_probability) {
            let side = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let gain = p.gain(&self.emotion.point_at(ph.start_ms));
            let yaw = side * p.gaze.away_yaw * rng.range(0.6, 1.0) as f32 * gain;
            let pitch = p.gaze.away_pitch * rng.range(-1.0, 1.0) as f32 * gain;
            let mut back = (ph.start_ms + p.gaze.away_ms).min(ph.end_ms);
            if let Some(q) = question_from {
                back = back.min(q - p.gaze.shift_ms);
            }
            if back - ph.start_ms >= 2.0 * p.gaze.shift_ms {
                self.fixations.push(Fixation {
                    at_ms: ph.start_ms,
                    yaw,
                    pitch,
                });
                self.fixations.push(Fixation {
                    at_ms: back,
                    yaw: 0.0,
                    pitch: 0.0,
                });
            }
        }
    }

    /// A blink, by chance, at the end of a phrase with a pause.
    fn boundary_blink(&mut self, ph: &PhraseInfo, rng: &mut SplitMix64) {
        if ph.breakindex >= 4 && ph.pause_ms > 0.0 && rng.chance(self.p.blinks.boundary_probability)
        {
            self.voluntary.push(ph.end_ms);
        }
    }
}

/// Spontaneous blinks: a Poisson process at the rate in force (speaking or not, scaled by
/// activation), never closer than the minimum interval to another blink; with the
/// `voluntary` ones, in time order.
fn spontaneous_blinks(
    utterance: &Utterance,
    emotion: &EmotionTrack,
    p: &BehaviourParams,
    voluntary: &[f64],
    rng: &mut SplitMix64,
) -> Vec<Pulse> {
    let end = utterance.duration_ms + p.combine.tail_ms;
    let mut times = voluntary.to_vec();
    let mut t = rng.range(0.0, p.blinks.min_interval_ms);
    while t < end {
        let per_min = if utterance.is_speaking(t) {
            p.blinks.speaking_per_min
        } else {
            p.blinks.rest_per_min
        };
        let a = emotion.point_at(t).activation;
        let per_min = per_min * (1.0 + p.emotion.blink_activation_gain * a / 100.0).max(0.2);
        let wait = rng.exponential(60_000.0 / per_min);
        t += wait.max(p.blinks.min_interval_ms);
        if t < end
            && times
                .iter()
                .all(|v| (v - t).abs() >= p.blinks.min_interval_ms)
        {
            times.push(t);
        }
    }
    times.sort_by(f64::total_cmp);
    times
        .into_iter()
        .map(|t| Pulse {
            onset_ms: t,
            rise_ms: p.blinks.close_ms,
            hold_ms: p.blinks.closed_ms,
            fall_ms: p.blinks.open_ms,
            amplitude: 1.0,
        })
        .collect()
}

impl Behaviour {
    /// Plans the gestures of an utterance under an emotion track, from a seed.
    pub fn plan(
        utterance: &Utterance,
        emotion: &EmotionTrack,
        params: Arc<BehaviourParams>,
        seed: u64,
    ) -> Behaviour {
        let p = &*params;
        let mut rng = SplitMix64::new(seed);
        let mut g = Gestures {
            p,
            emotion,
            brows: Vec::new(),
            question_brows: Vec::new(),
            nods: Vec::new(),
            voluntary: Vec::new(),
            fixations: vec![Fixation {
                at_ms: f64::NEG_INFINITY,
                yaw: 0.0,
                pitch: 0.0,
            }],
            forward: Vec::new(),
        };
        for s in &utterance.sentences {
            let question_from = g.question_end(s);
            for ph in &s.phrases {
                for a in &ph.accents {
                    g.accent(a, &mut rng);
                }
                g.glance(ph, question_from, &mut rng);
                g.boundary_blink(ph, &mut rng);
            }
        }
        let blinks = spontaneous_blinks(utterance, emotion, p, &g.voluntary, &mut rng);
        let Gestures {
            brows,
            question_brows,
            nods,
            mut fixations,
            forward,
            ..
        } = g;
        fixations.sort_by(|a, b| a.at_ms.total_cmp(&b.at_ms));
        Behaviour {
            brows,
            question_brows,
            nods,
            blinks,
            fixations,
            forward,
            params,
        }
    }

    /// How much the gaze is held on the listener at t (1 inside a question's end).
    fn forward_weight(&self, t: f64) -> f32 {
        let shift = self.params.gaze.shift_ms;
        self.forward
            .iter()
            .map(|&(a, b)| {
                ((1.0 - raised_cosine(t - (a - shift), shift)) * raised_cosine(t - b, shift)) as f32
            })
            .fold(0.0, f32::max)
    }

    /// The gestures at t, under the emotion in force then.
    pub fn sample(&self, t: f64, emotion: &EmotionPoint) -> BehaviourSample {
        let p = &*self.params;
        let max_of = |v: &[Pulse]| v.iter().map(|x| x.at(t)).fold(0.0f32, f32::max);
        let brow_raise = max_of(&self.brows).max(max_of(&self.question_brows));
        let blink = max_of(&self.blinks);
        let nod = max_of(&self.nods);
        // Gaze: each fixation shifts smoothly from the previous one.
        let shift = p.gaze.shift_ms;
        let mut yaw = 0.0f32;
        let mut pitch = 0.0f32;
        let mut prev = (0.0f32, 0.0f32);
        for f in &self.fixations {
            let w = if f.at_ms.is_finite() {
                (1.0 - raised_cosine(t - f.at_ms, shift)) as f32
            } else {
                1.0
            };
            yaw += w * (f.yaw - prev.0);
            pitch += w * (f.pitch - prev.1);
            prev = (f.yaw, f.pitch);
        }
        let listener = self.forward_weight(t);
        yaw *= 1.0 - listener;
        pitch *= 1.0 - listener;
        let sad = p.sadness(emotion) * (1.0 - listener);
        BehaviourSample {
            brow_raise: brow_raise.clamp(0.0, 1.0),
            blink: blink.clamp(0.0, 1.0),
            eye_yaw: yaw,
            eye_pitch: pitch - sad * p.emotion.sad_look_down,
            head_pitch: -nod - sad * p.emotion.sad_head_down,
            head_yaw: yaw * p.gaze.head_follow,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_parameters_follow_reference_11() {
        let p = BehaviourParams::builtin().expect("params");
        assert_eq!(p.blinks.rest_per_min, 17.0);
        assert_eq!(p.blinks.speaking_per_min, 26.0);
        let blink = p.blinks.close_ms + p.blinks.closed_ms + p.blinks.open_ms;
        assert!((100.0..=400.0).contains(&blink));
        assert!(p.blinks.close_ms < p.blinks.open_ms, "closing is faster");
        assert!(p.brows.nuclear > p.brows.accent);
    }

    #[test]
    fn emotion_scales_movement_and_sadness_looks_down() {
        let p = BehaviourParams::builtin().expect("params");
        let active = EmotionPoint::new(80.0, 0.0, 0.0);
        let passive = EmotionPoint::new(-60.0, 0.0, 0.0);
        assert!(p.gain(&active) > 1.3 && p.gain(&passive) < 0.7);
        let sad = EmotionPoint::new(-17.2, -40.1, -52.4);
        assert!(p.sadness(&sad) > 0.4);
        assert_eq!(p.sadness(&EmotionPoint::new(50.0, 60.0, 0.0)), 0.0);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let text = BUILTIN_BEHAVIOUR.replace("probability = 0.5", "probability = 1.5");
        let e = BehaviourParams::from_toml(&text, "b.toml").expect_err("chance");
        assert!(e.to_string().contains("nods.probability = 1.5"), "{e}");
        let text = BUILTIN_BEHAVIOUR.replace("close_ms = 100.0", "close_ms = 0.0");
        let e = BehaviourParams::from_toml(&text, "b.toml").expect_err("zero");
        assert!(e.to_string().contains("blinks.close_ms"), "{e}");
    }

    #[test]
    fn pulses_are_continuous_and_peak_at_their_amplitude() {
        let p = Pulse {
            onset_ms: 100.0,
            rise_ms: 100.0,
            hold_ms: 50.0,
            fall_ms: 200.0,
            amplitude: 0.5,
        };
        assert_eq!(p.at(100.0), 0.0);
        assert_eq!(p.at(220.0), 0.5);
        assert_eq!(p.at(p.end_ms()), 0.0);
        let mut last = 0.0f32;
        for i in 0..500 {
            let v = p.at(f64::from(i));
            assert!((v - last).abs() < 0.01);
            last = v;
        }
    }
}
