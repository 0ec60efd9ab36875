//! The first stage: input in one of four forms becomes a [`Markup`], a flat run of text
//! pieces, each with the markup in force (its emotion and prosody settings, emphasis).
//!
//! - plain text, with an inline form for several emotions: `{joy}` (any emotion as
//!   `talking-head expression` takes it: a word, `a=..,e=..[,p=..]`, `r=..,w=..`) switches the
//!   emotion from there on and `{}` returns to the base emotion; a blank line starts a new
//!   paragraph;
//! - SSML 1.1 (`speak p s prosody break emphasis say-as sub phoneme`, plus `voice`, `lang`,
//!   `audio`, `mark`, `token`/`w` and EmotionML `emotion` elements embedded in it);
//! - EmotionML 1.0 (`emotion` with `category` and `dimension`; the text inside an emotion is
//!   spoken with it);
//! - MaryXML is read by [`crate::speech::maryxml`] instead.
//!
//! Main types: [`InputFormat`], [`Markup`], [`Piece`], [`Context`]; entry point [`parse`].
//!
//! ```
//! use talking_head::emotion::{EmotionModel, EmotionPoint};
//! use talking_head::speech::input::{parse, InputFormat, Piece};
//! let model = EmotionModel::builtin().unwrap();
//! let m = parse("Hello {joy} world {}again", InputFormat::Text, &model.lexicon, &EmotionPoint::NEUTRAL).unwrap();
//! let emotions: Vec<f64> = m.pieces.iter().filter(|p| matches!(p.piece, Piece::Text { .. }))
//!     .map(|p| p.context.emotion().activation).collect();
//! assert_eq!(emotions, [0.0, 17.3, 0.0]);
//! ```

pub mod emotionml;
pub mod ssml;

use super::document::ProsodyChain;
use super::emotion_prosody::EmotionRules;
use super::error::{PositionCursor, SpeechError};
use super::settings::{ProsodyAttrs, Settings};
use crate::emotion::{EmotionPoint, EmotionSpec, Lexicon};
use std::sync::Arc;

/// The form of the input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum InputFormat {
    /// Plain text (with inline `{emotion}` switches).
    #[default]
    Text,
    /// SSML 1.1.
    Ssml,
    /// EmotionML 1.0.
    EmotionMl,
    /// MaryXML (a document to speak as it is, or to complete).
    MaryXml,
}

impl std::str::FromStr for InputFormat {
    type Err = SpeechError;
    fn from_str(s: &str) -> Result<Self, SpeechError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "text" | "plain" | "txt" => Ok(InputFormat::Text),
            "ssml" => Ok(InputFormat::Ssml),
            "emotionml" | "emotion-ml" => Ok(InputFormat::EmotionMl),
            "maryxml" | "mary" => Ok(InputFormat::MaryXml),
            other => Err(SpeechError::BadValue(format!(
                "unknown input format `{other}`; use text, ssml, emotionml or maryxml"
            ))),
        }
    }
}

impl InputFormat {
    /// The form of an input by its root element: `speak` is SSML, `emotionml` EmotionML,
    /// `maryxml` MaryXML (an XML declaration, comments and a doctype before it are skipped);
    /// anything else, markup-like or not, is plain text.
    ///
    /// ```
    /// use talking_head::speech::input::InputFormat;
    /// assert_eq!(InputFormat::detect("<speak>Hi</speak>"), InputFormat::Ssml);
    /// assert_eq!(InputFormat::detect("Hi <b>there</b>"), InputFormat::Text);
    /// ```
    pub fn detect(text: &str) -> InputFormat {
        let t = text.trim_start_matches('\u{feff}').trim_start();
        if !t.starts_with('<') {
            return InputFormat::Text;
        }
        // Skip the XML declaration, comments and doctype; look at the first element's name.
        let mut rest = t;
        loop {
            rest = rest.trim_start();
            if let Some(r) = rest.strip_prefix("<?") {
                rest = r.split_once("?>").map_or("", |x| x.1);
            } else if let Some(r) = rest.strip_prefix("<!--") {
                rest = r.split_once("-->").map_or("", |x| x.1);
            } else if let Some(r) = rest.strip_prefix("<!") {
                rest = r.split_once('>').map_or("", |x| x.1);
            } else {
                break;
            }
        }
        let name: String = rest
            .trim_start_matches('<')
            .chars()
            .take_while(|c| c.is_alphanumeric() || matches!(c, ':' | '-' | '_'))
            .collect();
        match name
            .rsplit(':')
            .next()
            .unwrap_or("")
            .to_ascii_lowercase()
            .as_str()
        {
            "maryxml" => InputFormat::MaryXml,
            "speak" => InputFormat::Ssml,
            "emotionml" => InputFormat::EmotionMl,
            _ => InputFormat::Text,
        }
    }
}

/// The markup in force for a piece of text.
#[derive(Debug, Clone, PartialEq)]
pub struct Context {
    /// The `prosody` chain: the emotion's settings first, then markup's.
    pub prosody: ProsodyChain,
    /// `Some(true)`: accent these words; `Some(false)`: never accent them.
    pub emphasis: Option<bool>,
}

impl Context {
    /// The context of an emotion with no other markup.
    pub fn of_emotion(rules: &EmotionRules, point: &EmotionPoint) -> Self {
        Context {
            prosody: Arc::new(vec![rules.prosody(point)]),
            emphasis: None,
        }
    }

    /// The emotion in force.
    pub fn emotion(&self) -> EmotionPoint {
        Settings::of(&self.prosody).emotion
    }

    /// This context with one more `prosody` element inside.
    pub fn with_prosody(&self, attrs: ProsodyAttrs) -> Self {
        let mut chain = (*self.prosody).clone();
        chain.push(attrs);
        Context {
            prosody: Arc::new(chain),
            emphasis: self.emphasis,
        }
    }

    /// This context with another emotion (its settings replace the first element).
    pub fn with_emotion(&self, rules: &EmotionRules, point: &EmotionPoint) -> Self {
        let mut chain = (*self.prosody).clone();
        let e = rules.prosody(point);
        match chain.first_mut() {
            Some(first) if first.emotion.is_some() => *first = e,
            _ => chain.insert(0, e),
        }
        Context {
            prosody: Arc::new(chain),
            emphasis: self.emphasis,
        }
    }
}

/// One piece of input.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// Text to tokenise and normalise.
    Text {
        /// The text.
        text: String,
        /// Byte offset in the source.
        offset: usize,
    },
    /// SSML `say-as`: text with a reading.
    SayAs {
        /// The text.
        text: String,
        /// `interpret-as` (characters, cardinal, ordinal, digits, date, time, telephone, …).
        interpret_as: String,
        /// `format` (for dates: mdy, dmy, ymd, …).
        format: Option<String>,
        /// Byte offset in the source.
        offset: usize,
    },
    /// SSML `phoneme`: text with a given pronunciation.
    Phoneme {
        /// The written text.
        text: String,
        /// `alphabet` (ipa, x-sampa/sampa, x-arpabet/arpabet).
        alphabet: String,
        /// `ph`.
        ph: String,
        /// Byte offset in the source.
        offset: usize,
    },
    /// A pause asked for: break index (0 means "no break here") and duration.
    Break {
        /// MARY break index 0-6 (SSML strength none … x-strong).
        breakindex: u8,
        /// Explicit duration in ms.
        time_ms: Option<f64>,
    },
    /// A paragraph ends here.
    ParagraphEnd,
    /// A sentence ends here (SSML `s`, `p`).
    SentenceEnd,
}

/// A piece with its context.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkedPiece {
    /// The piece.
    pub piece: Piece,
    /// The markup in force.
    pub context: Arc<Context>,
}

/// The parsed input.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Markup {
    /// The pieces in order.
    pub pieces: Vec<MarkedPiece>,
    /// Problems that did not stop parsing.
    pub warnings: Vec<String>,
}

impl Markup {
    pub(crate) fn push(&mut self, piece: Piece, context: &Arc<Context>) {
        // Join neighbouring text with the same context, so tokens are not split at markup
        // that changes nothing.
        if let (
            Piece::Text { text, .. },
            Some(MarkedPiece {
                piece: Piece::Text { text: prev, .. },
                context: c,
            }),
        ) = (&piece, self.pieces.last_mut())
        {
            if Arc::ptr_eq(c, context) || **c == **context {
                prev.push_str(text);
                return;
            }
        }
        self.pieces.push(MarkedPiece {
            piece,
            context: Arc::clone(context),
        });
    }
}

/// Parses input of a format (not MaryXML) with a base emotion. Emotion words are resolved
/// through `lexicon`.
pub fn parse(
    text: &str,
    format: InputFormat,
    lexicon: &Lexicon,
    base: &EmotionPoint,
) -> Result<Markup, SpeechError> {
    let rules = EmotionRules::builtin()?;
    let base_ctx = Arc::new(Context::of_emotion(rules, base));
    match format {
        InputFormat::Text => parse_plain(text, lexicon, rules, &base_ctx),
        InputFormat::Ssml => ssml::parse(text, lexicon, rules, &base_ctx),
        InputFormat::EmotionMl => emotionml::parse(text, lexicon, rules, &base_ctx),
        InputFormat::MaryXml => Err(SpeechError::BadValue(
            "MaryXML is read with speech::maryxml::read, not as markup".into(),
        )),
    }
}

/// Plain text: `{emotion}` switches, blank lines between paragraphs.
fn parse_plain(
    text: &str,
    lexicon: &Lexicon,
    rules: &EmotionRules,
    base: &Arc<Context>,
) -> Result<Markup, SpeechError> {
    let mut m = Markup::default();
    let mut ctx = Arc::clone(base);
    let mut pos = 0usize;
    let mut start = 0usize;
    let bytes = text.as_bytes();
    // Where paragraphs start: the first non-blank line after one or more blank lines.
    let mut breaks: Vec<usize> = Vec::new();
    let (mut offset, mut seen, mut blank_run) = (0usize, false, false);
    for line in text.split_inclusive('\n') {
        if line.trim().is_empty() {
            blank_run |= seen;
        } else {
            if blank_run {
                breaks.push(offset);
                blank_run = false;
            }
            seen = true;
        }
        offset += line.len();
    }
    let mut next_break = 0usize;
    let mut positions = PositionCursor::new(text);
    let mut flush = |m: &mut Markup, ctx: &Arc<Context>, from: usize, to: usize| {
        let mut from = from;
        while next_break < breaks.len() && breaks[next_break] < to {
            let b = breaks[next_break].max(from);
            if b > from {
                m.push(
                    Piece::Text {
                        text: text[from..b].to_string(),
                        offset: from,
                    },
                    ctx,
                );
            }
            m.push(Piece::ParagraphEnd, ctx);
            from = b;
            next_break += 1;
        }
        if to > from {
            m.push(
                Piece::Text {
                    text: text[from..to].to_string(),
                    offset: from,
                },
                ctx,
            );
        }
    };
    while pos < bytes.len() {
        if bytes[pos] == b'{' {
            // A switch is at most 80 bytes long: look no further for its end (so a text of
            // many `{` takes linear time).
            let window = &bytes[pos + 1..(pos + 82).min(bytes.len())];
            if let Some(len) = window.iter().position(|&b| b == b'}') {
                let inner = &text[pos + 1..pos + 1 + len];
                if inner.len() <= 80 && !inner.contains(['{', '\n']) {
                    flush(&mut m, &ctx, start, pos);
                    let at = positions.at(pos);
                    if inner.trim().is_empty() {
                        ctx = Arc::clone(base);
                    } else {
                        let point = inner
                            .parse::<EmotionSpec>()
                            .and_then(|s| s.resolve(lexicon))
                            .map_err(|source| SpeechError::Emotion {
                                context: format!("inline emotion `{{{inner}}}` at {at}"),
                                source,
                            })?;
                        ctx = Arc::new(base.with_emotion(rules, &point));
                    }
                    pos += len + 2;
                    start = pos;
                    continue;
                }
            }
        }
        pos += 1;
    }
    flush(&mut m, &ctx, start, text.len());
    Ok(m)
}

#[cfg(test)]
mod tests {
    #[test]
    fn markup_is_recognised_by_its_root_element() {
        assert_eq!(InputFormat::detect("Hello there."), InputFormat::Text);
        assert_eq!(
            InputFormat::detect("  <speak version=\"1.1\">Hi</speak>"),
            InputFormat::Ssml
        );
        assert_eq!(
            InputFormat::detect("<?xml version=\"1.0\"?>\n<!-- x -->\n<maryxml xmlns=\"http://mary.dfki.de/2002/MaryXML\">"),
            InputFormat::MaryXml
        );
        assert_eq!(
            InputFormat::detect("<emo:emotionml xmlns:emo=\"x\">"),
            InputFormat::EmotionMl
        );
        assert_eq!(InputFormat::detect("<b>bold</b> text"), InputFormat::Text);
    }

    use super::*;
    use crate::emotion::EmotionModel;

    fn plain(s: &str) -> Result<Markup, SpeechError> {
        let model = EmotionModel::builtin().expect("model");
        parse(s, InputFormat::Text, &model.lexicon, &EmotionPoint::NEUTRAL)
    }

    fn texts(m: &Markup) -> Vec<String> {
        m.pieces
            .iter()
            .map(|p| match &p.piece {
                Piece::Text { text, .. } => text.clone(),
                Piece::ParagraphEnd => "¶".into(),
                other => format!("{other:?}"),
            })
            .collect()
    }

    #[test]
    fn inline_emotions_make_spans() {
        let m = plain("I won! {a=80,e=60} Really {sadness}but then{} nothing.").expect("parses");
        assert_eq!(texts(&m), ["I won! ", " Really ", "but then", " nothing."]);
        let a: Vec<f64> = m
            .pieces
            .iter()
            .map(|p| p.context.emotion().activation)
            .collect();
        assert_eq!(a[0], 0.0);
        assert_eq!(a[1], 80.0);
        assert!(a[2] < 0.0);
        assert_eq!(a[3], 0.0);
    }

    #[test]
    fn bad_inline_emotion_says_where() {
        let err = plain("Hello\nthere {jyo} you")
            .expect_err("unknown")
            .to_string();
        assert!(
            err.contains("line 2, column 7") && err.contains("joy"),
            "{err}"
        );
        // Braces that are not a switch stay text.
        let m = plain("a { b").expect("parses");
        assert_eq!(texts(&m), ["a { b"]);
    }

    #[test]
    fn blank_lines_make_paragraphs() {
        let m = plain("One.\nStill one.\n\n  \nTwo.").expect("parses");
        assert_eq!(texts(&m), ["One.\nStill one.\n\n  \n", "¶", "Two."]);
        assert!(texts(&plain("").expect("empty")).is_empty());
    }

    #[test]
    fn formats_by_name() {
        assert_eq!(
            "SSML".parse::<InputFormat>().expect("ssml"),
            InputFormat::Ssml
        );
        assert!("html".parse::<InputFormat>().is_err());
    }
}
