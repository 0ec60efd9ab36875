//! Signal processing of the formant voice: the Klatt resonator and antiresonator, the
//! KLGLOTT88-style glottal flow source with spectral tilt, jitter and shimmer, the noise
//! generator, and [`render`], which turns a track of parameter [`Frame`]s into samples through
//! the cascade (voicing, aspiration, nasal pole/zero, F8…F1) and parallel (frication, bursts:
//! F2…F6 and a bypass) branches.
//!
//! ```text
//!  glottal flow derivative ─► tilt ─► ×AV ─┐
//!  noise ─► ×(AH + breathiness·AV·open) ───┴► NP ► NZ ► F8 ► … ► F2 ► F1 ───────┐
//!  noise ─► ×AF ─┬► A2·F2 − A3·F3 + A4·F4 − A5·F5 + A6·F6 + AB ─────────────────┴► ×gain ► out
//! ```
//!
//! Everything here is private to the formant voice; `formant_plan` fills the frames.

use std::f64::consts::PI;

/// Number of resonators in the parallel branch (F2 … F6).
pub(crate) const PARALLEL: usize = 5;

/// Number of formants in the cascade branch (F1 … F8: at 16 kHz the poles above F5 carry the
/// high-frequency energy of voiced sounds).
pub(crate) const CASCADE: usize = 8;

/// Gain of the parallel branch (+20 dB), so that frication and voicing amplitudes of the same
/// order give sounds of comparable loudness: each parallel formant has unit gain only at its
/// peak, while the cascade's resonances multiply.
const PARALLEL_GAIN: f64 = 10.0;

/// RMS of the noise sources: that of the flow derivative at 100 Hz with open quotient 0.5, so
/// that equal dB on voicing and noise mean equal power at the source. (The derivative's RMS is
/// `6.75 · sqrt(OQ · 2/15) / (OQ · T)` for a period of `T` samples.)
const NOISE_RMS: f64 = 6.75 * 0.258_198_889_747_161_1 / (0.5 * 160.0);

/// Filter coefficients `(A, B, C)` of a second-order section.
type Coefficients = [f64; 3];

/// Coefficients that glide linearly, sample by sample, from one frame's values to the next:
/// a direct-form filter whose coefficients jump every frame modulates the sound at the frame
/// rate (the stored oscillation is reinterpreted at the new frequency), which is audible and
/// breaks the periodicity of the voice. Every point on the line between two stable pole pairs
/// is stable (the stability region of `(B, C)` is a triangle, hence convex).
#[derive(Debug, Clone, Copy, Default)]
struct Glide {
    now: Coefficients,
    step: Coefficients,
    target: Coefficients,
}

impl Glide {
    /// Starts gliding toward `target` over `n` samples (from the previous target, which the
    /// last glide has reached); the first call jumps there.
    fn toward(&mut self, target: Coefficients, n: usize, first: bool) {
        self.now = if first { target } else { self.target };
        self.target = target;
        let n = n.max(1) as f64;
        for ((step, t), now) in self.step.iter_mut().zip(target).zip(self.now) {
            *step = (t - now) / n;
        }
    }

    #[inline(always)]
    fn advance(&mut self) {
        for (now, step) in self.now.iter_mut().zip(self.step) {
            *now += step;
        }
    }
}

/// Klatt's two-pole resonator: `y[n] = A·x[n] + B·y[n-1] + C·y[n-2]`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Resonator {
    k: Glide,
    y1: f64,
    y2: f64,
}

/// The feedback coefficients `(B, C)` of a pole pair at `f_hz` with bandwidth `bw_hz`.
fn pole_coefficients(f_hz: f64, bw_hz: f64, fs: f64) -> (f64, f64) {
    let f = f_hz.clamp(1.0, 0.49 * fs);
    let bw = bw_hz.clamp(1.0, 0.49 * fs);
    let r = (-PI * bw / fs).exp();
    (2.0 * r * (2.0 * PI * f / fs).cos(), -r * r)
}

/// A resonance with unity gain at 0 Hz (`A = 1 − B − C`), as in the cascade branch.
pub(crate) fn unity_dc(f_hz: f64, bw_hz: f64, fs: f64) -> Coefficients {
    let (b, c) = pole_coefficients(f_hz, bw_hz, fs);
    [1.0 - b - c, b, c]
}

/// A resonance with gain `peak_gain` at its centre frequency, as in the parallel branch, where
/// each formant's amplitude is a parameter of its own.
pub(crate) fn unity_peak(f_hz: f64, bw_hz: f64, fs: f64, peak_gain: f64) -> Coefficients {
    let (b, c) = pole_coefficients(f_hz, bw_hz, fs);
    let w = 2.0 * PI * f_hz.clamp(1.0, 0.49 * fs) / fs;
    let re = 1.0 - b * w.cos() - c * (2.0 * w).cos();
    let im = b * w.sin() + c * (2.0 * w).sin();
    [peak_gain * re.hypot(im), b, c]
}

impl Resonator {
    /// Sets the coefficients at once.
    #[cfg(test)]
    pub(crate) fn set(&mut self, k: Coefficients) {
        self.k.toward(k, 1, true);
    }

    /// Glides to `k` over the next `n` samples (`first`: jump there).
    pub(crate) fn glide(&mut self, k: Coefficients, n: usize, first: bool) {
        self.k.toward(k, n, first);
    }

    /// Filters one sample.
    #[inline(always)]
    pub(crate) fn process(&mut self, x: f64) -> f64 {
        let [a, b, c] = self.k.now;
        let y = a * x + b * self.y1 + c * self.y2;
        self.y2 = self.y1;
        self.y1 = y;
        self.k.advance();
        y
    }

    /// Whether the filter has rung out; a rung-out filter is reset to exact zeros so that no
    /// denormal numbers slow the loop down.
    pub(crate) fn settle(&mut self) -> bool {
        if self.y1.abs() < 1e-12 && self.y2.abs() < 1e-12 {
            self.y1 = 0.0;
            self.y2 = 0.0;
            true
        } else {
            false
        }
    }

    /// Magnitude of the frequency response at `f_hz` (current coefficients).
    #[cfg(test)]
    pub(crate) fn gain_at(&self, f_hz: f64, fs: f64) -> f64 {
        let [a, b, c] = self.k.now;
        let w = 2.0 * PI * f_hz / fs;
        let re = 1.0 - b * w.cos() - c * (2.0 * w).cos();
        let im = b * w.sin() + c * (2.0 * w).sin();
        a / re.hypot(im)
    }
}

/// Klatt's antiresonator (a zero pair), the inverse of a unity-DC resonator:
/// `y[n] = A'·x[n] + B'·x[n-1] + C'·x[n-2]`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct AntiResonator {
    k: Glide,
    x1: f64,
    x2: f64,
}

/// The coefficients of a zero pair at `f_hz`, unity gain at 0 Hz.
pub(crate) fn zero_pair(f_hz: f64, bw_hz: f64, fs: f64) -> Coefficients {
    let (b, c) = pole_coefficients(f_hz, bw_hz, fs);
    let a = 1.0 - b - c;
    [1.0 / a, -b / a, -c / a]
}

impl AntiResonator {
    /// Sets the coefficients at once.
    #[cfg(test)]
    pub(crate) fn set(&mut self, k: Coefficients) {
        self.k.toward(k, 1, true);
    }

    /// Glides to `k` over the next `n` samples (`first`: jump there).
    pub(crate) fn glide(&mut self, k: Coefficients, n: usize, first: bool) {
        self.k.toward(k, n, first);
    }

    /// Filters one sample.
    #[inline(always)]
    pub(crate) fn process(&mut self, x: f64) -> f64 {
        let [a, b, c] = self.k.now;
        let y = a * x + b * self.x1 + c * self.x2;
        self.x2 = self.x1;
        self.x1 = x;
        self.k.advance();
        y
    }
}

/// Spectral tilt of the voicing source (KLSYN88's TL), passing 0 Hz unchanged: for
/// `tilt_db > 0` a one-pole low-pass attenuating 3 kHz by that much, for `tilt_db < 0` a
/// one-zero emphasis boosting 3 kHz by `−tilt_db` (a tense, "blaring" source). In general
/// `y[n] = g·(x[n] − b·x[n−1]) + a·y[n−1]` with `g = (1 − a)/(1 − b)`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Tilt {
    a: f64,
    b: f64,
    g: f64,
    x1: f64,
    y1: f64,
}

impl Tilt {
    /// Sets the attenuation at 3 kHz in dB (0 = flat, negative = boost).
    pub(crate) fn set(&mut self, tilt_db: f64, fs: f64) {
        let (a, b) = if tilt_db >= 0.0 {
            (tilt_pole(tilt_db, fs), 0.0)
        } else {
            (0.0, tilt_zero(-tilt_db, fs))
        };
        self.a = a;
        self.b = b;
        self.g = (1.0 - a) / (1.0 - b);
    }

    /// Filters one sample.
    #[inline(always)]
    pub(crate) fn process(&mut self, x: f64) -> f64 {
        let y = self.g * (x - self.b * self.x1) + self.a * self.y1;
        self.x1 = x;
        self.y1 = y;
        y
    }
}

/// The tilt's reference frequency as an angle.
fn tilt_omega(fs: f64) -> f64 {
    2.0 * PI * 3000f64.min(0.45 * fs) / fs
}

/// The pole of a one-pole low-pass `(1 − a) / (1 − a·z⁻¹)` whose gain at 3 kHz is
/// `−tilt_db` dB: the smaller root of `(1 − g²)a² − 2(1 − g²·cos ω)a + (1 − g²) = 0`.
fn tilt_pole(tilt_db: f64, fs: f64) -> f64 {
    let tilt_db = tilt_db.clamp(0.0, 60.0);
    if tilt_db < 1e-3 {
        return 0.0;
    }
    let g2 = 10f64.powf(-tilt_db / 10.0);
    let p = 1.0 - g2 * tilt_omega(fs).cos();
    let q = 1.0 - g2;
    ((p - (p * p - q * q).max(0.0).sqrt()) / q).clamp(0.0, 0.999)
}

/// The zero of a one-zero emphasis `(1 − b·z⁻¹) / (1 − b)` whose gain at 3 kHz is
/// `+boost_db` dB: the root below 1 of `b² − 2c·b + 1 = 0`, `c = (cos ω − g²)/(1 − g²)`.
fn tilt_zero(boost_db: f64, fs: f64) -> f64 {
    let boost_db = boost_db.clamp(0.0, 20.0);
    if boost_db < 1e-3 {
        return 0.0;
    }
    let g2 = 10f64.powf(boost_db / 10.0);
    let c = (tilt_omega(fs).cos() - g2) / (1.0 - g2);
    (c - (c * c - 1.0).max(0.0).sqrt()).clamp(0.0, 0.95)
}

/// A fast deterministic noise generator (xorshift64*), roughly Gaussian (sum of two uniforms).
#[derive(Debug, Clone)]
pub(crate) struct Noise {
    state: u64,
}

impl Noise {
    /// A generator with a fixed seed, so the same input always gives the same samples.
    pub(crate) fn new(seed: u64) -> Self {
        Self { state: seed | 1 }
    }

    /// Uniform in [-1, 1).
    #[inline(always)]
    pub(crate) fn uniform(&mut self) -> f64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        let v = self.state.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((v >> 11) as f64) * (2.0 / (1u64 << 53) as f64) - 1.0
    }

    /// Zero mean, unit variance, triangular distribution.
    #[inline(always)]
    pub(crate) fn sample(&mut self) -> f64 {
        // The sum of two uniforms on [-1, 1) has variance 2/3.
        (self.uniform() + self.uniform()) * 1.224_744_871
    }
}

/// The glottal source: KLGLOTT88's flow `U(x) = 27/4 · x²(1 − x)` over the open phase
/// (`x` = time since opening / open-phase length; peak flow √(OQ/0.5)), zero in the closed phase; the
/// source is its first difference (flow derivative, which includes the lip radiation). A lower
/// open quotient gives a shorter, steeper closing (a tenser voice, more high-frequency
/// energy); a higher one a smoother, lax pulse.
#[derive(Debug, Clone)]
pub(crate) struct Glottis {
    /// Position within the current period, in samples.
    t: f64,
    /// Length of the current period, in samples.
    period: f64,
    /// Length of the current open phase, in samples.
    open: f64,
    /// Amplitude of the current period (shimmer).
    amplitude: f64,
    /// Flow at the previous sample.
    prev_flow: f64,
}

impl Glottis {
    pub(crate) fn new() -> Self {
        Self {
            t: 0.0,
            period: 0.0,
            open: 0.0,
            amplitude: 1.0,
            prev_flow: 0.0,
        }
    }

    /// The next sample of the flow derivative and whether the glottis is open.
    /// `period` (samples) and `open_quotient` are read only when a new period starts;
    /// `jitter` and `shimmer` are relative random perturbations of each period's length and
    /// amplitude.
    #[inline(always)]
    pub(crate) fn next(
        &mut self,
        period: f64,
        open_quotient: f64,
        jitter: f64,
        shimmer: f64,
        noise: &mut Noise,
    ) -> (f64, bool) {
        if self.t >= self.period {
            // A new period starts; carry the fractional part so F0 is exact on average.
            self.t = if self.period > 0.0 {
                self.t - self.period
            } else {
                0.0
            };
            self.period = (period * (1.0 + jitter * noise.uniform())).max(2.0);
            let oq = open_quotient.clamp(0.1, 0.95);
            self.open = oq * self.period;
            // A pressed (low open quotient) voice passes less air: peak flow ∝ √OQ.
            self.amplitude = (oq / 0.5).sqrt() * (1.0 + shimmer * noise.uniform());
        }
        let x = self.t / self.open;
        let flow = if x < 1.0 {
            6.75 * x * x * (1.0 - x) * self.amplitude
        } else {
            0.0
        };
        let d = flow - self.prev_flow;
        self.prev_flow = flow;
        self.t += 1.0;
        (d, x < 1.0)
    }

    /// Restarts the pulse train (after a voiceless stretch), opening at the next sample.
    pub(crate) fn restart(&mut self) {
        self.t = 0.0;
        self.period = 0.0;
        self.prev_flow = 0.0;
    }
}

/// The synthesis parameters at one frame. Amplitudes are linear; the renderer interpolates
/// them sample by sample toward the next frame, and sets the filters at each frame start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// Fundamental frequency, Hz (flutter included).
    pub f0_hz: f64,
    /// Voicing amplitude.
    pub av: f64,
    /// Aspiration amplitude (cascade branch).
    pub ah: f64,
    /// Frication amplitude (parallel branch input).
    pub af: f64,
    /// Parallel formant amplitudes A2 … A6 (gain at each formant's peak).
    pub parallel: [f64; PARALLEL],
    /// Parallel bypass amplitude AB (flat spectrum).
    pub bypass: f64,
    /// Formant frequencies F1 … F8, Hz.
    pub formants_hz: [f64; CASCADE],
    /// Formant bandwidths B1 … B8, Hz.
    pub bandwidths_hz: [f64; CASCADE],
    /// Nasal pole frequency and bandwidth, Hz.
    pub nasal_pole_hz: f64,
    pub nasal_pole_bw_hz: f64,
    /// Nasal zero frequency and bandwidth, Hz (equal to the pole outside nasal sounds).
    pub nasal_zero_hz: f64,
    pub nasal_zero_bw_hz: f64,
    /// Open quotient of the glottal pulse, 0-1.
    pub open_quotient: f64,
    /// Spectral tilt of the voicing source, dB down at 3 kHz.
    pub tilt_db: f64,
    /// Aspiration mixed into voicing, relative to AV (breathiness).
    pub breathiness: f64,
    /// Relative jitter and shimmer of each period.
    pub jitter: f64,
    pub shimmer: f64,
    /// Output gain (voice level × volume).
    pub gain: f64,
}

impl Frame {
    /// A silent frame with the filters at neutral values.
    #[cfg(test)]
    pub(crate) fn silent() -> Self {
        Self {
            f0_hz: 100.0,
            av: 0.0,
            ah: 0.0,
            af: 0.0,
            parallel: [0.0; PARALLEL],
            bypass: 0.0,
            formants_hz: [
                500.0, 1500.0, 2500.0, 3500.0, 4500.0, 5500.0, 6500.0, 7500.0,
            ],
            bandwidths_hz: [60.0, 90.0, 150.0, 250.0, 300.0, 500.0, 700.0, 900.0],
            nasal_pole_hz: 270.0,
            nasal_pole_bw_hz: 100.0,
            nasal_zero_hz: 270.0,
            nasal_zero_bw_hz: 100.0,
            open_quotient: 0.5,
            tilt_db: 0.0,
            breathiness: 0.0,
            jitter: 0.0,
            shimmer: 0.0,
            gain: 1.0,
        }
    }
}

/// Linear step of an amplitude across one frame.
#[inline(always)]
fn step(from: f64, to: f64, n: usize) -> f64 {
    (to - from) / n as f64
}

/// Renders `frames` (one every `frame_len` samples, the first at sample 0) into exactly
/// `n_samples` samples at `fs` Hz. Output is soft-limited to stay within [-1, 1].
pub(crate) fn render(
    frames: &[Frame],
    frame_len: usize,
    n_samples: usize,
    fs: f64,
    seed: u64,
) -> Vec<f32> {
    let mut out = Vec::with_capacity(n_samples);
    let mut synth = Synth::new(seed, fs, frame_len);
    for (k, frame) in frames.iter().enumerate() {
        let start = k * frame_len;
        if start >= n_samples {
            break;
        }
        let n = frame_len.min(n_samples - start);
        let next = frames.get(k + 1).unwrap_or(frame);
        synth.frame(frame, next, k == 0, n, &mut out);
    }
    out.resize(n_samples, 0.0);
    out
}

/// Which branches of the synthesizer a frame needs.
#[derive(Debug, Clone, Copy)]
struct Active {
    /// Voicing at either end of the frame.
    voiced: bool,
    /// Voicing or aspiration into the cascade.
    cascade_on: bool,
    /// Frication into the parallel branch.
    frication_on: bool,
    /// The parallel resonators still ring from earlier frames.
    parallel_ringing: bool,
}

/// The synthesizer's state from frame to frame: source, filters, noise.
struct Synth {
    fs: f64,
    frame_len: usize,
    noise: Noise,
    glottis: Glottis,
    tilt: Tilt,
    nasal_pole: Resonator,
    nasal_zero: AntiResonator,
    cascade: [Resonator; CASCADE],
    parallel: [Resonator; PARALLEL],
    voicing_was_on: bool,
}

impl Synth {
    fn new(seed: u64, fs: f64, frame_len: usize) -> Self {
        Self {
            fs,
            frame_len,
            noise: Noise::new(seed),
            glottis: Glottis::new(),
            tilt: Tilt::default(),
            nasal_pole: Resonator::default(),
            nasal_zero: AntiResonator::default(),
            cascade: [Resonator::default(); CASCADE],
            parallel: [Resonator::default(); PARALLEL],
            voicing_was_on: false,
        }
    }

    /// Appends one frame's `n` samples: the filters glide toward `next`, and a frame with
    /// nothing sounding or ringing is silence.
    fn frame(&mut self, frame: &Frame, next: &Frame, first: bool, n: usize, out: &mut Vec<f32>) {
        self.tilt.set(frame.tilt_db, self.fs);
        self.glide_filters(next, first);
        let frication_on = frame.af > 0.0 || next.af > 0.0;
        let cascade_on = frame.av > 0.0 || next.av > 0.0 || frame.ah > 0.0 || next.ah > 0.0;
        let cascade_ringing =
            !(self.nasal_pole.settle() & self.cascade.iter_mut().all(|r| r.settle()));
        let parallel_ringing = !self.parallel.iter_mut().all(|r| r.settle());
        if !cascade_on && !frication_on && !cascade_ringing && !parallel_ringing {
            out.extend(std::iter::repeat_n(0.0, n));
            self.voicing_was_on = false;
            return;
        }
        let voiced = frame.av > 0.0 || next.av > 0.0;
        if voiced && !self.voicing_was_on {
            self.glottis.restart();
        }
        self.voicing_was_on = voiced;
        let active = Active {
            voiced,
            cascade_on,
            frication_on,
            parallel_ringing,
        };
        self.samples(frame, next, active, n, out);
    }

    /// Filters glide from this frame's coefficients (reached at the end of the last frame)
    /// to the next frame's: nasal pole and zero, the cascade F8 … F1, the parallel
    /// formants (adjacent ones alternate in sign so their skirts do not cancel).
    fn glide_filters(&mut self, next: &Frame, first: bool) {
        let (fs, frame_len) = (self.fs, self.frame_len);
        self.nasal_pole.glide(
            unity_dc(next.nasal_pole_hz, next.nasal_pole_bw_hz, fs),
            frame_len,
            first,
        );
        self.nasal_zero.glide(
            zero_pair(next.nasal_zero_hz, next.nasal_zero_bw_hz, fs),
            frame_len,
            first,
        );
        for (i, r) in self.cascade.iter_mut().enumerate() {
            let j = CASCADE - 1 - i;
            r.glide(
                unity_dc(next.formants_hz[j], next.bandwidths_hz[j], fs),
                frame_len,
                first,
            );
        }
        for (i, r) in self.parallel.iter_mut().enumerate() {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let k = unity_peak(
                next.formants_hz[i + 1],
                next.bandwidths_hz[i + 1],
                fs,
                sign * next.parallel[i],
            );
            r.glide(k, frame_len, first);
        }
    }

    /// The frame's samples: source (glottal pulses through the tilt, aspiration and
    /// breath noise) through the nasal and cascade filters, plus frication through the
    /// parallel branch; amplitudes, period and gain step linearly toward `next`.
    fn samples(
        &mut self,
        frame: &Frame,
        next: &Frame,
        active: Active,
        n: usize,
        out: &mut Vec<f32>,
    ) {
        let (fs, frame_len) = (self.fs, self.frame_len);
        let period = fs / frame.f0_hz.max(20.0);
        let period_step = step(period, fs / next.f0_hz.max(20.0), frame_len);
        let mut period = period;
        let (mut av, dav) = (frame.av, step(frame.av, next.av, frame_len));
        let (mut ah, dah) = (frame.ah, step(frame.ah, next.ah, frame_len));
        let (mut af, daf) = (frame.af, step(frame.af, next.af, frame_len));
        let (mut ab, dab) = (frame.bypass, step(frame.bypass, next.bypass, frame_len));
        let (mut br, dbr) = (
            frame.breathiness,
            step(frame.breathiness, next.breathiness, frame_len),
        );
        let (mut gain, dgain) = (frame.gain, step(frame.gain, next.gain, frame_len));
        for _ in 0..n {
            let noise_sample = self.noise.sample() * NOISE_RMS;
            let mut cascade_in = 0.0;
            if active.voiced || active.cascade_on {
                let (source, open) = if active.voiced {
                    self.glottis.next(
                        period,
                        frame.open_quotient,
                        frame.jitter,
                        frame.shimmer,
                        &mut self.noise,
                    )
                } else {
                    (0.0, false)
                };
                let voice = self.tilt.process(source) * av;
                let breath = if open { br * av } else { 0.25 * br * av };
                cascade_in = voice + noise_sample * (ah + breath);
            }
            let mut y = self.nasal_zero.process(self.nasal_pole.process(cascade_in));
            for r in self.cascade.iter_mut() {
                y = r.process(y);
            }
            if active.frication_on || active.parallel_ringing {
                let x = noise_sample * af * PARALLEL_GAIN;
                let mut p = ab * x;
                for r in self.parallel.iter_mut() {
                    p += r.process(x);
                }
                y += p;
            }
            out.push(soft_limit(y * gain) as f32);
            period += period_step;
            av += dav;
            ah += dah;
            af += daf;
            ab += dab;
            br += dbr;
            gain += dgain;
        }
    }
}

/// Passes [-0.9, 0.9] unchanged and bends larger values smoothly toward ±1.
#[inline(always)]
fn soft_limit(x: f64) -> f64 {
    const KNEE: f64 = 0.9;
    let m = x.abs();
    if m <= KNEE {
        x
    } else {
        let bent = KNEE + (1.0 - KNEE) * ((m - KNEE) / (1.0 - KNEE)).tanh();
        bent.copysign(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FS: f64 = 16_000.0;

    #[test]
    fn resonator_peaks_at_its_frequency_with_its_bandwidth() {
        let mut r = Resonator::default();
        r.set(unity_dc(1000.0, 100.0, FS));
        assert!((r.gain_at(0.0, FS) - 1.0).abs() < 1e-9, "unity gain at DC");
        let peak = r.gain_at(1000.0, FS);
        // Half-power points lie about ±BW/2 around the centre.
        let lo = r.gain_at(950.0, FS);
        let hi = r.gain_at(1050.0, FS);
        assert!(peak > r.gain_at(900.0, FS) && peak > r.gain_at(1100.0, FS));
        for g in [lo, hi] {
            let ratio_db = 20.0 * (g / peak).log10();
            assert!(
                (ratio_db + 3.0).abs() < 0.5,
                "half power at ±BW/2: {ratio_db} dB"
            );
        }
        r.set(unity_peak(2500.0, 200.0, FS, 0.5));
        assert!((r.gain_at(2500.0, FS) - 0.5).abs() < 1e-9);
    }

    #[test]
    fn antiresonator_cancels_resonator() {
        let mut r = Resonator::default();
        let mut z = AntiResonator::default();
        r.set(unity_dc(450.0, 100.0, FS));
        z.set(zero_pair(450.0, 100.0, FS));
        let mut noise = Noise::new(7);
        for _ in 0..1000 {
            let x = noise.sample();
            let y = z.process(r.process(x));
            assert!((y - x).abs() < 1e-9);
        }
    }

    /// Gain of a tilt filter at `f_hz`, measured by filtering a sine.
    fn tilt_gain_db(tilt_db: f64, f_hz: f64) -> f64 {
        let mut t = Tilt::default();
        t.set(tilt_db, FS);
        let (mut e_in, mut e_out) = (0.0, 0.0);
        for n in 0..32_000 {
            let x = (2.0 * PI * f_hz * n as f64 / FS).sin();
            let y = t.process(x);
            if n > 16_000 {
                e_in += x * x;
                e_out += y * y;
            }
        }
        10.0 * (e_out / e_in).log10()
    }

    #[test]
    fn tilt_sets_the_gain_at_3khz_and_keeps_low_frequencies() {
        for tilt_db in [-8.0, -3.0, 0.0, 3.0, 10.0, 24.0] {
            let at_3k = tilt_gain_db(tilt_db, 3000.0);
            assert!((at_3k + tilt_db).abs() < 0.05, "{tilt_db} dB: {at_3k}");
            assert!(
                tilt_gain_db(tilt_db, 20.0).abs() < 0.1,
                "{tilt_db} dB at 20 Hz"
            );
        }
        assert_eq!(tilt_pole(0.0, FS), 0.0);
        assert_eq!(tilt_zero(0.0, FS), 0.0);
    }

    #[test]
    fn glottal_pulses_have_the_asked_period_and_open_phase() {
        let mut g = Glottis::new();
        let mut noise = Noise::new(1);
        let period = 160.0; // 100 Hz
        let mut open_samples = 0;
        let mut sum = 0.0;
        for _ in 0..16_000 {
            let (d, open) = g.next(period, 0.6, 0.0, 0.0, &mut noise);
            sum += d;
            open_samples += usize::from(open);
        }
        // Open 60 % of the time; the derivative integrates back to zero flow.
        assert!((open_samples as f64 / 16_000.0 - 0.6).abs() < 0.01);
        assert!(sum.abs() < 1e-9, "flow returns to zero: {sum}");
    }

    #[test]
    fn silent_frames_render_silence_of_the_exact_length() {
        let frames = vec![Frame::silent(); 10];
        let out = render(&frames, 32, 300, FS, 1);
        assert_eq!(out.len(), 300);
        assert!(out.iter().all(|&s| s == 0.0));
    }

    #[test]
    fn soft_limit_keeps_within_one() {
        for x in [-100.0, -1.0, -0.5, 0.0, 0.7, 0.95, 3.0] {
            let y = soft_limit(x);
            assert!(y.abs() <= 1.0);
            if x.abs() <= 0.9 {
                assert_eq!(y, x);
            }
        }
    }
}
