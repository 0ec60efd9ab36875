//! The input arguments that `say`, `animate`, `maryxml` and `record` share: TEXT (or `-` for
//! standard input), `--file`, `--emotion`, `--input` and `--voice`, flattened into each
//! command's arguments ([`InputArgs`]), and what the commands make of them: the text read with
//! the input bounds, the input's format, the emotion and the voice.
//!
//! What differs between the commands is said in their own arguments: which other arguments
//! may stand in for TEXT (`record --script`, `--text` with `--audio`), and `--input`'s default
//! (`text` for `maryxml` and `record`, whose inputs are typed by hand or written for them).

use anyhow::bail;
use std::path::{Path, PathBuf};
use talking_head::emotion::{EmotionModel, EmotionPoint};
use talking_head::limits;
use talking_head::speech::input::InputFormat;

/// What the input is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Input {
    /// Markup recognised by its root element, anything else text.
    Auto,
    /// Plain text; `{joy}` switches the emotion inline.
    #[value(alias = "plain", alias = "txt")]
    Text,
    /// SSML 1.1.
    Ssml,
    /// EmotionML 1.0.
    #[value(alias = "emotion-ml")]
    Emotionml,
    /// A MaryXML document, spoken as it is.
    #[value(alias = "mary")]
    Maryxml,
}

impl Input {
    /// The format of `text` given as this input.
    pub fn format(self, text: &str) -> InputFormat {
        match self {
            Input::Auto => InputFormat::detect(text),
            Input::Text => InputFormat::Text,
            Input::Ssml => InputFormat::Ssml,
            Input::Emotionml => InputFormat::EmotionMl,
            Input::Maryxml => InputFormat::MaryXml,
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default()
    }
}

/// Reads `--input` (any case, with the formats' other names): an unknown one is refused with
/// the known ones named, on one line.
fn parse_input(s: &str) -> Result<Input, String> {
    <Input as clap::ValueEnum>::from_str(s.trim(), true).map_err(|_| {
        let known: Vec<String> = <Input as clap::ValueEnum>::value_variants()
            .iter()
            .map(|v| v.name())
            .collect();
        format!(
            "unknown input format `{s}`; use {}",
            known.join(", ").replacen(", maryxml", " or maryxml", 1)
        )
    })
}

/// TEXT, `--file`, `--emotion`, `--input` and `--voice`.
#[derive(Debug, clap::Args)]
pub struct InputArgs {
    /// The text to speak, or `-` to read it from standard input.
    #[arg(allow_hyphen_values = true)]
    pub text: Option<String>,
    /// Read the input from this file instead (a text, SSML, EmotionML or MaryXML document).
    #[arg(long, value_name = "FILE", conflicts_with = "text")]
    pub file: Option<PathBuf>,
    /// The emotion: a word (`upset`), coordinates (`a=25,e=-50[,p=10]`) or the disc's polar
    /// form (`r=55.9,w=296.6`). Markup may change it; MaryXML input keeps its own.
    #[arg(long, allow_hyphen_values = true)]
    pub emotion: Option<String>,
    /// What the input is: `auto` (markup is recognised by its root element, anything else is
    /// text), `text` (`{joy}` switches the emotion inline), `ssml`, `emotionml` or `maryxml`.
    #[arg(long, value_parser = parse_input, default_value = "auto")]
    pub input: Input,
    /// The voice: `kal` (default) or `ked` (diphone voices, from Debian's Festvox packages), or
    /// `formant`, `formant-low`, `formant-high` (our formant synthesizer, no data needed).
    #[arg(long)]
    pub voice: Option<String>,
}

impl InputArgs {
    /// The input text: `--file`'s contents, standard input for `-`, or TEXT (else `stand_in`,
    /// an argument that may stand in for it); each at most `limits::MAX_INPUT_BYTES`.
    pub fn read(&self, stand_in: Option<&str>) -> anyhow::Result<String> {
        read_text(self.text.as_deref().or(stand_in), self.file.as_deref())
    }

    /// The voice named, or the default one.
    pub fn voice(&self) -> &str {
        self.voice
            .as_deref()
            .unwrap_or(talking_head::speech::voice::DEFAULT_VOICE)
    }

    /// The emotion given (neutral without one), read with `model` or, when none is given, the
    /// built-in model loaded only if needed. A MaryXML document keeps its own emotion, which
    /// a warning says.
    pub fn emotion_point(
        &self,
        format: InputFormat,
        model: Option<&EmotionModel>,
    ) -> anyhow::Result<EmotionPoint> {
        if format == InputFormat::MaryXml && self.emotion.is_some() {
            eprintln!("warning: a MaryXML document keeps its own emotion; --emotion is not used");
        }
        Ok(match (&self.emotion, model) {
            (Some(spec), Some(model)) => model.parse_point(spec)?,
            (Some(spec), None) => super::emotion_model()?.parse_point(spec)?,
            (None, _) => EmotionPoint::NEUTRAL,
        })
    }

    /// Refuses `--emotion auto` where there is no recording to read it from.
    pub fn refuse_auto_emotion(&self) -> anyhow::Result<()> {
        if self.emotion.as_deref().map(str::trim) == Some("auto") {
            bail!("--emotion auto reads the emotion from a recording: give one with --audio FILE");
        }
        Ok(())
    }
}

/// The input text: a file's contents, standard input for `-`, or the text itself; each at
/// most `limits::MAX_INPUT_BYTES`, read with that bound.
pub(crate) fn read_text(text: Option<&str>, file: Option<&Path>) -> anyhow::Result<String> {
    if let Some(path) = file {
        return Ok(limits::read_text_file(path)?);
    }
    match text {
        Some("-") => Ok(limits::read_stdin_text()?),
        Some(t) => {
            limits::check_text_size(t, "the TEXT argument")?;
            Ok(t.to_string())
        }
        None => bail!("give a TEXT to say, or --file"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_formats_are_read_by_any_of_their_names() {
        assert_eq!(parse_input("auto"), Ok(Input::Auto));
        assert_eq!(parse_input(" SSML "), Ok(Input::Ssml));
        assert_eq!(parse_input("plain"), Ok(Input::Text));
        assert_eq!(parse_input("emotion-ml"), Ok(Input::Emotionml));
        assert_eq!(parse_input("mary"), Ok(Input::Maryxml));
        let e = parse_input("html").expect_err("unknown");
        assert_eq!(
            e,
            "unknown input format `html`; use auto, text, ssml, emotionml or maryxml"
        );
        assert_eq!(Input::Auto.format("<speak>Hi</speak>"), InputFormat::Ssml);
        assert_eq!(Input::Text.format("<speak>Hi</speak>"), InputFormat::Text);
    }
}
