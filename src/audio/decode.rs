//! Reading a recording: WAV (any common rate, channel count and sample format), FLAC, MP3 and
//! Ogg Vorbis, decoded by symphonia into [`Recording`], which keeps the file's own rate and
//! channels and gives a mono mix ([`Recording::mono`]) for analysis.
//!
//! Everything that makes a file unusable is an [`AudioError::Decode`] naming the file and the
//! problem: it cannot be opened, its format is not one of these, it holds no audio track, it
//! decodes to no samples or only silence-free nothing, its sample rate is outside
//! [`MIN_RATE`]-[`MAX_RATE`], or it is longer than [`MAX_SECONDS`].
//!
//! ```
//! use talking_head::audio::decode::read_audio;
//! use talking_head::audio::wav::write_wav;
//! use talking_head::speech::synth::Pcm;
//! let path = std::env::temp_dir().join(format!("th-decode-doc-{}.wav", std::process::id()));
//! let pcm = Pcm { sample_rate: 22_050, samples: vec![0.25; 2205] };
//! write_wav(&path, &pcm, None).unwrap();
//! let rec = read_audio(&path).unwrap();
//! assert_eq!((rec.sample_rate, rec.channels), (22_050, 1));
//! assert!((rec.duration_s() - 0.1).abs() < 1e-9);
//! std::fs::remove_file(&path).unwrap();
//! ```

use super::AudioError;
use crate::speech::synth::Pcm;
use std::path::Path;
use symphonia::core::codecs::audio::AudioDecoderOptions;
use symphonia::core::errors::Error as SymError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, TrackType};
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::MetadataOptions;

/// The lowest sample rate accepted, Hz (telephone speech).
pub const MIN_RATE: u32 = 8_000;
/// The highest sample rate accepted, Hz.
pub const MAX_RATE: u32 = 384_000;
/// The longest recording accepted, seconds.
pub const MAX_SECONDS: f64 = 20.0 * 60.0;

/// A decoded recording at its own sample rate and channel count.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Samples per second (per channel).
    pub sample_rate: u32,
    /// Number of channels.
    pub channels: u16,
    /// The samples in [-1, 1], channels interleaved.
    pub samples: Vec<f32>,
}

impl Recording {
    /// Frames (samples per channel).
    pub fn frames(&self) -> usize {
        self.samples.len() / usize::from(self.channels.max(1))
    }

    /// Length in seconds.
    pub fn duration_s(&self) -> f64 {
        self.frames() as f64 / f64::from(self.sample_rate.max(1))
    }

    /// The channels averaged into one, at the recording's rate.
    pub fn mono(&self) -> Pcm {
        let c = usize::from(self.channels.max(1));
        let samples = if c == 1 {
            self.samples.clone()
        } else {
            self.samples
                .chunks_exact(c)
                .map(|f| f.iter().sum::<f32>() / c as f32)
                .collect()
        };
        Pcm {
            sample_rate: self.sample_rate,
            samples,
        }
    }
}

fn bad(path: &Path, message: impl Into<String>) -> AudioError {
    AudioError::Decode {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// Reads and decodes an audio file (WAV, FLAC, MP3, Ogg Vorbis).
pub fn read_audio(path: &Path) -> Result<Recording, AudioError> {
    let file = std::fs::File::open(path).map_err(|e| bad(path, format!("cannot open it: {e}")))?;
    let mss = MediaSourceStream::new(Box::new(file), Default::default());
    let mut hint = Hint::new();
    if let Some(ext) = path.extension().and_then(|e| e.to_str()) {
        hint.with_extension(ext);
    }
    let unreadable = |e: SymError| match e {
        SymError::Unsupported(_) => bad(
            path,
            "not an audio file this program reads (WAV, FLAC, MP3 or Ogg Vorbis)",
        ),
        other => bad(path, other.to_string()),
    };
    let mut format = symphonia::default::get_probe()
        .probe(
            &hint,
            mss,
            FormatOptions::default(),
            MetadataOptions::default(),
        )
        .map_err(unreadable)?;
    let track = format
        .default_track(TrackType::Audio)
        .ok_or_else(|| bad(path, "it holds no audio track"))?;
    let params = track
        .codec_params
        .as_ref()
        .and_then(|p| p.audio())
        .ok_or_else(|| bad(path, "its audio track has no codec parameters"))?
        .clone();
    let track_id = track.id;
    check_rate(path, params.sample_rate)?;
    let mut decoder = symphonia::default::get_codecs()
        .make_audio_decoder(&params, &AudioDecoderOptions::default())
        .map_err(unreadable)?;
    let mut samples: Vec<f32> = Vec::new();
    let mut block: Vec<f32> = Vec::new();
    let mut spec: Option<(u32, u16)> = None;
    loop {
        let packet = match format.next_packet() {
            Ok(Some(p)) => p,
            Ok(None) => break,
            // A file cut short mid-packet: keep what decoded.
            Err(SymError::IoError(e)) if e.kind() == std::io::ErrorKind::UnexpectedEof => break,
            Err(e) => return Err(bad(path, e.to_string())),
        };
        if packet.track_id != track_id {
            continue;
        }
        let buf = match decoder.decode(&packet) {
            Ok(b) => b,
            // A damaged packet is skipped, as players do.
            Err(SymError::DecodeError(_)) => continue,
            Err(e) => return Err(bad(path, e.to_string())),
        };
        let rate = buf.spec().rate();
        let channels = u16::try_from(buf.spec().channels().count())
            .map_err(|_| bad(path, "it has too many channels"))?;
        match spec {
            None => {
                check_rate(path, Some(rate))?;
                if channels == 0 {
                    return Err(bad(path, "its audio has no channels"));
                }
                spec = Some((rate, channels));
            }
            Some(s) if s != (rate, channels) => {
                return Err(bad(
                    path,
                    "its sample rate or channel count changes part way through",
                ))
            }
            Some(_) => {}
        }
        buf.copy_to_vec_interleaved(&mut block);
        samples.extend_from_slice(&block);
        let seconds = samples.len() as f64 / (f64::from(rate) * f64::from(channels));
        if seconds > MAX_SECONDS {
            return Err(bad(
                path,
                format!(
                    "it is longer than {:.0} minutes, the most this program reads",
                    MAX_SECONDS / 60.0
                ),
            ));
        }
    }
    let Some((sample_rate, channels)) = spec else {
        return Err(bad(path, "it holds no audio samples"));
    };
    if samples.is_empty() {
        return Err(bad(path, "it holds no audio samples"));
    }
    if samples.iter().any(|s| !s.is_finite()) {
        return Err(bad(path, "it holds samples that are not finite numbers"));
    }
    Ok(Recording {
        sample_rate,
        channels,
        samples,
    })
}

fn check_rate(path: &Path, rate: Option<u32>) -> Result<(), AudioError> {
    match rate {
        None => Err(bad(path, "its sample rate is not given")),
        Some(r) if !(MIN_RATE..=MAX_RATE).contains(&r) => Err(bad(
            path,
            format!("its sample rate {r} Hz is outside {MIN_RATE}-{MAX_RATE} Hz"),
        )),
        Some(_) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("th-decode-{}-{name}", std::process::id()))
    }

    fn write_stereo(path: &Path, rate: u32, bits: u16, frames: usize) {
        let spec = hound::WavSpec {
            channels: 2,
            sample_rate: rate,
            bits_per_sample: bits,
            sample_format: hound::SampleFormat::Int,
        };
        let mut w = hound::WavWriter::create(path, spec).expect("create");
        let full = (1i32 << (bits - 1)) - 1;
        for n in 0..frames {
            let x = (n as f32 * 0.05).sin();
            w.write_sample((x * 0.5 * full as f32) as i32)
                .expect("left");
            w.write_sample((-x * 0.5 * full as f32) as i32)
                .expect("right");
        }
        w.finalize().expect("finalize");
    }

    #[test]
    fn stereo_24_bit_wav_at_44k1_keeps_its_rate_and_channels() {
        let path = temp("stereo.wav");
        write_stereo(&path, 44_100, 24, 4410);
        let rec = read_audio(&path).expect("decode");
        std::fs::remove_file(&path).ok();
        assert_eq!(
            (rec.sample_rate, rec.channels, rec.frames()),
            (44_100, 2, 4410)
        );
        let left_peak = rec
            .samples
            .iter()
            .step_by(2)
            .fold(0.0f32, |m, s| m.max(s.abs()));
        assert!((left_peak - 0.5).abs() < 0.01, "{left_peak}");
        // The channels are in antiphase: their mix is silence.
        assert!(rec.mono().samples.iter().all(|s| s.abs() < 1e-4));
    }

    #[test]
    fn bad_files_are_named_with_the_reason() {
        let missing = read_audio(Path::new("no-such-recording.wav")).expect_err("missing");
        assert!(missing.to_string().contains("cannot open"), "{missing}");
        let text = temp("notes.wav");
        std::fs::write(&text, "these are not samples").expect("write");
        let e = read_audio(&text).expect_err("text");
        std::fs::remove_file(&text).ok();
        assert!(e.to_string().contains("notes.wav"), "{e}");
        let empty = temp("empty.wav");
        write_stereo(&empty, 16_000, 16, 0);
        let e = read_audio(&empty).expect_err("empty");
        std::fs::remove_file(&empty).ok();
        assert!(e.to_string().contains("no audio samples"), "{e}");
        let slow = temp("slow.wav");
        write_stereo(&slow, 4_000, 16, 400);
        let e = read_audio(&slow).expect_err("rate");
        std::fs::remove_file(&slow).ok();
        assert!(e.to_string().contains("4000 Hz"), "{e}");
    }
}
