//! The alignment written out: JSON for programs, and a Praat TextGrid (long text format) with
//! interval tiers `words` and `phones`, which tile the recording from 0 to its end; pauses
//! and the silence between words are empty intervals.
//!
//! ```
//! use talking_head::align::export::{textgrid, Interval};
//! let words = [Interval { start_s: 0.2, end_s: 0.5, text: "say \"hi\"".into() }];
//! let grid = textgrid(1.0, &[("words", &words[..])]);
//! assert!(grid.starts_with("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n"));
//! assert!(grid.contains("intervals: size = 3"));
//! assert!(grid.contains("text = \"say \"\"hi\"\"\""));
//! ```

use super::{AlignedPhone, AlignedWord, Alignment};
use crate::speech::Phone;
use serde::Serialize;
use std::fmt::Write as _;

/// One labelled stretch of a tier.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// Start, seconds.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
    /// The label (empty for silence).
    pub text: String,
}

/// The alignment as `align --json` prints it.
#[derive(Debug, Serialize)]
pub struct AlignmentJson<'a> {
    /// The recording's length, seconds.
    pub duration_s: f64,
    /// Its sample rate.
    pub sample_rate: u32,
    /// The voice whose speech the recording was aligned to.
    pub voice: &'a str,
    /// The vocal-tract warp chosen.
    pub warp: f64,
    /// The words.
    pub words: &'a [AlignedWord],
    /// Phones and pauses, tiling the recording.
    pub phones: &'a [AlignedPhone],
}

impl Alignment {
    /// The JSON view.
    pub fn json<'a>(&'a self, voice: &'a str) -> AlignmentJson<'a> {
        AlignmentJson {
            duration_s: self.duration_s,
            sample_rate: self.sample_rate,
            voice,
            warp: self.warp,
            words: &self.words,
            phones: &self.phones,
        }
    }

    /// The `words` tier: the words, with empty intervals between them.
    pub fn word_intervals(&self) -> Vec<Interval> {
        tile(
            self.duration_s,
            self.words
                .iter()
                .map(|w| (w.start_s, w.end_s, w.text.clone())),
        )
    }

    /// The `phones` tier: phones by ARPAbet name, pauses empty.
    pub fn phone_intervals(&self) -> Vec<Interval> {
        tile(
            self.duration_s,
            self.phones
                .iter()
                .filter(|p| p.phone != Phone::Pau)
                .map(|p| (p.start_s, p.end_s, p.phone.name().to_string())),
        )
    }

    /// The TextGrid with tiers `words` and `phones`.
    pub fn textgrid(&self) -> String {
        let words = self.word_intervals();
        let phones = self.phone_intervals();
        textgrid(self.duration_s, &[("words", &words), ("phones", &phones)])
    }
}

/// Labelled stretches (in order) made into a tier from 0 to `end_s`: gaps become empty
/// intervals, overlaps are cut at the later start.
fn tile(end_s: f64, labelled: impl Iterator<Item = (f64, f64, String)>) -> Vec<Interval> {
    let mut out: Vec<Interval> = Vec::new();
    let mut t = 0.0f64;
    for (a, b, text) in labelled {
        let a = a.clamp(t, end_s);
        let b = b.clamp(a, end_s);
        if b <= a {
            continue;
        }
        if a > t {
            out.push(Interval {
                start_s: t,
                end_s: a,
                text: String::new(),
            });
        }
        out.push(Interval {
            start_s: a,
            end_s: b,
            text,
        });
        t = b;
    }
    if t < end_s || out.is_empty() {
        out.push(Interval {
            start_s: t,
            end_s: end_s.max(t),
            text: String::new(),
        });
    }
    out
}

fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// A TextGrid (long text format) of interval tiers, each tiling 0 to `xmax_s`.
pub fn textgrid(xmax_s: f64, tiers: &[(&str, &[Interval])]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "File type = \"ooTextFile\"");
    let _ = writeln!(s, "Object class = \"TextGrid\"");
    let _ = writeln!(s);
    let _ = writeln!(s, "xmin = 0 ");
    let _ = writeln!(s, "xmax = {xmax_s} ");
    let _ = writeln!(s, "tiers? <exists> ");
    let _ = writeln!(s, "size = {} ", tiers.len());
    let _ = writeln!(s, "item []: ");
    for (k, (name, intervals)) in tiers.iter().enumerate() {
        let tiled = tile(
            xmax_s,
            intervals
                .iter()
                .map(|i| (i.start_s, i.end_s, i.text.clone())),
        );
        let _ = writeln!(s, "    item [{}]:", k + 1);
        let _ = writeln!(s, "        class = \"IntervalTier\" ");
        let _ = writeln!(s, "        name = {} ", quoted(name));
        let _ = writeln!(s, "        xmin = 0 ");
        let _ = writeln!(s, "        xmax = {xmax_s} ");
        let _ = writeln!(s, "        intervals: size = {} ", tiled.len());
        for (i, iv) in tiled.iter().enumerate() {
            let _ = writeln!(s, "        intervals [{}]:", i + 1);
            let _ = writeln!(s, "            xmin = {} ", iv.start_s);
            let _ = writeln!(s, "            xmax = {} ", iv.end_s);
            let _ = writeln!(s, "            text = {} ", quoted(&iv.text));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiers_tile_the_recording_without_gaps() {
        let t = tile(
            2.0,
            [(0.3, 0.6, "a".to_string()), (0.8, 1.2, "b".to_string())].into_iter(),
        );
        assert_eq!(t.len(), 5);
        assert_eq!(t[0].start_s, 0.0);
        for w in t.windows(2) {
            assert_eq!(w[0].end_s, w[1].start_s);
        }
        assert_eq!(t.last().map(|i| i.end_s), Some(2.0));
        assert_eq!(t[2].text, "");
        assert_eq!(tile(1.0, std::iter::empty()).len(), 1);
    }
}
