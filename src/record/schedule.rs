//! Video frame times on the simulation's time-line.
//!
//! The simulation steps every Δ = [`Simulator::dt`] (25 ms, from `assets/head/physics.toml`)
//! and each state carries the time it represents, the end of its step (the step that ends at T
//! is driven by the controls of T); a video frame at time t shows the interpolation of the two
//! states around it: those at k · Δ, k = ⌊t / Δ⌋, and (k + 1) · Δ, with weight α = t / Δ − k on
//! the later one. Frame i of a video at `fps` frames per second lies at t = i / fps, so a
//! recording of duration d has ⌈d · fps⌉ frames (at least one) and its last frame lies within
//! one frame of the end of the audio.
//!
//! The step is the simulator's own; [`SimStep::of`] refuses, by name, a simulator whose step is
//! not the one the animation is made for ([`crate::animation::STEP_MS`]: its closures hold for
//! at least half a step, its time-line has a frame per step), so an edited `physics.toml`
//! cannot desynchronise a recording.

use super::RecordError;
use crate::animation::STEP_MS;
use crate::face::Simulator;

/// The simulation's fixed step as a recording uses it: in whole microseconds, so that frames
/// fall on steps exactly when they should.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimStep {
    micros: u64,
}

impl SimStep {
    /// The step of `sim`, checked against the animation's.
    pub fn of(sim: &Simulator) -> Result<SimStep, RecordError> {
        SimStep::from_seconds(sim.dt())
    }

    /// A step of `seconds`, checked against the animation's ([`RecordError::StepMismatch`]).
    pub fn from_seconds(seconds: f64) -> Result<SimStep, RecordError> {
        let ms = seconds * 1e3;
        if !(ms.is_finite() && (ms - STEP_MS).abs() < 1e-9) {
            return Err(RecordError::StepMismatch {
                simulation_ms: ms,
                animation_ms: STEP_MS,
            });
        }
        Ok(SimStep {
            micros: (seconds * 1e6).round() as u64,
        })
    }

    /// The step in seconds.
    pub fn seconds(self) -> f64 {
        self.micros as f64 / 1e6
    }

    /// The step in milliseconds.
    pub fn millis(self) -> f64 {
        self.micros as f64 / 1e3
    }

    /// Frame `index` at `fps`.
    pub fn frame_time(self, index: u64, fps: u32) -> FrameTime {
        let fps = fps.max(1);
        // Exact rational arithmetic in whole microseconds so that frames fall on steps exactly
        // when they should (e.g. 40 fps: every frame is a step).
        let t_us = index as u128 * 1_000_000 / u128::from(fps);
        let step_us = u128::from(self.micros.max(1));
        let step = (t_us / step_us) as u64;
        let alpha = ((t_us % step_us) as f64 / step_us as f64) as f32;
        FrameTime {
            index,
            time_s: t_us as f64 / 1e6,
            step,
            alpha,
        }
    }
}

/// Where one video frame falls between simulation states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameTime {
    /// Frame number from 0.
    pub index: u64,
    /// Its time, seconds.
    pub time_s: f64,
    /// The earlier simulation state: the one at `step` · Δ (after `step` steps).
    pub step: u64,
    /// Weight of the state at (`step` + 1) · Δ, in [0, 1).
    pub alpha: f32,
}

/// Number of frames of a recording lasting `duration_s` at `fps`.
pub fn frame_count(duration_s: f64, fps: u32) -> u64 {
    if !duration_s.is_finite() || duration_s <= 0.0 || fps == 0 {
        return 1;
    }
    // A tiny tolerance so that 2.0 s at 25 fps is 50 frames, not 51 from rounding noise.
    ((duration_s * f64::from(fps)) - 1e-9).ceil().max(1.0) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_seconds_at_25_fps_is_50_frames() {
        assert_eq!(frame_count(2.0, 25), 50);
        assert_eq!(frame_count(2.01, 25), 51);
        assert_eq!(frame_count(0.0, 30), 1);
        assert_eq!(frame_count(f64::NAN, 30), 1);
    }

    #[test]
    fn frames_fall_between_the_right_steps() {
        let s = SimStep::from_seconds(STEP_MS / 1e3).expect("the animation step");
        assert_eq!(s.millis(), 25.0);
        let f = s.frame_time(1, 25); // 40 ms
        assert_eq!(f.step, 1);
        assert!((f.alpha - 0.6).abs() < 1e-6);
        let f = s.frame_time(3, 40); // 75 ms: exactly step 3
        assert_eq!(f.step, 3);
        assert_eq!(f.alpha, 0.0);
        // Frame 49 at 1.96 s lies between states 78 and 79.
        let f = s.frame_time(49, 25);
        assert_eq!(f.step, 78);
        assert!((f.alpha - 0.4).abs() < 1e-6);
    }

    #[test]
    fn a_step_other_than_the_animations_is_refused_by_name() {
        for bad in [0.02, 0.0251, 0.0, -0.025, f64::NAN, f64::INFINITY] {
            let e = SimStep::from_seconds(bad).expect_err("refused");
            assert!(matches!(e, RecordError::StepMismatch { .. }), "{bad}: {e}");
        }
        let e = SimStep::from_seconds(0.02)
            .expect_err("refused")
            .to_string();
        assert!(e.contains("20 ms") && e.contains("25 ms"), "{e}");
    }
}
