//! Signal analysis of speech that tests, tools and the synthesizers share: a YIN pitch tracker
//! with a voicing decision, frame energy, and a spectral "brightness" measure.
//!
//! [`track_pitch`] implements the YIN estimator (de Cheveigné and Kawahara, 2002): for each
//! frame the difference function `d(τ) = Σ (x[j - τ/2] - x[j + τ/2])²` (centred on the frame,
//! so that voicing onsets and offsets are located without bias) is normalised by its running mean
//! (the cumulative mean normalised difference, CMND), the first lag whose CMND dips under a
//! threshold is refined to its local minimum and by parabolic interpolation, and `f0 = rate / τ`.
//! A frame is voiced when that dip is deep enough (the signal is periodic) and the frame is not
//! silent; [`voicing_changes`] locates onsets and offsets of voicing. [`frame_rms_db`] gives the level of each frame in dB re full scale; [`brightness_hz`]
//! the RMS frequency of a signal (`√(E[Δx²] / E[x²])` in Hz), which rises when the spectrum is
//! less tilted.
//!
//! ```
//! use talking_head::speech::analysis::{track_pitch, PitchConfig};
//! let rate = 16_000;
//! // 0.3 s of a 150 Hz pulse-like tone.
//! let samples: Vec<f32> = (0..4800)
//!     .map(|n| {
//!         let ph = 2.0 * std::f32::consts::PI * 150.0 * n as f32 / rate as f32;
//!         0.5 * ph.sin() + 0.25 * (2.0 * ph).sin() + 0.1 * (3.0 * ph).sin()
//!     })
//!     .collect();
//! let frames = track_pitch(&samples, rate, &PitchConfig::default());
//! let voiced: Vec<f32> = frames.iter().filter(|f| f.voiced).map(|f| f.f0_hz).collect();
//! assert!(voiced.len() > 40);
//! assert!(voiced.iter().all(|f0| (f0 - 150.0).abs() < 1.5));
//! ```

/// Settings of the pitch tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchConfig {
    /// Lowest F0 searched, in Hz (sets the frame length: two periods of it).
    pub min_hz: f32,
    /// Highest F0 searched, in Hz.
    pub max_hz: f32,
    /// Distance between frame centres, in milliseconds.
    pub hop_ms: f32,
    /// CMND threshold: a frame whose deepest dip stays above it is aperiodic (unvoiced).
    /// YIN's authors use 0.1-0.15.
    pub threshold: f32,
    /// Frames quieter than this level (dB re full scale) are unvoiced whatever their shape.
    pub silence_db: f32,
}

impl Default for PitchConfig {
    fn default() -> Self {
        Self {
            min_hz: 60.0,
            max_hz: 400.0,
            hop_ms: 5.0,
            threshold: 0.2,
            silence_db: -50.0,
        }
    }
}

/// One analysis frame of [`track_pitch`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchFrame {
    /// Centre of the frame, in seconds from the first sample.
    pub time_s: f64,
    /// Estimated F0 in Hz (0 when unvoiced).
    pub f0_hz: f32,
    /// Whether the frame is periodic and loud enough to count as voiced.
    pub voiced: bool,
    /// Depth of the best CMND dip: near 0 for a clean periodic signal, near 1 for noise.
    pub aperiodicity: f32,
    /// Level of the frame in dB re full scale.
    pub rms_db: f32,
}

/// Tracks the pitch of `samples` (mono, in [-1, 1]) with YIN. Frames are centred every
/// `config.hop_ms`, starting half a frame (about two periods of `min_hz`) into the signal; a
/// signal shorter than one frame gives no frames.
pub fn track_pitch(samples: &[f32], sample_rate: u32, config: &PitchConfig) -> Vec<PitchFrame> {
    let rate = sample_rate as f32;
    if sample_rate == 0
        || config.min_hz.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || config.max_hz.partial_cmp(&config.min_hz) != Some(std::cmp::Ordering::Greater)
    {
        return Vec::new();
    }
    let tau_max = (rate / config.min_hz).ceil() as usize;
    let tau_min = ((rate / config.max_hz).floor() as usize).max(2);
    let window = tau_max; // integration window: one period of the lowest F0
                          // Frames are centred: lag τ compares the samples τ/2 before and after each point of a
                          // window centred on the frame, so evidence is gathered symmetrically in time and voicing
                          // onsets and offsets are not shifted.
    let half = window / 2 + tau_max / 2 + 1;
    let hop = ((config.hop_ms / 1000.0 * rate).round() as usize).max(1);
    if samples.len() < 2 * half + 1 || tau_min + 1 >= tau_max {
        return Vec::new();
    }
    let mut diff = vec![0.0f32; tau_max + 1];
    let mut cmnd = vec![0.0f32; tau_max + 1];
    let mut frames = Vec::with_capacity((samples.len() - 2 * half) / hop + 1);
    let mut centre = half;
    while centre + half < samples.len() {
        let span = &samples[centre - half..centre + half];
        let energy: f64 = span.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
        let rms = (energy / span.len() as f64).sqrt() as f32;
        let rms_db = 20.0 * rms.max(1e-10).log10();
        let time_s = centre as f64 / f64::from(sample_rate);

        // Difference function, centred.
        diff[0] = 0.0;
        let w0 = centre - window / 2;
        for (tau, d) in diff.iter_mut().enumerate().skip(1) {
            let a = &samples[w0 - tau / 2..w0 - tau / 2 + window];
            let b = &samples[w0 + (tau - tau / 2)..w0 + (tau - tau / 2) + window];
            *d = squared_distance(a, b);
        }
        // Cumulative mean normalised difference.
        cmnd[0] = 1.0;
        let mut running = 0.0f32;
        for tau in 1..=tau_max {
            running += diff[tau];
            cmnd[tau] = if running > 0.0 {
                diff[tau] * tau as f32 / running
            } else {
                1.0
            };
        }
        // First dip under the threshold, refined to its local minimum; else the global minimum.
        let mut best = None;
        let mut tau = tau_min;
        while tau < tau_max {
            if cmnd[tau] < config.threshold {
                while tau + 1 < tau_max && cmnd[tau + 1] < cmnd[tau] {
                    tau += 1;
                }
                best = Some(tau);
                break;
            }
            tau += 1;
        }
        let tau_best = best.unwrap_or_else(|| {
            (tau_min..tau_max)
                .min_by(|&a, &b| cmnd[a].total_cmp(&cmnd[b]))
                .unwrap_or(tau_min)
        });
        let aperiodicity = cmnd[tau_best];
        // Parabolic interpolation of the dip.
        let refined = if tau_best > 1 && tau_best < tau_max {
            let (y0, y1, y2) = (cmnd[tau_best - 1], cmnd[tau_best], cmnd[tau_best + 1]);
            let denom = y0 - 2.0 * y1 + y2;
            if denom.abs() > 1e-12 {
                tau_best as f32 + (0.5 * (y0 - y2) / denom).clamp(-1.0, 1.0)
            } else {
                tau_best as f32
            }
        } else {
            tau_best as f32
        };
        let voiced = best.is_some() && rms_db > config.silence_db;
        frames.push(PitchFrame {
            time_s,
            f0_hz: if voiced { rate / refined } else { 0.0 },
            voiced,
            aperiodicity,
            rms_db,
        });
        centre += hop;
    }
    frames
}

/// The sum of squared differences of two equally long runs of samples, in eight interleaved
/// partial sums (which the compiler keeps in vector registers; one running sum would have to
/// add every term in turn).
fn squared_distance(a: &[f32], b: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (a8, b8) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = a8
        .remainder()
        .iter()
        .zip(b8.remainder())
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    for (x, y) in a8.zip(b8) {
        for k in 0..8 {
            let d = x[k] - y[k];
            lanes[k] += d * d;
        }
    }
    lanes.iter().sum::<f32>() + tail
}

/// A change between voiced and unvoiced found by [`voicing_changes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoicingChange {
    /// When, in seconds.
    pub time_s: f64,
    /// True for an onset (unvoiced → voiced), false for an offset.
    pub onset: bool,
}

/// Where voicing starts and stops, located more precisely than the frames' `voiced` flags:
/// a frame counts as periodic here when its aperiodicity is below `level` (0.5 places the
/// change where half the analysis window is periodic, which is nearly unbiased in time) and
/// it is louder than `silence_db`; each change is placed between the two frames that differ.
pub fn voicing_changes(frames: &[PitchFrame], level: f32, silence_db: f32) -> Vec<VoicingChange> {
    let periodic = |f: &PitchFrame| f.aperiodicity < level && f.rms_db > silence_db;
    frames
        .windows(2)
        .filter(|w| periodic(&w[0]) != periodic(&w[1]))
        .map(|w| VoicingChange {
            time_s: 0.5 * (w[0].time_s + w[1].time_s),
            onset: periodic(&w[1]),
        })
        .collect()
}

/// The level of each frame of `frame_ms` milliseconds, every `hop_ms`, as
/// `(centre time in seconds, dB re full scale)` pairs. Silence reads as -200 dB.
pub fn frame_rms_db(
    samples: &[f32],
    sample_rate: u32,
    frame_ms: f32,
    hop_ms: f32,
) -> Vec<(f64, f32)> {
    let rate = sample_rate as f32;
    let len = ((frame_ms / 1000.0 * rate).round() as usize).max(1);
    let hop = ((hop_ms / 1000.0 * rate).round() as usize).max(1);
    let mut out = Vec::new();
    let mut start = 0;
    while start + len <= samples.len() {
        let e: f64 = samples[start..start + len]
            .iter()
            .map(|&x| f64::from(x) * f64::from(x))
            .sum();
        let rms = (e / len as f64).sqrt();
        let db = if rms > 0.0 {
            (20.0 * rms.log10()) as f32
        } else {
            -200.0
        };
        out.push((
            (start as f64 + len as f64 / 2.0) / f64::from(sample_rate),
            db,
        ));
        start += hop;
    }
    out
}

/// RMS level of a whole signal in dB re full scale (-200 for silence or an empty signal).
pub fn rms_db(samples: &[f32]) -> f32 {
    if samples.is_empty() {
        return -200.0;
    }
    let e: f64 = samples.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
    let rms = (e / samples.len() as f64).sqrt();
    if rms > 0.0 {
        (20.0 * rms.log10()) as f32
    } else {
        -200.0
    }
}

/// The RMS frequency of a signal in Hz, `rate/(2π) · √(E[Δx²] / E[x²])`: a one-number summary
/// of spectral balance that rises when high frequencies gain energy (a flatter, "tenser"
/// spectrum). 0 for silence.
pub fn brightness_hz(samples: &[f32], sample_rate: u32) -> f32 {
    if samples.len() < 2 {
        return 0.0;
    }
    let e: f64 = samples.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
    let d: f64 = samples
        .windows(2)
        .map(|w| {
            let v = f64::from(w[1] - w[0]);
            v * v
        })
        .sum();
    if e <= 0.0 {
        return 0.0;
    }
    let ratio = (d / e).sqrt().min(2.0);
    // Δ has gain 2·sin(ω/2); invert it for the RMS frequency.
    let omega = 2.0 * (ratio / 2.0).asin();
    (omega * f64::from(sample_rate) / (2.0 * std::f64::consts::PI)) as f32
}

/// The `p`-th percentile (0-100) of `values` by linear interpolation between order
/// statistics; `None` when there are no finite values.
pub fn percentile(values: &[f32], p: f32) -> Option<f32> {
    let mut v: Vec<f32> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    let pos = (p.clamp(0.0, 100.0) / 100.0) * (v.len() - 1) as f32;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let frac = pos - lo as f32;
    Some(v[lo] + (v[hi] - v[lo]) * frac)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(f0: impl Fn(f32) -> f32, seconds: f32, rate: u32) -> Vec<f32> {
        let n = (seconds * rate as f32) as usize;
        let mut phase = 0.0f32;
        (0..n)
            .map(|i| {
                let t = i as f32 / rate as f32;
                phase += 2.0 * std::f32::consts::PI * f0(t) / rate as f32;
                0.4 * phase.sin() + 0.3 * (2.0 * phase).sin() + 0.2 * (3.0 * phase).sin()
            })
            .collect()
    }

    #[test]
    fn steady_tones_are_measured_within_half_a_percent() {
        for f in [70.0, 100.0, 133.0, 210.0, 320.0] {
            let x = tone(|_| f, 0.5, 16_000);
            let frames = track_pitch(&x, 16_000, &PitchConfig::default());
            let voiced: Vec<_> = frames.iter().filter(|fr| fr.voiced).collect();
            assert!(voiced.len() as f32 > 0.9 * frames.len() as f32, "{f} Hz");
            for fr in voiced {
                assert!(
                    (fr.f0_hz - f).abs() / f < 0.005,
                    "{f} Hz read as {}",
                    fr.f0_hz
                );
            }
        }
    }

    #[test]
    fn a_glide_is_followed() {
        let x = tone(|t| 100.0 + 100.0 * t, 1.0, 16_000);
        let frames = track_pitch(&x, 16_000, &PitchConfig::default());
        for fr in frames.iter().filter(|f| f.voiced) {
            let expected = 100.0 + 100.0 * fr.time_s as f32;
            assert!((fr.f0_hz - expected).abs() / expected < 0.02, "{fr:?}");
        }
    }

    #[test]
    fn voicing_changes_are_located_within_three_milliseconds() {
        // Tone, noise from 300 to 420 ms, tone again.
        let mut state = 7u32;
        let mut phase = 0.0f32;
        let x: Vec<f32> = (0..16 * 720)
            .map(|n| {
                let t_ms = n as f32 / 16.0;
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                phase += 2.0 * std::f32::consts::PI * 110.0 / 16_000.0;
                if (300.0..420.0).contains(&t_ms) {
                    (state as f32 / u32::MAX as f32 - 0.5) * 0.1
                } else {
                    0.3 * phase.sin() + 0.2 * (2.0 * phase).sin()
                }
            })
            .collect();
        let config = PitchConfig {
            hop_ms: 1.0,
            min_hz: 70.0,
            ..PitchConfig::default()
        };
        let changes = voicing_changes(&track_pitch(&x, 16_000, &config), 0.5, -50.0);
        assert_eq!(changes.len(), 2, "{changes:?}");
        assert!(!changes[0].onset && changes[1].onset);
        assert!((changes[0].time_s - 0.300).abs() < 0.003, "{changes:?}");
        assert!((changes[1].time_s - 0.420).abs() < 0.003, "{changes:?}");
    }

    #[test]
    fn noise_and_silence_are_unvoiced() {
        let mut state = 12345u32;
        let noise: Vec<f32> = (0..8000)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state as f32 / u32::MAX as f32 - 0.5) * 0.5
            })
            .collect();
        let frames = track_pitch(&noise, 16_000, &PitchConfig::default());
        let voiced = frames.iter().filter(|f| f.voiced).count();
        assert!(
            voiced * 20 < frames.len(),
            "{voiced} of {} noise frames voiced",
            frames.len()
        );
        let silence = vec![0.0f32; 8000];
        assert!(track_pitch(&silence, 16_000, &PitchConfig::default())
            .iter()
            .all(|f| !f.voiced));
    }

    #[test]
    fn short_or_degenerate_input_gives_no_frames() {
        assert!(track_pitch(&[0.1; 100], 16_000, &PitchConfig::default()).is_empty());
        assert!(track_pitch(&[0.1; 10_000], 0, &PitchConfig::default()).is_empty());
        let bad = PitchConfig {
            min_hz: 0.0,
            ..PitchConfig::default()
        };
        assert!(track_pitch(&[0.1; 10_000], 16_000, &bad).is_empty());
    }

    #[test]
    fn energy_brightness_and_percentiles() {
        let x = tone(|_| 100.0, 0.2, 16_000);
        let frames = frame_rms_db(&x, 16_000, 10.0, 5.0);
        assert!(frames.iter().all(|(_, db)| (*db - rms_db(&x)).abs() < 1.0));
        assert_eq!(frame_rms_db(&[0.0; 400], 16_000, 10.0, 5.0)[0].1, -200.0);
        let low: Vec<f32> = (0..16000).map(|n| (n as f32 * 0.05).sin()).collect();
        let b = brightness_hz(&low, 16_000);
        let expected = 0.05 * 16_000.0 / (2.0 * std::f32::consts::PI);
        assert!((b - expected).abs() / expected < 0.01, "{b} vs {expected}");
        assert_eq!(percentile(&[3.0, 1.0, 2.0], 50.0), Some(2.0));
        assert_eq!(percentile(&[1.0, 2.0], 25.0), Some(1.25));
        assert_eq!(percentile(&[], 5.0), None);
    }
}
