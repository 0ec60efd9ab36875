//! The acoustic plan of an utterance as the synthesizers and lip sync read it: a flat run of
//! phone segments with their timing, pitch targets, loudness and emotion.
//!
//! The front end produces it from a MaryXML document; every synthesizer realises exactly these
//! durations and pitch targets, so audio and face share one time-line by construction.
//!
//! ```
//! use talking_head::speech::{F0Target, Phone, Segment};
//! let s = Segment::new(Phone::Aa, 100.0, 120.0).with_f0(vec![F0Target { percent: 50.0, hz: 120.0 }]);
//! assert_eq!(s.end_ms(), 220.0);
//! ```

use super::error::SpeechError;
use super::phone::Phone;
use crate::emotion::EmotionPoint;
use crate::limits::{compact, MAX_SEGMENT_MS, MAX_SPEECH_MS};
use serde::{Deserialize, Serialize};

/// A pitch target inside a segment: at `percent` of its duration the voice is at `hz`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct F0Target {
    /// Position within the segment, 0-100.
    pub percent: f32,
    /// Fundamental frequency in Hz.
    pub hz: f32,
}

/// One phone (or pause) of an utterance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// The phone.
    pub phone: Phone,
    /// Start time from the beginning of the utterance, in milliseconds.
    pub start_ms: f64,
    /// Duration in milliseconds.
    pub duration_ms: f64,
    /// Pitch targets within the segment (may be empty; pitch is interpolated between the
    /// targets of neighbouring segments).
    pub f0: Vec<F0Target>,
    /// Loudness on MARY's scale, 0-100, 50 neutral.
    pub volume: f32,
    /// Lexical stress of its syllable: 0 none, 1 primary, 2 secondary.
    pub stress: u8,
    /// Whether its syllable carries a pitch accent.
    pub accented: bool,
    /// The emotion in force (for voice quality and the face).
    pub emotion: EmotionPoint,
}

impl Segment {
    /// A segment with neutral loudness and emotion and no pitch targets.
    pub fn new(phone: Phone, start_ms: f64, duration_ms: f64) -> Self {
        Self {
            phone,
            start_ms,
            duration_ms,
            f0: Vec::new(),
            volume: 50.0,
            stress: 0,
            accented: false,
            emotion: EmotionPoint::NEUTRAL,
        }
    }

    /// The same segment with these pitch targets.
    pub fn with_f0(mut self, f0: Vec<F0Target>) -> Self {
        self.f0 = f0;
        self
    }

    /// End time in milliseconds.
    pub fn end_ms(&self) -> f64 {
        self.start_ms + self.duration_ms
    }

    /// The pitch targets as absolute `(time_ms, hz)` pairs.
    pub fn f0_points_ms(&self) -> impl Iterator<Item = (f64, f32)> + '_ {
        self.f0.iter().map(move |t| {
            (
                self.start_ms + f64::from(t.percent) / 100.0 * self.duration_ms,
                t.hz,
            )
        })
    }
}

/// Total duration of a run of segments, in milliseconds (the end of the last one).
pub fn total_ms(segments: &[Segment]) -> f64 {
    segments.last().map_or(0.0, Segment::end_ms)
}

/// How much speech an input has planned so far, against the limits of one input: no segment
/// longer than [`MAX_SEGMENT_MS`], no more than [`MAX_SPEECH_MS`] in all (pauses included).
/// Every command that plans speech (`say`, `animate`, `record`, the app) admits each
/// sentence's segments here before synthesizing or animating them, so an input that asks for
/// hours of speech, or for one enormous pause, is refused by name instead of running on.
///
/// ```
/// use talking_head::speech::{Phone, Segment, SpeechBudget};
/// let mut budget = SpeechBudget::default();
/// budget.admit(&[Segment::new(Phone::Aa, 0.0, 120.0)]).unwrap();
/// let err = budget.admit(&[Segment::new(Phone::Pau, 0.0, 1e12)]).unwrap_err();
/// assert!(err.to_string().contains("lasts 1e12 ms"), "{err}");
/// assert_eq!(budget.total_ms(), 120.0);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpeechBudget {
    total_ms: f64,
}

impl SpeechBudget {
    /// Admits a run of segments (one sentence): each finite, not negative and at most
    /// [`MAX_SEGMENT_MS`] long, and the total so far at most [`MAX_SPEECH_MS`]. A refused run
    /// is not counted.
    pub fn admit(&mut self, segments: &[Segment]) -> Result<(), SpeechError> {
        for (i, s) in segments.iter().enumerate() {
            let name = || format!("segment {} (`{}`)", i + 1, s.phone);
            if !(s.start_ms.is_finite() && s.duration_ms.is_finite()) || s.duration_ms < 0.0 {
                return Err(SpeechError::Limit(format!(
                    "{} starts at {} ms and lasts {} ms; both must be finite and the duration not negative",
                    name(),
                    compact(s.start_ms),
                    compact(s.duration_ms)
                )));
            }
            if s.duration_ms > MAX_SEGMENT_MS {
                return Err(SpeechError::Limit(format!(
                    "{} lasts {} ms; one segment of speech may last at most {} minutes",
                    name(),
                    compact(s.duration_ms),
                    MAX_SEGMENT_MS / 60_000.0
                )));
            }
        }
        let span = match (segments.first(), segments.last()) {
            (Some(first), Some(_)) => {
                segments
                    .iter()
                    .map(Segment::end_ms)
                    .fold(first.start_ms, f64::max)
                    - first.start_ms
            }
            _ => 0.0,
        };
        self.add_ms(span)
    }

    /// Admits a pause of `ms` between parts (a recording script's `pause_ms`).
    pub fn admit_pause(&mut self, ms: f64) -> Result<(), SpeechError> {
        if !ms.is_finite() || ms < 0.0 {
            return Err(SpeechError::Limit(format!(
                "a pause of {} ms is not a duration",
                compact(ms)
            )));
        }
        self.add_ms(ms)
    }

    fn add_ms(&mut self, ms: f64) -> Result<(), SpeechError> {
        let total = self.total_ms + ms;
        if total > MAX_SPEECH_MS {
            return Err(SpeechError::Limit(format!(
                "the speech lasts more than {} minutes, the limit of one input; say less at a time",
                MAX_SPEECH_MS / 60_000.0
            )));
        }
        self.total_ms = total;
        Ok(())
    }

    /// The speech admitted so far, ms.
    pub fn total_ms(&self) -> f64 {
        self.total_ms
    }
}
