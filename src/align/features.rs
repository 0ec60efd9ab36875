//! Spectral features that travel between speakers: mel-frequency cepstra (c1-c12) with deltas
//! of c0-c12, normalised per utterance to zero mean and unit variance over its speech frames.
//!
//! A frame is a 25 ms Hamming window of the pre-emphasised signal, centred every `hop_ms`
//! (frame k at k·hop, the signal padded with zeros at the ends). Its 512-point power
//! spectrum goes through triangular mel filters between 100 and 7000 Hz whose edges may be
//! scaled by a warp factor (vocal-tract length: a speaker whose formants sit 10 % higher is
//! read with filters 10 % higher); log energies are floored 70 dB under the utterance's
//! loudest filter so that digital silence and a quiet room look alike; a DCT gives c0-c12.
//! Deltas are the regression slope over ±20 ms.
//!
//! [`Noise`] is a recording's noise (the mean spectrum of its quietest frames), which
//! [`Spectra::add_noise`] puts into our voice's spectra at the recording's ratio of speech to
//! noise and [`Spectra::above_noise_db`] measures every frame against.

use crate::speech::analysis_formant::fft;

/// Analysis rate, Hz: every signal is brought to it first.
pub const RATE: u32 = 16_000;
/// Window length, ms.
const WINDOW_MS: f64 = 25.0;
/// FFT length at [`RATE`].
const FFT_LEN: usize = 512;
/// Mel filters.
const FILTERS: usize = 26;
/// Cepstra kept (c0 … c12).
const CEPS: usize = 13;
/// Lowest and highest filter edges, Hz.
const LOW_HZ: f64 = 100.0;
const HIGH_HZ: f64 = 7000.0;
/// Floor of the log filter energies below the loudest, in natural-log units (70 dB).
const FLOOR: f64 = 70.0 / 10.0 * std::f64::consts::LN_10;
/// Half-width of the delta regression, ms.
const DELTA_MS: f64 = 20.0;
/// Dimensions of a feature vector: c1-c12, the deltas of c0-c12, and voicing (see
/// [`Features::set_voicing`]; 0 unless set).
pub const DIM: usize = (CEPS - 1) + CEPS + 1;
/// Where the voicing value sits in a frame.
const VOICING: usize = DIM - 1;

/// Features of one signal, frame by frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    /// Distance between frame centres, ms.
    pub hop_ms: f64,
    /// `DIM` values per frame, frame after frame, normalised.
    pub values: Vec<f32>,
    /// The frames' level, dB re the loudest frame (0 or below, at least -100).
    pub energy_db: Vec<f32>,
}

impl Features {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.energy_db.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.energy_db.is_empty()
    }

    /// Frame `k`'s vector.
    pub fn frame(&self, k: usize) -> &[f32] {
        &self.values[k * DIM..(k + 1) * DIM]
    }

    /// Sets each frame's voicing value to `weight · voicing[k]` (voicing 0-1: how periodic the
    /// frame is, or is expected to be), so that warping prefers to match voiced with voiced.
    pub fn set_voicing(&mut self, voicing: &[f32], weight: f32) {
        for (row, v) in self.values.chunks_exact_mut(DIM).zip(voicing) {
            row[VOICING] = weight * v;
        }
    }

    /// Frames `range`, as a new set (normalisation kept).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Features {
        Features {
            hop_ms: self.hop_ms,
            values: self.values[range.start * DIM..range.end * DIM].to_vec(),
            energy_db: self.energy_db[range].to_vec(),
        }
    }

    /// Frames `range` with `count` copies of frame `silence` put in before frame `at`
    /// (`range.start <= at <= range.end`).
    pub fn with_silence(
        &self,
        range: std::ops::Range<usize>,
        at: usize,
        silence: usize,
        count: usize,
    ) -> Features {
        let at = at.clamp(range.start, range.end);
        let mut values = Vec::with_capacity((range.len() + count) * DIM);
        let mut energy_db = Vec::with_capacity(range.len() + count);
        values.extend_from_slice(&self.values[range.start * DIM..at * DIM]);
        energy_db.extend_from_slice(&self.energy_db[range.start..at]);
        for _ in 0..count {
            values.extend_from_slice(self.frame(silence));
            energy_db.push(self.energy_db[silence]);
        }
        values.extend_from_slice(&self.values[at * DIM..range.end * DIM]);
        energy_db.extend_from_slice(&self.energy_db[at..range.end]);
        Features {
            hop_ms: self.hop_ms,
            values,
            energy_db,
        }
    }

    /// Every `factor` frames averaged into one (a coarser time scale for the first pass).
    pub fn downsample(&self, factor: usize) -> Features {
        let factor = factor.max(1);
        let n = self.len().div_ceil(factor);
        let mut values = vec![0.0f32; n * DIM];
        let mut energy_db = vec![0.0f32; n];
        for (k, (out, e)) in values.chunks_exact_mut(DIM).zip(&mut energy_db).enumerate() {
            let frames = k * factor..((k + 1) * factor).min(self.len());
            let count = frames.len() as f32;
            *e = f32::MIN;
            for f in frames {
                for (o, v) in out.iter_mut().zip(self.frame(f)) {
                    *o += v / count;
                }
                *e = e.max(self.energy_db[f]);
            }
        }
        Features {
            hop_ms: self.hop_ms * factor as f64,
            values,
            energy_db,
        }
    }
}

fn mel(hz: f64) -> f64 {
    2595.0 * (1.0 + hz / 700.0).log10()
}

fn hz(mel: f64) -> f64 {
    700.0 * (10f64.powf(mel / 2595.0) - 1.0)
}

/// Triangular filters as (first bin, weights) over the FFT bins, edges scaled by `warp`.
fn filterbank(warp: f64) -> Vec<(usize, Vec<f64>)> {
    let bin_hz = f64::from(RATE) / FFT_LEN as f64;
    let nyquist = f64::from(RATE) / 2.0;
    let (lo, hi) = (mel(LOW_HZ), mel(HIGH_HZ));
    let edges: Vec<f64> = (0..FILTERS + 2)
        .map(|k| (hz(lo + (hi - lo) * k as f64 / (FILTERS + 1) as f64) * warp).min(nyquist))
        .collect();
    (0..FILTERS)
        .map(|f| {
            let (a, b, c) = (edges[f], edges[f + 1], edges[f + 2]);
            let first = (a / bin_hz).ceil() as usize;
            let last = ((c / bin_hz).floor() as usize).min(FFT_LEN / 2);
            let weights = (first..=last)
                .map(|bin| {
                    let x = bin as f64 * bin_hz;
                    if x <= b {
                        ((x - a) / (b - a).max(1e-9)).max(0.0)
                    } else {
                        ((c - x) / (c - b).max(1e-9)).max(0.0)
                    }
                })
                .collect();
            (first, weights)
        })
        .collect()
}

/// Power spectra of every frame of a signal (at [`RATE`]): frame k centred at k·hop.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    /// `FFT_LEN / 2 + 1` power values per frame.
    power: Vec<f32>,
}

const BINS: usize = FFT_LEN / 2 + 1;

impl Spectra {
    fn frames(&self) -> usize {
        self.power.len() / BINS
    }
}

/// The power spectra of `samples` (mono at [`RATE`]) every `hop_ms`.
pub fn spectra(samples: &[f32], hop_ms: f64) -> Spectra {
    let hop = ((hop_ms / 1000.0 * f64::from(RATE)).round() as usize).max(1);
    let win = (WINDOW_MS / 1000.0 * f64::from(RATE)).round() as usize;
    let window: Vec<f64> = (0..win)
        .map(|i| 0.54 - 0.46 * (2.0 * std::f64::consts::PI * i as f64 / (win - 1) as f64).cos())
        .collect();
    let frames = samples.len().div_ceil(hop);
    let at = |i: isize| -> f64 {
        if i < 0 || i as usize >= samples.len() {
            0.0
        } else {
            f64::from(samples[i as usize])
        }
    };
    let mut re = vec![0.0f64; FFT_LEN];
    let mut im = vec![0.0f64; FFT_LEN];
    let mut power = Vec::with_capacity(frames * BINS);
    for k in 0..frames {
        let start = (k * hop) as isize - (win / 2) as isize;
        re.iter_mut().for_each(|x| *x = 0.0);
        im.iter_mut().for_each(|x| *x = 0.0);
        for (i, w) in window.iter().enumerate() {
            let n = start + i as isize;
            re[i] = (at(n) - 0.97 * at(n - 1)) * w;
        }
        fft(&mut re, &mut im);
        power.extend((0..BINS).map(|b| (re[b] * re[b] + im[b] * im[b]) as f32));
    }
    Spectra { power }
}

/// Frames counted as a recording's noise: its quietest twentieth by power.
const NOISE_SHARE: f64 = 0.05;
/// The speech band the signal is compared with its noise in, Hz.
const BAND_HZ: (f64, f64) = (100.0, 4000.0);

fn bin_of(hz: f64) -> usize {
    ((hz / f64::from(RATE) * FFT_LEN as f64).round() as usize).min(BINS - 1)
}

/// A signal's noise: the mean power spectrum of its quietest frames, and the level of the speech
/// it goes with.
#[derive(Debug, Clone, PartialEq)]
pub struct Noise {
    /// `BINS` power values.
    power: Vec<f64>,
    /// The speech's level ([`Spectra::speech_level`]).
    level: f64,
}

impl Noise {
    /// The noise of the recording whose spectra are `spectra`: the mean spectrum of its
    /// quietest twentieth of frames.
    pub fn estimate(spectra: &Spectra) -> Noise {
        let totals = spectra.totals();
        let mut order: Vec<usize> = (0..totals.len()).collect();
        order.sort_by(|&a, &b| totals[a].total_cmp(&totals[b]));
        let sorted: Vec<f64> = order.iter().map(|&k| totals[k]).collect();
        let take = ((order.len() as f64 * NOISE_SHARE).ceil() as usize).min(order.len());
        let mut power = vec![0.0f64; BINS];
        for &k in &order[..take] {
            for (m, &p) in power
                .iter_mut()
                .zip(&spectra.power[k * BINS..(k + 1) * BINS])
            {
                *m += f64::from(p);
            }
        }
        for m in &mut power {
            *m /= take.max(1) as f64;
        }
        Noise {
            power,
            level: loud(&sorted),
        }
    }

    /// No noise at all.
    pub fn none() -> Noise {
        Noise {
            power: vec![0.0; BINS],
            level: 0.0,
        }
    }

    /// The same noise for a signal whose speech is as loud as `spectra`'s: the ratio of speech
    /// to noise kept.
    pub fn scaled_to(&self, spectra: &Spectra) -> Noise {
        let level = spectra.speech_level();
        let gain = if self.level > 0.0 {
            level / self.level
        } else {
            0.0
        };
        Noise {
            power: self.power.iter().map(|p| p * gain).collect(),
            level,
        }
    }

    /// The noise's power in the speech band.
    fn band(&self) -> f64 {
        self.power[bin_of(BAND_HZ.0)..=bin_of(BAND_HZ.1)]
            .iter()
            .sum()
    }

    /// How far the noise in the speech band lies under the speech's level, dB.
    pub fn below_speech_db(&self) -> f64 {
        10.0 * (self.level.max(1e-30) / self.band().max(1e-30)).log10()
    }
}

/// The 95th percentile of frame powers sorted from the quietest.
fn loud(sorted: &[f64]) -> f64 {
    sorted
        .get(((sorted.len() as f64 * 0.95) as usize).min(sorted.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0.0)
}

impl Spectra {
    /// Each frame's total power.
    fn totals(&self) -> Vec<f64> {
        self.power
            .chunks_exact(BINS)
            .map(|p| p.iter().map(|&x| f64::from(x)).sum())
            .collect()
    }

    /// The level of the speech: the power of its loud frames (the 95th percentile by power).
    pub fn speech_level(&self) -> f64 {
        let mut t = self.totals();
        t.sort_by(f64::total_cmp);
        loud(&t)
    }

    /// Adds `noise` to every frame. Power adds: the cross terms of two independent signals
    /// average out.
    pub fn add_noise(&mut self, noise: &Noise) {
        for frame in self.power.chunks_exact_mut(BINS) {
            for (p, n) in frame.iter_mut().zip(&noise.power) {
                *p += *n as f32;
            }
        }
    }

    /// How far each frame's power in the speech band lies above `noise`'s there, dB.
    pub fn above_noise_db(&self, noise: &Noise) -> Vec<f32> {
        let (a, b) = (bin_of(BAND_HZ.0), bin_of(BAND_HZ.1));
        let floor = noise.band().max(1e-30);
        self.power
            .chunks_exact(BINS)
            .map(|p| {
                let band: f64 = p[a..=b].iter().map(|&x| f64::from(x)).sum();
                (10.0 * (band.max(1e-30) / floor).log10()) as f32
            })
            .collect()
    }
}

/// Log mel energies of every frame, floored [`FLOOR`] under the loudest.
fn log_mel(spectra: &Spectra, warp: f64) -> Vec<[f64; FILTERS]> {
    let bank = filterbank(warp);
    let mut out: Vec<[f64; FILTERS]> = spectra
        .power
        .chunks_exact(BINS)
        .map(|p| {
            let mut energies = [0.0f64; FILTERS];
            for (e, (first, weights)) in energies.iter_mut().zip(&bank) {
                let sum: f64 = weights
                    .iter()
                    .zip(&p[*first..])
                    .map(|(w, &x)| w * f64::from(x))
                    .sum();
                *e = sum.max(1e-30).ln();
            }
            energies
        })
        .collect();
    let top = out
        .iter()
        .flat_map(|e| e.iter())
        .fold(f64::MIN, |m, &x| m.max(x));
    for e in &mut out {
        for x in e.iter_mut() {
            *x = x.max(top - FLOOR);
        }
    }
    out
}

fn dct(energies: &[f64; FILTERS]) -> [f64; CEPS] {
    let basis = dct_basis();
    let mut c = [0.0f64; CEPS];
    for (ck, row) in c.iter_mut().zip(basis) {
        *ck = energies.iter().zip(row).map(|(e, b)| e * b).sum::<f64>()
            * (2.0 / FILTERS as f64).sqrt();
    }
    c
}

/// The DCT-II's cosines, cos(π k (n + ½) / FILTERS) for each cepstrum k and filter n, worked out
/// once: computed afresh they were a quarter of an alignment's time (338 a frame, five warps).
fn dct_basis() -> &'static [[f64; FILTERS]; CEPS] {
    static BASIS: std::sync::OnceLock<[[f64; FILTERS]; CEPS]> = std::sync::OnceLock::new();
    BASIS.get_or_init(|| {
        let mut b = [[0.0; FILTERS]; CEPS];
        for (k, row) in b.iter_mut().enumerate() {
            for (n, v) in row.iter_mut().enumerate() {
                *v = (std::f64::consts::PI * k as f64 * (n as f64 + 0.5) / FILTERS as f64).cos();
            }
        }
        b
    })
}

/// The features of `samples` (mono at [`RATE`]) every `hop_ms`, with the mel filters scaled by
/// `warp` (1 for none). Normalisation statistics come from the frames within `speech_db` of
/// the loudest (all frames when fewer than ten are).
pub fn extract(samples: &[f32], hop_ms: f64, warp: f64, speech_db: f32) -> Features {
    from_spectra(&spectra(samples, hop_ms), hop_ms, warp, speech_db)
}

/// The features of spectra made by [`spectra`] with `hop_ms`, mel filters scaled by `warp`.
pub fn from_spectra(spectra: &Spectra, hop_ms: f64, warp: f64, speech_db: f32) -> Features {
    let mels = log_mel(spectra, warp);
    debug_assert_eq!(mels.len(), spectra.frames());
    let ceps: Vec<[f64; CEPS]> = mels.iter().map(dct).collect();
    let n = ceps.len();
    // The frames' level from their whole spectrum, dB re the loudest, floored at -100 dB.
    let power_db: Vec<f64> = spectra
        .power
        .chunks_exact(BINS)
        .map(|p| {
            10.0 * p
                .iter()
                .map(|&x| f64::from(x))
                .sum::<f64>()
                .max(1e-30)
                .log10()
        })
        .collect();
    let loudest = power_db.iter().fold(f64::MIN, |m, &x| m.max(x));
    let energy_db: Vec<f32> = power_db
        .iter()
        .map(|&e| (e - loudest).max(-100.0) as f32)
        .collect();
    let hop_frames = ((DELTA_MS / hop_ms).round() as usize).max(1);
    let norm: f64 = (1..=hop_frames).map(|i| (i * i) as f64).sum::<f64>() * 2.0;
    let mut raw = vec![0.0f64; n * DIM];
    // (The voicing value stays 0 here.)
    for t in 0..n {
        let row = &mut raw[t * DIM..(t + 1) * DIM];
        row[..CEPS - 1].copy_from_slice(&ceps[t][1..]);
        for d in 0..CEPS {
            let mut s = 0.0;
            for i in 1..=hop_frames {
                let a = ceps[(t + i).min(n - 1)][d];
                let b = ceps[t.saturating_sub(i)][d];
                s += i as f64 * (a - b);
            }
            row[CEPS - 1 + d] = s / norm;
        }
    }
    let speech: Vec<usize> = (0..n).filter(|&t| energy_db[t] > -speech_db).collect();
    let stats: Vec<usize> = if speech.len() >= 10 {
        speech
    } else {
        (0..n).collect()
    };
    let mut values = vec![0.0f32; n * DIM];
    for d in 0..VOICING {
        let count = stats.len().max(1) as f64;
        let mean = stats.iter().map(|&t| raw[t * DIM + d]).sum::<f64>() / count;
        let var = stats
            .iter()
            .map(|&t| (raw[t * DIM + d] - mean).powi(2))
            .sum::<f64>()
            / count;
        let scale = 1.0 / var.sqrt().max(1e-9);
        for t in 0..n {
            values[t * DIM + d] = ((raw[t * DIM + d] - mean) * scale) as f32;
        }
    }
    Features {
        hop_ms,
        values,
        energy_db,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(hz: f32, seconds: f32) -> Vec<f32> {
        (0..(seconds * RATE as f32) as usize)
            .map(|n| 0.5 * (2.0 * std::f32::consts::PI * hz * n as f32 / RATE as f32).sin())
            .collect()
    }

    #[test]
    fn frames_are_centred_every_hop_and_normalised() {
        let mut x = tone(300.0, 0.5);
        x.extend(tone(2500.0, 0.5));
        let f = extract(&x, 5.0, 1.0, 60.0);
        assert_eq!(f.len(), 200);
        for d in 0..DIM {
            let mean: f32 = (0..f.len()).map(|t| f.frame(t)[d]).sum::<f32>() / f.len() as f32;
            assert!(mean.abs() < 0.05, "dimension {d} mean {mean}");
        }
        // The two halves differ, and each is steady inside.
        let dist = |a: &[f32], b: &[f32]| -> f32 {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y) * (x - y))
                .sum::<f32>()
                .sqrt()
        };
        assert!(dist(f.frame(40), f.frame(160)) > 5.0 * dist(f.frame(40), f.frame(60)));
        assert!(f.energy_db.iter().all(|e| *e <= 0.0 && e.is_finite()));
    }

    #[test]
    fn silence_is_finite_and_a_coarser_scale_averages() {
        let mut x = vec![0.0f32; 4000];
        x.extend(tone(500.0, 0.25));
        let f = extract(&x, 5.0, 1.0, 60.0);
        assert!(f.values.iter().all(|v| v.is_finite()));
        assert!(
            f.energy_db[10] < -60.0 && f.energy_db[70] > -3.0,
            "{:?}",
            &f.energy_db[..5]
        );
        let c = f.downsample(4);
        assert_eq!(c.len(), f.len().div_ceil(4));
        assert_eq!(c.hop_ms, 20.0);
    }

    #[test]
    fn a_warped_filterbank_follows_a_higher_voice() {
        // The filter that peaks at 1000 Hz unwarped peaks at 1120 Hz with the edges 12 % up.
        let peak = |bank: &[(usize, Vec<f64>)], hz: f64| {
            let bin = (hz / (f64::from(RATE) / FFT_LEN as f64)).round() as usize;
            (0..bank.len())
                .max_by(|&a, &b| {
                    let w = |f: usize| {
                        let (first, ws) = &bank[f];
                        bin.checked_sub(*first)
                            .and_then(|i| ws.get(i))
                            .copied()
                            .unwrap_or(0.0)
                    };
                    w(a).total_cmp(&w(b))
                })
                .unwrap_or(0)
        };
        assert_eq!(
            peak(&filterbank(1.0), 1000.0),
            peak(&filterbank(1.12), 1120.0)
        );
        assert_ne!(
            peak(&filterbank(1.0), 1000.0),
            peak(&filterbank(1.0), 1500.0)
        );
    }

    /// A 2 kHz tone at `amp` for 0.6 s between 0.2 s of silence either side, in noise of `noise`
    /// amplitude (a fixed pseudo-random sequence, uniform).
    fn tone_in_noise(amp: f32, noise: f32) -> Vec<f32> {
        let mut state = 12345u32;
        (0..RATE as usize)
            .map(|n| {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let r = (state >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0;
                let t = n as f32 / RATE as f32;
                let s = if (0.2..0.8).contains(&t) {
                    amp * (2.0 * std::f32::consts::PI * 2000.0 * t).sin()
                } else {
                    0.0
                };
                s + noise * r
            })
            .collect()
    }

    #[test]
    fn the_noise_is_measured_in_the_silence_and_lies_where_the_ratio_puts_it() {
        // Tone power 0.125, uniform noise power 0.01²/3: 36 dB apart. After pre-emphasis the
        // tone loses 2.4 dB and the noise in the speech band (100-4000 Hz, half of it) 1.4 dB
        // and half its power: 38 dB.
        let x = tone_in_noise(0.5, 0.01);
        let spectra = spectra(&x, 5.0);
        let noise = Noise::estimate(&spectra);
        let below = noise.below_speech_db();
        assert!((36.0..40.0).contains(&below), "{below:.1} dB");
        let above = spectra.above_noise_db(&noise);
        // Inside the silence the frames sit at the noise (within the 3 dB a frame of noise
        // varies by); inside the tone far above it.
        assert!(
            above[10..30].iter().all(|a| a.abs() < 3.0),
            "{:?}",
            &above[10..30]
        );
        assert!(above[60..150].iter().all(|a| *a > 30.0));
    }

    #[test]
    fn our_voice_gets_the_recordings_noise_at_the_recordings_ratio() {
        let noisy = spectra(&tone_in_noise(0.5, 0.01), 5.0);
        let noise = Noise::estimate(&noisy);
        // Our voice: the same tone ten times quieter, in digital silence.
        let quiet: Vec<f32> = tone_in_noise(0.05, 0.0);
        let mut ours = spectra(&quiet, 5.0);
        let scaled = noise.scaled_to(&ours);
        ours.add_noise(&scaled);
        let n = Noise::estimate(&ours);
        assert!(
            (n.below_speech_db() - noise.below_speech_db()).abs() < 1.0,
            "{:.1} vs {:.1} dB",
            n.below_speech_db(),
            noise.below_speech_db()
        );
        // Its silence is now the noise, not digital silence.
        let above = ours.above_noise_db(&scaled);
        assert!(above[10..30].iter().all(|a| a.abs() < 1.0));
        // No noise adds nothing.
        let mut clean = spectra(&quiet, 5.0);
        clean.add_noise(&Noise::none().scaled_to(&clean));
        assert_eq!(clean, spectra(&quiet, 5.0));
    }
}
