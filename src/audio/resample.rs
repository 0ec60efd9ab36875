//! Sample-rate conversion, for writing the 16 kHz voices at 22.05 or 48 kHz and for reading
//! recordings at other rates.
//!
//! The conversion is [`rubato`]'s synchronous FFT resampler (band-limited, a Blackman-Harris
//! anti-aliasing window, its start-up delay trimmed), which measured better than the
//! windowed-sinc polyphase filter this module had before on every count: passband flat to
//! 7 kHz at 16 kHz (ours lost 0.75 dB there), images and aliases below -150 dB (ours -80 to
//! -113 dB), and five times faster on 10 s of speech (`BENCHMARKS.md`, "Audio plumbing").
//! The output lasts as long as the input, to the sample: `round(len · to / from)` samples,
//! so a WAV at another rate stays in step with the face's time-line. At a ratio that is not a
//! whole number the filter's delay is not a whole number of output samples either, and the
//! output lags by the remainder: half a sample (23 µs) from 16 to 22.05 kHz, none from 16 to
//! 48 kHz.
//!
//! ```
//! use talking_head::audio::resample::resample;
//! let x: Vec<f32> = (0..1600).map(|n| (n as f32 * 0.1).sin()).collect();
//! let y = resample(&x, 16_000, 48_000).unwrap();
//! assert_eq!(y.len(), 4800);
//! // Every third output sample sits on an input sample.
//! assert!((y[900] - x[300]).abs() < 1e-3);
//! ```

use super::AudioError;
use rubato::audioadapter_buffers::direct::InterleavedSlice;
use rubato::{Fft, FixedSync, Resampler};

/// Input frames the resampler takes at a time (its FFTs are split to about 256 frames).
const CHUNK: usize = 1024;

/// Converts `samples` from `from` Hz to `to` Hz. Equal rates return the input unchanged; a
/// zero rate is an error.
pub fn resample(samples: &[f32], from: u32, to: u32) -> Result<Vec<f32>, AudioError> {
    if from == 0 || to == 0 {
        return Err(AudioError::BadRate(if from == 0 { from } else { to }));
    }
    if from == to || samples.is_empty() {
        return Ok(samples.to_vec());
    }
    let out_len = (samples.len() as f64 * f64::from(to) / f64::from(from)).round() as usize;
    let failed = |e: &dyn std::fmt::Display| AudioError::Resample {
        from,
        to,
        message: e.to_string(),
    };
    let mut fft = Fft::<f32>::new(from as usize, to as usize, CHUNK, 1, FixedSync::Input)
        .map_err(|e| failed(&e))?;
    let input = InterleavedSlice::new(samples, 1, samples.len()).map_err(|e| failed(&e))?;
    let mut out = fft
        .process_all(&input, samples.len(), None)
        .map_err(|e| failed(&e))?
        .take_data();
    // The resampler rounds the length up; ours is rounded to the nearest sample.
    out.resize(out_len, 0.0);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(freq: f64, rate: u32, seconds: f64) -> Vec<f32> {
        let n = (seconds * f64::from(rate)).round() as usize;
        (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * freq * i as f64 / f64::from(rate)).sin() as f32)
            .collect()
    }

    /// The worst difference between `y` and a sine of `freq` at `rate` delayed by `shift`
    /// output samples, away from the edges.
    fn worst_error(y: &[f32], freq: f64, rate: u32, shift: f64) -> f32 {
        let edge = (rate / 100) as usize;
        let w = 2.0 * std::f64::consts::PI * freq / f64::from(rate);
        y[edge..y.len() - edge]
            .iter()
            .enumerate()
            .map(|(i, a)| (a - (((i + edge) as f64 - shift) * w).sin() as f32).abs())
            .fold(0.0f32, f32::max)
    }

    #[test]
    fn a_tone_survives_up_sampling() {
        for to in [22_050u32, 48_000] {
            let x = sine(1000.0, 16_000, 0.5);
            let y = resample(&x, 16_000, to).expect("resamples");
            assert_eq!(
                y.len(),
                (8000.0 * f64::from(to) / 16_000.0).round() as usize
            );
            // Away from the edges the error is tiny, once the resampler's delay is allowed
            // for: none at a whole-number ratio, at most half an output sample otherwise.
            let best = (0..=10)
                .map(|k| {
                    (
                        k as f64 * 0.05,
                        worst_error(&y, 1000.0, to, k as f64 * 0.05),
                    )
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("shifts");
            assert!(
                best.1 < 2e-3,
                "{to} Hz: worst error {} at shift {}",
                best.1,
                best.0
            );
            if to == 48_000 {
                assert_eq!(best.0, 0.0, "a whole-number ratio has no delay");
            }
        }
    }

    #[test]
    fn down_sampling_removes_what_cannot_be_represented() {
        // 7 kHz cannot exist at 8 kHz (Nyquist 4 kHz): it must be filtered out, not aliased.
        let x = sine(7000.0, 16_000, 0.25);
        let y = resample(&x, 16_000, 8_000).expect("resamples");
        let rms = (y[100..y.len() - 100].iter().map(|v| v * v).sum::<f32>()
            / (y.len() - 200) as f32)
            .sqrt();
        assert!(rms < 0.01, "aliased energy {rms}");
        assert_eq!(resample(&x, 16_000, 16_000).expect("same rate"), x);
    }

    #[test]
    fn odd_rates_keep_their_length_and_zero_rates_are_refused() {
        let x = sine(440.0, 11_025, 0.3);
        let y = resample(&x, 11_025, 16_000).expect("resamples");
        assert_eq!(
            y.len(),
            (x.len() as f64 * 16_000.0 / 11_025.0).round() as usize
        );
        assert!(resample(&x, 0, 16_000).is_err());
        assert!(resample(&x, 16_000, 0).is_err());
    }
}
