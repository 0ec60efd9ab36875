//! Acoustic analysis for judging synthesized speech without listening: LPC formant
//! estimation (autocorrelation method, Levinson-Durbin recursion, roots of the predictor
//! polynomial), Welch power spectra with band energies and peaks, and RMS level.
//!
//! Main items: [`lpc_formants`] → [`Formant`]s, [`Spectrum`] (`welch`, `band_energy`,
//! `peak`), [`lpc`], [`rms`].
//!
//! ```
//! use talking_head::speech::analysis_formant::{rms, Spectrum};
//! let fs = 16_000.0;
//! let tone: Vec<f32> = (0..16_000)
//!     .map(|n| (2.0 * std::f64::consts::PI * 1000.0 * n as f64 / fs).sin() as f32)
//!     .collect();
//! let spectrum = Spectrum::welch(&tone, fs, 1024).unwrap();
//! let (peak_hz, _db) = spectrum.peak(200.0, 4000.0).unwrap();
//! assert!((peak_hz - 1000.0).abs() < 20.0);
//! assert!(spectrum.band_energy(900.0, 1100.0) > 0.99 * spectrum.band_energy(0.0, 8000.0));
//! assert!((rms(&tone) - 0.7071).abs() < 0.001);
//! ```

use std::f64::consts::PI;

/// Root mean square of the samples (0 for none).
pub fn rms(samples: &[f32]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    let sum: f64 = samples.iter().map(|&s| f64::from(s) * f64::from(s)).sum();
    (sum / samples.len() as f64).sqrt()
}

/// In-place radix-2 FFT; `re.len()` must be a power of two (other lengths are left as they are).
pub(crate) fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    if n < 2 || !n.is_power_of_two() || im.len() != n {
        return;
    }
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        let (wr, wi) = (ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..len / 2 {
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * cr - im[b] * ci;
                let ti = re[b] * ci + im[b] * cr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let ncr = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = ncr;
            }
        }
        len <<= 1;
    }
}

fn hann(n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![1.0; n];
    }
    (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / (n - 1) as f64).cos())
        .collect()
}

/// A power spectrum from 0 Hz to the Nyquist frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Width of one bin, Hz.
    pub bin_hz: f64,
    /// Mean power per bin (bins 0 … fft_len/2).
    pub power: Vec<f64>,
}

impl Spectrum {
    /// Welch's method: Hann windows of `fft_len` samples (a power of two, at least 16) with
    /// half overlap, averaged. `None` if the signal is shorter than one window or `fft_len`
    /// is unusable.
    pub fn welch(samples: &[f32], fs: f64, fft_len: usize) -> Option<Self> {
        if fft_len < 16 || !fft_len.is_power_of_two() || samples.len() < fft_len || fs <= 0.0 {
            return None;
        }
        let window = hann(fft_len);
        let mut power = vec![0.0; fft_len / 2 + 1];
        let mut count = 0usize;
        let mut re = vec![0.0; fft_len];
        let mut im = vec![0.0; fft_len];
        let mut start = 0;
        while start + fft_len <= samples.len() {
            for i in 0..fft_len {
                re[i] = f64::from(samples[start + i]) * window[i];
                im[i] = 0.0;
            }
            fft(&mut re, &mut im);
            for (k, p) in power.iter_mut().enumerate() {
                *p += re[k] * re[k] + im[k] * im[k];
            }
            count += 1;
            start += fft_len / 2;
        }
        for p in &mut power {
            *p /= count as f64;
        }
        Some(Self {
            bin_hz: fs / fft_len as f64,
            power,
        })
    }

    /// Total power of the bins whose centre lies in `[lo_hz, hi_hz)`.
    pub fn band_energy(&self, lo_hz: f64, hi_hz: f64) -> f64 {
        self.power
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                let f = *k as f64 * self.bin_hz;
                f >= lo_hz && f < hi_hz
            })
            .map(|(_, p)| p)
            .sum()
    }

    /// The strongest bin in `[lo_hz, hi_hz)`: its frequency (refined by parabolic
    /// interpolation) and level in dB. `None` if the band holds no bin.
    pub fn peak(&self, lo_hz: f64, hi_hz: f64) -> Option<(f64, f64)> {
        let (k, &p) = self
            .power
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                let f = *k as f64 * self.bin_hz;
                f >= lo_hz && f < hi_hz
            })
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        let db = |x: f64| 10.0 * x.max(1e-30).log10();
        let mut offset = 0.0;
        if k > 0 && k + 1 < self.power.len() {
            let (a, b, c) = (db(self.power[k - 1]), db(p), db(self.power[k + 1]));
            let denom = a - 2.0 * b + c;
            if denom.abs() > 1e-12 {
                offset = (0.5 * (a - c) / denom).clamp(-0.5, 0.5);
            }
        }
        Some(((k as f64 + offset) * self.bin_hz, db(p)))
    }
}

/// LPC coefficients `[1, a1, …, a_order]` of a frame (Hann window, autocorrelation method,
/// Levinson-Durbin). `None` for a frame too short or silent.
pub fn lpc(frame: &[f64], order: usize) -> Option<Vec<f64>> {
    if order == 0 || frame.len() <= order {
        return None;
    }
    let w = hann(frame.len());
    let x: Vec<f64> = frame.iter().zip(&w).map(|(s, w)| s * w).collect();
    let r: Vec<f64> = (0..=order)
        .map(|lag| x.iter().zip(&x[lag..]).map(|(a, b)| a * b).sum())
        .collect();
    if r[0].is_nan() || r[0] <= 1e-20 {
        return None;
    }
    let mut a = vec![0.0; order + 1];
    a[0] = 1.0;
    let mut err = r[0] * (1.0 + 1e-9); // a touch of white-noise correction
    for i in 1..=order {
        let acc: f64 = (1..i).map(|j| a[j] * r[i - j]).sum::<f64>() + r[i];
        let k = -acc / err;
        let prev = a.clone();
        for j in 1..i {
            a[j] = prev[j] + k * prev[i - j];
        }
        a[i] = k;
        err *= 1.0 - k * k;
        if err.is_nan() || err <= 0.0 {
            return None;
        }
    }
    Some(a)
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn div(self, o: Self) -> Self {
        let d = o.re * o.re + o.im * o.im;
        if d == 0.0 {
            return Self::new(f64::INFINITY, 0.0);
        }
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// Roots of the monic polynomial `z^n + c[1] z^(n-1) + … + c[n]` (`c[0]` = 1), by the
/// Durand-Kerner iteration.
fn roots(c: &[f64]) -> Vec<Complex> {
    let n = c.len().saturating_sub(1);
    if n == 0 {
        return Vec::new();
    }
    let eval = |z: Complex| {
        c.iter().fold(Complex::new(0.0, 0.0), |acc, &ci| {
            acc.mul(z).add(Complex::new(ci, 0.0))
        })
    };
    let seed = Complex::new(0.4, 0.9);
    let mut z: Vec<Complex> = (0..n)
        .map(|i| {
            let mut p = Complex::new(1.0, 0.0);
            for _ in 0..i {
                p = p.mul(seed);
            }
            p
        })
        .collect();
    for _ in 0..500 {
        let mut change: f64 = 0.0;
        for i in 0..n {
            let mut denom = Complex::new(1.0, 0.0);
            for j in 0..n {
                if i != j {
                    denom = denom.mul(z[i].sub(z[j]));
                }
            }
            let delta = eval(z[i]).div(denom);
            if delta.re.is_finite() && delta.im.is_finite() {
                z[i] = z[i].sub(delta);
                change = change.max(delta.abs());
            }
        }
        if change < 1e-12 {
            break;
        }
    }
    z
}

/// A resonance found in a signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Formant {
    /// Centre frequency, Hz.
    pub frequency_hz: f64,
    /// Bandwidth (−3 dB), Hz.
    pub bandwidth_hz: f64,
}

/// Formants of a stretch of speech by LPC: pre-emphasis (0.97), Hann window, predictor of
/// `order` (about 2 + fs/1000), roots of the predictor polynomial; resonances between 90 Hz
/// and 50 Hz below the Nyquist frequency with bandwidths under 600 Hz, lowest first.
pub fn lpc_formants(samples: &[f32], fs: f64, order: usize) -> Vec<Formant> {
    if samples.len() < 2 || fs <= 0.0 {
        return Vec::new();
    }
    let mut x = Vec::with_capacity(samples.len());
    x.push(f64::from(samples[0]));
    for w in samples.windows(2) {
        x.push(f64::from(w[1]) - 0.97 * f64::from(w[0]));
    }
    let Some(a) = lpc(&x, order) else {
        return Vec::new();
    };
    let mut formants: Vec<Formant> = roots(&a)
        .into_iter()
        .filter(|z| z.im > 0.0)
        .map(|z| Formant {
            frequency_hz: z.im.atan2(z.re) * fs / (2.0 * PI),
            bandwidth_hz: -z.abs().max(1e-12).ln() * fs / PI,
        })
        .filter(|f| {
            f.frequency_hz > 90.0 && f.frequency_hz < fs / 2.0 - 50.0 && f.bandwidth_hz < 600.0
        })
        .collect();
    formants.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    formants
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An impulse train through three known resonances.
    fn synthetic_vowel(fs: f64, formants: &[(f64, f64)]) -> Vec<f32> {
        let n = 8000;
        let mut x: Vec<f64> = (0..n)
            .map(|i| if i % 160 == 0 { 1.0 } else { 0.0 })
            .collect();
        for &(f, bw) in formants {
            let r = (-PI * bw / fs).exp();
            let (b, c) = (2.0 * r * (2.0 * PI * f / fs).cos(), -r * r);
            let (mut y1, mut y2) = (0.0, 0.0);
            for s in &mut x {
                let y = (1.0 - b - c) * *s + b * y1 + c * y2;
                y2 = y1;
                y1 = y;
                *s = y;
            }
        }
        x.iter().map(|&v| v as f32).collect()
    }

    #[test]
    fn lpc_finds_known_resonances() {
        let fs = 16_000.0;
        let truth = [(700.0, 80.0), (1200.0, 90.0), (2500.0, 120.0)];
        let signal = synthetic_vowel(fs, &truth);
        let found = lpc_formants(&signal[2000..2800], fs, 12);
        for (f, _) in truth {
            let nearest = found
                .iter()
                .map(|x| (x.frequency_hz - f).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 0.05 * f, "{f} Hz: found {found:?}");
        }
    }

    #[test]
    fn roots_of_a_known_polynomial() {
        // (z - 0.5)(z + 0.25)(z² + 1) = z⁴ - 0.25 z³ + 0.875 z² - 0.25 z - 0.125
        let r = roots(&[1.0, -0.25, 0.875, -0.25, -0.125]);
        for want in [
            Complex::new(0.5, 0.0),
            Complex::new(-0.25, 0.0),
            Complex::new(0.0, 1.0),
            Complex::new(0.0, -1.0),
        ] {
            assert!(
                r.iter().any(|z| z.sub(want).abs() < 1e-9),
                "{want:?} in {r:?}"
            );
        }
    }

    #[test]
    fn degenerate_input_gives_no_result_not_a_panic() {
        assert!(lpc_formants(&[], 16_000.0, 18).is_empty());
        assert!(lpc_formants(&[0.0; 400], 16_000.0, 18).is_empty());
        assert!(Spectrum::welch(&[0.0; 10], 16_000.0, 1024).is_none());
        assert!(Spectrum::welch(&[0.0; 2048], 16_000.0, 1000).is_none());
        assert_eq!(rms(&[]), 0.0);
        assert!(lpc(&[1.0, 2.0], 4).is_none());
    }

    #[test]
    fn fft_matches_a_direct_dft() {
        let n = 64;
        let x: Vec<f64> = (0..n).map(|i| ((i * 7) % 11) as f64 - 5.0).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im);
        for k in [0, 1, 5, 31, 32, 63] {
            let (mut dr, mut di) = (0.0, 0.0);
            for (i, v) in x.iter().enumerate() {
                let a = -2.0 * PI * (k * i) as f64 / n as f64;
                dr += v * a.cos();
                di += v * a.sin();
            }
            assert!((re[k] - dr).abs() < 1e-9 && (im[k] - di).abs() < 1e-9);
        }
    }
}
