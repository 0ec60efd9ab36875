//! Intonation: ToBI accents and boundary tones become F0 targets in Hz, MARY's way. Each
//! phrase has a topline and a baseline from the voice, reshaped by the `prosody` chain in
//! force (the emotion's pitch, range and their dynamics, then markup's); a target given in
//! per mille between them is placed at an anchor of its syllable
//! (`assets/speech/tobi.toml`). Accent-prominence stretches star targets away from 500 ‰,
//! accent-slope moves leading and trailing tones toward or away from their star, H+L*
//! downsteps the rest of the phrase. Finally every vowel without a target gets one,
//! interpolated along the contour, so each vowel says its pitch.
//!
//! Main type: [`Intonation`]; [`Intonation::assign`] fills in a sentence.
//!
//! ```
//! use talking_head::emotion::EmotionPoint;
//! use talking_head::speech::{frontend::process, input::InputFormat, voice::VoiceProsody};
//! let voice = VoiceProsody::builtin("kal").unwrap();
//! let doc = process("Is it raining?", InputFormat::Text, &EmotionPoint::NEUTRAL, &voice).unwrap();
//! // L* on "rain-", then H-H%: the last target lies well above the star.
//! let targets: Vec<f32> = doc.segments().iter().flat_map(|s| s.f0.iter().map(|t| t.hz)).collect();
//! let star = targets.iter().cloned().fold(f32::MAX, f32::min);
//! assert!(*targets.last().unwrap() > 1.2 * star);
//! ```

use super::document::{Item, Ph, Phrase, Sentence};
use super::error::SpeechError;
use super::segment::F0Target;
use super::settings::{PitchLines, ProsodyAttrs, Settings};
use super::voice::VoiceProsody;
use serde::Deserialize;
use std::sync::OnceLock;

/// The built-in rules.
pub const BUILTIN_TOBI: &str = include_str!("../../assets/speech/tobi.toml");

/// Where a target sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Anchor {
    /// The first phone of the phrase.
    PhraseStart,
    /// The start of the previous syllable's nucleus.
    PreviousNucleusStart,
    /// The syllable's first phone.
    SyllableStart,
    /// The start of the nucleus.
    NucleusStart,
    /// The middle of the nucleus.
    NucleusMiddle,
    /// The end of the nucleus.
    NucleusEnd,
    /// The end of the syllable.
    SyllableEnd,
    /// The end of the next syllable's nucleus.
    NextNucleusEnd,
}

/// A star (the accent's own) or plus (leading, trailing) target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TargetKind {
    /// The accent's own target.
    #[default]
    Star,
    /// A leading or trailing tone.
    Plus,
}

/// One target of a rule.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetRule {
    /// Where.
    pub anchor: Anchor,
    /// Per mille between baseline and topline.
    pub f0: f64,
    /// Star or plus.
    #[serde(default)]
    pub kind: TargetKind,
    /// Only for the first tone of a phrase.
    #[serde(default)]
    pub first_in_phrase: bool,
}

/// The realisation of one ToBI label.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToneRule {
    /// The label (`H*`, `L-L%`).
    pub name: String,
    /// Its targets.
    pub targets: Vec<TargetRule>,
    /// Percent by which the range narrows from here to the end of the phrase.
    #[serde(default)]
    pub downstep: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ToBiFile {
    accent: Vec<ToneRule>,
    boundary: Vec<ToneRule>,
}

/// The ToBI realisation rules.
#[derive(Debug, Clone)]
pub struct Intonation {
    accents: Vec<ToneRule>,
    boundaries: Vec<ToneRule>,
}

/// A phone's place on the sentence's time-line.
#[derive(Debug, Clone, Copy)]
struct PhRef {
    item: usize,
    syl: usize,
    k: usize,
    start: f64,
    dur: f64,
    vowel: bool,
}

#[derive(Debug, Clone, Copy)]
struct Target {
    seg: usize,
    percent: f64,
    per_mille: f64,
    star: bool,
    accent: bool,
    /// Index of this tone's star in the target list, if any.
    own_star: Option<usize>,
    lines: PitchLines,
    hz: f64,
}

impl Target {
    fn time(&self, segs: &[PhRef]) -> f64 {
        let s = segs[self.seg];
        s.start + s.dur * self.percent / 100.0
    }
}

impl Intonation {
    /// The built-in rules, parsed once.
    pub fn builtin() -> Result<&'static Intonation, SpeechError> {
        static I: OnceLock<Result<Intonation, SpeechError>> = OnceLock::new();
        I.get_or_init(|| Intonation::parse(BUILTIN_TOBI))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Parses a rule file.
    pub fn parse(text: &str) -> Result<Intonation, SpeechError> {
        let f: ToBiFile =
            toml::from_str(text).map_err(|e| SpeechError::data("tobi.toml", e.to_string()))?;
        for r in f.accent.iter().chain(&f.boundary) {
            if r.targets.is_empty() || r.targets.iter().any(|t| !t.f0.is_finite()) {
                return Err(SpeechError::data(
                    "tobi.toml",
                    format!("`{}` needs targets with finite f0", r.name),
                ));
            }
        }
        Ok(Intonation {
            accents: f.accent,
            boundaries: f.boundary,
        })
    }

    /// The rule of an accent label.
    pub fn accent(&self, name: &str) -> Option<&ToneRule> {
        self.accents
            .iter()
            .find(|r| r.name.eq_ignore_ascii_case(name))
    }

    /// The rule of a boundary tone.
    pub fn boundary(&self, name: &str) -> Option<&ToneRule> {
        self.boundaries
            .iter()
            .find(|r| r.name.eq_ignore_ascii_case(name))
    }

    /// Computes F0 targets for every phrase of a sentence (only phrases without any target
    /// when `only_missing`). Times are taken from the phones' durations.
    pub fn assign(&self, sentence: &mut Sentence, voice: &VoiceProsody, only_missing: bool) {
        let mut t = 0.0f64;
        for phrase in &mut sentence.phrases {
            let start = t;
            let end = phrase_end_time(phrase, start);
            let has_targets = phrase.words().any(|w| w.phones().any(|p| !p.f0.is_empty()));
            if !(only_missing && has_targets) {
                self.phrase(phrase, start, voice);
            }
            t = end
                + phrase
                    .boundary
                    .as_ref()
                    .and_then(|b| b.duration_ms)
                    .unwrap_or(0.0);
        }
    }

    /// The F0 targets of one phrase that starts at `start` ms: its phones on a time-line,
    /// the pitch lines in force per item, the tones placed on their syllables, their
    /// frequencies, MARY's repair of inverted neighbours, and the targets written into the
    /// phones (every vowel without one gets one on the contour).
    fn phrase(&self, phrase: &mut Phrase, start: f64, voice: &VoiceProsody) {
        let segs = phone_timeline(phrase, start);
        let (Some(first), Some(last)) = (segs.first().copied(), segs.last().copied()) else {
            return;
        };
        let span = (first.start, last.start + last.dur);
        let lines = item_lines(phrase, &segs, span, voice);
        let syls = Syllables::of(&segs);
        let tones = self.tones(phrase, &syls);
        let (mut targets, downsteps) = place_targets(&tones, &segs, &syls, &lines, span);
        target_frequencies(&mut targets, &downsteps, &segs, voice);
        repair_inversions(&mut targets, &segs);
        write_targets(phrase, &targets, &segs);
    }

    /// Tones in order: accents on words, then the phrase's boundary tone; each with its
    /// syllable index and whether it is an accent.
    fn tones(&self, phrase: &Phrase, syls: &Syllables) -> Vec<(&ToneRule, usize, bool)> {
        let mut tones: Vec<(&ToneRule, usize, bool)> = Vec::new();
        for (ii, item) in phrase.items.iter().enumerate() {
            if let Item::Word(w) = item {
                if let (Some(label), Some(si)) = (&w.accent, w.stressed_syllable()) {
                    if let (Some(rule), Some(sx)) = (self.accent(label), syls.find(ii, si)) {
                        tones.push((rule, sx, true));
                    }
                }
            }
        }
        if let Some(tone) = phrase.boundary.as_ref().and_then(|b| b.tone.as_deref()) {
            if let Some(rule) = self.boundary(tone) {
                tones.push((rule, syls.len() - 1, false));
            }
        }
        tones
    }
}

/// The pitch lines and the prosody settings in force at every item of a phrase.
struct ItemLines {
    lines: Vec<PitchLines>,
    settings: Vec<Settings>,
}

/// The phrase's phones on a time-line from `start` (breaks inside the phrase take time).
fn phone_timeline(phrase: &Phrase, start: f64) -> Vec<PhRef> {
    let mut segs: Vec<PhRef> = Vec::new();
    let mut t = start;
    for (ii, item) in phrase.items.iter().enumerate() {
        match item {
            Item::Word(w) => {
                for (si, syl) in w.syllables.iter().enumerate() {
                    for (k, ph) in syl.phones.iter().enumerate() {
                        segs.push(PhRef {
                            item: ii,
                            syl: si,
                            k,
                            start: t,
                            dur: ph.duration_ms,
                            vowel: ph.phone.is_vowel(),
                        });
                        t += ph.duration_ms;
                    }
                }
            }
            Item::Break(b) => t += b.duration_ms.unwrap_or(0.0),
            Item::Punct(_) => {}
        }
    }
    segs
}

/// Lines: the phrase's common prosody chain over the whole phrase (stored in the phrase);
/// words with more elements get local lines over their stretch of consecutive items.
fn item_lines(
    phrase: &mut Phrase,
    segs: &[PhRef],
    (t0, t1): (f64, f64),
    voice: &VoiceProsody,
) -> ItemLines {
    let chains: Vec<&Vec<ProsodyAttrs>> = phrase.words().map(|w| w.prosody.as_ref()).collect();
    let common = common_prefix(&chains);
    let mut lines = voice.lines(t0, t1);
    for a in &chains[0][..common] {
        lines = lines.apply(a);
    }
    phrase.lines = Some(lines);
    let n = phrase.items.len();
    let mut out = ItemLines {
        lines: vec![lines; n],
        settings: vec![Settings::default(); n],
    };
    let mut i = 0;
    while i < n {
        let Item::Word(w) = &phrase.items[i] else {
            i += 1;
            continue;
        };
        let chain = w.prosody.clone();
        let settings = Settings::of(&chain);
        // The stretch of consecutive items with this chain.
        let mut j = i;
        while j < n
            && match &phrase.items[j] {
                Item::Word(w2) => *w2.prosody == *chain,
                _ => true,
            }
        {
            j += 1;
        }
        let local = if chain.len() > common {
            let g0 = segs.iter().find(|s| s.item >= i).map_or(t0, |s| s.start);
            let g1 = segs
                .iter()
                .rev()
                .find(|s| s.item < j)
                .map_or(t1, |s| s.start + s.dur);
            let mut l = PitchLines {
                top_start_hz: lines.top(g0),
                top_end_hz: lines.top(g1),
                base_start_hz: lines.base(g0),
                base_end_hz: lines.base(g1),
                start_ms: g0,
                end_ms: g1,
            };
            for a in &chain[common..] {
                l = l.apply(a);
            }
            l
        } else {
            lines
        };
        for k in i..j {
            out.lines[k] = local;
            out.settings[k] = settings.clone();
        }
        i = j.max(i + 1);
    }
    out
}

/// The syllables of a phrase in order, over its phone time-line.
struct Syllables {
    /// (item, syllable in the item, nucleus phone if any, first phone).
    syls: Vec<(usize, usize, Option<usize>, usize)>,
    /// First and last phone of each syllable.
    ranges: Vec<(usize, usize)>,
}

impl Syllables {
    fn of(segs: &[PhRef]) -> Syllables {
        let mut syls: Vec<(usize, usize, Option<usize>, usize)> = Vec::new();
        let mut ranges: Vec<(usize, usize)> = Vec::new();
        for (i, s) in segs.iter().enumerate() {
            if syls.last().is_some_and(|l| l.0 == s.item && l.1 == s.syl) {
                if let Some(last) = ranges.last_mut() {
                    last.1 = i;
                }
                if s.vowel && syls.last().is_some_and(|l| l.2.is_none()) {
                    if let Some(l) = syls.last_mut() {
                        l.2 = Some(i);
                    }
                }
            } else {
                syls.push((s.item, s.syl, if s.vowel { Some(i) } else { None }, i));
                ranges.push((i, i));
            }
        }
        Syllables { syls, ranges }
    }

    fn len(&self) -> usize {
        self.syls.len()
    }

    /// The index of a word's syllable.
    fn find(&self, item: usize, syl: usize) -> Option<usize> {
        self.syls.iter().position(|s| s.0 == item && s.1 == syl)
    }

    /// The nucleus phone of a syllable (its first phone if it has no vowel).
    fn nucleus(&self, si: usize) -> usize {
        self.syls[si].2.unwrap_or(self.syls[si].3)
    }

    /// Where an anchor lies for syllable `sx`: a phone and a percent of it; `None` where the
    /// anchor's neighbour does not exist.
    fn anchor(&self, anchor: Anchor, sx: usize) -> Option<(usize, f64)> {
        Some(match anchor {
            Anchor::PhraseStart => (0, 0.0),
            Anchor::PreviousNucleusStart => {
                if sx == 0 {
                    return None;
                }
                (self.nucleus(sx - 1), 0.0)
            }
            Anchor::SyllableStart => (self.ranges[sx].0, 0.0),
            Anchor::NucleusStart => (self.nucleus(sx), 0.0),
            Anchor::NucleusMiddle => (self.nucleus(sx), 50.0),
            Anchor::NucleusEnd => (self.nucleus(sx), 100.0),
            Anchor::SyllableEnd => (self.ranges[sx].1, 100.0),
            Anchor::NextNucleusEnd => {
                if sx + 1 >= self.len() {
                    return None;
                }
                (self.nucleus(sx + 1), 100.0)
            }
        })
    }
}

/// A downstep from a time on: (from time, factor on the range).
type Downstep = (f64, f64);

/// Every tone's targets at their anchors, star targets stretched by accent prominence and
/// plus targets moved by accent slope; the downsteps the tones bring.
fn place_targets(
    tones: &[(&ToneRule, usize, bool)],
    segs: &[PhRef],
    syls: &Syllables,
    lines: &ItemLines,
    span: (f64, f64),
) -> (Vec<Target>, Vec<Downstep>) {
    let mut targets: Vec<Target> = Vec::new();
    let mut downsteps: Vec<Downstep> = Vec::new();
    for &(rule, sx, is_accent) in tones {
        let first_tone = targets.is_empty();
        let mut placed: Vec<usize> = Vec::new();
        let mut star: Option<usize> = None;
        for tr in &rule.targets {
            if tr.first_in_phrase && !first_tone {
                continue;
            }
            let Some((seg, percent)) = syls.anchor(tr.anchor, sx) else {
                continue;
            };
            let item = segs[seg].item;
            let settings = &lines.settings[item];
            let mut pm = tr.f0;
            let is_star = tr.kind == TargetKind::Star && is_accent;
            if is_star {
                pm = 500.0 + (pm - 500.0) * settings.accent_prominence / 100.0;
            }
            let idx = targets.len();
            targets.push(Target {
                seg,
                percent,
                per_mille: pm,
                star: is_star,
                accent: is_accent,
                own_star: None,
                lines: lines.lines[item],
                hz: 0.0,
            });
            if is_star {
                star = Some(idx);
            }
            placed.push(idx);
        }
        for &i in &placed {
            targets[i].own_star = star;
        }
        if let Some(s) = star {
            apply_accent_slope(&mut targets, &placed, s, segs, lines, span);
        }
        if rule.downstep > 0.0 {
            downsteps.push((segs[syls.ranges[sx].0].start, 1.0 - rule.downstep / 100.0));
        }
    }
    (targets, downsteps)
}

/// Accent slope: the plus targets of one accent (`placed`) move toward or away from its
/// star `s`, within the phrase's span.
fn apply_accent_slope(
    targets: &mut [Target],
    placed: &[usize],
    s: usize,
    segs: &[PhRef],
    lines: &ItemLines,
    (t0, t1): (f64, f64),
) {
    let star_time = targets[s].time(segs);
    for &i in placed {
        if i == s || !targets[i].accent {
            continue;
        }
        let slope = lines.settings[segs[targets[i].seg].item].accent_slope;
        if (slope - 100.0).abs() < f64::EPSILON {
            continue;
        }
        let slope = if slope <= 0.0 { 1.0 } else { slope };
        let distance = star_time - targets[i].time(segs);
        let new_time = (star_time - 100.0 * distance / slope).clamp(t0, t1);
        let (seg, pct) = locate(segs, new_time);
        targets[i].seg = seg;
        targets[i].percent = pct;
    }
}

/// The frequency of every target between its lines, the range narrowed by the downsteps
/// before it, within the voice's limits.
fn target_frequencies(
    targets: &mut [Target],
    downsteps: &[Downstep],
    segs: &[PhRef],
    voice: &VoiceProsody,
) {
    for tg in targets {
        let time = tg.time(segs);
        let factor: f64 = downsteps
            .iter()
            .filter(|(from, _)| time >= *from)
            .map(|(_, f)| f)
            .product();
        let base = tg.lines.base(time);
        let top = base + (tg.lines.top(time) - base) * factor;
        tg.hz =
            (base + tg.per_mille * (top - base) / 1000.0).clamp(voice.f0_min_hz, voice.f0_max_hz);
    }
}

/// Inverted neighbours (MARY's repair): a plus target behind a later star moves next to
/// it; two plus targets merge into one at their mean.
fn repair_inversions(targets: &mut Vec<Target>, segs: &[PhRef]) {
    let mut i = 0;
    while i + 1 < targets.len() {
        let (a, b) = (targets[i], targets[i + 1]);
        if a.time(segs) > b.time(segs) {
            if a.star && !b.star {
                let (seg, pct) = if a.seg + 1 < segs.len() {
                    (a.seg + 1, 10.0)
                } else {
                    (a.seg, 100.0)
                };
                targets[i + 1].seg = seg;
                targets[i + 1].percent = pct;
            } else if b.star && !a.star {
                let (seg, pct) = if b.seg > 0 {
                    (b.seg - 1, 90.0)
                } else {
                    (b.seg, 0.0)
                };
                targets[i].seg = seg;
                targets[i].percent = pct;
            } else {
                let tm = (a.time(segs) + b.time(segs)) / 2.0;
                let (seg, pct) = locate(segs, tm);
                targets[i].seg = seg;
                targets[i].percent = pct;
                targets[i].hz = (a.hz + b.hz) / 2.0;
                targets.remove(i + 1);
                continue;
            }
        }
        i += 1;
    }
}

/// Every phone of a phrase, mutably.
fn phrase_phones_mut(phrase: &mut Phrase) -> impl Iterator<Item = &mut Ph> {
    phrase
        .items
        .iter_mut()
        .flat_map(|item| match item {
            Item::Word(w) => Some(w.syllables.iter_mut().flat_map(|s| s.phones.iter_mut())),
            _ => None,
        })
        .flatten()
}

/// Writes the targets into the phones (replacing what was there), then one target at the
/// middle of every vowel still without one, on the contour; each phone's targets sorted.
fn write_targets(phrase: &mut Phrase, targets: &[Target], segs: &[PhRef]) {
    for ph in phrase_phones_mut(phrase) {
        ph.f0.clear();
    }
    let mut points: Vec<(f64, f64)> = Vec::new();
    for tg in targets {
        let s = segs[tg.seg];
        let hz = tg.hz.round();
        points.push((tg.time(segs), hz));
        if let Item::Word(w) = &mut phrase.items[s.item] {
            let ph = &mut w.syllables[s.syl].phones[s.k];
            ph.f0.push(F0Target {
                percent: tg.percent.round() as f32,
                hz: hz as f32,
            });
        }
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    for s in segs {
        if !s.vowel {
            continue;
        }
        let Item::Word(w) = &mut phrase.items[s.item] else {
            continue;
        };
        let ph = &mut w.syllables[s.syl].phones[s.k];
        if !ph.f0.is_empty() || points.is_empty() {
            continue;
        }
        let tm = s.start + s.dur / 2.0;
        let hz = interpolate(&points, tm).round();
        ph.f0.push(F0Target {
            percent: 50.0,
            hz: hz as f32,
        });
    }
    for ph in phrase_phones_mut(phrase) {
        ph.f0.sort_by(|a, b| a.percent.total_cmp(&b.percent));
        ph.f0.dedup_by(|a, b| a.percent == b.percent);
    }
}

/// The end time of a phrase's last phone, given its start.
fn phrase_end_time(phrase: &Phrase, start: f64) -> f64 {
    let mut t = start;
    for item in &phrase.items {
        match item {
            Item::Word(w) => t += w.phones().map(|p| p.duration_ms).sum::<f64>(),
            Item::Break(b) => t += b.duration_ms.unwrap_or(0.0),
            Item::Punct(_) => {}
        }
    }
    t
}

fn common_prefix(chains: &[&Vec<ProsodyAttrs>]) -> usize {
    let Some(first) = chains.first() else {
        return 0;
    };
    let mut n = first.len();
    for c in &chains[1..] {
        n = n.min(c.len());
        while n > 0 && c[..n] != first[..n] {
            n -= 1;
        }
    }
    n
}

/// The phone containing a time, and the time's percent within it.
fn locate(segs: &[PhRef], t: f64) -> (usize, f64) {
    for (i, s) in segs.iter().enumerate() {
        if t <= s.start + s.dur || i + 1 == segs.len() {
            let pct = if s.dur > 0.0 {
                ((t - s.start) / s.dur * 100.0).clamp(0.0, 100.0)
            } else {
                0.0
            };
            return (i, pct);
        }
    }
    (0, 0.0)
}

/// Linear interpolation in time through sorted points, held flat beyond the ends.
fn interpolate(points: &[(f64, f64)], t: f64) -> f64 {
    match points {
        [] => 0.0,
        [only] => only.1,
        _ => {
            if t <= points[0].0 {
                return points[0].1;
            }
            for w in points.windows(2) {
                if t <= w[1].0 {
                    let span = w[1].0 - w[0].0;
                    if span <= 0.0 {
                        return w[1].1;
                    }
                    return w[0].1 + (w[1].1 - w[0].1) * (t - w[0].0) / span;
                }
            }
            points[points.len() - 1].1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_parse() {
        let i = Intonation::parse(BUILTIN_TOBI).expect("parses");
        for name in ["H*", "L*", "L+H*", "L*+H", "H+L*", "H*+L"] {
            assert!(i.accent(name).is_some(), "{name}");
        }
        for name in ["H-H%", "L-L%", "L-H%", "H-L%", "H-", "L-"] {
            assert!(i.boundary(name).is_some(), "{name}");
        }
        assert_eq!(i.accent("H+L*").map(|r| r.downstep), Some(25.0));
        assert!(Intonation::parse("accent = 1").is_err());
    }

    #[test]
    fn interpolation() {
        let pts = [(0.0, 100.0), (100.0, 200.0)];
        assert_eq!(interpolate(&pts, 50.0), 150.0);
        assert_eq!(interpolate(&pts, -5.0), 100.0);
        assert_eq!(interpolate(&pts, 500.0), 200.0);
    }
}
