//! The second pass: phone-class-aware refinement of the boundaries the warping path gave.
//!
//! A boundary between a voiceless obstruent (or a pause) and a voiced sound is where voicing
//! starts or stops: it moves to the recording's nearest voicing change of the right direction
//! within [`VOICING_SEARCH_MS`]. A boundary between two different broad classes otherwise (a
//! nasal and a vowel, a voiced fricative and a vowel, a stop and what follows) moves towards
//! the strongest spectral change near it: the peak of the cepstral distance between the frames
//! 10 ms either side, weighted by a Gaussian of `SPECTRAL_SIGMA_MS` around where the path
//! put it. Boundaries inside a class (vowel to vowel, liquid to vowel) stay where the path put
//! them: the spectrum glides there and no peak is trustworthy.

use super::features::{Features, RATE};
use super::layout::Layout;
use crate::speech::analysis::{
    track_pitch, voicing_changes, PitchConfig, PitchFrame, VoicingChange,
};
use crate::speech::{Phone, PhoneClass};

/// How far a voicing change may be from the path's boundary, ms.
pub const VOICING_SEARCH_MS: f64 = 25.0;
/// How far the spectral search looks, ms.
const SPECTRAL_SEARCH_MS: f64 = 20.0;
/// Width of the preference for the path's own boundary, ms.
const SPECTRAL_SIGMA_MS: f64 = 12.0;
/// Frames compared either side, ms.
const SPECTRAL_SPAN_MS: f64 = 10.0;

/// Which cue a boundary between `a` and `b` is refined on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cue {
    /// Voicing starts here.
    Onset,
    /// Voicing stops here.
    Offset,
    /// The spectrum changes here.
    Spectral,
    /// Left where the path put it.
    None,
}

fn voiceless(p: Phone) -> bool {
    p == Phone::Pau
        || (!p.is_voiced()
            && matches!(
                p.class(),
                PhoneClass::Plosive | PhoneClass::Fricative | PhoneClass::Affricate
            ))
}

fn sonorant(p: Phone) -> bool {
    matches!(
        p.class(),
        PhoneClass::Vowel | PhoneClass::Nasal | PhoneClass::Liquid | PhoneClass::Glide
    )
}

/// The cue for the boundary from phone `a` to phone `b`.
pub fn cue(a: Phone, b: Phone) -> Cue {
    if voiceless(a) && sonorant(b) && a != Phone::Hh {
        return Cue::Onset;
    }
    if sonorant(a) && voiceless(b) && b != Phone::Hh {
        return Cue::Offset;
    }
    let (ca, cb) = (a.class(), b.class());
    if ca == cb || a == Phone::Pau || b == Phone::Pau {
        return Cue::None;
    }
    let glides = |c: PhoneClass| {
        matches!(
            c,
            PhoneClass::Vowel | PhoneClass::Liquid | PhoneClass::Glide
        )
    };
    if glides(ca) && glides(cb) {
        return Cue::None;
    }
    Cue::Spectral
}

/// The recording's voicing: YIN frames every 5 ms (mono at the analysis rate).
#[derive(Debug, Clone)]
pub struct Voicing {
    frames: Vec<PitchFrame>,
    /// Where voicing starts and stops.
    pub changes: Vec<VoicingChange>,
}

impl Voicing {
    /// Tracks the voicing of `samples`.
    pub fn new(samples: &[f32]) -> Voicing {
        let config = PitchConfig {
            hop_ms: 5.0,
            min_hz: 70.0,
            max_hz: 400.0,
            ..PitchConfig::default()
        };
        let frames = track_pitch(samples, RATE, &config);
        let changes = voicing_changes(&frames, 0.5, -50.0);
        Voicing { frames, changes }
    }

    /// How periodic the signal is at each of `n` frames every `hop_ms` (frame k at k·hop),
    /// 0 (noise or silence) to 1 (clearly voiced).
    pub fn periodicity(&self, n: usize, hop_ms: f64) -> Vec<f32> {
        (0..n)
            .map(|k| {
                let t = k as f64 * hop_ms / 1000.0;
                let i = self.frames.partition_point(|f| f.time_s < t);
                let near = [i.checked_sub(1), Some(i)]
                    .into_iter()
                    .flatten()
                    .filter_map(|i| self.frames.get(i))
                    .min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs()));
                match near {
                    Some(f) if f.rms_db > -50.0 => ((0.6 - f.aperiodicity) / 0.4).clamp(0.0, 1.0),
                    _ => 0.0,
                }
            })
            .collect()
    }
}

/// How voiced a phone is expected to be: sonorants 1, voiced obstruents ½, the rest 0.
pub fn expected_voicing(p: Phone) -> f32 {
    if sonorant(p) {
        1.0
    } else if p.is_voiced() {
        0.5
    } else {
        0.0
    }
}

/// Moves each boundary (`bounds[k]` is the start of slot k, ms on the recording) to its cue;
/// a boundary moved to a voicing onset goes `onset_shift_ms` further.
pub fn refine(
    bounds: &mut [f64],
    layout: &Layout,
    rec: &Features,
    voicing: &Voicing,
    onset_shift_ms: f64,
) {
    let voicing = &voicing.changes[..];
    let change = spectral_change(rec);
    for k in 1..layout.slots.len() {
        let (a, b) = (layout.slots[k - 1].phone, layout.slots[k].phone);
        let t = bounds[k];
        let moved = match cue(a, b) {
            Cue::Onset => nearest_change(voicing, t, true).map(|m| m + onset_shift_ms),
            Cue::Offset => nearest_change(voicing, t, false),
            Cue::Spectral => spectral_peak(&change, rec.hop_ms, t),
            Cue::None => None,
        };
        if let Some(m) = moved {
            // Never past the neighbouring boundaries.
            let lo = bounds[k - 1];
            let hi = bounds.get(k + 1).copied().unwrap_or(f64::INFINITY);
            if m > lo && m < hi {
                bounds[k] = m;
            }
        }
    }
}

fn nearest_change(changes: &[VoicingChange], t_ms: f64, onset: bool) -> Option<f64> {
    changes
        .iter()
        .filter(|c| c.onset == onset)
        .map(|c| c.time_s * 1000.0)
        .filter(|c| (c - t_ms).abs() <= VOICING_SEARCH_MS)
        .min_by(|a, b| (a - t_ms).abs().total_cmp(&(b - t_ms).abs()))
}

/// The cepstral distance between the frames `SPECTRAL_SPAN_MS` either side of each frame.
fn spectral_change(f: &Features) -> Vec<f32> {
    let span = ((SPECTRAL_SPAN_MS / f.hop_ms).round() as usize).max(1);
    let n = f.len();
    (0..n)
        .map(|i| {
            if i < span || i + span >= n {
                return 0.0;
            }
            let (a, b) = (f.frame(i - span), f.frame(i + span));
            a[..12]
                .iter()
                .zip(&b[..12])
                .map(|(x, y)| (x - y) * (x - y))
                .sum::<f32>()
                .sqrt()
        })
        .collect()
}

fn spectral_peak(change: &[f32], hop_ms: f64, t_ms: f64) -> Option<f64> {
    let centre = t_ms / hop_ms;
    let reach = SPECTRAL_SEARCH_MS / hop_ms;
    let lo = (centre - reach).floor().max(0.0) as usize;
    let hi = ((centre + reach).ceil() as usize).min(change.len().checked_sub(1)?);
    let score = |i: usize| {
        let d = (i as f64 - centre) * hop_ms;
        f64::from(change[i]) * (-(d * d) / (2.0 * SPECTRAL_SIGMA_MS * SPECTRAL_SIGMA_MS)).exp()
    };
    let best = (lo..=hi).max_by(|&a, &b| score(a).total_cmp(&score(b)))?;
    // A peak, not the edge of the search on a slope.
    let is_peak = best > lo
        && best < hi
        && change[best] >= change[best - 1]
        && change[best] >= change[best + 1];
    is_peak.then_some(best as f64 * hop_ms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cues_follow_the_phone_classes() {
        assert_eq!(cue(Phone::S, Phone::Aa), Cue::Onset);
        assert_eq!(cue(Phone::Pau, Phone::M), Cue::Onset);
        assert_eq!(cue(Phone::Iy, Phone::T), Cue::Offset);
        assert_eq!(cue(Phone::M, Phone::Aa), Cue::Spectral);
        assert_eq!(cue(Phone::Aa, Phone::Iy), Cue::None);
        assert_eq!(cue(Phone::L, Phone::Aa), Cue::None);
        assert_eq!(cue(Phone::Hh, Phone::Aa), Cue::Spectral);
    }

    #[test]
    fn the_nearest_change_of_the_right_direction_is_taken() {
        let changes = [
            VoicingChange {
                time_s: 0.100,
                onset: true,
            },
            VoicingChange {
                time_s: 0.112,
                onset: false,
            },
            VoicingChange {
                time_s: 0.130,
                onset: true,
            },
        ];
        assert_eq!(nearest_change(&changes, 110.0, true), Some(100.0));
        assert_eq!(nearest_change(&changes, 110.0, false), Some(112.0));
        assert_eq!(nearest_change(&changes, 200.0, true), None);
    }
}
