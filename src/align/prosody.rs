//! The speaker's own prosody, read from the recording once it is aligned: pitch accents,
//! phrase-final rises and, from pitch level, range and tempo, an estimate of the speaker's
//! activation.
//!
//! F0 (our YIN tracker, every 10 ms) is taken in semitones. In each phrase a straight line is
//! fitted through the voiced frames (the declination); a word's stressed syllable is
//! accented when its vowel's F0 peak stands at least [`ACCENT_ST`] semitones above that line,
//! or its level is at least [`ACCENT_DB`] dB above the phrase's mean vowel level and its F0
//! above the line. The accent is `L+H*` when the F0 rises through the syllable, `H*`
//! otherwise. A phrase ending in a boundary rises (`H-H%`) when the F0 over its last voiced
//! [`FINAL_WINDOW_MS`] climbs at least [`RISE_ST`] semitones, and falls (`L-L%`) otherwise; a
//! statement whose end rises like that is treated as a question (the face raises its brows
//! and looks at the listener, as for a question).
//!
//! [`estimate_activation`] runs the paper's Table 2 backwards (MARY's rules: pitch
//! `0.3·A` %, range `4 + 0.04·A` semitones, rate `0.5·A` %) against the neutral baseline of the
//! voice nearest in pitch to the speaker, with tempo measured against our front end's neutral
//! durations for the same words.

use super::Alignment;
use crate::speech::analysis::{track_pitch, PitchConfig, PitchFrame};
use crate::speech::document::{Document, Item, SentenceKind};
use crate::speech::synth::Pcm;
use crate::speech::voice::VoiceProsody;

/// F0 peak above the phrase's line that makes an accent, semitones.
pub const ACCENT_ST: f64 = 1.5;
/// Vowel level above the phrase's mean that makes an accent (with F0 above the line), dB.
pub const ACCENT_DB: f64 = 3.0;
/// The stretch at a phrase's end whose F0 movement decides its boundary tone, ms.
pub const FINAL_WINDOW_MS: f64 = 300.0;
/// Rise over that stretch that makes a rising boundary, semitones.
pub const RISE_ST: f64 = 2.0;

/// What the recording's prosody put into the alignment.
#[derive(Debug, Clone, PartialEq)]
pub struct ProsodyReport {
    /// Accents found.
    pub accents: usize,
    /// Phrase ends that rise.
    pub rises: usize,
    /// Median F0 of the speaker, Hz (0 when nothing was voiced).
    pub median_f0_hz: f64,
    /// The speaker's F0 range, 10th to 90th percentile, semitones.
    pub range_st: f64,
    /// Share of frames in the speech that were voiced.
    pub voiced_share: f64,
}

/// The F0 track of a recording, every 10 ms.
#[derive(Debug, Clone)]
pub struct F0Track {
    frames: Vec<PitchFrame>,
    hop_s: f64,
}

impl F0Track {
    /// Tracks the pitch of a mono recording (brought to 16 kHz first: pitch needs no more,
    /// and the tracker's work grows with the square of the rate). Fails only for a recording
    /// whose rate cannot be resampled (zero).
    pub fn new(recording: &Pcm) -> Result<F0Track, crate::audio::AudioError> {
        let config = PitchConfig {
            hop_ms: 10.0,
            min_hz: 60.0,
            max_hz: 450.0,
            ..PitchConfig::default()
        };
        let rate = super::features::RATE;
        let samples =
            crate::audio::resample::resample(&recording.samples, recording.sample_rate, rate)?;
        let frames = track_pitch(&samples, rate, &config);
        Ok(F0Track {
            frames,
            hop_s: 0.010,
        })
    }

    /// Frames with centres in `[a_s, b_s)`.
    fn within(&self, a_s: f64, b_s: f64) -> impl Iterator<Item = &PitchFrame> {
        let first = self.frames.partition_point(|f| f.time_s < a_s);
        self.frames[first..]
            .iter()
            .take_while(move |f| f.time_s < b_s)
    }

    /// The voiced frames' F0 values, Hz.
    pub fn voiced_hz(&self) -> Vec<f32> {
        self.frames
            .iter()
            .filter(|f| f.voiced)
            .map(|f| f.f0_hz)
            .collect()
    }
}

fn semitones(hz: f64, re_hz: f64) -> f64 {
    12.0 * (hz / re_hz).log2()
}

/// A straight line through (t, y) points by least squares.
fn fit_line(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let mt = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let stt: f64 = points.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let sty: f64 = points.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let slope = if stt > 1e-12 { sty / stt } else { 0.0 };
    Some((my - slope * mt, slope))
}

/// A syllable's vowel on the recording's time-line.
struct Nucleus {
    start_s: f64,
    end_s: f64,
    syllable_start_s: f64,
}

/// Puts the speaker's accents and boundary tones into the alignment's documents.
pub fn apply(alignment: &mut Alignment, track: &F0Track) -> ProsodyReport {
    let voiced = track.voiced_hz();
    let median = crate::speech::analysis::percentile(&voiced, 50.0).map_or(0.0, f64::from);
    let range_st = match (
        crate::speech::analysis::percentile(&voiced, 10.0),
        crate::speech::analysis::percentile(&voiced, 90.0),
    ) {
        (Some(lo), Some(hi)) if lo > 0.0 => semitones(f64::from(hi), f64::from(lo)),
        _ => 0.0,
    };
    let mut report = ProsodyReport {
        accents: 0,
        rises: 0,
        median_f0_hz: median,
        range_st,
        voiced_share: voiced.len() as f64 / track.frames.len().max(1) as f64,
    };
    if median <= 0.0 || voiced.len() < 10 {
        // Nothing voiced to read accents from: the front end's stay.
        return report;
    }
    let mut t_ms = 0.0;
    for doc in &mut alignment.documents {
        t_ms = mark_document(doc, t_ms, track, median, &mut report);
    }
    report
}

/// Marks one document (its sentences starting at `t_ms`); returns where it ends.
fn mark_document(
    doc: &mut Document,
    mut t_ms: f64,
    track: &F0Track,
    median: f64,
    report: &mut ProsodyReport,
) -> f64 {
    for sentence in doc
        .paragraphs
        .iter_mut()
        .flat_map(|p| p.sentences.iter_mut())
    {
        let phrases = sentence.phrases.len();
        let mut last_rises = false;
        for (pi, phrase) in sentence.phrases.iter_mut().enumerate() {
            let start_ms = t_ms;
            // Each word's stressed nucleus on the time-line, and the phrase's extent.
            let mut nuclei: Vec<(usize, usize, Nucleus)> = Vec::new();
            let mut speech_end_ms = t_ms;
            for (ii, item) in phrase.items.iter().enumerate() {
                match item {
                    Item::Word(w) => {
                        let stressed = w.stressed_syllable();
                        for (si, syl) in w.syllables.iter().enumerate() {
                            let syl_start = t_ms;
                            let mut nucleus = None;
                            for ph in &syl.phones {
                                if nucleus.is_none() && ph.phone.is_vowel() {
                                    nucleus = Some((t_ms, t_ms + ph.duration_ms));
                                }
                                t_ms += ph.duration_ms;
                            }
                            speech_end_ms = t_ms;
                            if Some(si) == stressed && syl.stress > 0 {
                                if let Some((a, b)) = nucleus {
                                    nuclei.push((
                                        ii,
                                        si,
                                        Nucleus {
                                            start_s: a / 1000.0,
                                            end_s: b / 1000.0,
                                            syllable_start_s: syl_start / 1000.0,
                                        },
                                    ));
                                }
                            }
                        }
                    }
                    Item::Break(b) => t_ms += b.duration_ms.filter(|d| *d > 0.0).unwrap_or(0.0),
                    Item::Punct(_) => {}
                }
            }
            let accents = choose_accents(track, median, start_ms, speech_end_ms, &nuclei);
            for item in &mut phrase.items {
                if let Item::Word(w) = item {
                    w.accent = None;
                    for s in &mut w.syllables {
                        s.accent = None;
                    }
                }
            }
            for (ii, si, tobi) in accents {
                if let Some(Item::Word(w)) = phrase.items.get_mut(ii) {
                    w.accent = Some(tobi.clone());
                    w.syllables[si].accent = Some(tobi);
                    report.accents += 1;
                }
            }
            if let Some(b) = &mut phrase.boundary {
                let rises = final_rise(track, median, start_ms, speech_end_ms);
                if b.breakindex >= 3 || pi + 1 == phrases {
                    b.tone = Some(boundary_tone(b.breakindex, rises).to_string());
                    if rises {
                        report.rises += 1;
                    }
                }
                if pi + 1 == phrases {
                    last_rises = rises;
                }
                t_ms += b.duration_ms.filter(|d| *d > 0.0).unwrap_or(0.0);
            }
        }
        if last_rises && sentence.kind == SentenceKind::Statement {
            sentence.kind = SentenceKind::Question;
        }
    }
    t_ms
}

fn boundary_tone(breakindex: u8, rises: bool) -> &'static str {
    match (breakindex >= 4, rises) {
        (true, true) => "H-H%",
        (true, false) => "L-L%",
        (false, true) => "H-",
        (false, false) => "L-",
    }
}

/// The accented nuclei of a phrase: (item, syllable, ToBI label).
fn choose_accents(
    track: &F0Track,
    median: f64,
    start_ms: f64,
    end_ms: f64,
    nuclei: &[(usize, usize, Nucleus)],
) -> Vec<(usize, usize, String)> {
    let points: Vec<(f64, f64)> = track
        .within(start_ms / 1000.0, end_ms / 1000.0)
        .filter(|f| f.voiced)
        .map(|f| (f.time_s, semitones(f64::from(f.f0_hz), median)))
        .collect();
    let Some((a, b)) = fit_line(&points) else {
        return Vec::new();
    };
    let levels: Vec<f64> = nuclei
        .iter()
        .map(|(_, _, n)| mean_level(track, n))
        .collect();
    let mean_level = if levels.is_empty() {
        0.0
    } else {
        levels.iter().sum::<f64>() / levels.len() as f64
    };
    let mut out = Vec::new();
    for ((ii, si, n), level) in nuclei.iter().zip(&levels) {
        let voiced: Vec<(f64, f64)> = track
            .within(n.syllable_start_s, n.end_s)
            .filter(|f| f.voiced)
            .map(|f| (f.time_s, semitones(f64::from(f.f0_hz), median)))
            .collect();
        let in_vowel = voiced.iter().filter(|p| p.0 >= n.start_s);
        let Some(&(tp, peak)) = in_vowel.max_by(|x, y| x.1.total_cmp(&y.1)) else {
            continue;
        };
        let above = peak - (a + b * tp);
        let louder = level - mean_level;
        if above >= ACCENT_ST || (above > 0.0 && louder >= ACCENT_DB) {
            let rise = voiced.first().map_or(0.0, |f| peak - f.1);
            let tobi = if rise >= ACCENT_ST { "L+H*" } else { "H*" };
            out.push((*ii, *si, tobi.to_string()));
        }
    }
    out
}

fn mean_level(track: &F0Track, n: &Nucleus) -> f64 {
    let levels: Vec<f64> = track
        .within(n.start_s, n.end_s)
        .map(|f| f64::from(f.rms_db))
        .collect();
    if levels.is_empty() {
        -100.0
    } else {
        levels.iter().sum::<f64>() / levels.len() as f64
    }
}

/// Whether the F0 over the last voiced stretch of a phrase climbs by [`RISE_ST`].
fn final_rise(track: &F0Track, median: f64, start_ms: f64, end_ms: f64) -> bool {
    let voiced: Vec<(f64, f64)> = track
        .within(start_ms / 1000.0, end_ms / 1000.0 + track.hop_s)
        .filter(|f| f.voiced)
        .map(|f| (f.time_s, semitones(f64::from(f.f0_hz), median)))
        .collect();
    let Some(&(last_t, _)) = voiced.last() else {
        return false;
    };
    let window: Vec<f64> = voiced
        .iter()
        .filter(|p| p.0 >= last_t - FINAL_WINDOW_MS / 1000.0)
        .map(|p| p.1)
        .collect();
    if window.len() < 4 {
        return false;
    }
    // The end (mean of the last three frames) against the lowest point before it.
    let end = window[window.len() - 3..].iter().sum::<f64>() / 3.0;
    let low = window.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    end - low >= RISE_ST && end > window[0]
}

/// The speaker's activation (-100 to 100) estimated from F0 level, range and tempo: each
/// measure gives one estimate through MARY's rule for it, and they are averaged.
///
/// `neutral_ms` is how long our front end's neutral speech of the same words takes (pauses
/// left out), `spoken_ms` how long the speaker took.
pub fn estimate_activation(
    report: &ProsodyReport,
    spoken_ms: f64,
    neutral_ms: f64,
    baselines: &[VoiceProsody],
) -> Option<f64> {
    if report.median_f0_hz <= 0.0 || spoken_ms <= 0.0 || neutral_ms <= 0.0 {
        return None;
    }
    let nearest = baselines.iter().min_by(|a, b| {
        let d = |v: &VoiceProsody| semitones(report.median_f0_hz, neutral_mid_hz(v)).abs();
        d(a).total_cmp(&d(b))
    })?;
    // pitch % = 0.3·A against the voice's neutral middle.
    let pitch_pct = 100.0 * (report.median_f0_hz / neutral_mid_hz(nearest) - 1.0);
    let from_pitch = pitch_pct / 0.3;
    // range = 4 + 0.04·A semitones: the line-to-line range MARY sets; a speaker's 10-90 %
    // spread of F0 covers about that range.
    let from_range = (report.range_st - 4.0) / 0.04;
    // rate % = 0.5·A: faster than the neutral durations means higher activation.
    let rate_pct = 100.0 * (neutral_ms / spoken_ms - 1.0);
    let from_rate = rate_pct / 0.5;
    Some(((from_pitch + from_range + from_rate) / 3.0).clamp(-100.0, 100.0))
}

/// The middle of a voice's neutral pitch lines, Hz.
fn neutral_mid_hz(v: &VoiceProsody) -> f64 {
    let top = 0.5 * (v.topline_start_hz + v.topline_end_hz);
    let base = 0.5 * (v.baseline_start_hz + v.baseline_end_hz);
    (top * base).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_tones() {
        let (a, b) = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).expect("line");
        assert!((a - 1.0).abs() < 1e-9 && (b - 2.0).abs() < 1e-9);
        assert!(fit_line(&[(0.0, 1.0)]).is_none());
        assert_eq!(boundary_tone(5, true), "H-H%");
        assert_eq!(boundary_tone(3, false), "L-");
    }

    #[test]
    fn table_2_backwards_reads_a_lively_speaker_as_active() {
        let voices = [VoiceProsody::builtin("kal").expect("kal")];
        let mid = neutral_mid_hz(&voices[0]);
        let calm = ProsodyReport {
            accents: 3,
            rises: 0,
            median_f0_hz: mid,
            range_st: 4.0,
            voiced_share: 0.6,
        };
        let a = estimate_activation(&calm, 1000.0, 1000.0, &voices).expect("estimate");
        assert!(a.abs() < 1.0, "{a}");
        let lively = ProsodyReport {
            median_f0_hz: mid * 1.15,
            range_st: 6.0,
            ..calm.clone()
        };
        let a = estimate_activation(&lively, 800.0, 1000.0, &voices).expect("estimate");
        assert!(a > 40.0, "{a}");
    }
}
