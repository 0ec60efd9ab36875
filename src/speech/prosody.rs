//! Symbolic prosody: a normalised sentence becomes a document sentence with words
//! pronounced and tagged, phrase breaks with MARY's break indices, ToBI pitch accents and
//! boundary tones.
//!
//! - Break indices: 6 paragraph end, 5 sentence end, 4 intonation phrase (comma, semicolon,
//!   colon, dash, parenthesis, ellipsis), 3 intermediate phrase (before a conjunction or a
//!   clause-introducing word after six words; in any case after fourteen), 2 chunk boundary
//!   (before a preposition after four words); 1 between every two words is added later when
//!   the emotion asks for that many pauses (MARY's `number-of-pauses`).
//! - Accents: content words are accented (an expanded number on its last word), function
//!   words not; markup's emphasis overrides; every phrase gets at least one accent; the last
//!   accent of a phrase is its nucleus. The accent's shape is the emotion's
//!   `preferred-accent-shape`: rising → L+H*, falling → H+L*, alternating → H* and L* in turn
//!   from the end of the sentence; with no preference, H*. The nucleus of a yes/no question
//!   is L* whatever the preference, so that its H-H% rise is heard (L* H-H%).
//! - Boundary tones: the sentence-final one by sentence type (statement, exclamation and
//!   wh-question L-L%, yes/no question H-H%, continuation L-H%); the others by the emotion's
//!   `preferred-boundary-type` (high: H-H% and H-, low: L-L% and L-), MARY's way of filling
//!   boundaries the sentence type does not decide.
//!
//! Entry point: [`build_sentence`].
//!
//! ```
//! use talking_head::emotion::{EmotionModel, EmotionPoint};
//! use talking_head::speech::{input, normalize::normalize, pronounce::Pronouncer, prosody::build_sentence};
//! let lexicon = EmotionModel::builtin().unwrap().lexicon;
//! let m = input::parse("Well, is it raining?", input::InputFormat::Text, &lexicon, &EmotionPoint::NEUTRAL).unwrap();
//! let p = Pronouncer::builtin().unwrap();
//! let s = build_sentence(&normalize(&m, p.english, &mut Vec::new())[0], &p);
//! let tones: Vec<(u8, String)> = s.phrases.iter()
//!     .filter_map(|ph| ph.boundary.as_ref().map(|b| (b.breakindex, b.tone.clone().unwrap())))
//!     .collect();
//! assert_eq!(tones, [(4, "H-H%".to_string()), (6, "H-H%".to_string())]);
//! let raining = s.words().find(|w| w.text == "raining").unwrap();
//! assert_eq!(raining.accent.as_deref(), Some("L*")); // the nucleus of a yes/no question
//! ```

use super::document::{Boundary, Item, Ph, Phrase, Punct, Sentence, SentenceKind, Syl, Word};
use super::english::English;
use super::normalize::{NormSentence, NormWord, Tok};
use super::pos::{is_content, tag, TagInput};
use super::pronounce::{G2pMethod, Pronouncer, Pronunciation};
use super::settings::{AccentShape, BoundaryType, Settings};
use super::syllable::{assign_stress, syllabify};

/// Words since the last boundary after which a conjunction starts an intermediate phrase.
const IP_AFTER_WORDS: usize = 6;
/// Words after which an intermediate phrase is forced.
const IP_FORCED_WORDS: usize = 14;
/// Words since the last boundary after which a preposition starts a chunk (bi 2).
const CHUNK_AFTER_WORDS: usize = 4;

fn to_syls(p: &Pronunciation) -> Vec<Syl> {
    p.syllables
        .iter()
        .map(|s| Syl {
            stress: s.stress,
            accent: None,
            phones: s.phones.iter().map(|&ph| Ph::new(ph)).collect(),
        })
        .collect()
}

fn is_function(en: &English, lower: &str) -> bool {
    en.function_pos(lower).is_some() || en.auxiliary_pos(lower).is_some()
}

/// A pending boundary after a token position.
#[derive(Debug, Clone, Copy)]
struct Pending {
    bi: u8,
    time_ms: Option<f64>,
}

impl Pending {
    fn at(bi: u8) -> Slot {
        Slot::Boundary(Pending { bi, time_ms: None })
    }
}

/// One place in the sentence while phrases are being found: a word (its index), a
/// punctuation mark, or a boundary still to be realised.
enum Slot {
    Word(usize),
    Punct(String),
    Boundary(Pending),
}

/// The words of a sentence with what the later stages look them up by.
struct Tagged {
    /// Lower-case spelling of each word.
    lowers: Vec<String>,
    /// Part-of-speech tag of each word.
    tags: Vec<&'static str>,
}

/// A phrase being assembled, with the indices of its words.
type PhraseWords = (Phrase, Vec<usize>);

/// Builds the symbolic prosody of one sentence: tags and pronounces the words, places the
/// boundaries (punctuation, markup, then intermediate phrases and chunks in long stretches),
/// chooses the accented words, groups the phrases and gives every accent and boundary its
/// ToBI label.
pub fn build_sentence(ns: &NormSentence, p: &Pronouncer) -> Sentence {
    let en = p.english;
    let word_toks: Vec<&NormWord> = ns
        .tokens
        .iter()
        .filter_map(|t| match t {
            Tok::Word(w) => Some(w),
            _ => None,
        })
        .collect();
    let tagged = tag_words(&word_toks, en);
    let words = pronounce_words(&word_toks, &tagged, p);
    let slots = merge_neighbouring_boundaries(token_slots(&ns.tokens));
    let slots = insert_phrase_breaks(slots, &words, &tagged, en);
    let mut accented = accent_positions(&words, &tagged, en);
    let final_bi = if ns.paragraph_end { 6 } else { 5 };
    let mut phrases = group_phrases(slots, words, final_bi);
    ensure_phrase_accents(&phrases, &mut accented, &tagged, en);
    label_tones(&mut phrases, &accented, ns.kind);
    let mut sentence = Sentence::new(ns.kind);
    sentence.phrases = phrases.into_iter().map(|(p, _)| p).collect();
    sentence
}

/// Stage 1: the part of speech of every word.
fn tag_words(word_toks: &[&NormWord], en: &English) -> Tagged {
    let lowers: Vec<String> = word_toks
        .iter()
        .map(|w| w.text.to_ascii_lowercase())
        .collect();
    let inputs: Vec<TagInput> = word_toks
        .iter()
        .zip(&lowers)
        .enumerate()
        .map(|(i, (w, l))| TagInput {
            lower: l,
            capitalized: w.capitalized && i > 0,
            hint: w.hint,
        })
        .collect();
    let tags = tag(&inputs, en);
    Tagged { lowers, tags }
}

/// Stage 2: every word's syllables (markup's pronunciation, spelled out, or from the
/// lexicon and letter-to-sound rules).
fn pronounce_words(word_toks: &[&NormWord], tagged: &Tagged, p: &Pronouncer) -> Vec<Word> {
    let mut words: Vec<Word> = Vec::with_capacity(word_toks.len());
    for ((w, lower), t) in word_toks.iter().zip(&tagged.lowers).zip(&tagged.tags) {
        let pron = if let Some(markup) = &w.pron {
            let mut syllables = syllabify(markup);
            assign_stress(&mut syllables, lower);
            Pronunciation {
                syllables,
                method: G2pMethod::Markup,
            }
        } else if w.spell {
            p.spell(lower)
        } else {
            p.pronounce(lower, t)
        };
        words.push(Word {
            text: w.text.clone(),
            pos: t.to_string(),
            accent: None,
            syllables: to_syls(&pron),
            g2p: pron.method,
            prosody: std::sync::Arc::clone(&w.context.prosody),
            mtu: w.mtu.clone(),
            emphasis: w.context.emphasis,
        });
    }
    words
}

/// Stage 3: the tokens as words, punctuation and the boundaries that punctuation and markup
/// breaks place (a break of index 0 suppresses the boundary punctuation just placed, and the
/// next one).
fn token_slots(tokens: &[Tok]) -> Vec<Slot> {
    let mut slots: Vec<Slot> = Vec::new();
    let mut wi = 0usize;
    let mut suppress = false;
    for t in tokens {
        match t {
            Tok::Word(_) => {
                slots.push(Slot::Word(wi));
                wi += 1;
                suppress = false;
            }
            Tok::Punct { text, phrase_break } => {
                let opening = matches!(text.as_str(), "(" | "[");
                if opening && wi > 0 && !suppress {
                    slots.push(Pending::at(4));
                }
                slots.push(Slot::Punct(text.clone()));
                if *phrase_break && !opening && wi > 0 && !suppress {
                    slots.push(Pending::at(4));
                }
            }
            Tok::Break {
                breakindex,
                time_ms,
            } => {
                if *breakindex == 0 {
                    suppress = true;
                    // Remove a boundary just placed by punctuation.
                    // (The last slot that is not punctuation, found from the end: the
                    // search never walks back past a word.)
                    if let Some(i) = slots.iter().rposition(|s| !matches!(s, Slot::Punct(_))) {
                        if matches!(slots[i], Slot::Boundary(_)) {
                            slots.remove(i);
                        }
                    }
                } else {
                    slots.push(Slot::Boundary(Pending {
                        bi: *breakindex,
                        time_ms: *time_ms,
                    }));
                }
            }
        }
    }
    slots
}

/// Boundaries with no word between them become one: the strongest index, the explicit
/// times added.
fn merge_neighbouring_boundaries(slots: Vec<Slot>) -> Vec<Slot> {
    let mut merged: Vec<Slot> = Vec::with_capacity(slots.len());
    for s in slots {
        if let Slot::Boundary(b) = &s {
            let prev_boundary = merged
                .iter_mut()
                .rev()
                .take_while(|x| !matches!(x, Slot::Word(_)))
                .find_map(|x| match x {
                    Slot::Boundary(pb) => Some(pb),
                    _ => None,
                });
            if let Some(pb) = prev_boundary {
                pb.bi = pb.bi.max(b.bi);
                pb.time_ms = match (pb.time_ms, b.time_ms) {
                    (Some(a), Some(c)) => Some(a + c),
                    (a, c) => a.or(c),
                };
                continue;
            }
        }
        merged.push(s);
    }
    merged
}

/// Whether a word (its tag and spelling) may open a clause.
fn is_clause_word(t: &str, lower: &str) -> bool {
    t == "CC"
        || matches!(t, "WDT" | "WP" | "WRB")
        || matches!(
            lower,
            "because" | "although" | "though" | "unless" | "whereas" | "while" | "but"
        )
}

/// Words from `from` up to the next boundary of index 3 or more, counted up to 2: all the
/// rules ask is whether 1, 2 or 3 words are left (with the word at hand), so each word looks
/// only a little ahead and a long sentence costs linear time.
fn words_left_from(slots: &[Slot], from: usize) -> usize {
    slots[from..]
        .iter()
        .take_while(|s| !matches!(s, Slot::Boundary(b) if b.bi >= 3))
        .filter(|s| matches!(s, Slot::Word(_)))
        .take(2)
        .count()
}

/// Stage 4: intermediate phrases (bi 3) before clause words after six words or function
/// words after fourteen, and chunks (bi 2) before prepositions after four, inside long
/// stretches; never inside an expanded token.
fn insert_phrase_breaks(
    mut slots: Vec<Slot>,
    words: &[Word],
    tagged: &Tagged,
    en: &English,
) -> Vec<Slot> {
    let mut since_ip = 0usize; // words since the last boundary of index >= 3
    let mut since_any = 0usize;
    let mut out: Vec<Slot> = Vec::with_capacity(slots.len() + 8);
    for idx in 0..slots.len() {
        let s = std::mem::replace(&mut slots[idx], Slot::Punct(String::new()));
        match &s {
            Slot::Word(i) => {
                let lower = &tagged.lowers[*i];
                let t = tagged.tags[*i];
                let left = words_left_from(&slots, idx + 1) + 1;
                let clause_word = is_clause_word(t, lower);
                let in_mtu_middle =
                    *i > 0 && words[*i].mtu.is_some() && words[*i].mtu == words[*i - 1].mtu;
                if !in_mtu_middle
                    && since_ip > 0
                    && left >= 3
                    && ((clause_word && since_ip >= IP_AFTER_WORDS)
                        || (since_ip >= IP_FORCED_WORDS && is_function(en, lower)))
                {
                    out.push(Pending::at(3));
                    since_ip = 0;
                    since_any = 0;
                } else if !in_mtu_middle
                    && since_any >= CHUNK_AFTER_WORDS
                    && left >= 2
                    && matches!(t, "IN" | "TO" | "CC" | "WDT" | "WP" | "WRB")
                {
                    out.push(Pending::at(2));
                    since_any = 0;
                }
                if !in_mtu_middle && since_ip >= IP_FORCED_WORDS + 4 && left >= 2 {
                    out.push(Pending::at(3));
                    since_ip = 0;
                    since_any = 0;
                }
                since_ip += 1;
                since_any += 1;
            }
            Slot::Boundary(b) => {
                since_any = 0;
                if b.bi >= 3 {
                    since_ip = 0;
                }
            }
            Slot::Punct(_) => {}
        }
        out.push(s);
    }
    out
}

/// Stage 5: which words carry an accent: markup's emphasis, else content words; an
/// expanded token (a number, a date) keeps only the accent of its last word.
fn accent_positions(words: &[Word], tagged: &Tagged, en: &English) -> Vec<bool> {
    let mut accented: Vec<bool> = words
        .iter()
        .zip(&tagged.lowers)
        .zip(&tagged.tags)
        .map(|((w, l), t)| match w.emphasis {
            Some(e) => e,
            None => is_content(t) && !is_function(en, l) && !w.syllables.is_empty(),
        })
        .collect();
    for i in 0..words.len() {
        if words[i].emphasis.is_none() {
            if let Some(m) = &words[i].mtu {
                if words
                    .get(i + 1)
                    .and_then(|n| n.mtu.as_ref())
                    .is_some_and(|nm| nm.id == m.id)
                {
                    accented[i] = false;
                }
            }
        }
    }
    accented
}

/// Stage 6: the slots grouped into phrases at boundaries of index 3 or more (weaker ones
/// stay inside as breaks); the last phrase ends the sentence with `final_bi`.
fn group_phrases(slots: Vec<Slot>, words: Vec<Word>, final_bi: u8) -> Vec<PhraseWords> {
    let mut phrase = Phrase::default();
    let mut phrase_words: Vec<usize> = Vec::new();
    let mut all_phrases: Vec<PhraseWords> = Vec::new();
    let mut word_store: Vec<Option<Word>> = words.into_iter().map(Some).collect();
    for s in slots {
        match s {
            Slot::Word(i) => {
                if let Some(w) = word_store[i].take() {
                    phrase.items.push(Item::Word(w));
                    phrase_words.push(i);
                }
            }
            Slot::Punct(t) if !t.is_empty() => phrase.items.push(Item::Punct(Punct { text: t })),
            Slot::Punct(_) => {}
            Slot::Boundary(b) => {
                let boundary = Boundary {
                    breakindex: b.bi.min(6),
                    tone: None,
                    duration_ms: b.time_ms,
                };
                if b.bi >= 3 {
                    if phrase.items.is_empty() {
                        // A break before any word: keep it as a pause at the start.
                        phrase.items.push(Item::Break(boundary));
                        continue;
                    }
                    phrase.boundary = Some(boundary);
                    all_phrases.push((
                        std::mem::take(&mut phrase),
                        std::mem::take(&mut phrase_words),
                    ));
                } else {
                    phrase.items.push(Item::Break(boundary));
                }
            }
        }
    }
    if !phrase.items.is_empty() || all_phrases.is_empty() {
        all_phrases.push((phrase, phrase_words));
    }
    if let Some((last, _)) = all_phrases.last_mut() {
        let explicit = last.boundary.as_ref().and_then(|b| b.duration_ms);
        last.boundary = Some(Boundary {
            breakindex: final_bi.max(last.boundary.as_ref().map_or(0, |b| b.breakindex)),
            tone: None,
            duration_ms: explicit,
        });
    }
    all_phrases
}

/// Every phrase with words has an accent: else its best candidate, the last word that is
/// not a function word (or its last word), unless markup took the emphasis away.
fn ensure_phrase_accents(
    phrases: &[PhraseWords],
    accented: &mut [bool],
    tagged: &Tagged,
    en: &English,
) {
    for (ph, idxs) in phrases {
        if idxs.iter().any(|&i| accented[i]) || idxs.is_empty() {
            continue;
        }
        let allowed = |i: usize| tags_allow(&tagged.lowers[i], tagged.tags[i], en);
        let best = idxs
            .iter()
            .rev()
            .copied()
            .find(|&i| allowed(i))
            .or_else(|| idxs.last().copied());
        if let Some(b) = best {
            if !matches!(word_emphasis(ph, idxs, b), Some(false)) {
                accented[b] = true;
            }
        }
    }
}

/// The boundary tone of a phrase: the sentence-final one by sentence type, the others by
/// the emotion's preferred boundary type.
fn boundary_tone(
    is_last: bool,
    kind: SentenceKind,
    breakindex: u8,
    preferred: Option<BoundaryType>,
) -> &'static str {
    if is_last {
        match kind {
            SentenceKind::Question => "H-H%",
            SentenceKind::Continuation => "L-H%",
            _ => "L-L%",
        }
    } else if breakindex >= 4 {
        match preferred {
            Some(BoundaryType::High) => "H-H%",
            Some(BoundaryType::Low) => "L-L%",
            None => "L-H%",
        }
    } else {
        match preferred {
            Some(BoundaryType::Low) => "L-",
            _ => "H-",
        }
    }
}

/// The pitch accent of an accented word from the emotion's preferred shape; alternation
/// runs from the end of the sentence, through `last_alternating`.
fn accent_label(
    shape: Option<AccentShape>,
    last_alternating: &mut Option<&'static str>,
) -> &'static str {
    match shape {
        Some(AccentShape::Rising) => "L+H*",
        Some(AccentShape::Falling) => "H+L*",
        Some(AccentShape::Alternating) => {
            let l = if *last_alternating == Some("H*") {
                "L*"
            } else {
                "H*"
            };
            *last_alternating = Some(l);
            l
        }
        None => "H*",
    }
}

/// Stage 7: accent types (from the end, for alternation) and boundary tones. The nucleus of
/// a yes/no question is low, so that the final rise is heard.
fn label_tones(phrases: &mut [PhraseWords], accented: &[bool], kind: SentenceKind) {
    let mut last_alternating: Option<&'static str> = None;
    let n_phr = phrases.len();
    for (pi, (ph, idxs)) in phrases.iter_mut().enumerate().rev() {
        let is_last = pi + 1 == n_phr;
        let last_settings = ph
            .words()
            .last()
            .map(|w| Settings::of(&w.prosody))
            .unwrap_or_default();
        if let Some(b) = ph.boundary.as_mut() {
            let tone = boundary_tone(is_last, kind, b.breakindex, last_settings.boundary_type);
            b.tone = Some(tone.to_string());
        }
        let mut k = idxs.len();
        let mut nucleus_done = false;
        for item in ph.items.iter_mut().rev() {
            let Item::Word(w) = item else { continue };
            k -= 1;
            if !accented[idxs[k]] {
                continue;
            }
            let question_nucleus = is_last && kind == SentenceKind::Question && !nucleus_done;
            nucleus_done = true;
            let label = if question_nucleus {
                "L*"
            } else {
                accent_label(Settings::of(&w.prosody).accent_shape, &mut last_alternating)
            };
            if let Some(si) = w.stressed_syllable() {
                w.syllables[si].accent = Some(label.to_string());
                w.accent = Some(label.to_string());
            }
        }
    }
}

fn tags_allow(lower: &str, t: &str, en: &English) -> bool {
    is_content(t) && !is_function(en, lower)
}

/// The emphasis of the sentence's word `index`, which is in phrase `p` (its words' indices
/// `idxs`): looked up in that phrase alone, so the check costs one phrase, not the sentence.
fn word_emphasis(p: &Phrase, idxs: &[usize], index: usize) -> Option<bool> {
    let k = idxs.iter().position(|&i| i == index)?;
    p.words().nth(k).and_then(|w| w.emphasis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emotion::{EmotionModel, EmotionPoint};
    use crate::speech::input::{parse, InputFormat};
    use crate::speech::normalize::normalize;

    fn sentences(text: &str, e: EmotionPoint) -> Vec<Sentence> {
        let model = EmotionModel::builtin().expect("model");
        let m = parse(text, InputFormat::Text, &model.lexicon, &e).expect("parses");
        let p = Pronouncer::builtin().expect("data");
        let mut w = Vec::new();
        normalize(&m, p.english, &mut w)
            .iter()
            .map(|s| build_sentence(s, &p))
            .collect()
    }

    fn accents(s: &Sentence) -> Vec<(String, String)> {
        s.words()
            .filter_map(|w| w.accent.clone().map(|a| (w.text.clone(), a)))
            .collect()
    }

    #[test]
    fn content_words_are_accented_and_function_words_not() {
        let s = &sentences("The cat sat on the mat.", EmotionPoint::NEUTRAL)[0];
        let acc: Vec<String> = accents(s).into_iter().map(|(w, _)| w).collect();
        assert_eq!(acc, ["cat", "sat", "mat"]);
        // Neutral evaluation prefers rising accents.
        assert!(accents(s).iter().all(|(_, a)| a == "L+H*"));
    }

    #[test]
    fn boundaries_and_tones() {
        let s = &sentences("Well, is it raining?", EmotionPoint::NEUTRAL)[0];
        assert_eq!(s.phrases.len(), 2);
        let b0 = s.phrases[0].boundary.as_ref().expect("comma");
        assert_eq!(b0.breakindex, 4);
        // Power 0 prefers high boundaries.
        assert_eq!(b0.tone.as_deref(), Some("H-H%"));
        let b1 = s.phrases[1].boundary.as_ref().expect("end");
        assert_eq!((b1.breakindex, b1.tone.as_deref()), (6, Some("H-H%")));
        let s = &sentences("It is raining.", EmotionPoint::NEUTRAL)[0];
        assert_eq!(
            s.phrases[0]
                .boundary
                .as_ref()
                .and_then(|b| b.tone.as_deref()),
            Some("L-L%")
        );
        let s = &sentences("Where is it?", EmotionPoint::NEUTRAL)[0];
        assert_eq!(
            s.phrases[0]
                .boundary
                .as_ref()
                .and_then(|b| b.tone.as_deref()),
            Some("L-L%")
        );
        // Power +20: low internal boundaries.
        let s = &sentences("Well, it is.", EmotionPoint::new(0.0, 0.0, 20.0))[0];
        assert_eq!(
            s.phrases[0]
                .boundary
                .as_ref()
                .and_then(|b| b.tone.as_deref()),
            Some("L-L%")
        );
    }

    #[test]
    fn accent_shapes_follow_evaluation() {
        let s = &sentences("Big dogs bark loudly.", EmotionPoint::new(0.0, -30.0, 0.0))[0];
        assert!(
            accents(s).iter().all(|(_, a)| a == "H+L*"),
            "{:?}",
            accents(s)
        );
        let s = &sentences("Big dogs bark loudly.", EmotionPoint::new(0.0, 50.0, 0.0))[0];
        let a: Vec<String> = accents(s).into_iter().map(|(_, a)| a).collect();
        assert_eq!(a, ["L*", "H*", "L*", "H*"]);
    }

    #[test]
    fn long_stretches_get_intermediate_phrases() {
        let s = &sentences(
            "The old man walked slowly down the long road and the young woman ran quickly up the steep hill behind him.",
            EmotionPoint::NEUTRAL,
        )[0];
        assert!(s.phrases.len() >= 2, "{}", s.phrases.len());
        assert_eq!(
            s.phrases[0].boundary.as_ref().map(|b| b.breakindex),
            Some(3)
        );
        let minor = s
            .phrases
            .iter()
            .flat_map(|p| &p.items)
            .filter(|i| matches!(i, Item::Break(b) if b.breakindex == 2))
            .count();
        assert!(minor >= 1);
        // Every phrase has an accent.
        for p in &s.phrases {
            assert!(p.words().any(|w| w.accent.is_some()));
        }
    }
}
