//! Pronunciation of one word: the extra words of `english.toml`, heteronyms by part of
//! speech, the CMU dictionary, then morphology (a known stem plus a regular ending, or two
//! known words run together), then spelling for letter strings that cannot be words, and
//! finally the letter-to-sound rules with stress by spelling.
//!
//! Main types: [`Pronouncer`], [`Pronunciation`], [`G2pMethod`].
//!
//! ```
//! use talking_head::speech::pronounce::{G2pMethod, Pronouncer};
//! let p = Pronouncer::builtin().unwrap();
//! let hello = p.pronounce("hello", "UH");
//! assert_eq!(hello.method, G2pMethod::Lexicon);
//! assert_eq!(hello.arpabet(), "hh ah0 - l ow1");
//! let blorfing = p.pronounce("blorfing", "VBG");
//! assert_eq!(blorfing.method, G2pMethod::Rules);
//! ```

use super::english::{English, Heteronym};
use super::error::SpeechError;
use super::lexicon::{LexPhone, Lexicon};
use super::lts::LetterToSound;
use super::phone::Phone;
use super::syllable::{assign_stress, syllabify, Syllable};

/// Where a pronunciation came from (written as MaryXML's `g2p_method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum G2pMethod {
    /// The CMU dictionary or the extra words.
    Lexicon,
    /// A known stem and a regular ending, or two known words.
    Compound,
    /// Letter-to-sound rules.
    Rules,
    /// Spelled letter by letter.
    Spelled,
    /// Given in the markup (SSML `phoneme`, or a MaryXML document).
    Markup,
}

impl G2pMethod {
    /// The name written in MaryXML.
    pub fn name(self) -> &'static str {
        match self {
            G2pMethod::Lexicon => "lexicon",
            G2pMethod::Compound => "compound",
            G2pMethod::Rules => "rules",
            G2pMethod::Spelled => "spelled",
            G2pMethod::Markup => "markup",
        }
    }

    /// Reads a name written by [`G2pMethod::name`] (MARY's other values count as lexicon).
    pub fn from_name(s: &str) -> G2pMethod {
        match s {
            "rules" => G2pMethod::Rules,
            "compound" => G2pMethod::Compound,
            "spelled" => G2pMethod::Spelled,
            "markup" => G2pMethod::Markup,
            _ => G2pMethod::Lexicon,
        }
    }
}

/// A word's pronunciation: syllables with stress.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pronunciation {
    /// The syllables.
    pub syllables: Vec<Syllable>,
    /// Where it came from.
    pub method: G2pMethod,
}

impl Pronunciation {
    /// ARPAbet with stress digits, syllables separated by ` - ` (for tests and messages).
    pub fn arpabet(&self) -> String {
        self.syllables
            .iter()
            .map(|s| {
                s.phones
                    .iter()
                    .map(|p| {
                        if p.is_vowel() {
                            format!("{p}{}", s.stress)
                        } else {
                            p.to_string()
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect::<Vec<_>>()
            .join(" - ")
    }

    /// All phones in order.
    pub fn phones(&self) -> Vec<Phone> {
        self.syllables
            .iter()
            .flat_map(|s| s.phones.iter().copied())
            .collect()
    }
}

/// Parses ARPAbet with stress digits (`HH AH0 L OW1`).
pub fn parse_arpabet(s: &str) -> Result<Vec<LexPhone>, SpeechError> {
    s.split_whitespace()
        .map(|t| {
            let phone: Phone = t
                .parse()
                .map_err(|e: super::phone::UnknownPhone| SpeechError::BadValue(e.to_string()))?;
            let stress = match t.as_bytes().last() {
                Some(b'1') => 1,
                Some(b'2') => 2,
                _ => 0,
            };
            Ok(LexPhone {
                phone,
                stress: if phone.is_vowel() { stress } else { 0 },
            })
        })
        .collect()
}

/// Turns words into pronunciations.
#[derive(Debug, Clone, Copy)]
pub struct Pronouncer {
    /// The dictionary.
    pub lexicon: &'static Lexicon,
    /// The letter-to-sound rules.
    pub lts: &'static LetterToSound,
    /// The English data (extra words, heteronyms, letter names).
    pub english: &'static English,
}

fn lex_phones(p: &[LexPhone]) -> Pronunciation {
    Pronunciation {
        syllables: syllabify(p),
        method: G2pMethod::Lexicon,
    }
}

fn ends_voiceless(p: &[LexPhone]) -> bool {
    p.last().is_some_and(|l| {
        matches!(
            l.phone,
            Phone::P
                | Phone::T
                | Phone::K
                | Phone::F
                | Phone::Th
                | Phone::S
                | Phone::Sh
                | Phone::Ch
                | Phone::Hh
        )
    })
}

fn lp(phone: Phone, stress: u8) -> LexPhone {
    LexPhone { phone, stress }
}

impl Pronouncer {
    /// The pronouncer over the built-in data.
    pub fn builtin() -> Result<Pronouncer, SpeechError> {
        Ok(Pronouncer {
            lexicon: Lexicon::builtin()?,
            lts: LetterToSound::builtin()?,
            english: English::builtin()?,
        })
    }

    fn heteronym(&self, h: &Heteronym, pos: &str) -> Option<Vec<LexPhone>> {
        let pick = if matches!(pos, "VBD" | "VBN") {
            h.past.as_ref().or(h.verb.as_ref())
        } else if pos.starts_with("VB") {
            h.verb.as_ref()
        } else if pos.starts_with("JJ") {
            h.adjective.as_ref().or(h.noun.as_ref())
        } else {
            h.noun.as_ref().or(h.adjective.as_ref())
        }?;
        parse_arpabet(pick).ok()
    }

    /// The dictionary pronunciation of a lower-case word, if there is one.
    pub fn known(&self, word: &str, pos: &str) -> Option<Vec<LexPhone>> {
        if let Some(s) = self.english.words.get(word) {
            if let Ok(p) = parse_arpabet(s) {
                return Some(p);
            }
        }
        if let Some(h) = self.english.heteronyms.get(word) {
            if let Some(p) = self.heteronym(h, pos) {
                return Some(p);
            }
        }
        self.lexicon.lookup(word).into_iter().next()
    }

    /// The letters of a word spelled out, one stressed syllable group per letter.
    pub fn spell(&self, word: &str) -> Pronunciation {
        let mut syllables = Vec::new();
        for c in word.chars().filter(char::is_ascii_alphanumeric) {
            let c = c.to_ascii_lowercase();
            if let Some(name) = self.english.letters.get(&c) {
                if let Ok(p) = parse_arpabet(name) {
                    syllables.extend(syllabify(&p));
                }
            } else if let Some(d) = c.to_digit(10) {
                let w = &self.english.numbers.ones[d as usize];
                if let Some(p) = self.known(w, "CD") {
                    syllables.extend(syllabify(&p));
                }
            }
        }
        Pronunciation {
            syllables,
            method: G2pMethod::Spelled,
        }
    }

    /// A known stem with a regular ending (`-s`, `-ed`, `-ing`, `-er`, `-ly`, …) or two
    /// known words run together.
    fn morphology(&self, w: &str, pos: &str) -> Option<Vec<LexPhone>> {
        self.with_suffix(w, pos)
            .or_else(|| self.with_plural_s(w))
            .or_else(|| self.with_past_ed(w))
            .or_else(|| self.compound(w))
    }

    /// A known stem (of at least three letters) with one of the data's regular endings
    /// (`suffixes` in `assets/lexicon/english.toml`), added unstressed.
    fn with_suffix(&self, w: &str, pos: &str) -> Option<Vec<LexPhone>> {
        for suffix in &self.english.suffixes {
            let Some(stem) = w.strip_suffix(suffix.ending.as_str()) else {
                continue;
            };
            if stem.len() < 3 {
                continue;
            }
            for c in stem_candidates(stem) {
                if let Some(mut p) = self.known(&c, pos) {
                    p.extend_from_slice(&suffix.phones);
                    return Some(p);
                }
            }
        }
        None
    }

    /// Plurals and the third person (`-s`, `-es`) and the possessive `'s` of a known noun:
    /// /ɪz/ after a sibilant, /s/ after a voiceless sound, else /z/.
    fn with_plural_s(&self, w: &str) -> Option<Vec<LexPhone>> {
        use Phone::*;
        let stem = if let Some(s) = w.strip_suffix("'s") {
            s
        } else if let Some(s) = w.strip_suffix("es").filter(|s| {
            s.ends_with('s')
                || s.ends_with('x')
                || s.ends_with('z')
                || s.ends_with("ch")
                || s.ends_with("sh")
        }) {
            s
        } else {
            w.strip_suffix('s')
                .filter(|s| !s.ends_with('s'))
                .unwrap_or_default()
        };
        if stem.len() < 2 {
            return None;
        }
        let mut cands = vec![stem.to_string()];
        if let Some(s) = stem.strip_suffix("ie") {
            cands.push(format!("{s}y"));
        }
        for c in cands {
            if let Some(mut p) = self.known(&c, "NN") {
                let sibilant = p
                    .last()
                    .is_some_and(|l| matches!(l.phone, S | Z | Sh | Zh | Ch | Jh));
                if sibilant {
                    p.push(lp(Ih, 0));
                    p.push(lp(Z, 0));
                } else if ends_voiceless(&p) {
                    p.push(lp(S, 0));
                } else {
                    p.push(lp(Z, 0));
                }
                return Some(p);
            }
        }
        None
    }

    /// The past tense `-ed` of a known verb: /ɪd/ after t or d, /t/ after a voiceless
    /// sound, else /d/.
    fn with_past_ed(&self, w: &str) -> Option<Vec<LexPhone>> {
        use Phone::*;
        let stem = w.strip_suffix("ed").filter(|s| s.len() >= 3)?;
        for c in stem_candidates(stem) {
            if let Some(mut p) = self.known(&c, "VB") {
                if p.last().is_some_and(|l| matches!(l.phone, T | D)) {
                    p.push(lp(Ih, 0));
                    p.push(lp(D, 0));
                } else if ends_voiceless(&p) {
                    p.push(lp(T, 0));
                } else {
                    p.push(lp(D, 0));
                }
                return Some(p);
            }
        }
        None
    }

    /// Two known words run together: "snowboard", "keyhole". The second part's primary
    /// stress becomes secondary. Parts must be at least three letters.
    fn compound(&self, w: &str) -> Option<Vec<LexPhone>> {
        if w.len() < 7 || w.len() > 24 {
            return None;
        }
        for split in (3..=w.len() - 3).rev() {
            let (a, b) = w.split_at(split);
            if let (Some(pa), Some(pb)) = (self.known(a, "NN"), self.known(b, "NN")) {
                let mut p = pa;
                p.extend(pb.into_iter().map(|x| LexPhone {
                    stress: if x.stress == 1 { 2 } else { x.stress },
                    ..x
                }));
                return Some(p);
            }
        }
        None
    }

    /// Whether a string of letters cannot be read as a word (no vowel letter, or only one
    /// letter other than a and i).
    pub fn unpronounceable(word: &str) -> bool {
        let w = word.to_ascii_lowercase();
        let letters = w.chars().filter(char::is_ascii_alphabetic).count();
        if letters == 1 {
            return !matches!(w.as_str(), "a" | "i");
        }
        !w.chars()
            .any(|c| matches!(c, 'a' | 'e' | 'i' | 'o' | 'u' | 'y'))
    }

    /// The pronunciation of a lower-case word with its part-of-speech tag.
    pub fn pronounce(&self, word: &str, pos: &str) -> Pronunciation {
        let w = word.to_ascii_lowercase();
        if let Some(p) = self.known(&w, pos) {
            return lex_phones(&p);
        }
        let letters: String = w
            .chars()
            .filter(|c| c.is_ascii_alphabetic() || *c == '\'')
            .collect();
        if letters.is_empty() {
            return self.spell(&w);
        }
        if let Some(p) = self.morphology(&letters, pos) {
            return Pronunciation {
                syllables: syllabify(&p),
                method: G2pMethod::Compound,
            };
        }
        if Self::unpronounceable(&letters) {
            return self.spell(&letters);
        }
        let phones: Vec<LexPhone> = self
            .lts
            .phones(&letters)
            .into_iter()
            .map(|phone| LexPhone { phone, stress: 0 })
            .collect();
        if phones.is_empty() {
            return self.spell(&letters);
        }
        let mut syllables = syllabify(&phones);
        assign_stress(&mut syllables, &letters);
        Pronunciation {
            syllables,
            method: G2pMethod::Rules,
        }
    }
}

/// The stems a word with its ending stripped may come from: itself, with a silent e
/// (`hoping` → hope), with a doubled consonant undone (`running` → run), with y for i
/// (`happiness` → happy).
fn stem_candidates(stem: &str) -> Vec<String> {
    let mut cands = vec![stem.to_string(), format!("{stem}e")];
    let b = stem.as_bytes();
    if b.len() >= 2 && b[b.len() - 1] == b[b.len() - 2] {
        cands.push(stem[..stem.len() - 1].to_string());
    }
    if let Some(s) = stem.strip_suffix('i') {
        cands.push(format!("{s}y"));
    }
    cands
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> Pronouncer {
        Pronouncer::builtin().expect("data")
    }

    #[test]
    fn dictionary_words() {
        let p = p();
        assert_eq!(p.pronounce("speech", "NN").arpabet(), "s p iy1 ch");
        assert_eq!(p.pronounce("Welcome", "UH").arpabet(), "w eh1 l - k ah0 m");
        assert_eq!(
            p.pronounce("emotion", "NN").arpabet(),
            "ih0 - m ow1 - sh ah0 n"
        );
    }

    #[test]
    fn heteronyms_follow_the_part_of_speech() {
        let p = p();
        assert_eq!(p.pronounce("record", "NN").arpabet(), "r eh1 - k er0 d");
        assert_eq!(p.pronounce("record", "VB").arpabet(), "r ih0 - k ao1 r d");
        assert_eq!(p.pronounce("read", "VBD").arpabet(), "r eh1 d");
        assert_eq!(p.pronounce("read", "VBP").arpabet(), "r iy1 d");
    }

    #[test]
    fn unknown_words() {
        let p = p();
        // Morphology: a known stem with an ending.
        let w = p.pronounce("unemotionally", "RB");
        assert_ne!(w.method, G2pMethod::Rules, "{}", w.arpabet());
        let w = p.pronounce("snarfed", "VBD");
        assert_eq!(w.method, G2pMethod::Rules);
        // Letter-to-sound with stress on the first syllable.
        let w = p.pronounce("blick", "NN");
        assert_eq!(w.arpabet(), "b l ih1 k");
        let w = p.pronounce("frimble", "NN");
        assert_eq!(w.method, G2pMethod::Rules);
        assert_eq!(w.syllables[0].stress, 1);
        // No vowel letters: spelled.
        let w = p.pronounce("xkcd", "NN");
        assert_eq!(w.method, G2pMethod::Spelled);
        assert_eq!(w.syllables.len(), 4, "{}", w.arpabet());
    }

    #[test]
    fn compounds_and_plurals() {
        let p = p();
        let w = p.pronounce("zorbfish", "NN");
        assert!(
            w.phones().ends_with(&[Phone::F, Phone::Ih, Phone::Sh]),
            "{}",
            w.arpabet()
        );
        let w = p.pronounce("doghouses", "NNS");
        assert!(
            w.phones().ends_with(&[Phone::Ih, Phone::Z]),
            "{}",
            w.arpabet()
        );
    }

    #[test]
    fn letter_to_sound_against_the_dictionary() {
        // Word accuracy of the rules alone on a sample of dictionary words: a regression
        // guard for the rule file (the dictionary covers these words in use).
        let p = p();
        let entries = p.lexicon.entries();
        let (mut total, mut exact, mut edits, mut phones) = (0usize, 0usize, 0usize, 0usize);
        for (word, pron) in entries.iter().step_by(211) {
            if !word.chars().all(|c| c.is_ascii_lowercase()) {
                continue;
            }
            let want: Vec<Phone> = pron.iter().map(|x| x.phone).collect();
            let got = p.lts.phones(word);
            let d = crate::text::edit_distance(
                &want
                    .iter()
                    .map(|p| char::from(b'a' + *p as u8))
                    .collect::<String>(),
                &got.iter()
                    .map(|p| char::from(b'a' + *p as u8))
                    .collect::<String>(),
            );
            total += 1;
            exact += usize::from(d == 0);
            edits += d;
            phones += want.len();
        }
        let per = edits as f64 / phones as f64;
        let acc = exact as f64 / total as f64;
        eprintln!(
            "letter-to-sound on {total} dictionary words: {:.1}% exact, {:.1}% phone errors",
            100.0 * acc,
            100.0 * per
        );
        assert!(per < 0.40, "phone error rate {per}");
        assert!(acc > 0.15, "word accuracy {acc}");
    }
}
