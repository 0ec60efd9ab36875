//! `talking-head maryxml TEXT`: the front end's MaryXML document for a text, SSML, EmotionML
//! or MaryXML input (TEXT, `-` for standard input, or `--file`), with an emotion and a voice
//! whose pitch lines are used.

use super::input::InputArgs;
use talking_head::speech::frontend::Frontend;
use talking_head::speech::maryxml;
use talking_head::speech::voice::VoiceProsody;

/// Arguments of `talking-head maryxml`.
#[derive(Debug, clap::Args)]
#[command(
    mut_arg("text", |a| a.required_unless_present("file")),
    mut_arg("input", |a| a.default_value("text")),
)]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let input = &args.input;
    let text = input.read(None)?;
    let format = input.input.format(&text);
    let voice = VoiceProsody::builtin(input.voice())?;
    let emotion = input.emotion_point(format, None)?;
    let frontend = Frontend::shared()?;
    let doc = frontend.process(&text, format, &emotion, &voice)?;
    for w in &doc.warnings {
        super::warn(w);
    }
    out!("{}", maryxml::write(&doc)?);
    Ok(())
}
