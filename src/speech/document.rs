//! The front end's document: what MaryXML says, as types. Paragraphs hold sentences,
//! sentences phrases, phrases words (and punctuation and minor breaks) and end in a boundary;
//! words hold syllables, syllables phones with their durations and F0 targets. Every word
//! carries the chain of `prosody` settings in force (emotion first), so emotions may change
//! from word to word.
//!
//! The stages of [`crate::speech::frontend`] fill a document in; the MaryXML writer and
//! reader turn it into text and back; [`Document::segments`] flattens it into the
//! [`Segment`] plan that synthesizers and lip sync consume.
//!
//! ```
//! use talking_head::speech::document::{Boundary, Document, Paragraph, Phrase, Sentence, SentenceKind, Item};
//! let mut s = Sentence::new(SentenceKind::Statement);
//! let mut ph = Phrase::default();
//! ph.boundary = Some(Boundary { breakindex: 5, tone: Some("L-L%".into()), duration_ms: Some(300.0) });
//! s.phrases.push(ph);
//! let doc = Document { paragraphs: vec![Paragraph { sentences: vec![s] }], ..Document::default() };
//! let segs = doc.segments();
//! assert_eq!(segs.len(), 1);
//! assert_eq!(segs[0].duration_ms, 300.0);
//! ```

use super::phone::Phone;
use super::pronounce::G2pMethod;
use super::segment::{F0Target, Segment};
use super::settings::{PitchLines, ProsodyAttrs, Settings};
use crate::emotion::EmotionPoint;
use std::sync::Arc;

/// A chain of nested `prosody` settings, outermost first.
pub type ProsodyChain = Arc<Vec<ProsodyAttrs>>;

/// The type of a sentence, which decides its final boundary tone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SentenceKind {
    /// Ends in a full stop (or nothing).
    Statement,
    /// A yes/no question.
    Question,
    /// A question that starts with a wh-word (falls in English).
    WhQuestion,
    /// Ends in an exclamation mark.
    Exclamation,
    /// Ends in a comma, colon, semicolon, dash or ellipsis: more is to come.
    Continuation,
}

/// Words that make a question a wh-question, which falls in English.
const WH_WORDS: &[&str] = &[
    "what", "where", "when", "why", "who", "whom", "whose", "which", "how",
];

impl SentenceKind {
    /// The kind of a sentence from its last punctuation that counts (closing quotes and
    /// brackets do not: see [`SentenceKind::looks_past`]; `Some("")` or `None` when a word
    /// ends it) and its first word: `?` a question (a wh-question after a wh-word), `!` an
    /// exclamation, `, ; : — ...` a continuation, anything else a statement.
    pub fn from_ending(last_punct: Option<&str>, first_word: Option<&str>) -> SentenceKind {
        match last_punct {
            Some("?") => {
                if first_word.is_some_and(|f| WH_WORDS.iter().any(|w| f.eq_ignore_ascii_case(w))) {
                    SentenceKind::WhQuestion
                } else {
                    SentenceKind::Question
                }
            }
            Some("!") => SentenceKind::Exclamation,
            Some("," | ";" | ":" | "—" | "...") => SentenceKind::Continuation,
            _ => SentenceKind::Statement,
        }
    }

    /// Punctuation that closes a quotation or bracket, which the kind looks past
    /// (`"Really?"` is a question).
    pub fn looks_past(punct: &str) -> bool {
        matches!(punct, "\"" | "'" | ")" | "]")
    }

    /// Whether this is a question of either kind.
    pub fn is_question(self) -> bool {
        matches!(self, SentenceKind::Question | SentenceKind::WhQuestion)
    }
}

/// One phone with its duration and pitch targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Ph {
    /// The phone.
    pub phone: Phone,
    /// Duration in ms (0 until durations are assigned).
    pub duration_ms: f64,
    /// Pitch targets within the phone.
    pub f0: Vec<F0Target>,
}

impl Ph {
    /// A phone without duration or targets.
    pub fn new(phone: Phone) -> Self {
        Ph {
            phone,
            duration_ms: 0.0,
            f0: Vec::new(),
        }
    }
}

/// A syllable: stress, accent and phones.
#[derive(Debug, Clone, PartialEq)]
pub struct Syl {
    /// Lexical stress: 0, 1 or 2.
    pub stress: u8,
    /// The ToBI accent on this syllable, if it is the accented syllable of an accented word.
    pub accent: Option<String>,
    /// The phones.
    pub phones: Vec<Ph>,
}

impl Syl {
    /// Index of the first vowel.
    pub fn nucleus(&self) -> Option<usize> {
        self.phones.iter().position(|p| p.phone.is_vowel())
    }
}

/// A group of words that came from one written token (`$45` → forty five dollars).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mtu {
    /// Number of the group within its sentence.
    pub id: u32,
    /// The token as written (shared by the group's words).
    pub orig: Arc<str>,
}

/// A word.
#[derive(Debug, Clone, PartialEq)]
pub struct Word {
    /// The word as spoken (its written form when it was not expanded).
    pub text: String,
    /// Part-of-speech tag (Penn Treebank).
    pub pos: String,
    /// The ToBI accent of the word, if accented.
    pub accent: Option<String>,
    /// The syllables.
    pub syllables: Vec<Syl>,
    /// Where the pronunciation came from.
    pub g2p: G2pMethod,
    /// The prosody settings in force.
    pub prosody: ProsodyChain,
    /// The written token this word was expanded from, if any.
    pub mtu: Option<Mtu>,
    /// Markup's wish: `Some(true)` accent it, `Some(false)` never accent it.
    pub emphasis: Option<bool>,
}

impl Word {
    /// The index of the syllable that carries an accent: primary stress, else secondary,
    /// else the first (MARY's rule).
    pub fn stressed_syllable(&self) -> Option<usize> {
        if self.syllables.is_empty() {
            return None;
        }
        self.syllables
            .iter()
            .position(|s| s.stress == 1)
            .or_else(|| self.syllables.iter().position(|s| s.stress == 2))
            .or(Some(0))
    }

    /// All phones in order.
    pub fn phones(&self) -> impl Iterator<Item = &Ph> {
        self.syllables.iter().flat_map(|s| s.phones.iter())
    }
}

/// Punctuation, kept as MaryXML keeps it (a token without phones).
#[derive(Debug, Clone, PartialEq)]
pub struct Punct {
    /// The mark.
    pub text: String,
}

/// A prosodic boundary: break index (1 weakest … 6 paragraph end), boundary tone and the
/// pause realised there.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// MARY's break index, 1-6.
    pub breakindex: u8,
    /// ToBI boundary tone (phrase boundaries only).
    pub tone: Option<String>,
    /// The pause in ms; `None` when the boundary is not realised as a pause.
    pub duration_ms: Option<f64>,
}

/// Something inside a phrase.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// A word.
    Word(Word),
    /// Punctuation.
    Punct(Punct),
    /// A minor boundary (break index below 3) or a pause asked for by markup.
    Break(Boundary),
}

/// A phrase: the stretch between two boundaries of break index 3 or more. Its topline and
/// baseline span it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Phrase {
    /// Words, punctuation and minor breaks.
    pub items: Vec<Item>,
    /// The boundary that ends the phrase.
    pub boundary: Option<Boundary>,
    /// The topline and baseline used for its F0 targets (computed, not written to MaryXML).
    pub lines: Option<PitchLines>,
}

impl Phrase {
    /// The words of the phrase.
    pub fn words(&self) -> impl Iterator<Item = &Word> {
        self.items.iter().filter_map(|i| match i {
            Item::Word(w) => Some(w),
            _ => None,
        })
    }

    /// The words of the phrase, mutably.
    pub fn words_mut(&mut self) -> impl Iterator<Item = &mut Word> {
        self.items.iter_mut().filter_map(|i| match i {
            Item::Word(w) => Some(w),
            _ => None,
        })
    }
}

/// A sentence.
#[derive(Debug, Clone, PartialEq)]
pub struct Sentence {
    /// Its type.
    pub kind: SentenceKind,
    /// Its phrases.
    pub phrases: Vec<Phrase>,
}

impl Sentence {
    /// An empty sentence of a kind.
    pub fn new(kind: SentenceKind) -> Self {
        Sentence {
            kind,
            phrases: Vec::new(),
        }
    }

    /// The words of the sentence.
    pub fn words(&self) -> impl Iterator<Item = &Word> {
        self.phrases.iter().flat_map(|p| p.words())
    }
}

/// A paragraph.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Paragraph {
    /// Its sentences.
    pub sentences: Vec<Sentence>,
}

/// A whole document.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// Language tag (`en-US`).
    pub lang: String,
    /// The paragraphs.
    pub paragraphs: Vec<Paragraph>,
    /// Problems found that did not stop processing (dropped characters, unknown markup).
    pub warnings: Vec<String>,
}

impl Default for Document {
    fn default() -> Self {
        Document {
            lang: "en-US".to_string(),
            paragraphs: Vec::new(),
            warnings: Vec::new(),
        }
    }
}

/// A stretch of time during which one emotion is in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmotionSpan {
    /// Start in ms.
    pub start_ms: f64,
    /// End in ms.
    pub end_ms: f64,
    /// The emotion.
    pub emotion: EmotionPoint,
}

impl Document {
    /// Every sentence, in order.
    pub fn sentences(&self) -> impl Iterator<Item = &Sentence> {
        self.paragraphs.iter().flat_map(|p| p.sentences.iter())
    }

    /// Every word, in order.
    pub fn words(&self) -> impl Iterator<Item = &Word> {
        self.sentences().flat_map(|s| s.words())
    }

    /// Whether the document has nothing to say (no phones, no pauses).
    pub fn is_empty(&self) -> bool {
        self.segments().is_empty()
    }

    /// The spoken text, words separated by spaces.
    pub fn text(&self) -> String {
        self.words()
            .map(|w| w.text.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Appends another document's paragraphs (for joining streamed sentences).
    pub fn append(&mut self, other: Document) {
        self.paragraphs.extend(other.paragraphs);
        self.warnings.extend(other.warnings);
    }

    /// The flat plan of phones and pauses the synthesizers and lip sync consume: start,
    /// duration, F0 targets (Hz), volume, stress, accent and the emotion in force. Pauses are
    /// `pau` segments; boundaries that are not realised add nothing.
    pub fn segments(&self) -> Vec<Segment> {
        let mut out = Vec::new();
        let mut t = 0.0f64;
        let mut cache: Option<(*const Vec<ProsodyAttrs>, f32, EmotionPoint)> = None;
        let mut last = (50.0f32, EmotionPoint::NEUTRAL);
        let pause =
            |out: &mut Vec<Segment>, t: &mut f64, b: &Boundary, last: (f32, EmotionPoint)| {
                if let Some(d) = b.duration_ms.filter(|d| *d > 0.0) {
                    let mut s = Segment::new(Phone::Pau, *t, d);
                    s.volume = last.0;
                    s.emotion = last.1;
                    out.push(s);
                    *t += d;
                }
            };
        for sentence in self.sentences() {
            for phrase in &sentence.phrases {
                for item in &phrase.items {
                    match item {
                        Item::Word(w) => {
                            let key = Arc::as_ptr(&w.prosody);
                            let (volume, emotion) = match cache {
                                Some((k, v, e)) if k == key => (v, e),
                                _ => {
                                    let s = Settings::of(&w.prosody);
                                    let v = s.volume as f32;
                                    cache = Some((key, v, s.emotion));
                                    (v, s.emotion)
                                }
                            };
                            last = (volume, emotion);
                            for syl in &w.syllables {
                                for ph in &syl.phones {
                                    let mut s = Segment::new(ph.phone, t, ph.duration_ms)
                                        .with_f0(ph.f0.clone());
                                    s.volume = volume;
                                    s.stress = syl.stress;
                                    s.accented = syl.accent.is_some();
                                    s.emotion = emotion;
                                    out.push(s);
                                    t += ph.duration_ms;
                                }
                            }
                        }
                        Item::Break(b) => pause(&mut out, &mut t, b, last),
                        Item::Punct(_) => {}
                    }
                }
                if let Some(b) = &phrase.boundary {
                    pause(&mut out, &mut t, b, last);
                }
            }
        }
        out
    }

    /// The emotions in force over time, neighbouring segments with the same emotion merged.
    pub fn emotion_spans(&self) -> Vec<EmotionSpan> {
        let mut spans: Vec<EmotionSpan> = Vec::new();
        for s in self.segments() {
            match spans.last_mut() {
                Some(last) if last.emotion == s.emotion => last.end_ms = s.end_ms(),
                _ => spans.push(EmotionSpan {
                    start_ms: s.start_ms,
                    end_ms: s.end_ms(),
                    emotion: s.emotion,
                }),
            }
        }
        spans
    }

    /// Total duration in ms.
    pub fn duration_ms(&self) -> f64 {
        super::segment::total_ms(&self.segments())
    }
}
