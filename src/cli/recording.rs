//! What the commands that speak a voice recording share: the `--audio FILE` and
//! `--text TEXT | --file TRANSCRIPT` arguments, reading and aligning the recording, reading
//! the speaker's prosody into the alignment, and `--emotion auto`.

use anyhow::Context;
use std::path::{Path, PathBuf};
use talking_head::align::prosody::{self, F0Track, ProsodyReport};
use talking_head::align::{Aligner, Alignment};
use talking_head::audio::decode::{read_audio, Recording};
use talking_head::emotion::{EmotionModel, EmotionPoint};
use talking_head::speech::voice::VoiceProsody;

/// The transcript of a recording.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct TranscriptArgs {
    /// The recording's transcript (`-` reads it from standard input).
    #[arg(long = "text", value_name = "TEXT", allow_hyphen_values = true)]
    pub transcript: Option<String>,
    /// Read the recording's transcript from this file.
    #[arg(
        long = "file",
        value_name = "TRANSCRIPT",
        conflicts_with = "transcript"
    )]
    pub transcript_file: Option<PathBuf>,
}

impl TranscriptArgs {
    /// The transcript's text.
    pub fn read(&self) -> anyhow::Result<String> {
        if self.transcript.is_none() && self.transcript_file.is_none() {
            anyhow::bail!("give the recording's transcript with --text TEXT or --file TRANSCRIPT");
        }
        super::say::read_text(self.transcript.as_deref(), self.transcript_file.as_deref())
    }
}

/// A recording aligned with its transcript, with the speaker's prosody read into it.
pub struct Spoken {
    /// The recording as decoded.
    pub recording: Recording,
    /// Where its phones and words are; its documents carry the speaker's accents.
    pub alignment: Alignment,
    /// What the speaker's prosody gave.
    pub prosody: ProsodyReport,
}

/// Reads `audio`, aligns it with `transcript` through our voice `voice`, and reads the
/// speaker's accents and phrase ends into the alignment. Notes go to standard error.
pub fn speak_recording(audio: &Path, transcript: &str, voice: &str) -> anyhow::Result<Spoken> {
    let recording = read_audio(audio)?;
    let aligner = Aligner::open(voice)?;
    for n in &aligner.notes {
        eprintln!("note: {n}");
    }
    let mono = recording.mono();
    let mut alignment = aligner
        .align(&mono, transcript)
        .with_context(|| format!("cannot align {} with its transcript", audio.display()))?;
    for n in &alignment.notes {
        eprintln!("note: {n}");
    }
    let prosody = prosody::apply(&mut alignment, &F0Track::new(&mono)?);
    Ok(Spoken {
        recording,
        alignment,
        prosody,
    })
}

/// The emotion the face shows with a recording: `auto` estimates the speaker's activation
/// from pitch level, range and tempo (printed); a word or coordinates as everywhere else.
pub fn recording_emotion(
    spec: Option<&str>,
    model: &EmotionModel,
    spoken: &Spoken,
) -> anyhow::Result<EmotionPoint> {
    match spec {
        None => Ok(EmotionPoint::NEUTRAL),
        Some(s) if s.trim().eq_ignore_ascii_case("auto") => {
            let baselines: Vec<VoiceProsody> = ["kal", "formant-high"]
                .iter()
                .map(|v| VoiceProsody::builtin(v))
                .collect::<Result<_, _>>()?;
            let activation = prosody::estimate_activation(
                &spoken.prosody,
                spoken.alignment.spoken_ms(),
                spoken.alignment.neutral_speech_ms,
                &baselines,
            );
            match activation {
                Some(a) => {
                    eprintln!(
                        "note: --emotion auto: the speaker's activation is about {a:.0} (median F0 {:.0} Hz, range {:.1} semitones, tempo {:.0} % of our voice's)",
                        spoken.prosody.median_f0_hz,
                        spoken.prosody.range_st,
                        100.0 * spoken.alignment.neutral_speech_ms
                            / spoken.alignment.spoken_ms().max(1.0)
                    );
                    Ok(EmotionPoint::new(a, 0.0, 0.0))
                }
                None => {
                    eprintln!("note: --emotion auto: the recording has too little voiced speech to read; neutral");
                    Ok(EmotionPoint::NEUTRAL)
                }
            }
        }
        Some(s) => Ok(model.parse_point(s)?),
    }
}
