//! Where every phone and pause of the front end's documents falls on the synthetic speech's
//! time-line, which word each phone belongs to, and the edits the pause pass makes (a pause
//! after a word set, inserted or removed) and the retiming that writes aligned durations back.
//!
//! The walk visits exactly what [`Document::segments`] turns into segments, in its order: the
//! phones of each word, realised breaks inside a phrase, then the phrase's boundary pause.

use crate::speech::document::{Boundary, Document, Item};
use crate::speech::Phone;

/// One phone or pause of the synthetic speech.
#[derive(Debug, Clone, PartialEq)]
pub struct Slot {
    /// The phone (`Pau` for a pause).
    pub phone: Phone,
    /// The word it belongs to (index into [`Layout::words`]); `None` for pauses.
    pub word: Option<usize>,
    /// Start on the synthetic time-line, ms.
    pub start_ms: f64,
    /// End, ms.
    pub end_ms: f64,
}

/// A word of the documents.
#[derive(Debug, Clone, PartialEq)]
pub struct WordSlot {
    /// The word as spoken.
    pub text: String,
    /// Its first and last slot.
    pub first: usize,
    /// Its last slot.
    pub last: usize,
    /// Whether it ends its sentence (the sentence's last word).
    pub ends_sentence: bool,
}

/// The slots and words of a run of documents, each document starting where the previous
/// one's audio ended.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layout {
    /// Phones and pauses in order.
    pub slots: Vec<Slot>,
    /// Words in order.
    pub words: Vec<WordSlot>,
}

/// Where a word sits in the documents: document, sentence, phrase, item.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct WordPos {
    doc: usize,
    sentence: usize,
    phrase: usize,
    item: usize,
}

fn realised(b: &Boundary) -> Option<f64> {
    b.duration_ms.filter(|d| *d > 0.0)
}

impl Layout {
    /// The layout of `docs`, document `k` starting at `offsets_ms[k]`.
    pub fn new(docs: &[Document], offsets_ms: &[f64]) -> Layout {
        let mut out = Layout::default();
        for (d, doc) in docs.iter().enumerate() {
            let mut t = offsets_ms.get(d).copied().unwrap_or(0.0);
            for sentence in doc.sentences() {
                let first_word = out.words.len();
                for phrase in &sentence.phrases {
                    for item in &phrase.items {
                        match item {
                            Item::Word(w) => {
                                let index = out.words.len();
                                let first = out.slots.len();
                                for ph in w.phones() {
                                    out.slots.push(Slot {
                                        phone: ph.phone,
                                        word: Some(index),
                                        start_ms: t,
                                        end_ms: t + ph.duration_ms,
                                    });
                                    t += ph.duration_ms;
                                }
                                if out.slots.len() > first {
                                    out.words.push(WordSlot {
                                        text: w.text.clone(),
                                        first,
                                        last: out.slots.len() - 1,
                                        ends_sentence: false,
                                    });
                                }
                            }
                            Item::Break(b) => out.pause(&mut t, b),
                            Item::Punct(_) => {}
                        }
                    }
                    if let Some(b) = &phrase.boundary {
                        out.pause(&mut t, b);
                    }
                }
                if out.words.len() > first_word {
                    if let Some(w) = out.words.last_mut() {
                        w.ends_sentence = true;
                    }
                }
            }
        }
        out
    }

    fn pause(&mut self, t: &mut f64, b: &Boundary) {
        if let Some(d) = realised(b) {
            self.slots.push(Slot {
                phone: Phone::Pau,
                word: None,
                start_ms: *t,
                end_ms: *t + d,
            });
            *t += d;
        }
    }

    /// Where the speech starts and ends (first and last phone that is not a pause), ms.
    pub fn speech_span_ms(&self) -> Option<(f64, f64)> {
        let first = self.slots.iter().find(|s| s.phone != Phone::Pau)?;
        let last = self.slots.iter().rev().find(|s| s.phone != Phone::Pau)?;
        Some((first.start_ms, last.end_ms))
    }

    /// The pause right after word `w` (its slot), if the documents realise one.
    pub fn pause_after(&self, w: usize) -> Option<usize> {
        let next = self.words.get(w)?.last + 1;
        self.slots
            .get(next)
            .is_some_and(|s| s.phone == Phone::Pau)
            .then_some(next)
    }
}

fn word_positions(docs: &[Document]) -> Vec<WordPos> {
    let mut out = Vec::new();
    for (d, doc) in docs.iter().enumerate() {
        for (s, sentence) in doc.sentences().enumerate() {
            for (p, phrase) in sentence.phrases.iter().enumerate() {
                for (i, item) in phrase.items.iter().enumerate() {
                    if let Item::Word(w) = item {
                        if w.phones().next().is_some() {
                            out.push(WordPos {
                                doc: d,
                                sentence: s,
                                phrase: p,
                                item: i,
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

/// Sets the pause after word `w` (counted as [`Layout::words`] counts) to `duration_ms`
/// (`None` removes it): the break that follows the word inside its phrase, else the phrase's
/// boundary; a break is inserted after the word when there is neither.
pub fn set_pause_after(docs: &mut [Document], w: usize, duration_ms: Option<f64>) {
    let Some(pos) = word_positions(docs).get(w).copied() else {
        return;
    };
    let Some(sentence) = docs[pos.doc]
        .paragraphs
        .iter_mut()
        .flat_map(|p| p.sentences.iter_mut())
        .nth(pos.sentence)
    else {
        return;
    };
    let phrase = &mut sentence.phrases[pos.phrase];
    let mut k = pos.item + 1;
    while matches!(phrase.items.get(k), Some(Item::Punct(_))) {
        k += 1;
    }
    match phrase.items.get_mut(k) {
        Some(Item::Break(b)) => b.duration_ms = duration_ms,
        Some(_) => {
            if duration_ms.is_some() {
                phrase.items.insert(
                    pos.item + 1,
                    Item::Break(Boundary {
                        breakindex: 2,
                        tone: None,
                        duration_ms,
                    }),
                );
            }
        }
        None => match &mut phrase.boundary {
            Some(b) => b.duration_ms = duration_ms,
            None => {
                if duration_ms.is_some() {
                    phrase.boundary = Some(Boundary {
                        breakindex: 2,
                        tone: None,
                        duration_ms,
                    });
                }
            }
        },
    }
}

/// Writes durations back in walk order: `durations[k]` becomes the duration of the `k`-th
/// slot of [`Layout::new`] (phones and realised pauses).
pub fn retime(docs: &mut [Document], durations: &[f64]) {
    let mut it = durations.iter().copied();
    for doc in docs.iter_mut() {
        for sentence in doc
            .paragraphs
            .iter_mut()
            .flat_map(|p| p.sentences.iter_mut())
        {
            for phrase in &mut sentence.phrases {
                for item in &mut phrase.items {
                    match item {
                        Item::Word(w) => {
                            for ph in w.syllables.iter_mut().flat_map(|s| s.phones.iter_mut()) {
                                if let Some(d) = it.next() {
                                    ph.duration_ms = d;
                                }
                            }
                        }
                        Item::Break(b) => retime_pause(b, &mut it),
                        Item::Punct(_) => {}
                    }
                }
                if let Some(b) = &mut phrase.boundary {
                    retime_pause(b, &mut it);
                }
            }
        }
    }
}

fn retime_pause(b: &mut Boundary, it: &mut impl Iterator<Item = f64>) {
    if realised(b).is_some() {
        if let Some(d) = it.next() {
            b.duration_ms = Some(d);
        }
    }
}

/// Puts `lead_ms` of silence before the first word of the documents (a break at the start of
/// their first phrase) and `tail_ms` after the last (added to the last phrase's boundary).
pub fn frame_with_silence(docs: &mut [Document], lead_ms: f64, tail_ms: f64) {
    let mut sentences = docs
        .iter_mut()
        .flat_map(|d| d.paragraphs.iter_mut())
        .flat_map(|p| p.sentences.iter_mut());
    if lead_ms > 0.0 {
        if let Some(phrase) = sentences.next().and_then(|s| s.phrases.first_mut()) {
            phrase.items.insert(
                0,
                Item::Break(Boundary {
                    breakindex: 1,
                    tone: None,
                    duration_ms: Some(lead_ms),
                }),
            );
        }
    }
    if tail_ms > 0.0 {
        let last = docs
            .iter_mut()
            .flat_map(|d| d.paragraphs.iter_mut())
            .flat_map(|p| p.sentences.iter_mut())
            .filter_map(|s| s.phrases.last_mut())
            .last();
        if let Some(phrase) = last {
            match &mut phrase.boundary {
                Some(b) => b.duration_ms = Some(realised(b).unwrap_or(0.0) + tail_ms),
                None => {
                    phrase.boundary = Some(Boundary {
                        breakindex: 1,
                        tone: None,
                        duration_ms: Some(tail_ms),
                    })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emotion::EmotionPoint;
    use crate::speech::frontend::sentence_documents;
    use crate::speech::input::InputFormat;
    use crate::speech::voice::VoiceProsody;

    fn docs(text: &str) -> Vec<Document> {
        let voice = VoiceProsody::builtin("kal").expect("voice");
        sentence_documents(text, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice)
            .expect("front end")
            .collect()
    }

    fn offsets(docs: &[Document]) -> Vec<f64> {
        let mut t = 0.0;
        docs.iter()
            .map(|d| {
                let start = t;
                t += d.duration_ms();
                start
            })
            .collect()
    }

    #[test]
    fn the_layout_follows_the_segments_of_every_document() {
        let d = docs("Hello there, my friend. Are you coming?");
        let layout = Layout::new(&d, &offsets(&d));
        let segments: Vec<_> = d.iter().flat_map(|doc| doc.segments()).collect();
        assert_eq!(layout.slots.len(), segments.len());
        for (slot, seg) in layout.slots.iter().zip(&segments) {
            assert_eq!(slot.phone, seg.phone);
            assert!((slot.end_ms - slot.start_ms - seg.duration_ms).abs() < 1e-9);
        }
        let words: Vec<&str> = layout.words.iter().map(|w| w.text.as_str()).collect();
        assert_eq!(
            words,
            ["Hello", "there", "my", "friend", "Are", "you", "coming"]
        );
        assert!(layout.words[3].ends_sentence && !layout.words[2].ends_sentence);
        assert!(layout.pause_after(1).is_some(), "a pause at the comma");
    }

    #[test]
    fn pauses_are_inserted_removed_and_retimed() {
        let mut d = docs("Hello there, my friend.");
        set_pause_after(&mut d, 2, Some(250.0));
        set_pause_after(&mut d, 1, None);
        let layout = Layout::new(&d, &offsets(&d));
        assert!(layout.pause_after(1).is_none());
        let p = layout.pause_after(2).expect("inserted");
        assert!((layout.slots[p].end_ms - layout.slots[p].start_ms - 250.0).abs() < 1e-9);
        let durations: Vec<f64> = (0..layout.slots.len()).map(|k| 10.0 + k as f64).collect();
        retime(&mut d, &durations);
        frame_with_silence(&mut d, 120.0, 80.0);
        let again = Layout::new(&d, &offsets(&d));
        assert_eq!(again.slots.len(), layout.slots.len() + 1);
        assert_eq!(again.slots[0].phone, Phone::Pau);
        assert!((again.slots[0].end_ms - 120.0).abs() < 1e-9);
        assert!((again.slots[1].end_ms - again.slots[1].start_ms - 10.0).abs() < 1e-9);
        let last = again.slots.last().expect("slots");
        let expected = 10.0 + (layout.slots.len() - 1) as f64 + 80.0;
        let last_is_pause = layout.slots.last().map(|s| s.phone) == Some(Phone::Pau);
        if last_is_pause {
            assert!((last.end_ms - last.start_ms - expected).abs() < 1e-9);
        }
    }
}
