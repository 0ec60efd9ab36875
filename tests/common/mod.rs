//! Helpers shared by the tests: running the program ([`cli`]), the audio-visual sync measure
//! ([`av_sync`]), noise at a chosen signal-to-noise ratio ([`noise`]), a small
//! autocorrelation pitch tracker (kept here, not in
//! the library, so the synthesis branch's tracker can replace it) and builders for hand-made
//! segment runs.

#![allow(dead_code)]

pub mod av_sync;
pub mod cli;
pub mod noise;

use talking_head::emotion::EmotionPoint;
use talking_head::speech::{F0Target, Phone, Segment};

/// One pitch measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchFrame {
    /// Centre of the analysis window, ms.
    pub time_ms: f64,
    /// F0 in Hz, `None` where the frame is unvoiced.
    pub f0_hz: Option<f64>,
}

/// Pitch every `hop_ms` over windows of 40 ms by normalised autocorrelation between 50 and
/// 500 Hz, on the signal low-passed at 600 Hz (four one-pole stages), so that frication
/// noise does not hide voicing and the first harmonics dominate: a frame is voiced when its best normalised correlation exceeds 0.6
/// and it is not near-silent; the smallest lag within 10 % of the best correlation is taken
/// (to avoid octave-low errors), refined by parabolic interpolation.
pub fn track_pitch(samples: &[f32], fs: f64, hop_ms: f64) -> Vec<PitchFrame> {
    let win = (0.040 * fs) as usize;
    let hop = ((hop_ms / 1000.0) * fs).max(1.0) as usize;
    let min_lag = (fs / 500.0) as usize;
    let max_lag = (fs / 50.0) as usize;
    let low = low_pass(samples, fs, 600.0);
    let peak = low.iter().fold(0f64, |m, &s| m.max(s.abs()));
    let mut out = Vec::new();
    let mut start = 0;
    while start + win + max_lag <= samples.len() {
        let x = &low[start..start + win + max_lag];
        let e0: f64 = x[..win].iter().map(|v| v * v).sum();
        let rms = (e0 / win as f64).sqrt();
        let time_ms = (start + win / 2) as f64 * 1000.0 / fs;
        let mut corr = vec![0.0; max_lag + 1];
        for (lag, c) in corr.iter_mut().enumerate().skip(min_lag) {
            let mut num = 0.0;
            let mut e1 = 0.0;
            for n in 0..win {
                num += x[n] * x[n + lag];
                e1 += x[n + lag] * x[n + lag];
            }
            *c = if e0 > 0.0 && e1 > 0.0 {
                num / (e0 * e1).sqrt()
            } else {
                0.0
            };
        }
        let best = corr[min_lag..].iter().cloned().fold(f64::MIN, f64::max);
        let f0_hz = if best > 0.6 && rms > 0.01 * peak {
            // The first local maximum that comes close to the best one.
            let lag = (min_lag + 1..max_lag)
                .find(|&l| {
                    corr[l] >= 0.9 * best && corr[l] >= corr[l - 1] && corr[l] >= corr[l + 1]
                })
                .unwrap_or(min_lag);
            let (a, b, c) = (corr[lag - 1], corr[lag], corr[lag + 1]);
            let denom = a - 2.0 * b + c;
            let offset = if denom.abs() > 1e-12 {
                (0.5 * (a - c) / denom).clamp(-0.5, 0.5)
            } else {
                0.0
            };
            Some(fs / (lag as f64 + offset))
        } else {
            None
        };
        out.push(PitchFrame { time_ms, f0_hz });
        start += hop;
    }
    out
}

/// A run of segments back to back from time 0, each with primary stress and one F0 target
/// in its middle at `f0_hz`.
pub fn run(phones: &[(Phone, f64)], f0_hz: f32) -> Vec<Segment> {
    let mut t = 0.0;
    phones
        .iter()
        .map(|&(phone, d)| {
            let mut s = Segment::new(phone, t, d);
            s.f0 = vec![F0Target {
                percent: 50.0,
                hz: f0_hz,
            }];
            s.stress = 1;
            t += d;
            s
        })
        .collect()
}

/// The same run with every segment's emotion set to `activation` (evaluation and power 0).
pub fn with_activation(mut segments: Vec<Segment>, activation: f64) -> Vec<Segment> {
    for s in &mut segments {
        s.emotion = EmotionPoint::new(activation, 0.0, 0.0);
    }
    segments
}

/// Samples between `from_ms` and `to_ms` at `fs`.
pub fn slice(samples: &[f32], fs: f64, from_ms: f64, to_ms: f64) -> &[f32] {
    let a = ((from_ms / 1000.0) * fs) as usize;
    let b = (((to_ms / 1000.0) * fs) as usize).min(samples.len());
    &samples[a.min(b)..b]
}

/// Four cascaded one-pole low-passes at `cutoff_hz`.
fn low_pass(samples: &[f32], fs: f64, cutoff_hz: f64) -> Vec<f64> {
    let a = (-2.0 * std::f64::consts::PI * cutoff_hz / fs).exp();
    let mut y = [0.0; 4];
    samples
        .iter()
        .map(|&x| {
            let mut v = f64::from(x);
            for s in &mut y {
                *s = (1.0 - a) * v + a * *s;
                v = *s;
            }
            v
        })
        .collect()
}
