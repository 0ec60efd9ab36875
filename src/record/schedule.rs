//! Video frame times on the 40 Hz simulation time-line.
//!
//! The simulation steps every 25 ms and each state carries the time it represents, the end of
//! its step (the step that ends at T is driven by the controls of T); a video frame at time t
//! shows the interpolation of the two states around it: those at k · 25 ms, k = ⌊t / 25 ms⌋,
//! and (k + 1) · 25 ms, with weight α = t / 25 ms − k on the later one. Frame i of a video at `fps` frames per second lies at t = i / fps, so a recording of
//! duration d has ⌈d · fps⌉ frames (at least one) and its last frame lies within one frame of
//! the end of the audio.

/// The simulation's fixed step, seconds.
pub const SIM_STEP_S: f64 = 0.025;

/// Where one video frame falls between simulation states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameTime {
    /// Frame number from 0.
    pub index: u64,
    /// Its time, seconds.
    pub time_s: f64,
    /// The earlier simulation state: the one at `step` · 25 ms (after `step` steps).
    pub step: u64,
    /// Weight of the state at (`step` + 1) · 25 ms, in [0, 1).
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

/// Frame `index` at `fps`.
pub fn frame_time(index: u64, fps: u32) -> FrameTime {
    let fps = fps.max(1);
    // Exact rational arithmetic in whole microseconds so that frames fall on steps exactly
    // when they should (e.g. 40 fps: every frame is a step).
    let t_us = index as u128 * 1_000_000 / u128::from(fps);
    let step_us = 25_000u128;
    let step = (t_us / step_us) as u64;
    let alpha = ((t_us % step_us) as f64 / step_us as f64) as f32;
    FrameTime {
        index,
        time_s: t_us as f64 / 1e6,
        step,
        alpha,
    }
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
        let f = frame_time(1, 25); // 40 ms
        assert_eq!(f.step, 1);
        assert!((f.alpha - 0.6).abs() < 1e-6);
        let f = frame_time(3, 40); // 75 ms: exactly step 3
        assert_eq!(f.step, 3);
        assert_eq!(f.alpha, 0.0);
        // Frame 49 at 1.96 s lies between states 78 and 79.
        let f = frame_time(49, 25);
        assert_eq!(f.step, 78);
        assert!((f.alpha - 0.4).abs() < 1e-6);
    }
}
