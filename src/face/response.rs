//! The face's response time: how long the simulated skin takes to follow its controls.
//!
//! The mandible, eyes and tongue are rigid and go where their controls say at once; the skin
//! is a damped mass-spring network and follows a control only over some tens of milliseconds.
//! Lip sync compensates this by asking for each shape that much earlier (the leads in
//! `assets/visemes.toml`), and this module measures how much that is.
//!
//! The measure is a **step response**: from a face settled under one set of controls, the
//! controls jump to another set and stay there; after each 25 ms step the positions of some
//! landmarks (by default [`MOUTH_LANDMARKS`]) are compared with where they started and where
//! they end up. Their *progress* is the share of the way they have come, projected on the
//! whole way (so sideways wobble does not count), 0 at the jump and 1 at the end:
//!
//! ```text
//! y(t) = Σ_i (p_i(t) − p_i(0)) · (p_i(∞) − p_i(0)) / Σ_i |p_i(∞) − p_i(0)|²
//! ```
//!
//! Its **delay** is the area between the ideal response (a jump to 1) and the skin's:
//! `∫ (1 − y(t)) dt`, the first moment of the impulse response, which for a pure delay is that
//! delay and for any response the shift that lines a slowly varying input up with the output
//! best. The integral runs over the states linearly interpolated between steps, as the
//! renderer draws them. The convention of the steps is the one every caller uses: the step
//! that ends at time T is driven by the controls of time T, so the state after the first step
//! (t = 25 ms) already has the new controls. A control sampled every step and interpolated
//! linearly has no delay of its own, but a jump between two samples is seen as a ramp over the
//! step, so the ideal jump is taken half a step after the last state with the old controls:
//! a rigid part (or a skin that followed at once) has delay 0.
//!
//! ```
//! use std::sync::Arc;
//! use talking_head::controls::{Control, FaceControls};
//! use talking_head::face::{response, HeadModel, Simulator};
//! let head = Arc::new(HeadModel::builtin().unwrap());
//! let mut sim = Simulator::new(head).unwrap();
//! let rest = FaceControls::neutral();
//! let open = rest.with(Control::JawOpen, 0.4);
//! let r = response::step_response(&mut sim, &rest, &open, response::MOUTH_LANDMARKS, 0.5, 1.0)
//!     .unwrap();
//! assert!(r.travel_mm > 2.0, "the mouth opens");
//! assert!(r.delay_ms() > 0.0 && r.delay_ms() < 200.0);
//! ```

use super::{FaceError, FaceState, Simulator};
use crate::controls::{Control, FaceControls};
use glam::Vec3;

/// The landmarks around the mouth whose motion is what a viewer reads as the mouth's shape.
pub const MOUTH_LANDMARKS: &[&str] = &[
    "upper_lip_mid",
    "lower_lip_mid",
    "upper_lip_margin",
    "lower_lip_margin",
    "mouth_corner_l",
    "mouth_corner_r",
];

/// The skin's answer to one jump of the controls.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// The step, ms.
    pub step_ms: f64,
    /// Progress after each step: `progress[k]` at `k · step_ms` after the jump (`progress[0]`
    /// is 0, the face before the jump).
    pub progress: Vec<f64>,
    /// How far the landmarks moved in all from start to end (root of the summed squares), mm.
    pub travel_mm: f32,
}

impl StepResponse {
    /// The delay, ms: `∫ (1 − y) dt` over the linearly interpolated progress, from half a step
    /// after the last state before the jump.
    pub fn delay_ms(&self) -> f64 {
        let area: f64 = self
            .progress
            .windows(2)
            .map(|w| self.step_ms * (1.0 - 0.5 * (w[0] + w[1])))
            .sum();
        area - 0.5 * self.step_ms
    }

    /// The phase delay at a modulation frequency, ms: how late a slow sinusoidal motion of the
    /// controls at `hz` comes out on the skin (the phase of the response's transfer function
    /// over its angular frequency). Taken from the step response: the interpolated progress is
    /// the step response of a piecewise-constant impulse response, whose transfer function at
    /// ω, with time counted as in [`StepResponse::delay_ms`], is Σ_k (y_{k+1} − y_k)·e^{−iωkΔ}
    /// times a real factor.
    pub fn phase_delay_ms(&self, hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * hz / 1000.0;
        let (mut re, mut im) = (0.0, 0.0);
        for (k, d) in self.progress.windows(2).enumerate() {
            let inc = d[1] - d[0];
            let phase = w * k as f64 * self.step_ms;
            re += inc * phase.cos();
            im -= inc * phase.sin();
        }
        -im.atan2(re) / w
    }

    /// When the progress first reaches `level` (0-1), ms after the jump (counted like
    /// [`StepResponse::delay_ms`], from half a step after the last state before it),
    /// interpolated between steps; `None` if it never does.
    pub fn time_to(&self, level: f64) -> Option<f64> {
        self.progress.windows(2).enumerate().find_map(|(k, w)| {
            (w[1] >= level && w[0] < level).then(|| {
                let x = (level - w[0]) / (w[1] - w[0]);
                (k as f64 + x - 0.5) * self.step_ms
            })
        })
    }
}

/// Landmark positions of a state, metres.
fn positions(
    sim: &Simulator,
    state: &FaceState,
    names: &[&str],
    out: &mut Vec<Vec3>,
) -> Result<(), FaceError> {
    out.clear();
    for n in names {
        out.push(state.landmark(sim.head(), n).ok_or_else(|| {
            FaceError::Geometry(format!("the head has no landmark `{n}` to measure"))
        })?);
    }
    Ok(())
}

/// The step response of the skin to a jump of the controls from `from` to `to`: the face
/// settles `settle_s` seconds from rest under `from`, then `to` holds for `record_s` seconds
/// (long enough for the skin to come to rest: its end is taken as where it goes). If the
/// landmarks do not move at all, the response has no travel and no delay.
pub fn step_response(
    sim: &mut Simulator,
    from: &FaceControls,
    to: &FaceControls,
    landmarks: &[&str],
    settle_s: f64,
    record_s: f64,
) -> Result<StepResponse, FaceError> {
    let step_s = sim.dt();
    let steps = |s: f64| (s / step_s).round().max(1.0) as usize;
    let mut state = sim.rest_state();
    for _ in 0..steps(settle_s) {
        sim.step(&mut state, from);
    }
    let mut start = Vec::new();
    positions(sim, &state, landmarks, &mut start)?;
    let mut track = vec![start.clone()];
    let mut p = Vec::new();
    for _ in 0..steps(record_s) {
        sim.step(&mut state, to);
        positions(sim, &state, landmarks, &mut p)?;
        track.push(p.clone());
    }
    let end = track.last().cloned().unwrap_or_default();
    let way: Vec<Vec3> = end.iter().zip(&start).map(|(e, s)| *e - *s).collect();
    let norm: f32 = way.iter().map(|w| w.length_squared()).sum();
    if norm.is_nan() || norm <= 0.0 {
        // Nothing moved: a response with no travel (and, by convention, no delay).
        let mut progress = vec![1.0; track.len()];
        progress[0] = 0.0;
        return Ok(StepResponse {
            step_ms: step_s * 1000.0,
            progress,
            travel_mm: 0.0,
        });
    }
    let progress = track
        .iter()
        .map(|ps| {
            let along: f32 = ps
                .iter()
                .zip(&start)
                .zip(&way)
                .map(|((p, s), w)| (*p - *s).dot(*w))
                .sum();
            f64::from(along / norm)
        })
        .collect();
    Ok(StepResponse {
        step_ms: step_s * 1000.0,
        progress,
        travel_mm: norm.sqrt() * 1000.0,
    })
}

/// How one control's skin follows it (with its mirror image, when the pair is measured as
/// one): opening (from the base to `amount`) and closing (back).
#[derive(Debug, Clone, PartialEq)]
pub struct ControlResponse {
    /// The controls stepped together (one control, or both sides of a pair).
    pub controls: Vec<Control>,
    /// The value stepped to and from.
    pub amount: f32,
    /// From the base to `amount`.
    pub on: StepResponse,
    /// From `amount` back to the base.
    pub off: StepResponse,
}

impl ControlResponse {
    /// The mean of both directions' delays, ms (speech opens and closes the mouth alike).
    pub fn delay_ms(&self) -> f64 {
        0.5 * (self.on.delay_ms() + self.off.delay_ms())
    }

    /// How far the mouth moves, both ways together, mm (the control's weight in its channel).
    pub fn travel_mm(&self) -> f32 {
        self.on.travel_mm + self.off.travel_mm
    }
}

/// Seconds the face settles before a jump, and is recorded after it.
const SETTLE_S: f64 = 0.75;
const RECORD_S: f64 = 1.25;

/// Measures controls stepped together both ways, from the face settled under `base` (the
/// other controls as they are there).
pub fn control_response(
    sim: &mut Simulator,
    base: &FaceControls,
    controls: &[Control],
    amount: f32,
) -> Result<ControlResponse, FaceError> {
    let mut on_controls = *base;
    for &c in controls {
        on_controls.set(c, c.clamp(amount));
    }
    let on = step_response(sim, base, &on_controls, MOUTH_LANDMARKS, SETTLE_S, RECORD_S)?;
    let off = step_response(sim, &on_controls, base, MOUTH_LANDMARKS, SETTLE_S, RECORD_S)?;
    Ok(ControlResponse {
        controls: controls.to_vec(),
        amount,
        on,
        off,
    })
}

/// The response of a group of controls that lip sync moves together (a channel: the jaw, the
/// lips, the corners).
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelResponse {
    /// Each control's (or pair's) response.
    pub controls: Vec<ControlResponse>,
}

impl ChannelResponse {
    /// The channel's delay, ms: the mean of its controls' delays weighted by how far each
    /// moves the mouth (a control that hardly shows counts little); 0 if none moves it.
    pub fn delay_ms(&self) -> f64 {
        self.weighted(&|c| c.delay_ms())
    }

    /// The channel's delay for controls moving away from rest (to their targets), ms,
    /// weighted as [`ChannelResponse::delay_ms`].
    pub fn rise_delay_ms(&self) -> f64 {
        self.weighted(&|c| c.on.delay_ms())
    }

    /// The channel's delay for controls coming back to rest, ms.
    pub fn fall_delay_ms(&self) -> f64 {
        self.weighted(&|c| c.off.delay_ms())
    }

    fn weighted(&self, delay: &dyn Fn(&ControlResponse) -> f64) -> f64 {
        let (mut sum, mut weight) = (0.0, 0.0);
        for c in &self.controls {
            let w = f64::from(c.travel_mm());
            sum += w * delay(c);
            weight += w;
        }
        if weight > 0.0 {
            sum / weight
        } else {
            0.0
        }
    }
}

/// What the stored lead is taken to be, beside the channel's delay, ms: the first-moment delay
/// is the lag of a slowly varying input; speech moves the mouth at 4-5 syllables a second, where
/// this skin's phase delay is some 30 ms shorter. The two end-to-end measures of the lip sync
/// disagree by that much too: the dark open-mouth pixels of a recording (`tests/lipsync_pixels.rs`)
/// see the mouth open at its first parting, 35 ms before the sound with the full delay as the
/// lead, while the simulated lip gap (`tests/lipsync_skin.rs`) is then on time. The lead is
/// the delay less this correction, which puts both within their ±20 ms.
pub const LEAD_CORRECTION_MS: f64 = 15.0;

impl ChannelResponse {
    /// The lead for controls moving away from rest, ms: their delay less
    /// [`LEAD_CORRECTION_MS`] (never negative).
    pub fn rise_lead_ms(&self) -> f64 {
        (self.rise_delay_ms() - LEAD_CORRECTION_MS).max(0.0)
    }

    /// The lead for controls coming back to rest, ms.
    pub fn fall_lead_ms(&self) -> f64 {
        (self.fall_delay_ms() - LEAD_CORRECTION_MS).max(0.0)
    }
}

/// Measures a channel: every control stepped from `base` to `amount(control)` and back, a
/// left/right pair of the channel together (as lip sync moves them).
pub fn channel_response(
    sim: &mut Simulator,
    base: &FaceControls,
    controls: &[Control],
    amount: &dyn Fn(Control) -> f32,
) -> Result<ChannelResponse, FaceError> {
    let mut groups: Vec<Vec<Control>> = Vec::new();
    for &c in controls {
        if groups.iter().any(|g| g.contains(&c)) {
            continue;
        }
        let m = c.mirror();
        if m != c && controls.contains(&m) {
            groups.push(vec![c, m]);
        } else {
            groups.push(vec![c]);
        }
    }
    let controls = groups
        .iter()
        .map(|g| control_response(sim, base, g, amount(g[0])))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ChannelResponse { controls })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_of_known_responses() {
        // Following at once (a rigid part): no delay.
        let r = StepResponse {
            step_ms: 25.0,
            progress: vec![0.0, 1.0, 1.0, 1.0],
            travel_mm: 1.0,
        };
        assert!(r.delay_ms().abs() < 1e-9);
        assert_eq!(r.time_to(0.5), Some(0.0));
        // One step later: 25 ms.
        let r = StepResponse {
            progress: vec![0.0, 0.0, 1.0, 1.0],
            ..r
        };
        assert!((r.delay_ms() - 25.0).abs() < 1e-9);
        assert_eq!(r.time_to(0.5), Some(25.0));
        assert_eq!(r.time_to(2.0), None);
        // Halfway after one step, the rest after two: 12.5 ms.
        let r = StepResponse {
            progress: vec![0.0, 0.5, 1.0, 1.0],
            ..r
        };
        assert!((r.delay_ms() - 12.5).abs() < 1e-9);
    }
}
