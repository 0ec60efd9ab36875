//! Noise added to a recording at a chosen signal-to-noise ratio, the same on every run: how a
//! recording made with a laptop's microphone in a quiet room, or near a fan, reaches the
//! aligner. Shared by the alignment tests and `tools/align_accuracy.rs` (which includes this
//! file by path).

/// The colour of the noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseKind {
    /// Equal power at every frequency (hiss).
    White,
    /// Equal power in every octave, power falling 3 dB an octave (a fan, a room's rumble).
    Pink,
}

impl std::str::FromStr for NoiseKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "white" => Ok(NoiseKind::White),
            "pink" => Ok(NoiseKind::Pink),
            _ => Err(format!("unknown noise {s:?} (white or pink)")),
        }
    }
}

/// A xorshift generator: reproducible, and good enough for noise.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal value (Box-Muller).
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// `n` samples of noise of unit power.
pub fn noise(kind: NoiseKind, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut out: Vec<f64> = match kind {
        NoiseKind::White => (0..n).map(|_| rng.normal()).collect(),
        NoiseKind::Pink => {
            // Sixteen sources, source k drawn afresh every 2^k samples: their sum has about
            // equal power per octave over the 16 octaves.
            let mut rows = [0.0f64; 16];
            for r in &mut rows {
                *r = rng.normal();
            }
            let mut sum: f64 = rows.iter().sum();
            (0..n)
                .map(|i| {
                    let k = ((i + 1).trailing_zeros() as usize).min(rows.len() - 1);
                    sum -= rows[k];
                    rows[k] = rng.normal();
                    sum += rows[k];
                    sum + rng.normal()
                })
                .collect()
        }
    };
    let mean = out.iter().sum::<f64>() / n.max(1) as f64;
    let power = out.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n.max(1) as f64;
    let scale = 1.0 / power.sqrt().max(1e-12);
    for x in &mut out {
        *x = (*x - mean) * scale;
    }
    out
}

/// The samples (at `rate` Hz) that a reference's phones (name, start s, end s) cover, its pauses
/// (`pau`) left out: the speech that [`add_noise`] measures the ratio against.
pub fn speech_of(phones: &[(String, f64, f64)], rate: u32) -> Vec<std::ops::Range<usize>> {
    let at = |s: f64| (s * f64::from(rate)) as usize;
    phones
        .iter()
        .filter(|p| p.0 != "pau")
        .map(|p| at(p.1)..at(p.2))
        .collect()
}

/// Adds noise to `samples` so that the speech in them (the samples in `speech`, ranges of
/// sample indices) is `snr_db` louder than the noise, by mean power.
pub fn add_noise(
    samples: &mut [f32],
    speech: &[std::ops::Range<usize>],
    kind: NoiseKind,
    snr_db: f64,
    seed: u64,
) {
    let (mut power, mut count) = (0.0f64, 0usize);
    for r in speech {
        for &x in &samples[r.start.min(samples.len())..r.end.min(samples.len())] {
            power += f64::from(x) * f64::from(x);
            count += 1;
        }
    }
    let speech_power = power / count.max(1) as f64;
    let gain = (speech_power / 10f64.powf(snr_db / 10.0)).sqrt();
    let added = noise(kind, samples.len(), seed);
    for (x, n) in samples.iter_mut().zip(added) {
        *x = (f64::from(*x) + gain * n).clamp(-1.0, 1.0) as f32;
    }
}
