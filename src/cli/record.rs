//! `talking-head record TEXT --out FILE`: renders an utterance (or a demo script) offline,
//! frame by frame, into an MP4 with its sound, a folder of PNG frames with a WAV, or a WAV.

use anyhow::bail;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use talking_head::face::Simulator;
use talking_head::record::encode::{OutputKind, Sink};
use talking_head::record::pipeline::{render_plan, FrameRenderer, Plan, RecordSettings};
use talking_head::record::progress::Progress;
use talking_head::record::script::Script;
use talking_head::render::CameraPreset;

/// Arguments of `talking-head record`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to say (or use --script / --file).
    #[arg(allow_hyphen_values = true, required_unless_present_any = ["script", "file", "text_option"])]
    text: Option<String>,
    /// The text as an option (the same as TEXT; with --audio, the recording's transcript).
    #[arg(long = "text", value_name = "TEXT", allow_hyphen_values = true, conflicts_with_all = ["text", "file", "script"])]
    text_option: Option<String>,
    /// A voice recording of the text (WAV, FLAC, MP3 or Ogg Vorbis): the face speaks it,
    /// lip-synced from the recording and its transcript, and the recording is the video's
    /// sound, untouched (the video lasts as long as the recording).
    #[arg(long, value_name = "FILE", conflicts_with = "script")]
    audio: Option<PathBuf>,
    /// The output: `.mp4` (video with sound, needs ffmpeg), a folder name without an extension
    /// (numbered PNG frames, `audio.wav` and the ffmpeg command that joins them), or `.wav`.
    #[arg(long, short = 'o', value_name = "FILE")]
    out: PathBuf,
    /// A demo script (TOML: parts with text, emotions and pauses).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["text", "file"])]
    script: Option<PathBuf>,
    /// Read the text (or SSML, EmotionML) from this file.
    #[arg(long, value_name = "FILE", conflicts_with = "text")]
    file: Option<PathBuf>,
    /// The emotion: a word, `a=..,e=..[,p=..]` or `r=..,w=..`; with --audio, `auto` estimates
    /// it from the speaker's pitch and tempo.
    #[arg(long, allow_hyphen_values = true)]
    emotion: Option<String>,
    /// The voice: kal (default), ked, formant, formant-low, formant-high.
    #[arg(long)]
    voice: Option<String>,
    /// How the text is marked up: text (default), ssml or emotionml.
    #[arg(long, default_value = "text")]
    input: String,
    /// Frame size.
    #[arg(long, default_value = "1280x720", value_name = "WxH")]
    size: String,
    /// Frames per second.
    #[arg(long, default_value_t = 30)]
    fps: u32,
    /// The camera: front, three-quarter or profile.
    #[arg(long, default_value = "front")]
    camera: String,
    /// A flat background: `#rrggbb` or black, white, grey, green, blue (default: the studio
    /// gradient).
    #[arg(long)]
    background: Option<String>,
    /// Quality tier: high (the full look; the default, since a video is made once and watched
    /// many times), balanced, fast, or auto (fast on a software renderer, high on a GPU).
    /// Each tier gives the same frames every time.
    #[arg(long, default_value = "high", value_name = "TIER")]
    quality: String,
    /// Seed of the random behaviour (blinks, glances); the same seed gives the same video.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// No progress line.
    #[arg(long)]
    quiet: bool,
}

/// A background colour as sRGB in [0, 1].
pub fn parse_colour(s: &str) -> anyhow::Result<[f32; 3]> {
    let named = match s.trim().to_ascii_lowercase().as_str() {
        "black" => Some("000000"),
        "white" => Some("ffffff"),
        "grey" | "gray" => Some("808080"),
        "green" => Some("00b140"),
        "blue" => Some("0047bb"),
        _ => None,
    };
    let hex = named.unwrap_or_else(|| s.trim().trim_start_matches('#'));
    let bad = || {
        anyhow::anyhow!(
            "--background `{s}` is not a colour: use #rrggbb or black, white, grey, green, blue"
        )
    };
    if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let channel = |i: usize| -> anyhow::Result<f32> {
        let v = u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad())?;
        Ok(f32::from(v) / 255.0)
    };
    Ok([channel(0)?, channel(2)?, channel(4)?])
}

pub fn run(args: Args) -> anyhow::Result<()> {
    // Everything the user typed is checked before any work starts.
    let (width, height) = super::parse_size(&args.size, "1280x720")?;
    let camera: CameraPreset = args.camera.parse()?;
    let background = args.background.as_deref().map(parse_colour).transpose()?;
    let settings = RecordSettings {
        width,
        height,
        fps: args.fps,
        camera,
        background,
        voice: args.voice.clone(),
        seed: args.seed,
        quality: args.quality.parse()?,
        ..RecordSettings::default()
    };
    settings.validate()?;
    let kind = OutputKind::for_path(&args.out)?;
    talking_head::record::encode::check_destination(&args.out)?;
    if kind == OutputKind::Mp4 && !talking_head::record::encode::ffmpeg_available() {
        return Err(talking_head::record::RecordError::NoFfmpeg {
            program: talking_head::record::encode::ffmpeg_program()
                .display()
                .to_string(),
        }
        .into());
    }
    if !matches!(args.input.as_str(), "text" | "ssml" | "emotionml") {
        bail!(
            "--input `{}` is not one of text, ssml, emotionml",
            args.input
        );
    }
    let model = super::emotion_model()?;
    if let Some(audio) = &args.audio {
        let text = super::say::read_text(
            args.text.as_deref().or(args.text_option.as_deref()),
            args.file.as_deref(),
        )?;
        return record_recording(&args, &settings, &model, audio, &text);
    }
    if let Some(e) = &args.emotion {
        if e.trim() == "auto" {
            bail!("--emotion auto reads the emotion from a recording: give one with --audio FILE");
        }
        model.parse_point(e)?;
    }
    let script = match (&args.script, &args.file, &args.text) {
        (Some(path), _, _) => {
            let mut s = Script::load(path)?;
            if args.emotion.is_some() {
                s.emotion = args.emotion.clone();
            }
            s
        }
        (None, Some(path), _) => {
            let text = talking_head::limits::read_text_file(path)?;
            Script::single(&text, &args.input, args.emotion.as_deref())
        }
        (None, None, Some(text)) => {
            let text = super::say::read_text(Some(text), None)?;
            Script::single(&text, &args.input, args.emotion.as_deref())
        }
        (None, None, None) => bail!("nothing to record: give a TEXT, --file or --script"),
    };

    let interrupted = on_interrupt();
    let plan = Plan::new(&script, &settings, &model)?;
    render(&args, &settings, &plan, &interrupted)
}

/// `record --audio`: the face speaks a voice recording; the recording is the sound.
fn record_recording(
    args: &Args,
    settings: &RecordSettings,
    model: &talking_head::emotion::EmotionModel,
    audio: &std::path::Path,
    text: &str,
) -> anyhow::Result<()> {
    let interrupted = on_interrupt();
    let voice = settings
        .voice
        .as_deref()
        .unwrap_or(talking_head::speech::voice::DEFAULT_VOICE);
    let mut spoken = super::recording::speak_recording(audio, text, voice)?;
    let emotion = super::recording::recording_emotion(args.emotion.as_deref(), model, &spoken)?;
    spoken.alignment.show_emotion(emotion);
    let mono = spoken.recording.mono();
    let utterance =
        talking_head::animation::Utterance::new(&spoken.alignment.documents, mono.sample_rate);
    let plan = Plan::for_recording(&utterance, mono, audio, emotion, settings, model)?;
    render(args, settings, &plan, &interrupted)
}

/// Renders a plan into the output named by `--out`.
fn render(
    args: &Args,
    settings: &RecordSettings,
    plan: &Plan,
    interrupted: &Arc<AtomicBool>,
) -> anyhow::Result<()> {
    let (width, height) = (settings.width, settings.height);
    if interrupted.load(Ordering::SeqCst) {
        return Err(talking_head::record::RecordError::Cancelled.into());
    }
    for n in &plan.notes {
        eprintln!("note: {n}");
    }
    let sink = Sink::open_with_soundtrack(
        &args.out,
        width,
        height,
        settings.fps,
        &plan.audio,
        plan.soundtrack.as_deref(),
    )?;
    if !sink.wants_frames() {
        sink.finish()?;
        outln!(
            "wrote {} ({:.2} s of audio)",
            args.out.display(),
            plan.duration_ms / 1000.0
        );
        return Ok(());
    }
    let head = Arc::new(super::head_model(None)?);
    let mut sim = Simulator::new(head.clone())?;
    let mut frames = FrameRenderer::new(head, settings)?;
    let total = plan.frame_count(settings.fps);
    let mut progress = Progress::new(total, args.quiet);
    let (report, note) = render_plan(
        plan,
        settings,
        &mut sim,
        &mut frames,
        sink,
        &mut progress,
        &|| interrupted.load(Ordering::SeqCst),
    )?;
    let t = report.timing;
    let loop_s = t.frames.as_secs_f64().max(1e-9);
    outln!(
        "wrote {} ({} frames at {} fps, {:.2} s, {}x{}, {} quality, rendered on {}); {:.1} frames rendered a second; busy: simulation {:.1} s, rendering and readback {:.1} s, encoding {:.1} s (overlapping, in {:.1} s)",
        args.out.display(),
        report.frames,
        settings.fps,
        report.audio_s,
        width,
        height,
        frames.quality(),
        report.adapter,
        report.frames as f64 / loop_s,
        t.simulate.as_secs_f64(),
        t.render.as_secs_f64(),
        t.encode.as_secs_f64(),
        loop_s,
    );
    if let Some(n) = note {
        outln!("{n}");
    }
    Ok(())
}

/// A flag that Ctrl-C (SIGINT, SIGTERM) sets, so that an interrupted recording stops between
/// frames and removes its partial output. A second Ctrl-C ends the program at once.
fn on_interrupt() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let seen = flag.clone();
    let installed = ctrlc::set_handler(move || {
        if seen.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: stopping after this frame and removing the partial output");
    });
    if let Err(e) = installed {
        eprintln!("note: an interrupted recording may leave a hidden partial file: {e}");
    }
    flag
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_parse_and_bad_ones_are_explained() {
        assert_eq!(parse_colour("#ff0000").expect("red"), [1.0, 0.0, 0.0]);
        assert_eq!(parse_colour("black").expect("black"), [0.0, 0.0, 0.0]);
        assert!(parse_colour("#ff00").is_err());
        assert!(parse_colour("mauve")
            .expect_err("unknown")
            .to_string()
            .contains("#rrggbb"));
    }
}
