//! `talking-head maryxml TEXT`: the front end's MaryXML document for a text, SSML, EmotionML
//! or MaryXML input, with an emotion and a voice.

use talking_head::emotion::EmotionPoint;
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::maryxml;
use talking_head::speech::voice::VoiceProsody;

/// Arguments of `talking-head maryxml`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The text to speak, or `-` to read it from standard input.
    #[arg(allow_hyphen_values = true)]
    text: String,
    /// The emotion: a word (`upset`), coordinates (`a=25,e=-50[,p=10]`) or the disc's polar
    /// form (`r=55.9,w=296.6`). Markup may change it; MaryXML input keeps its own.
    #[arg(long, allow_hyphen_values = true)]
    emotion: Option<String>,
    /// What TEXT is: `text` (default; `{joy}` switches the emotion inline), `ssml`,
    /// `emotionml` or `maryxml`.
    #[arg(long, default_value = "text")]
    input: String,
    /// The voice whose pitch lines are used: `kal` (default) or `ked`.
    #[arg(long, default_value = talking_head::speech::voice::DEFAULT_VOICE)]
    voice: String,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let format: InputFormat = args.input.parse()?;
    let text = super::say::read_text(Some(&args.text), None)?;
    let voice = VoiceProsody::builtin(&args.voice)?;
    if format == InputFormat::MaryXml && args.emotion.is_some() {
        eprintln!("warning: a MaryXML document keeps its own emotion; --emotion is not used");
    }
    let emotion = match &args.emotion {
        Some(spec) => super::emotion_model()?.parse_point(spec)?,
        None => EmotionPoint::NEUTRAL,
    };
    let frontend = Frontend::shared()?;
    let doc = frontend.process(&text, format, &emotion, &voice)?;
    for w in &doc.warnings {
        super::warn(w);
    }
    out!("{}", maryxml::write(&doc)?);
    Ok(())
}
