//! Bodily signs of emotion: blushing and breathing, from `emotions/bodily.toml`.
//!
//! - Blushing: [`BodilySigns::blush_target`] says how much an emotion point blushes (0-1), from
//!   sources in the lexicon (ashamed, embarrassed, guilty, shy, and aroused anger);
//!   [`BlushFollower`] fades the face toward it over seconds (faster in than out);
//!   [`BlushRules::region_strength`] turns the level into per-region tint strengths for the
//!   renderer.
//! - Breathing: [`BreathingRules::rate_bpm`] and [`BreathingRules::depth`] follow activation
//!   (calm slow, excited fast); [`BreathPlan`] lays breaths along a time-line, breathing in
//!   only in pauses of speech and before it starts, never mid-phrase; [`BreathingRules::apply`]
//!   turns the lung volume into small head, nostril and jaw motion.
//!
//! ```
//! use talking_head::emotion::{bodily::BodilySigns, EmotionModel};
//! let model = EmotionModel::builtin().unwrap();
//! let signs = BodilySigns::builtin(&model.lexicon).unwrap();
//! let shame = model.lexicon.lookup("ashamed").unwrap().point;
//! let joy = model.lexicon.lookup("happy").unwrap().point;
//! assert!(signs.blush_target(&shame) > 0.9);
//! assert!(signs.blush_target(&joy) < 0.05);
//! let b = &signs.breathing;
//! assert!(b.rate_bpm(80.0) > b.rate_bpm(-80.0));
//! ```

use super::{EmotionError, EmotionPoint, Lexicon};
use crate::controls::{Control, FaceControls};
use serde::Deserialize;

/// The built-in rules.
pub const BUILTIN_BODILY: &str = include_str!("../../emotions/bodily.toml");
const FILE: &str = "emotions/bodily.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodilyFile {
    blush: BlushFile,
    breathing: BreathingRules,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BlushFile {
    colour: [f32; 3],
    max_strength: f32,
    rise_s: f32,
    fall_s: f32,
    regions: BlushRegions,
    source: Vec<SourceFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SourceFile {
    word: String,
    strength: f64,
    width_deg: f64,
    #[serde(default)]
    min_activation: Option<f64>,
}

/// How much each skin region takes of the blush (0-1).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlushRegions {
    /// Both cheeks.
    pub cheeks: f32,
    /// The nose.
    pub nose: f32,
    /// The forehead.
    pub forehead: f32,
    /// Ears, neck and chin.
    pub ears_and_neck: f32,
}

/// One emotion that makes the face blush.
#[derive(Debug, Clone, PartialEq)]
pub struct BlushSource {
    /// The lexicon word.
    pub word: String,
    /// Its point.
    pub point: EmotionPoint,
    /// Blush at the word's own point.
    pub strength: f64,
    /// Angular width of its influence, degrees.
    pub width_deg: f64,
    /// Only above this activation (ramping over 20 units), if given.
    pub min_activation: Option<f64>,
}

/// Blushing rules.
#[derive(Debug, Clone, PartialEq)]
pub struct BlushRules {
    /// Linear RGB of flushed skin.
    pub colour: [f32; 3],
    /// Largest blend toward [`BlushRules::colour`].
    pub max_strength: f32,
    /// Rise time constant, seconds.
    pub rise_s: f32,
    /// Fall time constant, seconds.
    pub fall_s: f32,
    /// Region weights.
    pub regions: BlushRegions,
    /// The emotions that blush.
    pub sources: Vec<BlushSource>,
}

impl BlushRules {
    /// Tint strengths (cheeks, nose, forehead, ears and neck) for a blush level in [0, 1].
    pub fn region_strength(&self, level: f32) -> [f32; 4] {
        let l = if level.is_finite() {
            level.clamp(0.0, 1.0) * self.max_strength
        } else {
            0.0
        };
        let r = &self.regions;
        [
            l * r.cheeks,
            l * r.nose,
            l * r.forehead,
            l * r.ears_and_neck,
        ]
    }
}

/// Breathing rules (see the data file for their meaning).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BreathingRules {
    /// Breaths per minute at activation -100, 0 and +100.
    pub rate_bpm: [f64; 3],
    /// Relative depth at activation -100, 0 and +100.
    pub depth: [f64; 3],
    /// Share of a quiet cycle spent breathing in.
    pub inhale_share: f64,
    /// Shortest pause of speech that takes an in-breath, seconds.
    pub min_pause_s: f64,
    /// Longest in-breath in a pause of speech, seconds.
    pub speech_inhale_s: f64,
    /// Head pitch at full volume and depth 1.
    pub head_pitch: f32,
    /// Nostril flare (levator labii alaeque nasi) at full volume and depth 1.
    pub nostril_flare: f32,
    /// Jaw opening at full volume in aroused breathing.
    pub jaw_open_aroused: f32,
    /// Activation above which the jaw takes part.
    pub jaw_activation: f64,
}

fn piecewise(values: &[f64; 3], activation: f64) -> f64 {
    let a = if activation.is_finite() {
        activation.clamp(-100.0, 100.0)
    } else {
        0.0
    };
    if a < 0.0 {
        values[1] + (values[1] - values[0]) * a / 100.0
    } else {
        values[1] + (values[2] - values[1]) * a / 100.0
    }
}

impl BreathingRules {
    /// Breaths per minute at an activation.
    pub fn rate_bpm(&self, activation: f64) -> f64 {
        piecewise(&self.rate_bpm, activation)
    }

    /// Relative depth at an activation.
    pub fn depth(&self, activation: f64) -> f64 {
        piecewise(&self.depth, activation)
    }

    /// Adds breathing motion for lung volume `volume` (0 empty to 1 full of a quiet breath)
    /// at `activation` to `controls` (on top of what is there).
    pub fn apply(&self, volume: f32, activation: f64, controls: &mut FaceControls) {
        if !volume.is_finite() {
            return;
        }
        let v = volume.clamp(0.0, 1.0) * self.depth(activation) as f32;
        add(controls, Control::HeadPitch, self.head_pitch * v);
        add(
            controls,
            Control::LevatorLabiiAlaequeNasiL,
            self.nostril_flare * v,
        );
        add(
            controls,
            Control::LevatorLabiiAlaequeNasiR,
            self.nostril_flare * v,
        );
        let a = if activation.is_finite() {
            activation
        } else {
            0.0
        };
        if a > self.jaw_activation {
            let k = ((a - self.jaw_activation) / 30.0).min(1.0) as f32;
            add(controls, Control::JawOpen, self.jaw_open_aroused * v * k);
        }
    }
}

fn add(controls: &mut FaceControls, c: Control, x: f32) {
    controls.set(c, controls.get(c) + x);
}

/// The bodily-signs rules.
#[derive(Debug, Clone, PartialEq)]
pub struct BodilySigns {
    /// Blushing.
    pub blush: BlushRules,
    /// Breathing.
    pub breathing: BreathingRules,
}

fn data(message: impl Into<String>) -> EmotionError {
    EmotionError::Data {
        file: FILE.into(),
        message: message.into(),
    }
}

impl BodilySigns {
    /// The built-in rules, with their words looked up in `lexicon`.
    pub fn builtin(lexicon: &Lexicon) -> Result<BodilySigns, EmotionError> {
        Self::from_toml(BUILTIN_BODILY, lexicon)
    }

    /// Rules from TOML text.
    pub fn from_toml(text: &str, lexicon: &Lexicon) -> Result<BodilySigns, EmotionError> {
        let f: BodilyFile = toml::from_str(text).map_err(|e| data(e.to_string()))?;
        let b = f.blush;
        let unit = |x: f32| x.is_finite() && (0.0..=1.0).contains(&x);
        if !b.colour.iter().all(|&c| unit(c)) || !unit(b.max_strength) {
            return Err(data("blush colour and max_strength must lie in [0, 1]"));
        }
        let r = b.regions;
        if ![r.cheeks, r.nose, r.forehead, r.ears_and_neck]
            .iter()
            .all(|&w| unit(w))
        {
            return Err(data("blush region weights must lie in [0, 1]"));
        }
        if !(b.rise_s.is_finite() && b.rise_s > 0.0 && b.fall_s.is_finite() && b.fall_s > 0.0) {
            return Err(data("blush rise_s and fall_s must be positive seconds"));
        }
        let mut sources = Vec::new();
        for s in b.source {
            let word = lexicon.lookup(&s.word).map_err(|e| data(e.to_string()))?;
            if !(s.strength.is_finite() && (0.0..=1.0).contains(&s.strength)) {
                return Err(data(format!(
                    "blush source {}: strength must lie in [0, 1]",
                    s.word
                )));
            }
            if !(s.width_deg.is_finite() && s.width_deg > 0.0) {
                return Err(data(format!(
                    "blush source {}: width_deg must be positive",
                    s.word
                )));
            }
            sources.push(BlushSource {
                word: s.word,
                point: word.point,
                strength: s.strength,
                width_deg: s.width_deg,
                min_activation: s.min_activation,
            });
        }
        let br = f.breathing;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !br.rate_bpm.iter().all(|&x| positive(x) && x <= 60.0)
            || !br.depth.iter().all(|&x| positive(x) && x <= 3.0)
        {
            return Err(data(
                "breathing rate_bpm must lie in (0, 60] and depth in (0, 3]",
            ));
        }
        let share_ok = br.inhale_share > 0.05 && br.inhale_share < 0.95;
        if !(share_ok && positive(br.min_pause_s) && positive(br.speech_inhale_s)) {
            return Err(data(
                "breathing inhale_share must lie in (0.05, 0.95) and the pause times be positive",
            ));
        }
        for (name, x) in [
            ("head_pitch", br.head_pitch),
            ("nostril_flare", br.nostril_flare),
            ("jaw_open_aroused", br.jaw_open_aroused),
        ] {
            if !(x.is_finite() && x.abs() <= 0.5) {
                return Err(data(format!("breathing {name} must be a small number")));
            }
        }
        Ok(BodilySigns {
            blush: BlushRules {
                colour: b.colour,
                max_strength: b.max_strength,
                rise_s: b.rise_s,
                fall_s: b.fall_s,
                regions: b.regions,
                sources,
            },
            breathing: br,
        })
    }

    /// How much `point` makes the face blush, in [0, 1].
    pub fn blush_target(&self, point: &EmotionPoint) -> f32 {
        if !point.is_finite() {
            return 0.0;
        }
        let v = [point.activation, point.evaluation, point.power];
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if r < 1e-9 {
            return 0.0;
        }
        let mut best = 0.0f64;
        for s in &self.blush.sources {
            let w = [s.point.activation, s.point.evaluation, s.point.power];
            let rw = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            if rw < 1e-9 {
                continue;
            }
            let cos = ((v[0] * w[0] + v[1] * w[1] + v[2] * w[2]) / (r * rw)).clamp(-1.0, 1.0);
            let theta = cos.acos().to_degrees();
            let angular = (-(theta / s.width_deg).powi(2)).exp();
            let intensity = (r / rw).min(1.0);
            let gate = match s.min_activation {
                Some(a0) => ((point.activation - a0) / 20.0).clamp(0.0, 1.0),
                None => 1.0,
            };
            best = best.max(s.strength * angular * intensity * gate);
        }
        best.clamp(0.0, 1.0) as f32
    }
}

/// The blush level over time: follows its target with the rules' rise and fall times.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BlushFollower {
    /// The current level, 0-1.
    pub level: f32,
}

impl BlushFollower {
    /// Advances by `dt_s` seconds toward `target`; returns the new level.
    pub fn update(&mut self, target: f32, dt_s: f32, rules: &BlushRules) -> f32 {
        let target = if target.is_finite() {
            target.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        let tau = if target > self.level {
            rules.rise_s
        } else {
            rules.fall_s
        };
        let k = 1.0 - (-dt / tau).exp();
        self.level += (target - self.level) * k;
        self.level = self.level.clamp(0.0, 1.0);
        self.level
    }
}

/// One breath: in from `start_s` to `peak_s`, out from `peak_s` to `end_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breath {
    /// The in-breath begins.
    pub start_s: f64,
    /// Lungs fullest.
    pub peak_s: f64,
    /// Breathed out (the next breath may begin).
    pub end_s: f64,
}

/// Breaths laid along a time-line.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BreathPlan {
    /// The breaths in order.
    pub breaths: Vec<Breath>,
}

impl BreathPlan {
    /// Breaths from 0 to `duration_s`, with speech in the intervals `speech` (start, end in
    /// seconds, sorted, not overlapping) and the activation over time `activation_at`.
    ///
    /// Out of speech the breathing is periodic at the activation's rate. Before each stretch
    /// of speech there is an in-breath ending at its start; within speech the only in-breaths
    /// are in pauses (gaps between intervals) of at least `min_pause_s`, ending with the pause;
    /// the breath out lasts until the next in-breath, so a long phrase is one long breath out.
    pub fn new(
        rules: &BreathingRules,
        duration_s: f64,
        speech: &[(f64, f64)],
        activation_at: &dyn Fn(f64) -> f64,
    ) -> BreathPlan {
        let mut breaths: Vec<Breath> = Vec::new();
        if !duration_s.is_finite() || duration_s <= 0.0 {
            return BreathPlan { breaths };
        }
        let duration_s = duration_s.min(24.0 * 3600.0);
        // Merge speech intervals separated by pauses too short for a breath: a phrase.
        let mut phrases: Vec<(f64, f64)> = Vec::new();
        for &(s, e) in speech {
            if !(s.is_finite() && e.is_finite()) || e <= s {
                continue;
            }
            match phrases.last_mut() {
                Some(last) if s - last.1 < rules.min_pause_s => last.1 = last.1.max(e),
                _ => phrases.push((s, e)),
            }
        }
        let mut t = 0.0f64;
        let mut next_phrase = 0usize;
        let mut guard = 0usize;
        while t < duration_s && guard < 1_000_000 {
            guard += 1;
            let a = activation_at(t);
            let period = 60.0 / rules.rate_bpm(a).max(1.0);
            let inhale = period * rules.inhale_share;
            if let Some(&(ps, pe)) = phrases.get(next_phrase) {
                // An in-breath that ends when the phrase starts, if a free cycle would run into it.
                if t + period > ps {
                    let len = rules.speech_inhale_s.min(inhale).min((ps - t).max(0.0));
                    if len > 0.05 {
                        breaths.push(Breath {
                            start_s: ps - len,
                            peak_s: ps,
                            end_s: pe,
                        });
                    } else if let Some(last) = breaths.last_mut() {
                        // No room: the previous breath out runs on through the phrase.
                        last.end_s = last.end_s.max(pe);
                    }
                    t = pe;
                    next_phrase += 1;
                    continue;
                }
            }
            breaths.push(Breath {
                start_s: t,
                peak_s: t + inhale,
                end_s: t + period,
            });
            t += period;
        }
        BreathPlan { breaths }
    }

    /// Lung volume at `t_s`: 0 empty, 1 full (smooth: raised cosine in, falling cosine out).
    pub fn volume(&self, t_s: f64) -> f32 {
        // The breath under way: the last one starting at or before t.
        let i = self.breaths.partition_point(|b| b.start_s <= t_s);
        if i == 0 {
            return 0.0;
        }
        let b = &self.breaths[i - 1];
        let v = if t_s < b.peak_s {
            let x = (t_s - b.start_s) / (b.peak_s - b.start_s).max(1e-6);
            0.5 - 0.5 * (std::f64::consts::PI * x).cos()
        } else if t_s < b.end_s {
            let x = (t_s - b.peak_s) / (b.end_s - b.peak_s).max(1e-6);
            0.5 + 0.5 * (std::f64::consts::PI * x).cos()
        } else {
            0.0
        };
        v.clamp(0.0, 1.0) as f32
    }

    /// Whether some in-breath overlaps the interval (start, end).
    pub fn inhales_during(&self, start_s: f64, end_s: f64) -> bool {
        self.breaths
            .iter()
            .any(|b| b.start_s < end_s - 1e-9 && b.peak_s > start_s + 1e-9)
    }
}

/// Breathing as it happens, for a face whose speech and emotion are not known in advance (the
/// app): the same rules as [`BreathPlan`], decided step by step. Out of speech it breathes
/// periodically at the activation's rate; it never breathes in during a phrase (speech
/// stretches closer than `min_pause_s` count as one), breathes out through it, and takes a
/// quick in-breath (at most `speech_inhale_s`) that ends as speech starts or resumes after a
/// pause. The volume moves along raised-cosine strokes, so it never jumps, even when speech
/// arrives in the middle of a breath.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LiveBreathing {
    t0: f64,
    t1: f64,
    v0: f64,
    v1: f64,
}

impl LiveBreathing {
    /// Lungs empty, a new breath due at once.
    pub fn new() -> Self {
        Self::default()
    }

    fn volume_at(&self, t: f64) -> f64 {
        if t >= self.t1 || self.t1 <= self.t0 {
            return self.v1;
        }
        let x = ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0);
        let w = 0.5 - 0.5 * (std::f64::consts::PI * x).cos();
        self.v0 + (self.v1 - self.v0) * w
    }

    fn stroke(&mut self, t: f64, to: f64, until: f64) {
        self.v0 = self.volume_at(t);
        self.t0 = t;
        self.v1 = to;
        self.t1 = until.max(t);
    }

    /// Whether the lungs are filling at `t`.
    pub fn inhaling(&self, t: f64) -> bool {
        self.v1 > self.v0 && t < self.t1
    }

    /// Advances to `t_s` (seconds, never going back) at `activation`, with the stretches of
    /// speech under way or ahead as `speech` (start, end, seconds on the same clock, sorted);
    /// returns the lung volume, 0 empty to 1 full.
    pub fn update(
        &mut self,
        rules: &BreathingRules,
        t_s: f64,
        activation: f64,
        speech: &[(f64, f64)],
    ) -> f32 {
        if !t_s.is_finite() {
            return self.v1.clamp(0.0, 1.0) as f32;
        }
        // The phrase under way (pauses too short to breathe in are part of it) and the next.
        let mut phrase: Option<(f64, f64)> = None;
        let mut next: Option<f64> = None;
        for &(s, e) in speech {
            if !(s.is_finite() && e.is_finite()) || e <= s || e < t_s {
                continue;
            }
            match &mut phrase {
                Some(p) if s - p.1 < rules.min_pause_s => p.1 = p.1.max(e),
                Some(_) => {
                    next = Some(s);
                    break;
                }
                None if s <= t_s => phrase = Some((s, e)),
                None => {
                    next = Some(s);
                    break;
                }
            }
        }
        let period = 60.0 / rules.rate_bpm(activation).max(1.0);
        let inhale = period * rules.inhale_share;
        if let Some((_, end)) = phrase {
            // Speaking: breathe out until the phrase ends, never in.
            let v = self.volume_at(t_s);
            if self.inhaling(t_s) || (v > 1e-6 && (self.t1 - end).abs() > 1e-6) {
                self.stroke(t_s, 0.0, end);
            }
        } else if let Some(start) = next.filter(|s| s - t_s <= rules.speech_inhale_s.min(inhale)) {
            // Speech comes: the in-breath ends when it starts.
            let heading_there = self.inhaling(t_s) && self.t1 <= start + 1e-9;
            if !heading_there && start - t_s > 0.05 {
                self.stroke(t_s, 1.0, start);
            }
        } else if t_s >= self.t1 {
            if self.v1 >= 0.5 {
                self.stroke(t_s, 0.0, t_s + period - inhale);
            } else {
                self.stroke(t_s, 1.0, t_s + inhale);
            }
        }
        self.volume_at(t_s).clamp(0.0, 1.0) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emotion::EmotionModel;

    fn signs() -> (EmotionModel, BodilySigns) {
        let m = EmotionModel::builtin().expect("test data");
        let s = BodilySigns::builtin(&m.lexicon).expect("test data");
        (m, s)
    }

    #[test]
    fn shame_and_aroused_anger_blush_joy_and_calm_do_not() {
        let (m, s) = signs();
        let p = |w: &str| m.lexicon.lookup(w).expect("test data").point;
        assert!(s.blush_target(&p("embarrassed")) > 0.9);
        assert!(
            s.blush_target(&p("anger")) > 0.5,
            "{}",
            s.blush_target(&p("anger"))
        );
        for w in ["happy", "relaxed", "sleepy", "surprise"] {
            assert!(
                s.blush_target(&p(w)) < 0.1,
                "{w}: {}",
                s.blush_target(&p(w))
            );
        }
        // Weak anger (low activation) does not flush.
        let calm_anger = p("anger").with_radius(10.0);
        assert!(s.blush_target(&calm_anger) < 0.05);
        assert_eq!(s.blush_target(&EmotionPoint::NEUTRAL), 0.0);
    }

    #[test]
    fn the_blush_fades_in_and_out_over_seconds() {
        let (_, s) = signs();
        let mut f = BlushFollower::default();
        let mut t = 0.0;
        while f.level < 0.63 {
            f.update(1.0, 0.025, &s.blush);
            t += 0.025;
        }
        assert!((t - f64::from(s.blush.rise_s)).abs() < 0.1, "rise {t}");
        let mut t = 0.0;
        while f.level > 0.63 * 0.37 {
            f.update(0.0, 0.025, &s.blush);
            t += 0.025;
        }
        assert!(t > 2.0, "fades slower than it comes: {t}");
        assert_eq!(f.update(f32::NAN, f32::NAN, &s.blush), f.level);
    }

    #[test]
    fn in_breaths_fall_in_pauses_never_mid_phrase() {
        let (_, s) = signs();
        let b = &s.breathing;
        // Speech 2-5 s and 5.6-9 s (a 0.6 s pause), 9.1-12 s (0.1 s: no breath there).
        let speech = [(2.0, 5.0), (5.6, 9.0), (9.1, 12.0)];
        let plan = BreathPlan::new(b, 20.0, &speech, &|_| 0.0);
        assert!(!plan.inhales_during(2.0, 5.0));
        assert!(!plan.inhales_during(5.6, 12.0));
        assert!(plan.inhales_during(5.0, 5.6), "{:?}", plan.breaths);
        assert!(plan.inhales_during(1.0, 2.0), "a breath before speaking");
        assert!(
            plan.breaths.iter().any(|x| x.start_s > 12.0),
            "breathing goes on after"
        );
        for t in 0..2000 {
            let v = plan.volume(f64::from(t) * 0.01);
            assert!((0.0..=1.0).contains(&v));
        }
    }

    /// Breaths begun (volume turning from falling to rising) in `secs` of live breathing.
    fn live_breaths(b: &BreathingRules, activation: f64, secs: f64) -> usize {
        let mut live = LiveBreathing::new();
        let mut last = 0.0f32;
        let mut rising = false;
        let mut count = 0;
        let mut t = 0.0;
        while t < secs {
            let v = live.update(b, t, activation, &[]);
            let up = v > last + 1e-6;
            if up && !rising {
                count += 1;
            }
            if (v - last).abs() > 1e-6 {
                rising = up;
            }
            last = v;
            t += 0.025;
        }
        count
    }

    #[test]
    fn live_breathing_quickens_with_activation_and_waits_for_pauses() {
        let (_, s) = signs();
        let b = &s.breathing;
        let calm = live_breaths(b, -80.0, 60.0);
        let rest = live_breaths(b, 0.0, 60.0);
        let excited = live_breaths(b, 80.0, 60.0);
        assert!((8..=11).contains(&calm), "{calm} a minute when calm");
        assert!((13..=15).contains(&rest), "{rest} a minute at rest");
        assert!(excited >= 22, "{excited} a minute when excited");
        // Speech 1-4 s and 4.6-8 s: in-breaths only before 1 s and in the pause.
        let speech = [(1.0, 4.0), (4.6, 8.0)];
        let mut live = LiveBreathing::new();
        let mut last = 0.0f32;
        let mut t = 0.0;
        let mut rose_in_pause = false;
        while t < 10.0 {
            let v = live.update(b, t, 0.0, &speech);
            assert!((v - last).abs() < 0.15, "no jump at {t}: {last} -> {v}");
            let speaking = speech.iter().any(|&(s, e)| t > s + 0.03 && t < e);
            if speaking {
                assert!(v <= last + 1e-6, "no in-breath mid-phrase at {t}");
            }
            if t > 4.0 && t < 4.6 && v > last + 1e-3 {
                rose_in_pause = true;
            }
            last = v;
            t += 0.025;
        }
        assert!(rose_in_pause, "a breath in the pause");
    }

    #[test]
    fn bad_data_is_an_error_naming_the_file() {
        let m = EmotionModel::builtin().expect("test data");
        let bad = BUILTIN_BODILY.replace("word = \"shy\"", "word = \"shyy\"");
        let e = BodilySigns::from_toml(&bad, &m.lexicon)
            .expect_err("an error")
            .to_string();
        assert!(
            e.contains("emotions/bodily.toml") && e.contains("shyy"),
            "{e}"
        );
        let bad = BUILTIN_BODILY.replace(
            "rate_bpm = [8.0, 14.0, 26.0]",
            "rate_bpm = [8.0, -1.0, 26.0]",
        );
        assert!(BodilySigns::from_toml(&bad, &m.lexicon).is_err());
    }
}
