//! 16-bit mono WAV files through hound: [`write_wav`] (optionally at another rate) and
//! [`read_wav`] for tests and tools.
//!
//! ```
//! use talking_head::audio::wav::{read_wav, write_wav};
//! use talking_head::speech::synth::Pcm;
//! let path = std::env::temp_dir().join(format!("th-wav-doc-{}.wav", std::process::id()));
//! let pcm = Pcm { sample_rate: 16_000, samples: vec![0.0, 0.5, -0.5, 1.0] };
//! write_wav(&path, &pcm, None).unwrap();
//! let back = read_wav(&path).unwrap();
//! assert_eq!(back.sample_rate, 16_000);
//! assert!((back.samples[1] - 0.5).abs() < 1e-4);
//! std::fs::remove_file(&path).unwrap();
//! ```

use super::resample::resample;
use super::AudioError;
use crate::speech::synth::Pcm;
use std::path::Path;

/// Sample rates a WAV may be written at besides the voice's own.
pub const OUTPUT_RATES: &[u32] = &[16_000, 22_050, 48_000];

/// Converts a sample in [-1, 1] to 16 bits (clipping outside).
pub fn to_i16(x: f32) -> i16 {
    (x.clamp(-1.0, 1.0) * 32767.0).round() as i16
}

/// Writes `pcm` as a 16-bit mono WAV file, resampled to `rate` when given.
pub fn write_wav(path: &Path, pcm: &Pcm, rate: Option<u32>) -> Result<(), AudioError> {
    let io = |e: hound::Error| AudioError::Wav {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let target = rate.unwrap_or(pcm.sample_rate);
    if target == 0 || pcm.sample_rate == 0 {
        return Err(AudioError::BadRate(target));
    }
    let samples = if target == pcm.sample_rate {
        std::borrow::Cow::Borrowed(&pcm.samples[..])
    } else {
        std::borrow::Cow::Owned(resample(&pcm.samples, pcm.sample_rate, target)?)
    };
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: target,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).map_err(io)?;
    {
        let mut i16w = w.get_i16_writer(samples.len() as u32);
        for &s in samples.iter() {
            i16w.write_sample(to_i16(s));
        }
        i16w.flush().map_err(io)?;
    }
    w.finalize().map_err(io)
}

/// Reads a mono (or the first channel of a multi-channel) WAV file of 16-bit integers or
/// 32-bit floats.
pub fn read_wav(path: &Path) -> Result<Pcm, AudioError> {
    let io = |e: hound::Error| AudioError::Wav {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut r = hound::WavReader::open(path).map_err(io)?;
    let spec = r.spec();
    let channels = usize::from(spec.channels.max(1));
    let all: Vec<f32> = match (spec.sample_format, spec.bits_per_sample) {
        (hound::SampleFormat::Int, bits) if bits <= 32 => {
            let scale = 1.0 / (1u64 << (bits - 1)) as f32;
            r.samples::<i32>()
                .map(|s| s.map(|v| v as f32 * scale))
                .collect::<Result<_, _>>()
                .map_err(io)?
        }
        (hound::SampleFormat::Float, 32) => {
            r.samples::<f32>().collect::<Result<_, _>>().map_err(io)?
        }
        (f, b) => {
            return Err(AudioError::Wav {
                path: path.display().to_string(),
                message: format!("unsupported sample format {f:?} with {b} bits"),
            })
        }
    };
    Ok(Pcm {
        sample_rate: spec.sample_rate,
        samples: all.into_iter().step_by(channels).collect(),
    })
}
