//! Visemes as data and the Cohen-Massaro coarticulation model over them.
//!
//! [`VisemeTable`] is read from `assets/visemes.toml` (or a user file of the same form): for
//! every phone its targets on the lip-sync controls and its dominance parameters. [`LipSync`]
//! evaluates, for one control p at time t, the normalised sum of REFERENCE §8
//!
//! ```text
//! a_p(t) = Σ_s D_sp(t) · T_sp / Σ_s D_sp(t),   D_sp(τ) = α_sp · exp(-θ_sp · |τ|^c)
//! ```
//!
//! (the paper's printed equation 1 lacks the sum in the denominator), over the segments whose
//! centres lie within the table's horizon of t only, and then applies the closure guarantee:
//! around the centre of a bilabial (or labiodental) the lips are held at the closure's limits,
//! so coarticulation with open neighbours can never wash a /p/ out.
//!
//! ```
//! use talking_head::animation::visemes::{LipSync, VisemeTable};
//! use talking_head::controls::Control;
//! use talking_head::speech::{Phone, Segment};
//! let table = VisemeTable::builtin().unwrap();
//! let segs = vec![
//!     Segment::new(Phone::Aa, 0.0, 300.0),
//!     Segment::new(Phone::P, 300.0, 80.0),
//!     Segment::new(Phone::Aa, 380.0, 300.0),
//! ];
//! let lips = LipSync::new(table, &segs);
//! let open = lips.sample(120.0);
//! let closed = lips.sample(340.0);
//! assert!(open.get(Control::JawOpen) > 0.4);
//! assert_eq!(closed.get(Control::JawOpen), 0.0);
//! ```

use super::AnimationError;
use crate::controls::{Control, FaceControls};
use crate::speech::{Phone, Segment};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

/// The built-in viseme table's text.
pub const BUILTIN_VISEMES: &str = include_str!("../../assets/visemes.toml");

/// The dominance function of one segment on one control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dominance {
    /// Magnitude α at the segment's centre.
    pub alpha: f64,
    /// Rate θ (per ms^c) before the centre.
    pub theta_anticipation: f64,
    /// Rate θ (per ms^c) after the centre.
    pub theta_carryover: f64,
    /// Exponent c.
    pub c: f64,
}

impl Dominance {
    /// D(τ) for τ = t - centre in ms.
    pub fn at(&self, tau_ms: f64) -> f64 {
        let theta = if tau_ms < 0.0 {
            self.theta_anticipation
        } else {
            self.theta_carryover
        };
        self.alpha * (-theta * tau_ms.abs().powf(self.c)).exp()
    }
}

/// A constraint on the lips that coarticulation cannot wash out.
#[derive(Debug, Clone, PartialEq)]
pub struct Closure {
    /// Its name in the data (`lips`, `teeth`).
    pub name: String,
    /// Fraction of the segment around its centre that is held.
    pub core: f64,
    /// How much earlier than the core the hold starts, ms (the face needs a moment to close).
    pub lead_ms: f64,
    /// How much later than the core the hold ends, ms: the response leads move the whole
    /// mouth earlier, the release too, and the skin parts sooner than it closes.
    pub lag_ms: f64,
    /// The shortest hold a control gets when its two directions' leads shorten it, ms
    /// ([`Closure::timed_slack`]).
    pub min_hold_ms: f64,
    /// Controls held at or below a value (those that would open the lips).
    pub at_most: Vec<(Control, f32)>,
    /// Controls held at or above a value (those that close them).
    pub at_least: Vec<(Control, f32)>,
    /// How fast the held controls may come to their limits before the hold, in control units
    /// per ms: before the hold they may lie this much per ms of the time left beyond them.
    pub closing_per_ms: f64,
    /// How fast they may leave the limits after the hold, in control units per ms.
    pub opening_per_ms: f64,
}

/// Slack at or beyond which a hold constrains nothing: a closure may only hold controls whose
/// range is at most this wide (the table refuses others).
pub const HOLD_REACH: f32 = 1.0;

impl Closure {
    /// How far the held controls may be beyond the limits at t (control units): 0 inside the
    /// hold (the middle `core` fraction of the segment, but at least half a 25 ms step either
    /// side of the centre so a sampled frame always falls in it, starting `lead_ms` early and
    /// ending `lag_ms` late), growing at the closing speed before it and the opening speed
    /// after it. So the mouth closes for the segment and opens after it as fast as the face
    /// moves, and no faster: a short vowel between two bilabials still opens, and a control
    /// never jumps.
    pub fn slack(&self, t: f64, centre: f64, duration: f64) -> f32 {
        let half = (duration * self.core / 2.0).max(super::STEP_MS / 2.0);
        self.ramp(t, centre - half - self.lead_ms, centre + half + self.lag_ms)
    }

    /// The slack at t of a hold from `start` to `end` (ms): 0 inside, growing at the closing
    /// speed before it and the opening speed after it.
    fn ramp(&self, t: f64, start: f64, end: f64) -> f32 {
        let slack = if t < start {
            (start - t) * self.closing_per_ms
        } else if t > end {
            (t - end) * self.opening_per_ms
        } else {
            0.0
        };
        (slack as f32).min(HOLD_REACH)
    }

    /// [`Closure::slack`] for one control planned `approach_lead` ms early while it moves
    /// toward the closure's limit and `leave_lead` ms early while it moves away (ms, on lip
    /// sync's own time): the hold starts `approach_lead` and ends `leave_lead` before the
    /// plain one. A hold that this shortens below `min_hold_ms` is widened equally at both
    /// ends to it, so the skin has time to meet: the hold of a short bilabial stays what it
    /// is with one lead (the mean of the two), that of a long one closes later and opens
    /// sooner.
    pub fn timed_slack(
        &self,
        t: f64,
        approach_lead: f64,
        leave_lead: f64,
        centre: f64,
        duration: f64,
    ) -> f32 {
        let half = (duration * self.core / 2.0).max(super::STEP_MS / 2.0);
        let start = centre - half - self.lead_ms - approach_lead;
        let end = centre + half + self.lag_ms - leave_lead;
        let pad = ((self.min_hold_ms - (end - start)) / 2.0).max(0.0);
        self.ramp(t, start - pad, end + pad)
    }

    /// The limit the closure holds `ctl` to, if it holds it: the value and whether it is an
    /// upper bound (a control that would open the lips) or a lower one (one that closes them).
    /// A control with both (the sphincter) gets its upper one: its lower one is already timed
    /// by [`Animator::sample`](super::Animator::sample)'s choice of the move that is due, from
    /// combinations that each hold it (though without `min_hold_ms`; holding both here moved
    /// the skin's lip gap in sadness 5 ms later, outside `tests/lipsync_skin.rs`'s window).
    pub fn limit_of(&self, ctl: Control) -> Option<(f32, bool)> {
        if let Some(&(_, v)) = self.at_most.iter().find(|(c, _)| *c == ctl) {
            return Some((v, true));
        }
        self.at_least
            .iter()
            .find(|(c, _)| *c == ctl)
            .map(|&(_, v)| (v, false))
    }

    /// Holds `c` within `slack` of the closure's limits (0: at them).
    pub fn apply(&self, c: &mut FaceControls, slack: f32) {
        if slack >= HOLD_REACH {
            return;
        }
        for &(ctl, lim) in &self.at_most {
            let v = c.get(ctl);
            if v > lim + slack {
                c.set(ctl, lim + slack);
            }
        }
        for &(ctl, lim) in &self.at_least {
            let v = c.get(ctl);
            if v < lim - slack {
                c.set(ctl, lim - slack);
            }
        }
    }
}

/// A group of lip-sync controls whose skin follows them with about the same delays (the jaw,
/// the lips, the corners), and the leads that compensate them: lip sync asks for the
/// channel's shape earlier, so that the simulated skin, not the control, meets the sound.
/// The skin follows a control moving away from rest (the jaw dropping, the sphincter
/// tightening) with another delay than one coming back, so each direction has its own lead.
/// Measured from the simulation's step responses (`face::response`; the leads in
/// `assets/visemes.toml` are derived by `examples/face_lag.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct LeadChannel {
    /// Its name in the data (`jaw`, `lips`, `corners`).
    pub name: String,
    /// The lip-sync controls in it.
    pub controls: Vec<Control>,
    /// How much earlier a control's move away from rest is planned, ms.
    pub rise_lead_ms: f64,
    /// How much earlier its move back toward rest is planned, ms.
    pub fall_lead_ms: f64,
}

impl LeadChannel {
    /// The mean of both directions' leads, ms: how much earlier the channel's controls are
    /// planned on average, and where the middle of a closure's hold of one of them lies
    /// (its start moves by one lead, its end by the other; [`Closure::timed_slack`]).
    pub fn lead_ms(&self) -> f64 {
        0.5 * (self.rise_lead_ms + self.fall_lead_ms)
    }
}

/// One phone's viseme.
#[derive(Debug, Clone, PartialEq)]
pub struct Viseme {
    /// Target value of every lip-sync control (indexed like [`VisemeTable::controls`]).
    pub targets: Vec<f32>,
    /// Dominance on every lip-sync control (same indexing).
    pub dominance: Vec<Dominance>,
    /// Index into [`VisemeTable::closures`], if the phone has a closure.
    pub closure: Option<usize>,
}

/// Every phone's viseme, the lip-sync controls and the model's global settings.
#[derive(Debug, Clone, PartialEq)]
pub struct VisemeTable {
    /// The controls lip sync drives (every control any viseme names), in inventory order.
    pub controls: Vec<Control>,
    /// One viseme per phone, indexed by the phone's position in [`Phone::ALL`].
    pub visemes: Vec<Viseme>,
    /// The closures the visemes refer to.
    pub closures: Vec<Closure>,
    /// Shift of the articulation against the audio, ms (positive: the face leads).
    pub lead_ms: f64,
    /// The response channels and their leads (on top of `lead_ms`); lip-sync controls in no
    /// channel (the tongue, drawn rigidly from its controls) have no lead of their own.
    pub channels: Vec<LeadChannel>,
    /// Segments whose centres are farther than this from t are not evaluated.
    pub horizon_ms: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDoc {
    lead_ms: f64,
    horizon_ms: f64,
    #[serde(default)]
    closures: BTreeMap<String, FileClosure>,
    #[serde(default)]
    channels: BTreeMap<String, FileChannel>,
    phone: BTreeMap<String, FileViseme>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileChannel {
    controls: Vec<String>,
    rise_lead_ms: f64,
    fall_lead_ms: f64,
}

/// The largest lead a channel may have, ms (a face slower than this would need more than a
/// lead to speak).
pub const MAX_CHANNEL_LEAD_MS: f64 = 300.0;

/// The longest `min_hold_ms` a closure may ask for, ms (longer, it would keep the lips shut
/// through the vowels around a bilabial).
pub const MAX_HOLD_MS: f64 = 200.0;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileClosure {
    core: f64,
    #[serde(default)]
    lead_ms: f64,
    #[serde(default)]
    lag_ms: f64,
    #[serde(default)]
    min_hold_ms: f64,
    #[serde(default)]
    at_most: BTreeMap<String, f32>,
    #[serde(default)]
    at_least: BTreeMap<String, f32>,
    closing_per_s: f64,
    opening_per_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileViseme {
    alpha: f64,
    theta_anticipation: f64,
    theta_carryover: f64,
    c: f64,
    #[serde(default)]
    closure: Option<String>,
    #[serde(default)]
    targets: BTreeMap<String, f32>,
    #[serde(default)]
    alpha_of: BTreeMap<String, f64>,
}

/// The controls a data-file name stands for: one control, or both sides of a pair.
fn controls_named(name: &str) -> Option<Vec<Control>> {
    if let Some(c) = Control::from_name(name) {
        return Some(vec![c]);
    }
    let l = Control::from_name(&format!("{name}_l"))?;
    let r = Control::from_name(&format!("{name}_r"))?;
    Some(vec![l, r])
}

/// The viseme file being read, named in its errors.
struct DataFile<'a> {
    origin: &'a str,
}

impl DataFile<'_> {
    fn bad(&self, message: String) -> AnimationError {
        AnimationError::Data {
            file: self.origin.to_string(),
            message,
        }
    }

    /// The controls a name in the file stands for; `what` says where it stands.
    fn resolve(&self, name: &str, what: &str) -> Result<Vec<Control>, AnimationError> {
        controls_named(name).ok_or_else(|| {
            self.bad(format!(
                "{what}: unknown control `{name}`; did you mean {}?",
                crate::controls::suggest_controls(name).join(", ")
            ))
        })
    }

    /// The global times: usable numbers of ms, the horizon long enough to reach neighbours.
    fn check_times(&self, doc: &FileDoc) -> Result<(), AnimationError> {
        for (what, v) in [("lead_ms", doc.lead_ms), ("horizon_ms", doc.horizon_ms)] {
            if !v.is_finite() || (what != "lead_ms" && v < 0.0) {
                return Err(self.bad(format!("{what} = {v} is not a usable number of ms")));
            }
        }
        if doc.horizon_ms < 50.0 {
            return Err(self.bad(format!(
                "horizon_ms = {} is too short to reach the neighbouring segments (at least 50)",
                doc.horizon_ms
            )));
        }
        Ok(())
    }

    /// The closures, and the index of each by name.
    #[allow(clippy::type_complexity)]
    fn closures(
        &self,
        file: &BTreeMap<String, FileClosure>,
    ) -> Result<(Vec<Closure>, BTreeMap<String, usize>), AnimationError> {
        let mut closures = Vec::new();
        let mut closure_index = BTreeMap::new();
        for (name, fc) in file {
            for (what, v) in [("lead_ms", fc.lead_ms), ("lag_ms", fc.lag_ms)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(self.bad(format!(
                        "closure `{name}`: {what} = {v} must be a number ≥ 0"
                    )));
                }
            }
            if !(fc.min_hold_ms.is_finite() && (0.0..=MAX_HOLD_MS).contains(&fc.min_hold_ms)) {
                return Err(self.bad(format!(
                    "closure `{name}`: min_hold_ms = {} must be a number of ms from 0 to {MAX_HOLD_MS}",
                    fc.min_hold_ms
                )));
            }
            for (what, v) in [
                ("closing_per_s", fc.closing_per_s),
                ("opening_per_s", fc.opening_per_s),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(self.bad(format!(
                        "closure `{name}`: {what} = {v} must be a speed > 0 (control units per second)"
                    )));
                }
            }
            if !(0.0..=1.0).contains(&fc.core) {
                return Err(self.bad(format!(
                    "closure `{name}`: core = {} must be a fraction in [0, 1]",
                    fc.core
                )));
            }
            let limits = |bounds: &BTreeMap<String, f32>| -> Result<_, AnimationError> {
                let mut out = Vec::new();
                for (c, v) in bounds {
                    for ctl in self.resolve(c, &format!("closure `{name}`"))? {
                        let range = ctl.info().max - ctl.info().min;
                        if range > HOLD_REACH {
                            return Err(self.bad(format!(
                                "closure `{name}`: `{c}` ranges over {range}, more than a closure can hold ({HOLD_REACH})"
                            )));
                        }
                        out.push((ctl, ctl.clamp(*v)));
                    }
                }
                Ok(out)
            };
            let at_most = limits(&fc.at_most)?;
            let at_least = limits(&fc.at_least)?;
            closure_index.insert(name.clone(), closures.len());
            closures.push(Closure {
                name: name.clone(),
                core: fc.core,
                lead_ms: fc.lead_ms,
                lag_ms: fc.lag_ms,
                min_hold_ms: fc.min_hold_ms,
                at_most,
                at_least,
                closing_per_ms: fc.closing_per_s / 1000.0,
                opening_per_ms: fc.opening_per_s / 1000.0,
            });
        }
        Ok((closures, closure_index))
    }

    /// Every phone's entry by its position in [`Phone::ALL`] (each phone once, none missing),
    /// and the lip-sync controls: every control any viseme names.
    #[allow(clippy::type_complexity)]
    fn phones<'f>(
        &self,
        file: &'f BTreeMap<String, FileViseme>,
    ) -> Result<(BTreeMap<usize, &'f FileViseme>, Vec<Control>), AnimationError> {
        let mut named = std::collections::BTreeSet::new();
        let mut parsed: BTreeMap<usize, &FileViseme> = BTreeMap::new();
        for (name, v) in file {
            let phone: Phone = name.parse().map_err(|e: crate::speech::UnknownPhone| {
                self.bad(format!("[phone.{name}]: {e}"))
            })?;
            let i = Phone::ALL
                .iter()
                .position(|p| *p == phone)
                .unwrap_or_default();
            if parsed.insert(i, v).is_some() {
                return Err(self.bad(format!("phone `{phone}` is given twice")));
            }
            for c in v.targets.keys().chain(v.alpha_of.keys()) {
                named.extend(self.resolve(c, &format!("[phone.{name}]"))?);
            }
        }
        let missing: Vec<&str> = Phone::ALL
            .iter()
            .enumerate()
            .filter(|(i, _)| !parsed.contains_key(i))
            .map(|(_, p)| p.name())
            .collect();
        if !missing.is_empty() {
            return Err(self.bad(format!("no viseme for the phones {}", missing.join(", "))));
        }
        Ok((parsed, named.into_iter().collect()))
    }

    /// The response channels: lip-sync controls, each in one channel at most.
    fn channels(
        &self,
        file: &BTreeMap<String, FileChannel>,
        controls: &[Control],
    ) -> Result<Vec<LeadChannel>, AnimationError> {
        let mut channels = Vec::new();
        let mut owner: BTreeMap<Control, String> = BTreeMap::new();
        for (name, fc) in file {
            for (what, v) in [
                ("rise_lead_ms", fc.rise_lead_ms),
                ("fall_lead_ms", fc.fall_lead_ms),
            ] {
                if !(v.is_finite() && (0.0..=MAX_CHANNEL_LEAD_MS).contains(&v)) {
                    return Err(self.bad(format!(
                        "channel `{name}`: {what} = {v} must be a number of ms from 0 to {MAX_CHANNEL_LEAD_MS}"
                    )));
                }
            }
            let mut members = Vec::new();
            for c in &fc.controls {
                for ctl in self.resolve(c, &format!("channel `{name}`"))? {
                    if !controls.contains(&ctl) {
                        return Err(self.bad(format!(
                            "channel `{name}`: `{}` is not a lip-sync control (no viseme names it)",
                            ctl.name()
                        )));
                    }
                    if let Some(other) = owner.insert(ctl, name.clone()) {
                        return Err(self.bad(format!(
                            "`{}` is in both channels `{other}` and `{name}`",
                            ctl.name()
                        )));
                    }
                    members.push(ctl);
                }
            }
            channels.push(LeadChannel {
                name: name.clone(),
                controls: members,
                rise_lead_ms: fc.rise_lead_ms,
                fall_lead_ms: fc.fall_lead_ms,
            });
        }
        Ok(channels)
    }

    /// One phone's viseme: its targets and dominance on every lip-sync control, its closure.
    fn viseme(
        &self,
        phone: Phone,
        v: &FileViseme,
        controls: &[Control],
        closure_index: &BTreeMap<String, usize>,
    ) -> Result<Viseme, AnimationError> {
        let column = |c: Control| controls.iter().position(|x| *x == c).unwrap_or_default();
        let check = |what: &str, x: f64, lo: f64| {
            if x.is_finite() && x >= lo {
                Ok(())
            } else {
                Err(self.bad(format!(
                    "[phone.{phone}]: {what} = {x} must be a number ≥ {lo}"
                )))
            }
        };
        check("alpha", v.alpha, 0.0)?;
        check("theta_anticipation", v.theta_anticipation, 0.0)?;
        check("theta_carryover", v.theta_carryover, 0.0)?;
        check("c", v.c, 0.1)?;
        let base = Dominance {
            alpha: v.alpha,
            theta_anticipation: v.theta_anticipation,
            theta_carryover: v.theta_carryover,
            c: v.c,
        };
        let mut targets = vec![0.0f32; controls.len()];
        let mut dominance = vec![base; controls.len()];
        for (name, value) in &v.targets {
            for ctl in self.resolve(name, "")? {
                targets[column(ctl)] = ctl.clamp(*value);
            }
        }
        for (name, alpha) in &v.alpha_of {
            check(&format!("alpha_of.{name}"), *alpha, 0.0)?;
            for ctl in self.resolve(name, "")? {
                dominance[column(ctl)].alpha = *alpha;
            }
        }
        let closure = match &v.closure {
            None => None,
            Some(name) => Some(*closure_index.get(name).ok_or_else(|| {
                self.bad(format!(
                    "[phone.{phone}]: unknown closure `{name}`; the file defines {}",
                    closure_index.keys().cloned().collect::<Vec<_>>().join(", ")
                ))
            })?),
        };
        Ok(Viseme {
            targets,
            dominance,
            closure,
        })
    }
}

impl VisemeTable {
    /// The table built into the program (parsed once).
    pub fn builtin() -> Result<Arc<VisemeTable>, AnimationError> {
        static T: OnceLock<Result<Arc<VisemeTable>, AnimationError>> = OnceLock::new();
        T.get_or_init(|| {
            VisemeTable::from_toml(BUILTIN_VISEMES, "assets/visemes.toml").map(Arc::new)
        })
        .clone()
    }

    /// Reads a table; `origin` names the file in errors. Every phone of the phone set must
    /// have a viseme; unknown phones, controls and closures are errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<VisemeTable, AnimationError> {
        let file = DataFile { origin };
        let doc: FileDoc = toml::from_str(text).map_err(|e| file.bad(e.to_string()))?;
        file.check_times(&doc)?;
        let (closures, closure_index) = file.closures(&doc.closures)?;
        let (parsed, controls) = file.phones(&doc.phone)?;
        let channels = file.channels(&doc.channels, &controls)?;
        let mut visemes = Vec::with_capacity(Phone::ALL.len());
        for (i, v) in parsed {
            visemes.push(file.viseme(Phone::ALL[i], v, &controls, &closure_index)?);
        }
        Ok(VisemeTable {
            controls,
            visemes,
            closures,
            lead_ms: doc.lead_ms,
            channels,
            horizon_ms: doc.horizon_ms,
        })
    }

    /// The viseme of a phone.
    pub fn viseme(&self, phone: Phone) -> &Viseme {
        let i = Phone::ALL
            .iter()
            .position(|p| *p == phone)
            .unwrap_or_default();
        &self.visemes[i]
    }

    /// The response channel a control belongs to, if any.
    pub fn channel_of(&self, c: Control) -> Option<&LeadChannel> {
        self.channels.iter().find(|ch| ch.controls.contains(&c))
    }

    /// A typical value lip sync asks of a control: the mean of the non-zero targets the
    /// visemes give it (0 if none). The step responses that derive the leads step each control
    /// to this.
    pub fn typical_target(&self, c: Control) -> f32 {
        let Some(k) = self.controls.iter().position(|x| *x == c) else {
            return 0.0;
        };
        let (sum, n) = self
            .visemes
            .iter()
            .map(|v| v.targets[k])
            .filter(|t| *t > 0.0)
            .fold((0.0f32, 0u32), |(s, n), t| (s + t, n + 1));
        if n == 0 {
            0.0
        } else {
            sum / n as f32
        }
    }

    /// Whether lip sync drives this control.
    pub fn drives(&self, c: Control) -> bool {
        self.controls.contains(&c)
    }
}

/// A small weight of the rest position in every sum, so the face rests where no segment is
/// near (before and after speech) instead of dividing by zero.
const REST_DOMINANCE: f64 = 1e-4;

/// Lip sync of one run of segments.
#[derive(Debug, Clone)]
pub struct LipSync {
    table: Arc<VisemeTable>,
    /// (centre ms, start ms, end ms, phone) per segment, in time order.
    segments: Vec<(f64, f64, f64, Phone)>,
}

/// What lip sync gives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LipSample {
    /// The lip-sync controls' values (other controls are 0).
    pub controls: FaceControls,
    /// The tightest closure hold in force: its index into the table's closures and its slack
    /// (see [`Closure::slack`]; below [`HOLD_REACH`]).
    pub closure: Option<(usize, f32)>,
}

impl LipSample {
    /// A lip-sync control's value.
    pub fn get(&self, c: Control) -> f32 {
        self.controls.get(c)
    }
}

impl LipSync {
    /// Lip sync over segments timed on one time-line (start times in ms).
    pub fn new(table: Arc<VisemeTable>, segments: &[Segment]) -> LipSync {
        let mut segs: Vec<(f64, f64, f64, Phone)> = segments
            .iter()
            .filter(|s| s.duration_ms.is_finite() && s.start_ms.is_finite())
            .map(|s| {
                let d = s.duration_ms.max(0.0);
                (s.start_ms + d / 2.0, s.start_ms, s.start_ms + d, s.phone)
            })
            .collect();
        segs.sort_by(|a, b| a.0.total_cmp(&b.0));
        LipSync {
            table,
            segments: segs,
        }
    }

    /// The table in use.
    pub fn table(&self) -> &VisemeTable {
        &self.table
    }

    /// The phone under way at t (None outside the segments).
    pub fn phone_at(&self, t_ms: f64) -> Option<Phone> {
        self.segments
            .iter()
            .find(|s| s.1 <= t_ms && t_ms < s.2)
            .map(|s| s.3)
    }

    /// The segments whose centres lie within the horizon of t (indices).
    fn nearby(&self, t_ms: f64) -> std::ops::Range<usize> {
        let h = self.table.horizon_ms;
        let lo = self.segments.partition_point(|s| s.0 < t_ms - h);
        let hi = self.segments.partition_point(|s| s.0 <= t_ms + h);
        lo..hi.max(lo)
    }

    /// The lip-sync controls at t: the Cohen-Massaro normalised sum over nearby segments,
    /// then the closure holds.
    pub fn sample_full(&self, t_ms: f64) -> LipSample {
        let table = &*self.table;
        // The face leads the audio by lead_ms: at t it shows what the audio has at t + lead.
        let t = t_ms + table.lead_ms;
        let n = table.controls.len();
        let mut num = [0.0f64; crate::controls::CONTROL_COUNT];
        let mut den = [REST_DOMINANCE; crate::controls::CONTROL_COUNT];
        let range = self.nearby(t);
        for &(centre, _, _, phone) in &self.segments[range.clone()] {
            let v = table.viseme(phone);
            let tau = t - centre;
            for k in 0..n {
                let d = v.dominance[k].at(tau);
                num[k] += d * f64::from(v.targets[k]);
                den[k] += d;
            }
        }
        let mut out = FaceControls::neutral();
        for (k, &c) in table.controls.iter().enumerate() {
            out.set(c, (num[k] / den[k]) as f32);
        }
        // Closure guarantee.
        let mut tightest: Option<(usize, f32)> = None;
        for i in range {
            let (centre, start, end, phone) = self.segments[i];
            let Some(ci) = table.viseme(phone).closure else {
                continue;
            };
            let cl = &table.closures[ci];
            let slack = cl.slack(t, centre, end - start);
            if slack < HOLD_REACH {
                cl.apply(&mut out, slack);
                if tightest.is_none_or(|(_, s)| slack < s) {
                    tightest = Some((ci, slack));
                }
            }
        }
        LipSample {
            controls: out,
            closure: tightest,
        }
    }

    /// The lip-sync controls at t.
    pub fn sample(&self, t_ms: f64) -> FaceControls {
        self.sample_full(t_ms).controls
    }

    /// Holds control `ctl` of `c` (the face at t, ms on the audio's time-line) to every
    /// closure in force, planned `rise_lead` ms early while it moves away from rest and
    /// `fall_lead` ms early while it comes back: a control a closure holds down (the jaw)
    /// approaches its limit falling and leaves it rising, one it holds up (the sphincter)
    /// the other way round ([`Closure::timed_slack`]).
    pub fn hold_control(
        &self,
        c: &mut FaceControls,
        ctl: Control,
        t_ms: f64,
        rise_lead: f64,
        fall_lead: f64,
    ) {
        let table = &*self.table;
        let t = t_ms + table.lead_ms;
        // The horizon (hundreds of ms) reaches past any lead and hold.
        for i in self.nearby(t) {
            let (centre, start, end, phone) = self.segments[i];
            let Some(ci) = table.viseme(phone).closure else {
                continue;
            };
            let cl = &table.closures[ci];
            let Some((limit, upper)) = cl.limit_of(ctl) else {
                continue;
            };
            let (approach, leave) = if upper {
                (fall_lead, rise_lead)
            } else {
                (rise_lead, fall_lead)
            };
            let slack = cl.timed_slack(t, approach, leave, centre, end - start);
            if slack >= HOLD_REACH {
                continue;
            }
            let v = c.get(ctl);
            if upper && v > limit + slack {
                c.set(ctl, limit + slack);
            } else if !upper && v < limit - slack {
                c.set(ctl, limit - slack);
            }
        }
    }

    /// The closure holds in force at t (lip sync's own time, before any response lead), as
    /// (start of the held segment, ms, slack), in time order.
    pub fn holds(&self, t_ms: f64) -> Vec<(f64, f32)> {
        let table = &*self.table;
        let t = t_ms + table.lead_ms;
        self.nearby(t)
            .filter_map(|i| {
                let (centre, start, end, phone) = self.segments[i];
                let ci = table.viseme(phone).closure?;
                let slack = table.closures[ci].slack(t, centre, end - start);
                (slack < HOLD_REACH).then_some((start, slack))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Arc<VisemeTable> {
        VisemeTable::builtin().expect("built-in visemes")
    }

    #[test]
    fn every_phone_has_a_viseme_and_the_classes_do_what_they_should() {
        let t = table();
        assert_eq!(t.visemes.len(), Phone::ALL.len());
        let target = |p: Phone, c: Control| {
            let v = t.viseme(p);
            t.controls
                .iter()
                .position(|x| *x == c)
                .map_or(0.0, |k| v.targets[k])
        };
        for p in [Phone::P, Phone::B, Phone::M] {
            assert_eq!(
                t.closures[t.viseme(p).closure.expect("closure")].name,
                "lips"
            );
        }
        for p in [Phone::F, Phone::V] {
            assert_eq!(
                t.closures[t.viseme(p).closure.expect("closure")].name,
                "teeth"
            );
        }
        assert!(target(Phone::Aa, Control::JawOpen) > 2.0 * target(Phone::Iy, Control::JawOpen));
        assert!(target(Phone::Uw, Control::OrbicularisOris) > 0.5);
        assert!(target(Phone::Th, Control::TongueProtrude) > 0.3);
        assert!(target(Phone::Iy, Control::RisoriusL) > 0.3);
        assert_eq!(
            target(Phone::Iy, Control::RisoriusL),
            target(Phone::Iy, Control::RisoriusR)
        );
    }

    #[test]
    fn the_sum_is_normalised() {
        // Two identical vowels: the value is their target, whatever the dominances add up to.
        let segs = vec![
            Segment::new(Phone::Aa, 0.0, 100.0),
            Segment::new(Phone::Aa, 100.0, 100.0),
        ];
        let lips = LipSync::new(table(), &segs);
        let target = 0.55;
        for t in [50.0, 100.0, 150.0] {
            assert!((lips.sample(t).get(Control::JawOpen) - target).abs() < 1e-3);
        }
    }

    #[test]
    fn a_short_bilabial_between_open_vowels_still_closes() {
        let segs = vec![
            Segment::new(Phone::Aa, 0.0, 300.0),
            Segment::new(Phone::B, 300.0, 20.0),
            Segment::new(Phone::Aa, 320.0, 150.0),
        ];
        let lips = LipSync::new(table(), &segs);
        // The 25 ms step nearest the centre (310 ms), 300 ms, is held, and so is the centre.
        for t in [300.0, 310.0] {
            let s = lips.sample(t);
            assert_eq!(s.get(Control::JawOpen), 0.0, "{t}: {s:?}");
            assert!(s.get(Control::OrbicularisOris) >= 0.3, "{t}");
        }
        // Well before the closure's lead the vowel is open.
        assert!(lips.sample(100.0).get(Control::JawOpen) > 0.45);
    }

    #[test]
    fn a_short_vowel_between_bilabials_opens_the_jaw_as_fast_as_it_may_move() {
        // "…a bama…" at a fast rate: a 70 ms /ae/ between two 60 ms bilabials.
        let segs = vec![
            Segment::new(Phone::Aa, 0.0, 300.0),
            Segment::new(Phone::B, 300.0, 60.0),
            Segment::new(Phone::Ae, 360.0, 70.0),
            Segment::new(Phone::M, 430.0, 60.0),
            Segment::new(Phone::Aa, 490.0, 300.0),
        ];
        let t = table();
        let lips = LipSync::new(t.clone(), &segs);
        let jaw: Vec<f32> = (0..=790)
            .map(|ms| lips.sample(f64::from(ms)).get(Control::JawOpen))
            .collect();
        // Both bilabials are held shut at their centres.
        assert_eq!(jaw[330], 0.0);
        assert_eq!(jaw[460], 0.0);
        // The vowel between them opens the jaw (a fade as slow as an open vowel's kept it
        // under 0.03).
        let widest = jaw[360..430].iter().cloned().fold(0.0f32, f32::max);
        assert!(widest > 0.1, "the /ae/ opens the jaw by {widest:.3} only");
        // And no faster than the closure's opening speed: within a 25 ms step the jaw rises by
        // at most that speed's worth, and at every step at most 0.4 (no jump).
        let lips_closure = &t.closures[t.viseme(Phone::B).closure.expect("closure")];
        let rise = (lips_closure.opening_per_ms * crate::animation::STEP_MS) as f32;
        for k in 300..=490 {
            let d = jaw[k + 25] - jaw[k];
            assert!(d <= rise + 1e-4, "the jaw rises by {d:.3} from {k} ms");
        }
        for k in 0..jaw.len() - 25 {
            assert!((jaw[k + 25] - jaw[k]).abs() <= 0.4, "a jump at {k} ms");
        }
    }

    #[test]
    fn bad_tables_are_refused_with_the_reason() {
        let e = VisemeTable::from_toml(
            "lead_ms = 0.0\nhorizon_ms = 400.0\n[phone.aa]\nalpha = 1.0\ntheta_anticipation = 0.02\ntheta_carryover = 0.02\nc = 1.0\n",
            "x.toml",
        )
        .expect_err("incomplete");
        assert!(e.to_string().contains("no viseme for the phones ae"), "{e}");
        let bad_control = BUILTIN_VISEMES.replace("risorius = 0.2", "risorious = 0.2");
        let e = VisemeTable::from_toml(&bad_control, "x.toml").expect_err("typo");
        assert!(e.to_string().contains("unknown control `risorious`"), "{e}");
        let bad_closure = BUILTIN_VISEMES.replacen("closure = \"lips\"", "closure = \"lip\"", 1);
        let e = VisemeTable::from_toml(&bad_closure, "x.toml").expect_err("closure");
        assert!(e.to_string().contains("unknown closure `lip`"), "{e}");
        let eyes =
            BUILTIN_VISEMES.replacen("mentalis = 0.2 }", "mentalis = 0.2, eye_yaw = 0.0 }", 1);
        let e = VisemeTable::from_toml(&eyes, "x.toml").expect_err("a wide control");
        assert!(e.to_string().contains("`eye_yaw` ranges over"), "{e}");
        let stuck = BUILTIN_VISEMES.replacen("opening_per_s = 12.0", "opening_per_s = 0.0", 1);
        let e = VisemeTable::from_toml(&stuck, "x.toml").expect_err("no speed");
        assert!(
            e.to_string().contains("closure `lips`: opening_per_s = 0"),
            "{e}"
        );
        let long = BUILTIN_VISEMES.replacen("min_hold_ms = 80.0", "min_hold_ms = 500.0", 1);
        let e = VisemeTable::from_toml(&long, "x.toml").expect_err("a hold too long");
        assert!(
            e.to_string().contains("closure `lips`: min_hold_ms = 500"),
            "{e}"
        );
        // The jaw's channel comes first in the file.
        let jaw_fall = table()
            .channels
            .iter()
            .find(|c| c.name == "jaw")
            .map(|c| c.fall_lead_ms)
            .expect("the jaw's channel");
        let lead = BUILTIN_VISEMES.replacen(
            &format!("fall_lead_ms = {jaw_fall:.1}"),
            "fall_lead_ms = -1.0",
            1,
        );
        let e = VisemeTable::from_toml(&lead, "x.toml").expect_err("a negative lead");
        assert!(
            e.to_string().contains("channel `jaw`: fall_lead_ms = -1"),
            "{e}"
        );
    }

    /// Where a timed hold holds (slack 0), sampled every millisecond.
    fn held_span(slack: impl Fn(f64) -> f32) -> (f64, f64) {
        let held: Vec<f64> = (-400..=400)
            .map(f64::from)
            .filter(|&t| slack(t) == 0.0)
            .collect();
        (held[0], held[held.len() - 1])
    }

    #[test]
    fn a_hold_timed_by_two_leads_moves_its_ends_by_them_but_keeps_its_shortest_length() {
        let t = table();
        let lips = t.closures.iter().find(|c| c.name == "lips").expect("lips");
        // A long /p/ (150 ms): the plain hold, then the one of a control that approaches the
        // limit 20 ms early and leaves it 50 ms early.
        let (start, end) = held_span(|x| lips.slack(x, 0.0, 150.0));
        let (a, b) = held_span(|x| lips.timed_slack(x, 20.0, 50.0, 0.0, 150.0));
        assert_eq!((a, b), (start - 20.0, end - 50.0), "plain {start}..{end}");
        // Both ends still ramp at the closure's speeds (the span's ends are whole ms, within
        // 1 ms of the hold's).
        let before = f64::from(lips.timed_slack(a - 10.0, 20.0, 50.0, 0.0, 150.0));
        let k = lips.closing_per_ms;
        assert!((9.0 * k..=11.0 * k).contains(&before), "{before}");
        let after = f64::from(lips.timed_slack(b + 10.0, 20.0, 50.0, 0.0, 150.0));
        let k = lips.opening_per_ms;
        assert!((9.0 * k..=11.0 * k).contains(&after), "{after}");
        // A short /b/ (40 ms), whose hold the two leads would shorten below the minimum: it
        // lasts the minimum, centred where the shortened one was.
        let (a, b) = held_span(|x| lips.timed_slack(x, 20.0, 80.0, 0.0, 40.0));
        assert!((b - a - lips.min_hold_ms).abs() <= 1.0, "{a}..{b}");
        let (s, e) = held_span(|x| lips.slack(x, 0.0, 40.0));
        assert!(((a + b) / 2.0 - ((s - 20.0) + (e - 80.0)) / 2.0).abs() <= 1.0);
    }
}
