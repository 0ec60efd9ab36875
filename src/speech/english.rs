//! English text data: number words, dates, currencies, units, abbreviations, symbols, letter
//! names, function words, heteronyms and extra dictionary words, read from
//! `assets/lexicon/english.toml` (compiled in).
//!
//! Main type: [`English`].
//!
//! ```
//! use talking_head::speech::english::English;
//! let en = English::builtin().unwrap();
//! assert_eq!(en.numbers.ones[7], "seven");
//! assert_eq!(en.function_pos("the"), Some("DT"));
//! assert_eq!(en.symbols.get("&").map(String::as_str), Some("and"));
//! ```

use super::error::SpeechError;
use super::lexicon::LexPhone;
use super::pronounce::parse_arpabet;
use serde::Deserialize;
use std::collections::HashMap;
use std::sync::OnceLock;

/// The built-in data file.
pub const BUILTIN_ENGLISH: &str = include_str!("../../assets/lexicon/english.toml");

/// How numbers are named.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Numbers {
    /// zero … nineteen.
    pub ones: Vec<String>,
    /// The tens (index 2 = twenty).
    pub tens: Vec<String>,
    /// "hundred".
    pub hundred: String,
    /// thousand, million, … (powers of 1000 from 10^3).
    pub scales: Vec<String>,
    /// Ordinals that do not just add "th".
    pub ordinals: HashMap<String, String>,
    /// Plurals of decades that do not just add "s".
    pub decades: HashMap<String, String>,
    /// "point".
    pub point: String,
    /// "minus".
    pub minus: String,
    /// "oh" (for 3:05).
    pub oh: String,
    /// "o'clock".
    pub oclock: String,
    /// Names of halves.
    pub halves: Fraction,
    /// Names of quarters.
    pub quarters: Fraction,
}

/// Singular and plural of a fraction's name.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fraction {
    /// One half.
    pub singular: String,
    /// Three halves.
    pub plural: String,
}

/// Month and weekday names.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dates {
    /// january … december.
    pub months: Vec<String>,
    /// jan → 1, …
    pub month_abbreviations: HashMap<String, u32>,
    /// mon → monday, …
    pub weekday_abbreviations: HashMap<String, String>,
    /// Words after which a four-digit number is a year.
    pub year_cues: Vec<String>,
    /// Era abbreviations after years.
    pub eras: HashMap<String, String>,
}

/// A currency's names.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Currency {
    /// dollar.
    pub unit: String,
    /// dollars.
    pub units: String,
    /// cent.
    pub cent: String,
    /// cents.
    pub cents: String,
}

/// An abbreviation's reading.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum Abbreviation {
    /// Always read the same way.
    Plain(String),
    /// Read according to what follows.
    Context {
        /// Before a capitalised word.
        #[serde(default)]
        before_name: Option<String>,
        /// Before a number.
        #[serde(default)]
        before_number: Option<String>,
        /// Elsewhere.
        otherwise: String,
    },
}

/// Pronunciations of a heteronym by part of speech (ARPAbet with stress digits).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Heteronym {
    /// As a noun.
    pub noun: Option<String>,
    /// As a verb (present tense).
    pub verb: Option<String>,
    /// As an adjective.
    pub adjective: Option<String>,
    /// As a verb in the past tense or participle.
    pub past: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AbbreviationRoles {
    titles: Vec<String>,
    never_final: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnglishFile {
    numbers: Numbers,
    dates: Dates,
    currency: HashMap<String, Currency>,
    units: HashMap<String, [String; 2]>,
    abbreviations: HashMap<String, Abbreviation>,
    abbreviation_roles: AbbreviationRoles,
    short_forms: HashMap<String, String>,
    symbols: HashMap<String, String>,
    letters: HashMap<String, String>,
    fold: HashMap<String, String>,
    function_words: HashMap<String, Vec<String>>,
    auxiliaries: HashMap<String, Vec<String>>,
    heteronyms: HashMap<String, Heteronym>,
    words: HashMap<String, String>,
    suffixes: Vec<SuffixSpec>,
}

/// A regular ending as the data file writes it.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuffixSpec {
    ending: String,
    phones: String,
}

/// A regular ending that morphology strips to find a known stem, and what it adds to the
/// stem's pronunciation.
#[derive(Debug, Clone)]
pub struct Suffix {
    /// The ending's letters (`ing`).
    pub ending: String,
    /// The phones it adds, unstressed.
    pub phones: Vec<LexPhone>,
}

/// The English text data.
#[derive(Debug, Clone)]
pub struct English {
    /// Number words.
    pub numbers: Numbers,
    /// Month and weekday names.
    pub dates: Dates,
    /// Currencies by symbol.
    pub currency: HashMap<String, Currency>,
    /// Units by abbreviation (lower case): singular and plural.
    pub units: HashMap<String, [String; 2]>,
    /// Abbreviations with their final dot, lower case.
    pub abbreviations: HashMap<String, Abbreviation>,
    /// Abbreviations that stand before a name and never end a sentence (`dr.`).
    pub titles: Vec<String>,
    /// Other abbreviations that do not end a sentence even before a capital (`vs.`).
    pub never_final: Vec<String>,
    /// Abbreviations without a dot.
    pub short_forms: HashMap<String, String>,
    /// Symbols read as words.
    pub symbols: HashMap<String, String>,
    /// Letter names (ARPAbet).
    pub letters: HashMap<char, String>,
    /// Letters with diacritics folded to plain letters.
    pub fold: HashMap<char, String>,
    /// Heteronyms.
    pub heteronyms: HashMap<String, Heteronym>,
    /// Extra dictionary words (ARPAbet).
    pub words: HashMap<String, String>,
    /// Regular endings, in the order morphology tries them.
    pub suffixes: Vec<Suffix>,
    function: HashMap<String, &'static str>,
    auxiliary: HashMap<String, &'static str>,
}

fn intern(tag: &str) -> &'static str {
    const TAGS: &[&str] = &[
        "DT", "IN", "CC", "PRP", "PRP$", "MD", "TO", "WDT", "WP", "WRB", "EX", "RP", "UH", "VB",
        "VBZ", "VBP", "VBD", "VBN", "VBG",
    ];
    TAGS.iter().copied().find(|t| *t == tag).unwrap_or("NN")
}

impl English {
    /// The built-in data, parsed once.
    pub fn builtin() -> Result<&'static English, SpeechError> {
        static EN: OnceLock<Result<English, SpeechError>> = OnceLock::new();
        EN.get_or_init(|| English::parse(BUILTIN_ENGLISH))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Parses a data file in the format of `assets/lexicon/english.toml`.
    pub fn parse(text: &str) -> Result<English, SpeechError> {
        let file = "english.toml";
        let f: EnglishFile =
            toml::from_str(text).map_err(|e| SpeechError::data(file, e.to_string()))?;
        if f.numbers.ones.len() != 20 || f.numbers.tens.len() != 10 {
            return Err(SpeechError::data(
                file,
                "numbers.ones needs 20 words and numbers.tens 10",
            ));
        }
        if f.dates.months.len() != 12 {
            return Err(SpeechError::data(file, "dates.months needs 12 names"));
        }
        let single = |m: HashMap<String, String>, what: &str| {
            m.into_iter()
                .map(|(k, v)| {
                    let mut cs = k.chars();
                    match (cs.next(), cs.next()) {
                        (Some(c), None) => Ok((c, v)),
                        _ => Err(SpeechError::data(
                            file,
                            format!("{what} key `{k}` must be one character"),
                        )),
                    }
                })
                .collect::<Result<HashMap<char, String>, _>>()
        };
        // A word listed under several tags takes the first in this order (TO for "to", DT
        // for "that"); the file's tables themselves have no order.
        const PRIORITY: &[&str] = &[
            "TO", "MD", "CC", "PRP$", "PRP", "WP", "WRB", "EX", "UH", "DT", "IN", "WDT", "RP",
        ];
        let mut tags: Vec<&String> = f.function_words.keys().collect();
        tags.sort_by_key(|t| {
            PRIORITY
                .iter()
                .position(|p| p == t)
                .unwrap_or(PRIORITY.len())
        });
        let mut function = HashMap::new();
        for tag in tags {
            for w in &f.function_words[tag] {
                function.entry(w.clone()).or_insert(intern(tag));
            }
        }
        let mut auxiliary = HashMap::new();
        for (tag, words) in &f.auxiliaries {
            for w in words {
                auxiliary.insert(w.clone(), intern(tag));
            }
        }
        let suffixes = f
            .suffixes
            .into_iter()
            .map(|s| {
                let phones = parse_arpabet(&s.phones)
                    .map_err(|e| SpeechError::data(file, format!("suffix `{}`: {e}", s.ending)))?;
                if s.ending.is_empty() || phones.is_empty() {
                    return Err(SpeechError::data(
                        file,
                        format!("suffix `{}` needs an ending and phones", s.ending),
                    ));
                }
                Ok(Suffix {
                    ending: s.ending,
                    phones,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(English {
            suffixes,
            numbers: f.numbers,
            dates: f.dates,
            currency: f.currency,
            units: f.units,
            abbreviations: f.abbreviations,
            titles: f.abbreviation_roles.titles,
            never_final: f.abbreviation_roles.never_final,
            short_forms: f.short_forms,
            symbols: f.symbols,
            letters: single(f.letters, "letters")?,
            fold: single(f.fold, "fold")?,
            heteronyms: f.heteronyms,
            words: f.words,
            function,
            auxiliary,
        })
    }

    /// The part of speech of a function word (lower case), if it is one.
    pub fn function_pos(&self, word: &str) -> Option<&'static str> {
        self.function.get(word).copied()
    }

    /// The part of speech of a form of be, have or do, if it is one.
    pub fn auxiliary_pos(&self, word: &str) -> Option<&'static str> {
        self.auxiliary.get(word).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_parses() {
        let en = English::parse(BUILTIN_ENGLISH).expect("parses");
        assert_eq!(en.letters.len(), 26);
        assert_eq!(en.numbers.scales[1], "million");
        assert_eq!(en.dates.month_abbreviations["sept"], 9);
        assert_eq!(en.auxiliary_pos("was"), Some("VBD"));
        assert!(en.heteronyms["record"].noun.is_some());
        assert!(matches!(
            en.abbreviations["st."],
            Abbreviation::Context { .. }
        ));
    }

    #[test]
    fn malformed_data_is_a_clear_error() {
        let err = English::parse("numbers = 3").expect_err("bad").to_string();
        assert!(err.starts_with("english.toml:"), "{err}");
    }
}
