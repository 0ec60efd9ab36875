//! Tokenising and normalising: the markup's text becomes sentences of words in spoken form,
//! with punctuation and breaks between them.
//!
//! Handles Unicode punctuation and quotes; letters with diacritics (folded to plain letters);
//! numbers (cardinals, ordinals `21st`, decimals, negative numbers, years, decades `1990s`,
//! digit strings with leading zeros, phone numbers, ranges `5-10`, fractions `3/4`); currency
//! (`$45.50`, `€20`, `£3 million`); percentages; units after numbers (`5 km`, `10kg`); times
//! (`3:45pm`); dates (`12/25/2024`, `2024-03-01`, `March 5`); abbreviations (`Dr.`, `St.`,
//! `e.g.`) and acronyms (spelled when they cannot be words); symbols (`&`, `@`, `+`); e-mail
//! addresses and web addresses. Anything that cannot be spoken (emoji, other scripts, stray
//! symbols) is dropped with a warning naming it.
//!
//! Main types: [`NormSentence`], [`Tok`], [`NormWord`]; entry point [`normalize`].
//!
//! ```
//! use talking_head::emotion::{EmotionModel, EmotionPoint};
//! use talking_head::speech::english::English;
//! use talking_head::speech::input::{parse, InputFormat};
//! use talking_head::speech::normalize::normalize;
//! let model = EmotionModel::builtin().unwrap();
//! let m = parse("Dr. Smith paid $45.50 on 12/25/2024. Really?", InputFormat::Text, &model.lexicon, &EmotionPoint::NEUTRAL).unwrap();
//! let mut warnings = Vec::new();
//! let sentences = normalize(&m, English::builtin().unwrap(), &mut warnings);
//! assert_eq!(sentences.len(), 2);
//! assert_eq!(sentences[0].spoken(), "doctor Smith paid forty five dollars and fifty cents on december twenty fifth twenty twenty four");
//! assert_eq!(sentences[1].spoken(), "Really");
//! ```

use super::alphabet::{self, Alphabet};
use super::document::{Mtu, SentenceKind};
use super::english::{Abbreviation, English};
use super::input::{Context, Markup, Piece};
use super::lexicon::LexPhone;
use super::numbers::Numbers;
use crate::limits::DIGIT_GROUP;
use std::sync::Arc;

/// A word in spoken form.
#[derive(Debug, Clone, PartialEq)]
pub struct NormWord {
    /// The word as it will be written in the document (original spelling for ordinary words,
    /// lower case for expansions).
    pub text: String,
    /// The markup in force.
    pub context: Arc<Context>,
    /// The written token it was expanded from.
    pub mtu: Option<Mtu>,
    /// Read letter by letter.
    pub spell: bool,
    /// A pronunciation given by markup.
    pub pron: Option<Vec<LexPhone>>,
    /// A part-of-speech tag known from normalisation.
    pub hint: Option<&'static str>,
    /// Written with a capital letter.
    pub capitalized: bool,
}

/// A token of a normalised sentence.
#[derive(Debug, Clone, PartialEq)]
pub enum Tok {
    /// A word.
    Word(NormWord),
    /// Punctuation; `phrase_break` when it ends an intonation phrase (comma, semicolon,
    /// colon, dash, parenthesis, ellipsis).
    Punct {
        /// The mark.
        text: String,
        /// Whether it separates phrases.
        phrase_break: bool,
    },
    /// A break asked for by markup.
    Break {
        /// Break index, 0 meaning "none here".
        breakindex: u8,
        /// Explicit duration.
        time_ms: Option<f64>,
    },
}

/// A normalised sentence.
#[derive(Debug, Clone, PartialEq)]
pub struct NormSentence {
    /// Its tokens.
    pub tokens: Vec<Tok>,
    /// Its type, from its final punctuation.
    pub kind: SentenceKind,
    /// Whether it ends a paragraph.
    pub paragraph_end: bool,
}

impl NormSentence {
    /// The words, space-separated (for tests and messages).
    pub fn spoken(&self) -> String {
        self.tokens
            .iter()
            .filter_map(|t| match t {
                Tok::Word(w) => Some(w.text.as_str()),
                _ => None,
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Whether it has any word.
    pub fn has_words(&self) -> bool {
        self.tokens.iter().any(|t| matches!(t, Tok::Word(_)))
    }
}

/// A raw token before classification.
#[derive(Debug, Clone)]
enum Raw {
    Text {
        s: String,
        ctx: Arc<Context>,
    },
    Punct {
        s: String,
    },
    SayAs {
        s: String,
        how: String,
        format: Option<String>,
        ctx: Arc<Context>,
    },
    Phoneme {
        s: String,
        alphabet: String,
        ph: String,
        ctx: Arc<Context>,
    },
    Break {
        bi: u8,
        time_ms: Option<f64>,
    },
    SentenceEnd,
    ParagraphEnd,
}

struct Dropped {
    chars: Vec<char>,
    total: usize,
}

/// Maps one character to what the tokeniser sees: ASCII letters, digits, spaces and a small
/// set of marks; `None` drops it.
fn map_char(c: char, en: &English, out: &mut String, dropped: &mut Dropped) {
    match c {
        'a'..='z' | 'A'..='Z' | '0'..='9' => out.push(c),
        ' ' | '\t' | '\n' | '\r' | '\u{a0}' | '\u{2000}'..='\u{200a}' | '\u{202f}' | '\u{3000}' => {
            out.push(' ')
        }
        '\u{ad}' | '\u{200b}'..='\u{200d}' | '\u{2060}' | '\u{feff}' | '\u{fe0f}' | '\u{fe0e}' => {}
        '’' | '‘' | '‛' | '′' | '`' | '´' => out.push('\''),
        '“' | '”' | '„' | '‟' | '«' | '»' | '‹' | '›' | '″' => out.push('"'),
        '–' | '—' | '―' | '‒' | '−' if false => {}
        '–' | '‒' => out.push_str(" - "),
        '—' | '―' => out.push_str(" — "),
        '−' => out.push('-'),
        '…' => out.push_str("..."),
        '¿' | '¡' => {}
        '.' | ',' | ';' | ':' | '!' | '?' | '\'' | '"' | '(' | ')' | '[' | ']' | '{' | '}'
        | '-' | '/' => out.push(c),
        _ => {
            if let Some(f) = en.fold.get(&c) {
                out.push_str(f);
            } else if let Some(lower) = c.to_lowercase().next().and_then(|l| en.fold.get(&l)) {
                // Upper-case letters with diacritics fold like their lower-case forms.
                let mut cs = lower.chars();
                if let Some(first) = cs.next() {
                    out.extend(first.to_uppercase());
                    out.extend(cs);
                }
            } else if en.symbols.contains_key(&c.to_string())
                || en.currency.contains_key(&c.to_string())
            {
                out.push(c);
            } else if c.is_control() {
                out.push(' ');
            } else {
                dropped.total += 1;
                if dropped.chars.len() < 8 && !dropped.chars.contains(&c) {
                    dropped.chars.push(c);
                }
                out.push(' ');
            }
        }
    }
}

fn is_lead(c: char) -> bool {
    matches!(c, '"' | '\'' | '(' | '[' | '{')
}

fn is_trail(c: char) -> bool {
    matches!(
        c,
        '.' | ',' | ';' | ':' | '!' | '?' | '"' | '\'' | ')' | ']' | '}'
    )
}

/// Splits markup into raw tokens.
fn raw_tokens(m: &Markup, en: &English, warnings: &mut Vec<String>) -> Vec<Raw> {
    let mut out = Vec::new();
    let mut dropped = Dropped {
        chars: Vec::new(),
        total: 0,
    };
    for p in &m.pieces {
        let ctx = &p.context;
        match &p.piece {
            Piece::Text { text, .. } => {
                let mut clean = String::with_capacity(text.len());
                for c in text.chars() {
                    map_char(c, en, &mut clean, &mut dropped);
                }
                for chunk in clean.split(' ').filter(|c| !c.is_empty()) {
                    split_chunk(chunk, ctx, &mut out);
                }
            }
            Piece::SayAs {
                text,
                interpret_as,
                format,
                ..
            } => {
                let mut clean = String::new();
                for c in text.chars() {
                    map_char(c, en, &mut clean, &mut dropped);
                }
                out.push(Raw::SayAs {
                    s: clean.trim().to_string(),
                    how: interpret_as.to_ascii_lowercase(),
                    format: format.clone(),
                    ctx: Arc::clone(ctx),
                });
            }
            Piece::Phoneme {
                text, alphabet, ph, ..
            } => out.push(Raw::Phoneme {
                s: text.trim().to_string(),
                alphabet: alphabet.clone(),
                ph: ph.clone(),
                ctx: Arc::clone(ctx),
            }),
            Piece::Break {
                breakindex,
                time_ms,
            } => out.push(Raw::Break {
                bi: *breakindex,
                time_ms: *time_ms,
            }),
            Piece::SentenceEnd => out.push(Raw::SentenceEnd),
            Piece::ParagraphEnd => out.push(Raw::ParagraphEnd),
        }
    }
    if dropped.total > 0 {
        let shown: Vec<String> = dropped
            .chars
            .iter()
            .map(|c| format!("'{c}' (U+{:04X})", *c as u32))
            .collect();
        warnings.push(format!(
            "dropped {} character{} that cannot be spoken: {}{}",
            dropped.total,
            if dropped.total == 1 { "" } else { "s" },
            shown.join(", "),
            if dropped.total > shown.len() {
                ", …"
            } else {
                ""
            }
        ));
    }
    out
}

/// Splits one whitespace-free chunk into leading punctuation, a core, trailing punctuation;
/// a double hyphen inside it is a dash between two pieces (found in one pass, however many).
fn split_chunk(chunk: &str, ctx: &Arc<Context>, out: &mut Vec<Raw>) {
    if is_dash(chunk) {
        out.push(Raw::Punct { s: "—".into() });
        return;
    }
    let mut rest = chunk;
    while let Some(i) = rest.find("--") {
        let (a, b) = rest.split_at(i);
        if !a.is_empty() {
            split_piece(a, ctx, out);
        }
        out.push(Raw::Punct { s: "—".into() });
        rest = b.trim_start_matches('-');
    }
    if !rest.is_empty() {
        split_piece(rest, ctx, out);
    }
}

fn is_dash(s: &str) -> bool {
    s == "—" || s.chars().all(|c| c == '-')
}

/// One piece without a double hyphen: leading punctuation, a core, trailing punctuation.
fn split_piece(chunk: &str, ctx: &Arc<Context>, out: &mut Vec<Raw>) {
    let punct = |s: &str, out: &mut Vec<Raw>| out.push(Raw::Punct { s: s.to_string() });
    if is_dash(chunk) {
        punct("—", out);
        return;
    }
    let mut s = chunk;
    while let Some(c) = s.chars().next() {
        if is_lead(c) {
            punct(&c.to_string(), out);
            s = &s[1..];
        } else {
            break;
        }
    }
    // Trailing marks; an ellipsis is one mark.
    let mut trail: Vec<String> = Vec::new();
    loop {
        if s.ends_with("...") && s.len() > 3 {
            trail.push("...".into());
            s = &s[..s.len() - 3];
        } else if let Some(c) = s.chars().last().filter(|c| is_trail(*c)) {
            // Keep the apostrophe of a plural possessive (dogs') and a dot that may belong
            // to an abbreviation; the classifier decides.
            if c == '\'' && s.len() > 1 && s[..s.len() - 1].ends_with('s') {
                break;
            }
            if c == '.' && s.len() > 1 && s[..s.len() - 1].chars().any(|x| x.is_ascii_alphabetic())
            {
                // Dotted tokens stay whole: the classifier splits off a final period.
                break;
            }
            trail.push(c.to_string());
            s = &s[..s.len() - c.len_utf8()];
        } else {
            break;
        }
    }
    if s == "..." {
        trail.push("...".into());
        s = "";
    }
    if !s.is_empty() {
        out.push(Raw::Text {
            s: s.to_string(),
            ctx: Arc::clone(ctx),
        });
    }
    for t in trail.iter().rev() {
        punct(t, out);
    }
}

/// One expanded word before it gets its context.
#[derive(Debug, Clone)]
struct Exp {
    text: String,
    spell: bool,
    hint: Option<&'static str>,
    capitalized: bool,
}

fn w(text: &str) -> Exp {
    Exp {
        text: text.to_string(),
        spell: false,
        hint: None,
        capitalized: false,
    }
}

fn words(text: &str, hint: Option<&'static str>) -> Vec<Exp> {
    text.split_whitespace()
        .map(|t| Exp {
            text: t.to_string(),
            spell: false,
            hint,
            capitalized: false,
        })
        .collect()
}

fn spelled(text: &str) -> Vec<Exp> {
    text.chars()
        .filter(char::is_ascii_alphanumeric)
        .map(|c| Exp {
            text: c.to_ascii_lowercase().to_string(),
            spell: true,
            hint: Some("NNP"),
            capitalized: false,
        })
        .collect()
}

struct Normalizer<'a> {
    en: &'a English,
    nums: Numbers<'a>,
    sentences: Vec<NormSentence>,
    cur: Vec<Tok>,
    mtu_id: u32,
    /// The previous emitted word in lower case (context for years and dates).
    prev: Option<String>,
    /// The last expansion was a month name, or a month and a day.
    after_month: bool,
    after_date: bool,
    all_caps_text: bool,
    warnings: Vec<String>,
}

fn is_all_digits(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_digit())
}

/// The core of a raw token (no surrounding punctuation), lower case.
fn core_lower(r: Option<&Raw>) -> Option<String> {
    match r {
        Some(Raw::Text { s, .. }) => Some(s.trim_end_matches('.').to_ascii_lowercase()),
        _ => None,
    }
}

fn starts_sentence(r: Option<&Raw>) -> bool {
    match r {
        None | Some(Raw::SentenceEnd | Raw::ParagraphEnd) => true,
        Some(Raw::Text { s, .. }) | Some(Raw::SayAs { s, .. }) | Some(Raw::Phoneme { s, .. }) => s
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_uppercase() || c.is_ascii_digit()),
        Some(Raw::Punct { s }) => matches!(s.as_str(), "\"" | "'" | "(" | "["),
        Some(Raw::Break { .. }) => true,
    }
}

/// A text token being read, with the one after it (several readings look one token ahead).
struct Ahead<'t> {
    s: &'t str,
    lower: String,
    next: Option<&'t Raw>,
    /// The next token's core in lower case.
    next_lower: Option<String>,
    next_is_number: bool,
    next_capital: bool,
}

impl<'t> Ahead<'t> {
    fn new(s: &'t str, next: Option<&'t Raw>) -> Ahead<'t> {
        let next_starts = |p: fn(&char) -> bool| matches!(next, Some(Raw::Text { s, .. }) if s.chars().next().is_some_and(|c| p(&c)));
        Ahead {
            s,
            lower: s.to_ascii_lowercase(),
            next,
            next_lower: core_lower(next),
            next_is_number: next_starts(char::is_ascii_digit),
            next_capital: next_starts(char::is_ascii_uppercase),
        }
    }

    /// The next token when it is am or pm (with or without the inner period).
    fn next_am_pm(&self) -> Option<&str> {
        self.next_lower
            .as_deref()
            .filter(|nl| matches!(*nl, "am" | "pm" | "a.m" | "p.m"))
    }

    /// This token and the next, as the written form of a reading that took both.
    fn with_next(&self) -> String {
        match self.next {
            Some(Raw::Text { s: ns, .. }) => format!("{} {ns}", self.s),
            _ => self.s.to_string(),
        }
    }
}

/// One way of reading a text token: how many raw tokens it took, or `None` when the token
/// is not of its kind (nothing emitted then).
type Reading<'a> = fn(&mut Normalizer<'a>, &Ahead<'_>, &Arc<Context>) -> Option<usize>;

impl<'a> Normalizer<'a> {
    fn end_sentence(&mut self, paragraph_end: bool) {
        let tokens = std::mem::take(&mut self.cur);
        if tokens.is_empty() {
            if paragraph_end {
                if let Some(last) = self.sentences.last_mut() {
                    last.paragraph_end = true;
                }
            }
            return;
        }
        let kind = sentence_kind(&tokens);
        self.sentences.push(NormSentence {
            tokens,
            kind,
            paragraph_end,
        });
        self.mtu_id = 0;
        self.prev = None;
        self.after_month = false;
        self.after_date = false;
    }

    fn emit(
        &mut self,
        exps: Vec<Exp>,
        orig: Option<&str>,
        ctx: &Arc<Context>,
        pron: Option<Vec<Vec<LexPhone>>>,
    ) {
        if exps.is_empty() {
            return;
        }
        let mtu = match orig {
            Some(o) if exps.len() > 1 || !exps[0].text.eq_ignore_ascii_case(o) => {
                self.mtu_id += 1;
                Some(Mtu {
                    id: self.mtu_id,
                    orig: Arc::from(o),
                })
            }
            _ => None,
        };
        let mut prons = pron.map(|p| p.into_iter());
        for e in exps {
            self.prev = Some(e.text.to_ascii_lowercase());
            self.cur.push(Tok::Word(NormWord {
                text: e.text,
                context: Arc::clone(ctx),
                mtu: mtu.clone(),
                spell: e.spell,
                pron: prons.as_mut().and_then(|p| p.next()),
                hint: e.hint,
                capitalized: e.capitalized,
            }));
        }
    }

    fn punct(&mut self, s: &str) {
        let phrase_break = matches!(s, "," | ";" | ":" | "—" | "(" | ")" | "[" | "]" | "...");
        self.cur.push(Tok::Punct {
            text: s.to_string(),
            phrase_break,
        });
        if phrase_break {
            self.after_month = false;
        }
    }

    fn run(&mut self, raws: &[Raw]) {
        let mut i = 0;
        while i < raws.len() {
            let next = raws.get(i + 1);
            match &raws[i] {
                Raw::SentenceEnd => self.end_sentence(false),
                Raw::ParagraphEnd => self.end_sentence(true),
                Raw::Break { bi, time_ms } => self.cur.push(Tok::Break {
                    breakindex: *bi,
                    time_ms: *time_ms,
                }),
                Raw::Punct { s } => {
                    self.punct(s);
                    let terminal = matches!(s.as_str(), "." | "!" | "?" | "...");
                    if terminal
                        && starts_sentence(
                            next.filter(|n| !matches!(n, Raw::Punct { s } if is_trail_only(s))),
                        )
                    {
                        // Closing quotes and brackets belong to the sentence they end.
                        let mut j = i + 1;
                        while let Some(Raw::Punct { s: q }) = raws.get(j) {
                            if matches!(q.as_str(), "\"" | "'" | ")" | "]" | "!" | "?" | ".") {
                                self.punct(q);
                                j += 1;
                            } else {
                                break;
                            }
                        }
                        i = j;
                        if !matches!(raws.get(i), Some(Raw::SentenceEnd | Raw::ParagraphEnd)) {
                            self.end_sentence(false);
                        }
                        continue;
                    }
                }
                Raw::SayAs {
                    s,
                    how,
                    format,
                    ctx,
                } => {
                    let exps = self.say_as(s, how, format.as_deref());
                    self.emit(exps, Some(s), ctx, None);
                }
                Raw::Phoneme {
                    s,
                    alphabet,
                    ph,
                    ctx,
                } => self.phoneme(s, alphabet, ph, ctx),
                Raw::Text { s, ctx } => {
                    let consumed = self.text(s, ctx, next);
                    i += consumed;
                    continue;
                }
            }
            i += 1;
        }
        self.end_sentence(true);
    }

    fn phoneme(&mut self, s: &str, alphabet_name: &str, ph: &str, ctx: &Arc<Context>) {
        let Some(alpha) = Alphabet::from_name(alphabet_name) else {
            self.warn(format!("phoneme alphabet `{alphabet_name}` is not known (ipa, x-sampa, x-arpabet); `{s}` is read normally"));
            self.plain_words(s, ctx);
            return;
        };
        match alphabet::parse(ph, alpha) {
            Ok(mut prons) if !prons.is_empty() => {
                let written: Vec<&str> = s.split_whitespace().collect();
                let exps: Vec<Exp> = if written.len() == prons.len() {
                    written.iter().map(|t| w(t)).collect()
                } else {
                    let joined: Vec<LexPhone> = prons.concat();
                    prons = vec![joined];
                    vec![w(&written.join(" "))]
                };
                self.emit(exps, None, ctx, Some(prons));
            }
            Ok(_) => self.plain_words(s, ctx),
            Err(e) => {
                self.warn(format!("{e}; `{s}` is read normally"));
                self.plain_words(s, ctx);
            }
        }
    }

    fn warn(&mut self, m: String) {
        self.warnings.push(m);
    }

    fn plain_words(&mut self, s: &str, ctx: &Arc<Context>) {
        let mut raws = Vec::new();
        for chunk in s.split_whitespace() {
            split_chunk(chunk, ctx, &mut raws);
        }
        for r in &raws {
            if let Raw::Text { s, ctx } = r {
                let e = self.word_like(s);
                self.emit(e, Some(s), ctx, None);
            }
        }
    }

    fn say_as(&mut self, s: &str, how: &str, format: Option<&str>) -> Vec<Exp> {
        let n = self.nums;
        let digits: String = s.chars().filter(char::is_ascii_digit).collect();
        let out = match how {
            "characters" | "spell-out" | "letters" | "verbatim" | "acronym" => Some(spelled(s)),
            "cardinal" | "number" => self.number_core(s).or_else(|| {
                (!digits.is_empty())
                    .then(|| words(&n.cardinal(digits.parse().unwrap_or(0)), Some("CD")))
            }),
            "ordinal" => digits
                .parse::<u64>()
                .ok()
                .map(|v| words(&n.ordinal(v), Some("CD"))),
            "digits" => Some(words(&n.digits(&digits), Some("CD"))),
            "telephone" => Some(
                s.split(|c: char| !c.is_ascii_digit())
                    .filter(|g| !g.is_empty())
                    .flat_map(|g| words(&n.digits(g), Some("CD")))
                    .collect(),
            ),
            "date" => self.date_say_as(s, format),
            "time" => self.time_core(s).or_else(|| self.number_core(s)),
            "currency" => self.currency_core(s),
            _ => {
                self.warn(format!(
                    "say-as interpret-as=\"{how}\" is not known; `{s}` is read normally"
                ));
                None
            }
        };
        out.unwrap_or_else(|| {
            let mut v = Vec::new();
            for t in s.split_whitespace() {
                v.extend(self.word_like(t.trim_matches(|c: char| !c.is_ascii_alphanumeric())));
            }
            v
        })
    }

    fn date_say_as(&self, s: &str, format: Option<&str>) -> Option<Vec<Exp>> {
        let parts: Vec<u64> = s
            .split(|c: char| !c.is_ascii_digit())
            .filter(|p| !p.is_empty())
            .filter_map(|p| p.parse().ok())
            .collect();
        let f = format.unwrap_or("mdy");
        let get = |c: char| f.find(c).and_then(|i| parts.get(i).copied());
        if parts.len() != f.len() {
            return None;
        }
        let text = match (get('y'), get('m'), get('d')) {
            (y, Some(m), d) => self.nums.date(y, m, d)?,
            (Some(y), None, None) => self.nums.year(y),
            (None, None, Some(d)) => self.nums.ordinal(d),
            _ => return None,
        };
        Some(words(&text, Some("CD")))
    }

    /// A token that is mostly letters: a word, abbreviation, acronym or letters-and-digits.
    fn word_like(&mut self, s: &str) -> Vec<Exp> {
        if s.is_empty() {
            return Vec::new();
        }
        let lower = s.to_ascii_lowercase();
        if let Some(expansion) = self.en.short_forms.get(&lower) {
            return words(expansion, None);
        }
        // Hyphenated and slashed words: each part on its own.
        if s.contains(['-', '/']) {
            let mut v = Vec::new();
            for part in s.split(['-', '/']).filter(|p| !p.is_empty()) {
                v.extend(self.word_like(part));
            }
            return v;
        }
        let has_digit = s.chars().any(|c| c.is_ascii_digit());
        let has_alpha = s.chars().any(|c| c.is_ascii_alphabetic());
        if has_digit && has_alpha {
            // Letters and digits: split into runs (MP3 → M P three, 4K → four K).
            let mut v = Vec::new();
            let mut run = String::new();
            let mut run_digit = None;
            for c in s.chars().chain(std::iter::once(' ')) {
                let d = c.is_ascii_digit();
                let boundary =
                    c == ' ' || !c.is_ascii_alphanumeric() || run_digit.is_some_and(|rd| rd != d);
                if boundary && !run.is_empty() {
                    if run_digit == Some(true) {
                        v.extend(words(
                            &self.nums.cardinal(run.parse().unwrap_or(0)),
                            Some("CD"),
                        ));
                    } else if run.len() <= 3 || super::pronounce::Pronouncer::unpronounceable(&run)
                    {
                        v.extend(spelled(&run));
                    } else {
                        v.push(w(&run));
                    }
                    run.clear();
                }
                if c.is_ascii_alphanumeric() {
                    run.push(c);
                    run_digit = Some(d);
                }
            }
            return v;
        }
        if !has_alpha {
            return Vec::new();
        }
        let letters: String = s.chars().filter(|c| c.is_ascii_alphabetic()).collect();
        let upper = letters.len() >= 2 && letters.chars().all(|c| c.is_ascii_uppercase());
        if upper && !self.all_caps_text {
            // An acronym: spelled when short or unpronounceable, else read as a word.
            let in_dict = letters.len() >= 4;
            if !in_dict || super::pronounce::Pronouncer::unpronounceable(&letters) {
                return spelled(&letters);
            }
        }
        let cleaned: String = s
            .chars()
            .filter(|c| c.is_ascii_alphabetic() || *c == '\'')
            .collect::<String>()
            .trim_matches('\'')
            .to_string();
        if cleaned.is_empty() {
            return Vec::new();
        }
        vec![Exp {
            capitalized: cleaned
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_uppercase())
                && !upper,
            text: cleaned,
            spell: false,
            hint: None,
        }]
    }

    /// A plain number (integer, decimal, negative) in words.
    fn number_core(&self, s: &str) -> Option<Vec<Exp>> {
        let n = self.nums;
        let t = s.trim();
        let body = t.trim_start_matches(['-', '+']);
        if body.is_empty() {
            return None;
        }
        if is_all_digits(body) && body.len() > 1 && body.starts_with('0') {
            return Some(words(&n.digits(body), Some("CD")));
        }
        if is_all_digits(body) && body.len() > 15 {
            return Some(words(&n.digits(body), Some("CD")));
        }
        n.decimal(t).map(|x| words(&x, Some("CD")))
    }

    fn time_core(&self, s: &str) -> Option<Vec<Exp>> {
        let lower = s.to_ascii_lowercase();
        let (clock, ampm) = if let Some(c) = lower
            .strip_suffix("am")
            .or_else(|| lower.strip_suffix("a.m"))
        {
            (c, Some("a m"))
        } else if let Some(c) = lower
            .strip_suffix("pm")
            .or_else(|| lower.strip_suffix("p.m"))
        {
            (c, Some("p m"))
        } else {
            (lower.as_str(), None)
        };
        let parts: Vec<&str> = clock.split(':').collect();
        if !(2..=3).contains(&parts.len()) || !parts.iter().all(|p| is_all_digits(p)) {
            return None;
        }
        let h: u64 = parts[0].parse().ok()?;
        let m: u64 = parts[1].parse().ok()?;
        if parts[1].len() != 2 || h > 24 || m > 59 {
            return None;
        }
        let mut text = if ampm.is_some() && m == 0 {
            self.nums.cardinal(h)
        } else {
            self.nums.time(h, m)
        };
        if let Some(sec) = parts.get(2) {
            let sv: u64 = sec.parse().ok()?;
            if sec.len() != 2 || sv > 59 {
                return None;
            }
            text = format!("{text} and {} seconds", self.nums.cardinal(sv));
        }
        if let Some(ap) = ampm {
            text = format!("{text} {ap}");
        }
        Some(words(&text, Some("CD")))
    }

    fn currency_core(&self, s: &str) -> Option<Vec<Exp>> {
        let (sym, amount) = self
            .en
            .currency
            .keys()
            .filter_map(|k| s.strip_prefix(k.as_str()).map(|rest| (k.as_str(), rest)))
            .max_by_key(|(k, _)| k.len())
            .or_else(|| {
                self.en
                    .currency
                    .keys()
                    .filter_map(|k| s.strip_suffix(k.as_str()).map(|rest| (k.as_str(), rest)))
                    .max_by_key(|(k, _)| k.len())
            })?;
        let c = &self.en.currency[sym];
        let (whole, cents) = match amount.split_once('.') {
            Some((a, b)) => (a, Some(b)),
            None => (amount, None),
        };
        if whole.is_empty() && cents.is_none() {
            return None;
        }
        self.nums
            .money(c, whole, cents)
            .map(|t| words(&t, Some("CD")))
    }

    /// Classifies a text token; returns how many raw tokens it consumed (1, or 2 when it
    /// took the next token as a unit, scale word, era, month or am/pm). The readings are tried
    /// in a fixed order, the first that fits wins; an ordinary word is the last resort.
    fn text(&mut self, s: &str, ctx: &Arc<Context>, next: Option<&Raw>) -> usize {
        if s.len() > 15 && is_all_digits(s) {
            self.long_digits(s, ctx);
            return 1;
        }
        let t = Ahead::new(s, next);
        if s.ends_with('.') {
            return self.dotted(&t, ctx);
        }
        let readings: [Reading<'a>; 11] = [
            Self::currency,
            Self::percentage,
            Self::ordinal,
            Self::decade,
            Self::clock_time,
            Self::date,
            Self::fraction,
            Self::digit_groups,
            Self::number,
            Self::hour_with_am_pm,
            Self::address,
        ];
        for reading in readings {
            if let Some(used) = reading(self, &t, ctx) {
                return used;
            }
        }
        if let Some(used) = self.symbol(&t, ctx) {
            return used;
        }
        self.ordinary_word(&t, ctx)
    }

    /// Dotted tokens: abbreviations, month and weekday abbreviations, initials, or a word
    /// with a sentence-final period.
    fn dotted(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> usize {
        if self.abbreviation(t, ctx) {
            return 1;
        }
        let core = t.s.strip_suffix('.').unwrap_or(t.s);
        if self.calendar_abbreviation(core, t.s, ctx) || self.initials(core, t, ctx) {
            return 1;
        }
        // Otherwise the period is punctuation after the token.
        self.text(core, ctx, None);
        self.punct(".");
        if starts_sentence(t.next) {
            self.end_sentence(false);
        }
        1
    }

    /// An abbreviation of the lexicon (Dr., St., etc.), read by what follows it; one that is
    /// not a title also ends a sentence before a capital.
    fn abbreviation(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> bool {
        let en = self.en;
        let Some(ab) = en.abbreviations.get(&t.lower) else {
            return false;
        };
        let reading = match ab {
            Abbreviation::Plain(r) => r.clone(),
            Abbreviation::Context {
                before_name,
                before_number,
                otherwise,
            } => {
                if t.next_is_number && before_number.is_some() {
                    before_number.clone().unwrap_or_default()
                } else if t.next_capital && before_name.is_some() {
                    before_name.clone().unwrap_or_default()
                } else {
                    otherwise.clone()
                }
            }
        };
        let title = matches!(
            ab,
            Abbreviation::Context {
                before_name: Some(_),
                ..
            }
        ) || en.titles.contains(&t.lower);
        self.emit(words(&reading, None), Some(t.s), ctx, None);
        self.check_month(&t.lower);
        if !title && (t.next.is_none() || (t.next_capital && !en.never_final.contains(&t.lower))) {
            self.punct(".");
            self.end_sentence(false);
        }
        true
    }

    /// Month and weekday abbreviations (Jan., Mon.).
    fn calendar_abbreviation(&mut self, core: &str, s: &str, ctx: &Arc<Context>) -> bool {
        let en = self.en;
        let core_lower = core.to_ascii_lowercase();
        if let Some(&m) = en.dates.month_abbreviations.get(&core_lower) {
            self.emit(
                vec![w(&en.dates.months[m as usize - 1])],
                Some(s),
                ctx,
                None,
            );
            self.after_month = true;
            return true;
        }
        if let Some(day) = en.dates.weekday_abbreviations.get(&core_lower) {
            self.emit(vec![w(day)], Some(s), ctx, None);
            return true;
        }
        false
    }

    /// Initials: U.S, e.g (single letters separated by dots) are spelled.
    fn initials(&mut self, core: &str, t: &Ahead<'_>, ctx: &Arc<Context>) -> bool {
        let letters = core.contains('.')
            && core
                .split('.')
                .all(|p| p.len() == 1 && p.chars().all(|c| c.is_ascii_alphabetic()));
        if !letters {
            return false;
        }
        self.emit(spelled(core), Some(t.s), ctx, None);
        if t.next.is_none() || t.next_capital {
            self.punct(".");
            self.end_sentence(false);
        }
        true
    }

    /// Currency, with an optional scale word after it ($2.5 million).
    fn currency(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let en = self.en;
        let s = t.s;
        let exps = self.currency_core(s)?;
        let scale = t
            .next_lower
            .as_deref()
            .filter(|nl| en.numbers.scales.iter().any(|sc| sc == nl));
        if let Some(sc) = scale {
            let sym_len = en
                .currency
                .keys()
                .filter(|k| s.starts_with(k.as_str()))
                .map(|k| k.len())
                .max()
                .unwrap_or(0);
            if let Some(num) = self.nums.decimal(&s[sym_len..]) {
                let c = &en.currency[&s[..sym_len]];
                let text = format!("{num} {sc} {}", c.units);
                self.emit(
                    words(&text, Some("CD")),
                    Some(&format!("{s} {sc}")),
                    ctx,
                    None,
                );
                return Some(2);
            }
        }
        self.emit(exps, Some(s), ctx, None);
        Some(1)
    }

    /// Percentages: 12%, 2.5%.
    fn percentage(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let x = self.nums.decimal(t.s.strip_suffix('%')?)?;
        let text = format!("{x} {}", self.en.units["%"][1]);
        self.emit(words(&text, Some("CD")), Some(t.s), ctx, None);
        Some(1)
    }

    /// Ordinals: 1st 2nd 3rd 21st.
    fn ordinal(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let v = ["st", "nd", "rd", "th"].iter().find_map(|suf| {
            let num = t.lower.strip_suffix(suf)?;
            if is_all_digits(num) && num.len() <= 15 {
                num.parse::<u64>().ok()
            } else {
                None
            }
        })?;
        self.emit(
            words(&self.nums.ordinal(v), Some("CD")),
            Some(t.s),
            ctx,
            None,
        );
        Some(1)
    }

    /// Decades: 1990s, '90s.
    fn decade(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let num = t.lower.strip_suffix('s')?.trim_start_matches('\'');
        if !(is_all_digits(num) && (num.len() == 4 || num.len() == 2) && num.ends_with('0')) {
            return None;
        }
        let v = num.parse::<u64>().ok()?;
        self.emit(
            words(&self.nums.decade(v), Some("CD")),
            Some(t.s),
            ctx,
            None,
        );
        Some(1)
    }

    /// Times: 3:45, 3:45pm, 3:45 pm.
    fn clock_time(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        if !t.s.contains(':') {
            return None;
        }
        let mut exps = self.time_core(t.s)?;
        if let Some(ap) = t.next_am_pm() {
            exps.extend(spelled(ap));
            self.emit(exps, Some(t.s), ctx, None);
            return Some(2);
        }
        self.emit(exps, Some(t.s), ctx, None);
        Some(1)
    }

    /// Dates: m/d/y, y-m-d, d.m.y.
    fn date(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let exps = self.date_core(t.s)?;
        self.emit(exps, Some(t.s), ctx, None);
        self.after_date = true;
        Some(1)
    }

    /// Fractions: 1/2, 3/4.
    fn fraction(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let (a, b) = t.s.split_once('/')?;
        if !(is_all_digits(a) && is_all_digits(b) && a.len() <= 3 && b.len() <= 3) {
            return None;
        }
        let text = self.nums.fraction(a.parse().ok()?, b.parse().ok()?)?;
        self.emit(words(&text, Some("CD")), Some(t.s), ctx, None);
        Some(1)
    }

    /// Phone numbers and ranges: digit groups joined by hyphens (or dots, +1 prefix).
    fn digit_groups(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let s = t.s;
        let n = self.nums;
        let groups: Vec<&str> = s.trim_start_matches('+').split(['-', '.']).collect();
        if groups.len() < 2 || !groups.iter().all(|g| is_all_digits(g)) || s.starts_with('-') {
            return None;
        }
        let total: usize = groups.iter().map(|g| g.len()).sum();
        if groups.len() == 2
            && total <= 8
            && s.contains('-')
            && groups.iter().all(|g| g.len() <= 4)
            && !(groups[0].len() == 3 && groups[1].len() == 4)
        {
            let read = |g: &str| {
                let v: u64 = g.parse().unwrap_or(0);
                if g.len() == 4 && (1100..2100).contains(&v) {
                    n.year(v)
                } else {
                    n.cardinal(v)
                }
            };
            let text = format!("{} to {}", read(groups[0]), read(groups[1]));
            self.emit(words(&text, Some("CD")), Some(s), ctx, None);
            return Some(1);
        }
        if total >= 7 || s.starts_with('+') {
            let exps: Vec<Exp> = groups
                .iter()
                .flat_map(|g| words(&n.digits(g), Some("CD")))
                .collect();
            self.emit(exps, Some(s), ctx, None);
            return Some(1);
        }
        None
    }

    /// Numbers, with a unit after them (attached or in the next token), as years, as the
    /// day of a month, or before am/pm.
    fn number(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let s = t.s;
        let numeric_end = s
            .char_indices()
            .find(|(i, c)| {
                !(c.is_ascii_digit()
                    || *c == ','
                    || *c == '.'
                    || (*i == 0 && (*c == '-' || *c == '+')))
            })
            .map_or(s.len(), |(i, _)| i);
        if numeric_end == 0 || !s[..numeric_end].chars().any(|c| c.is_ascii_digit()) {
            return None;
        }
        let num = &s[..numeric_end];
        let unit = s[numeric_end..].to_ascii_lowercase();
        if !unit.is_empty() {
            return self.number_with_unit(t, num, &unit, ctx);
        }
        if let Some(used) = self.year(t, num, ctx) {
            return Some(used);
        }
        if let Some(used) = self.day_after_month(t, num, ctx) {
            return Some(used);
        }
        let exps = self.number_core(num)?;
        Some(self.number_before(t, num, exps, ctx))
    }

    /// A number with its unit attached: 5kg, 3km.
    fn number_with_unit(
        &mut self,
        t: &Ahead<'_>,
        num: &str,
        unit: &str,
        ctx: &Arc<Context>,
    ) -> Option<usize> {
        let [one, many] = self.en.units.get(unit)?;
        let x = self.nums.decimal(num)?;
        let u = if num.trim_start_matches('+') == "1" {
            one
        } else {
            many
        };
        self.emit(words(&format!("{x} {u}"), Some("CD")), Some(t.s), ctx, None);
        Some(1)
    }

    /// A four-digit number after a year cue, a month or a date, or before an era (1066 AD).
    fn year(&mut self, t: &Ahead<'_>, num: &str, ctx: &Arc<Context>) -> Option<usize> {
        let en = self.en;
        if !(is_all_digits(num) && num.len() == 4) {
            return None;
        }
        let v: u64 = num.parse().unwrap_or(0);
        let era = t.next_lower.as_deref().and_then(|nl| {
            en.dates
                .eras
                .get(nl.trim_end_matches('.').replace('.', "").as_str())
        });
        let cue = self
            .prev
            .as_deref()
            .is_some_and(|p| en.dates.year_cues.iter().any(|c| c == p));
        if !(1000..2100).contains(&v)
            || !(cue || self.after_month || self.after_date || era.is_some())
        {
            return None;
        }
        let mut text = self.nums.year(v);
        let mut used = 1;
        if let Some(e) = era {
            text = format!("{text} {e}");
            used = 2;
        }
        self.emit(words(&text, Some("CD")), Some(t.s), ctx, None);
        self.after_month = false;
        self.after_date = false;
        Some(used)
    }

    /// A day after a month name: March 5 → March fifth.
    fn day_after_month(&mut self, t: &Ahead<'_>, num: &str, ctx: &Arc<Context>) -> Option<usize> {
        if !(is_all_digits(num) && self.after_month && num.len() <= 2) {
            return None;
        }
        let v: u64 = num.parse().unwrap_or(0);
        if !(1..=31).contains(&v) {
            return None;
        }
        self.emit(
            words(&self.nums.ordinal(v), Some("CD")),
            Some(t.s),
            ctx,
            None,
        );
        self.after_month = false;
        self.after_date = true;
        Some(1)
    }

    /// A plain number, taking the next token along when it is a unit (5 kg), a month
    /// (5 March → the fifth of March) or am/pm after an hour (5 pm).
    fn number_before(
        &mut self,
        t: &Ahead<'_>,
        num: &str,
        mut exps: Vec<Exp>,
        ctx: &Arc<Context>,
    ) -> usize {
        let en = self.en;
        let int_only = is_all_digits(num);
        if let Some(nl) = t.next_lower.as_deref() {
            // Single letters and `st`/`min` after a number are too often not units.
            let unit = en
                .units
                .get(nl)
                .filter(|_| !matches!(nl, "s" | "m" | "h" | "g" | "l" | "st" | "min"));
            if let Some([one, many]) = unit {
                let u = if num.trim_start_matches('+') == "1" {
                    one
                } else {
                    many
                };
                exps.extend(words(u, None));
                self.emit(exps, Some(&t.with_next()), ctx, None);
                return 2;
            }
            if let Some(month) = en
                .dates
                .months
                .iter()
                .position(|m| m == nl.trim_end_matches('.'))
            {
                let v: u64 = num.parse().unwrap_or(0);
                if int_only && (1..=31).contains(&v) {
                    let text =
                        format!("the {} of {}", self.nums.ordinal(v), en.dates.months[month]);
                    self.emit(words(&text, Some("CD")), Some(&t.with_next()), ctx, None);
                    self.after_date = true;
                    return 2;
                }
            }
            if let Some(ap) = t.next_am_pm().filter(|_| int_only) {
                let v: u64 = num.parse().unwrap_or(0);
                if (1..=12).contains(&v) {
                    exps.extend(spelled(ap));
                    self.emit(exps, Some(t.s), ctx, None);
                    return 2;
                }
            }
        }
        self.emit(exps, Some(t.s), ctx, None);
        1
    }

    /// Hours with am/pm attached: 3pm.
    fn hour_with_am_pm(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let lower = &t.lower;
        let h = lower
            .strip_suffix("am")
            .or_else(|| lower.strip_suffix("pm"))?;
        if !(is_all_digits(h) && h.len() <= 2) {
            return None;
        }
        let v: u64 = h.parse().unwrap_or(0);
        if !(1..=12).contains(&v) {
            return None;
        }
        let mut e = words(&self.nums.cardinal(v), Some("CD"));
        e.extend(spelled(&lower[h.len()..]));
        self.emit(e, Some(t.s), ctx, None);
        Some(1)
    }

    /// E-mail and web addresses, read part by part with their punctuation named.
    fn address(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let lower = &t.lower;
        let is_address = (t.s.contains('@') && t.s.contains('.'))
            || lower.starts_with("http")
            || lower.starts_with("www.");
        if !is_address {
            return None;
        }
        let mut exps = Vec::new();
        let body = lower
            .trim_start_matches("https://")
            .trim_start_matches("http://");
        let mut part = String::new();
        for c in body.chars().chain(std::iter::once(' ')) {
            if c.is_ascii_alphanumeric() {
                part.push(c);
                continue;
            }
            if !part.is_empty() {
                if part == "www" {
                    exps.extend(spelled(&part));
                } else {
                    exps.extend(self.word_like(&part));
                }
                part.clear();
            }
            let name = match c {
                '.' => Some("dot"),
                '@' => Some("at"),
                '/' => Some("slash"),
                ':' => Some("colon"),
                '-' => Some("dash"),
                '_' => Some("underscore"),
                _ => None,
            };
            if let Some(nm) = name {
                exps.push(w(nm));
            }
        }
        while exps
            .last()
            .is_some_and(|e| e.text == "slash" || e.text == "dot")
        {
            exps.pop();
        }
        self.emit(exps, Some(t.s), ctx, None);
        Some(1)
    }

    /// Symbols alone or leading a word (#1, @name, &).
    fn symbol(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> Option<usize> {
        let first = t.s.chars().next()?;
        let name = self.en.symbols.get(&first.to_string())?;
        let rest = &t.s[first.len_utf8()..];
        let mut exps = words(name, None);
        if !rest.is_empty() {
            let mut sub = Vec::new();
            split_chunk(rest, ctx, &mut sub);
            for r in sub {
                if let Raw::Text { s: part, .. } = r {
                    if let Some(e) = self.number_core(&part) {
                        exps.extend(e);
                    } else {
                        exps.extend(self.word_like(&part));
                    }
                }
            }
        }
        self.emit(exps, Some(t.s), ctx, None);
        Some(1)
    }

    /// Ordinary words; a token with nothing speakable is dropped with a warning.
    fn ordinary_word(&mut self, t: &Ahead<'_>, ctx: &Arc<Context>) -> usize {
        let exps = self.word_like(t.s);
        self.check_month(&t.lower);
        if exps.is_empty() && !t.s.is_empty() {
            self.warn(format!("`{}` cannot be spoken and was dropped", t.s));
        }
        self.emit(exps, Some(t.s), ctx, None);
        1
    }

    /// More digits than a number is read by: digit by digit, in groups of
    /// [`DIGIT_GROUP`], each group one token of its own, so the work grows linearly with the
    /// length of the string.
    fn long_digits(&mut self, digits: &str, ctx: &Arc<Context>) {
        for group in digits.as_bytes().chunks(DIGIT_GROUP) {
            // The string is all ASCII digits, so every chunk is text.
            let g = std::str::from_utf8(group).unwrap_or_default();
            let exps = words(&self.nums.digits(g), Some("CD"));
            self.emit(exps, Some(g), ctx, None);
        }
    }

    fn check_month(&mut self, lower: &str) {
        self.after_month = self
            .en
            .dates
            .months
            .iter()
            .any(|m| m == lower.trim_end_matches('.'));
    }

    fn date_core(&self, s: &str) -> Option<Vec<Exp>> {
        for sep in ['/', '-', '.'] {
            let parts: Vec<&str> = s.split(sep).collect();
            if parts.len() != 3 || !parts.iter().all(|p| is_all_digits(p)) {
                continue;
            }
            let v: Vec<u64> = parts.iter().filter_map(|p| p.parse().ok()).collect();
            if v.len() != 3 {
                return None;
            }
            let text = if parts[0].len() == 4 {
                self.nums.date(Some(v[0]), v[1], Some(v[2]))
            } else if sep == '.' {
                self.nums
                    .date(Some(expand_year(v[2], parts[2])), v[1], Some(v[0]))
            } else {
                self.nums
                    .date(Some(expand_year(v[2], parts[2])), v[0], Some(v[1]))
            }?;
            return Some(words(&text, Some("CD")));
        }
        None
    }
}

fn expand_year(y: u64, written: &str) -> u64 {
    if written.len() == 2 {
        if y < 50 {
            2000 + y
        } else {
            1900 + y
        }
    } else {
        y
    }
}

fn is_trail_only(s: &str) -> bool {
    matches!(s, ")" | "]" | "\"" | "'")
}

fn sentence_kind(tokens: &[Tok]) -> SentenceKind {
    let last_punct = tokens.iter().rev().find_map(|t| match t {
        Tok::Punct { text, .. } if !SentenceKind::looks_past(text) => Some(text.as_str()),
        Tok::Word(_) => Some(""),
        _ => None,
    });
    let first_word = tokens.iter().find_map(|t| match t {
        Tok::Word(w) => Some(w.text.as_str()),
        _ => None,
    });
    SentenceKind::from_ending(last_punct, first_word)
}

/// Normalises the markup into sentences. Warnings about dropped text are appended to
/// `warnings`.
pub fn normalize(m: &Markup, en: &English, warnings: &mut Vec<String>) -> Vec<NormSentence> {
    let raws = raw_tokens(m, en, warnings);
    let letters: Vec<char> = raws
        .iter()
        .filter_map(|r| match r {
            Raw::Text { s, .. } => Some(
                s.chars()
                    .filter(|c| c.is_ascii_alphabetic())
                    .collect::<Vec<_>>(),
            ),
            _ => None,
        })
        .flatten()
        .collect();
    let all_caps_text = letters.len() > 12 && letters.iter().all(|c| c.is_ascii_uppercase());
    let mut nz = Normalizer {
        en,
        nums: Numbers::new(en),
        sentences: Vec::new(),
        cur: Vec::new(),
        mtu_id: 0,
        prev: None,
        after_month: false,
        after_date: false,
        all_caps_text,
        warnings: Vec::new(),
    };
    nz.run(&raws);
    let n = nz.warnings.len();
    warnings.extend(nz.warnings.drain(..).take(20));
    if n > 20 {
        warnings.push(format!("… and {} more warnings like these", n - 20));
    }
    // Sentences without words but with a break keep it; those with neither are dropped.
    nz.sentences
        .into_iter()
        .filter(|s| {
            s.has_words()
                || s.tokens.iter().any(|t| {
                    matches!(
                        t,
                        Tok::Break {
                            time_ms: Some(_),
                            ..
                        }
                    )
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emotion::{EmotionModel, EmotionPoint};
    use crate::speech::input::{parse, InputFormat};

    fn norm(text: &str) -> (Vec<NormSentence>, Vec<String>) {
        let model = EmotionModel::builtin().expect("model");
        let m = parse(
            text,
            InputFormat::Text,
            &model.lexicon,
            &EmotionPoint::NEUTRAL,
        )
        .expect("parses");
        let mut warnings = Vec::new();
        let s = normalize(&m, English::builtin().expect("data"), &mut warnings);
        (s, warnings)
    }

    fn spoken(text: &str) -> String {
        norm(text)
            .0
            .iter()
            .map(NormSentence::spoken)
            .collect::<Vec<_>>()
            .join(" | ")
    }

    #[test]
    fn numbers() {
        assert_eq!(
            spoken("I have 3 cats and 1,234 dogs"),
            "I have three cats and one thousand two hundred thirty four dogs"
        );
        assert_eq!(spoken("Pi is 3.14"), "Pi is three point one four");
        assert_eq!(spoken("It was -5 outside"), "It was minus five outside");
        assert_eq!(spoken("the 21st century"), "the twenty first century");
        assert_eq!(spoken("Agent 007"), "Agent zero zero seven");
        assert_eq!(spoken("in 1984"), "in nineteen eighty four");
        assert_eq!(
            spoken("1984 people"),
            "one thousand nine hundred eighty four people"
        );
        assert_eq!(spoken("the 1990s"), "the nineteen nineties");
        assert_eq!(
            spoken("call 555-1234"),
            "call five five five one two three four"
        );
        assert_eq!(spoken("pages 5-10"), "pages five to ten");
        assert_eq!(spoken("add 3/4 cup"), "add three quarters cup");
        assert_eq!(spoken("50% off"), "fifty percent off");
        assert_eq!(spoken("run 5 km"), "run five kilometers");
        assert_eq!(spoken("a 10kg bag"), "a ten kilograms bag");
    }

    #[test]
    fn currency_times_dates() {
        assert_eq!(spoken("$45"), "forty five dollars");
        assert_eq!(
            spoken("It costs $1.50"),
            "It costs one dollar and fifty cents"
        );
        assert_eq!(spoken("€20 and £5"), "twenty euros and five pounds");
        assert_eq!(spoken("$2.5 million"), "two point five million dollars");
        assert_eq!(spoken("at 3:45pm"), "at three forty five p m");
        assert_eq!(spoken("at 10:05"), "at ten oh five");
        assert_eq!(spoken("at 3 pm"), "at three p m");
        assert_eq!(
            spoken("on 12/25/2024"),
            "on december twenty fifth twenty twenty four"
        );
        assert_eq!(spoken("on 2024-03-01"), "on march first twenty twenty four");
        assert_eq!(spoken("on March 5, 2020"), "on March fifth twenty twenty");
        assert_eq!(spoken("on 5 May"), "on the fifth of may");
        assert_eq!(spoken("Jan. 3"), "january third");
    }

    #[test]
    fn abbreviations_and_acronyms() {
        assert_eq!(
            spoken("Dr. Smith lives on Oak St. in town"),
            "doctor Smith lives on Oak street in town"
        );
        assert_eq!(spoken("St. Paul"), "saint Paul");
        assert_eq!(
            spoken("apples, pears, etc. are fruit"),
            "apples pears et cetera are fruit"
        );
        assert_eq!(spoken("the FBI and NASA"), "the f b i and NASA");
        assert_eq!(spoken("an MP3 file"), "an m p three file");
        assert_eq!(spoken("Tom & Jerry"), "Tom and Jerry");
        assert_eq!(
            spoken("mail bob@example.com"),
            "mail bob at example dot com"
        );
        assert_eq!(
            spoken("I live in the U.S. Today it rains."),
            "I live in the u s | Today it rains"
        );
        assert_eq!(spoken("well-known"), "well known");
    }

    #[test]
    fn sentences_and_kinds() {
        let (s, _) = norm("Is it raining? What a day! Where is it? I think so... Maybe");
        let kinds: Vec<SentenceKind> = s.iter().map(|x| x.kind).collect();
        assert_eq!(
            kinds,
            [
                SentenceKind::Question,
                SentenceKind::Exclamation,
                SentenceKind::WhQuestion,
                SentenceKind::Continuation,
                SentenceKind::Statement
            ]
        );
        let (s, _) = norm("He said “hello.” Then he left.");
        assert_eq!(s.len(), 2);
        assert!(s.last().expect("one").paragraph_end);
    }

    #[test]
    fn unpronounceable_text_is_dropped_with_a_warning() {
        let (s, w) = norm("I love 🍕 and 東京!");
        assert_eq!(s[0].spoken(), "I love and");
        assert!(
            w.iter()
                .any(|m| m.contains("U+1F355") && m.contains("3 characters")),
            "{w:?}"
        );
        let (s, w) = norm("!!! ... ???");
        assert!(s.is_empty() && w.is_empty(), "{s:?} {w:?}");
        let (s, _) = norm("");
        assert!(s.is_empty());
        assert_eq!(spoken("café naïve Zürich"), "cafe naive Zurich");
    }
}
