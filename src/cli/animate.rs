//! `talking-head animate TEXT`: prints the face's time-line for an input — one frame per 25 ms
//! simulation step with the phone under way and every control — as a table or as JSON, for
//! tests and for users who drive another renderer.
//!
//! Each frame also carries what the face simulation makes of it: the frames' controls drive
//! `face::sim` one 25 ms step each from rest, and the state the step ends in gives `lip_gap_mm`
//! (the distance between the landmarks `upper_lip_mid` and `lower_lip_mid`), `jaw_drop_mm` (how
//! far the `chin` landmark has come down from rest) and `jaw_open` (the mandible's opening as
//! the simulation applied it, 0-1). Every number of a frame belongs to its `t_ms`: the step
//! that frame's controls drive ends at `t_ms`, and the simulated state carries that time
//! (its `time_s`), so the skin of a frame is the face at `t_ms`, as the video and the window
//! show it then. (The lip-sync controls of a frame lead the sound by the face's response time,
//! `[channels]` in `assets/visemes.toml`, so that the skin meets it.)
//!
//! With `--audio FILE` the face speaks a voice recording instead of our voice: the text (TEXT,
//! `--text` or `--file`) is its transcript, the recording is aligned with it
//! (`talking_head::align`), and the time-line is on the recording's own sample grid, with the
//! speaker's accents and phrase ends; `--emotion auto` estimates the speaker's activation.
//!
//! Otherwise the input is read exactly as `say` reads it (same TEXT, `--file`, `--emotion`, `--input`,
//! `--voice`) and timed sentence by sentence on the voice's sample grid, so `say --wav` with
//! the same arguments writes the audio this time-line belongs to, sample-aligned.

use anyhow::Context;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use talking_head::animation::{AnimationConfig, Animator, Timeline, Utterance};
use talking_head::controls::Control;
use talking_head::emotion::EmotionPoint;
use talking_head::face::{HeadModel, Simulator};
use talking_head::speech::input::InputFormat;
use talking_head::speech::synth::diphone::DiphoneVoice;
use talking_head::speech::synth::Synthesizer;
use talking_head::speech::voice::VoiceProsody;

/// The sample rate of the built-in diphone voices, used when their data is not installed.
const DIPHONE_RATE: u32 = 16_000;

/// Arguments of `talking-head animate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The text, or `-` to read it from standard input.
    #[arg(allow_hyphen_values = true, required_unless_present_any = ["file", "text_option"])]
    text: Option<String>,
    /// The text as an option (the same as TEXT; with --audio, the recording's transcript).
    #[arg(long = "text", value_name = "TEXT", allow_hyphen_values = true, conflicts_with_all = ["text", "file"])]
    text_option: Option<String>,
    /// Read the input from this file instead (a text, SSML, EmotionML or MaryXML document).
    #[arg(long, conflicts_with = "text")]
    file: Option<PathBuf>,
    /// A voice recording of the text (WAV, FLAC, MP3 or Ogg Vorbis) that the face speaks
    /// instead of our voice, lip-synced from the recording and its transcript.
    #[arg(long, value_name = "FILE")]
    audio: Option<PathBuf>,
    /// The emotion (a word, `a=25,e=-50[,p=10]` or `r=55.9,w=296.6`); also the idle emotion
    /// before and after speech. Markup may change it; MaryXML input keeps its own. With
    /// --audio, `auto` estimates it from the speaker's pitch and tempo.
    #[arg(long, allow_hyphen_values = true)]
    emotion: Option<String>,
    /// What the input is: `auto` (default), `text`, `ssml`, `emotionml` or `maryxml`.
    #[arg(long, default_value = "auto")]
    input: String,
    /// The voice whose timing and sample rate the time-line follows: `kal` (default) or `ked`.
    #[arg(long, default_value = talking_head::speech::voice::DEFAULT_VOICE)]
    voice: String,
    /// The seed of blinks, nods and glances (the same seed gives the same time-line).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print JSON: `step_ms`, `audio_ms`, `sample_rate`, `samples` and `frames` (`t_ms`,
    /// `phone`, `controls`, and from the simulated skin `lip_gap_mm`, `jaw_drop_mm`,
    /// `jaw_open`).
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JsonFrame<'a> {
    t_ms: f64,
    phone: Option<&'a str>,
    controls: BTreeMap<&'static str, f32>,
    lip_gap_mm: f32,
    jaw_drop_mm: f32,
    jaw_open: f32,
}

/// What the simulated skin does in one frame.
#[derive(Debug, Clone, Copy)]
struct Skin {
    /// The time the state represents (the end of its step), ms.
    t_ms: f64,
    lip_gap_mm: f32,
    jaw_drop_mm: f32,
    jaw_open: f32,
}

/// Plays the frames through the face simulation from rest, one step each.
fn simulate(timeline: &Timeline) -> anyhow::Result<Vec<Skin>> {
    let head = std::sync::Arc::new(HeadModel::builtin().context("cannot build the head")?);
    let mut sim = Simulator::new(head.clone()).context("cannot set up the face simulation")?;
    let mut state = sim.rest_state();
    let landmark = |state: &talking_head::face::FaceState, name: &str| {
        state
            .landmark(&head, name)
            .with_context(|| format!("the head has no landmark `{name}`"))
    };
    let chin_rest = landmark(&state, "chin")?;
    if (sim.dt() * 1000.0 - timeline.step_ms).abs() > 1e-9 {
        anyhow::bail!(
            "the face simulation steps {} ms at a time, the time-line {} ms",
            sim.dt() * 1000.0,
            timeline.step_ms
        );
    }
    // The rest state is the face one step before the first frame; each step ends at its frame.
    if let Some(first) = timeline.frames.first() {
        state.time_s = (first.t_ms - timeline.step_ms) / 1000.0;
    }
    let mut out = Vec::with_capacity(timeline.frames.len());
    for f in &timeline.frames {
        sim.step(&mut state, &f.controls);
        let gap = landmark(&state, "upper_lip_mid")?.distance(landmark(&state, "lower_lip_mid")?);
        out.push(Skin {
            // In whole microseconds: the sum of steps carries rounding noise.
            t_ms: (state.time_s * 1e6).round() / 1e3,
            lip_gap_mm: gap * 1000.0,
            jaw_drop_mm: (chin_rest.y - landmark(&state, "chin")?.y) * 1000.0,
            jaw_open: state.controls.get(Control::JawOpen),
        });
    }
    Ok(out)
}

#[derive(Serialize)]
struct JsonTimeline<'a> {
    step_ms: f64,
    audio_ms: f64,
    sample_rate: u32,
    samples: usize,
    seed: u64,
    frames: Vec<JsonFrame<'a>>,
}

fn sample_rate(voice: &str) -> u32 {
    match DiphoneVoice::load(voice) {
        Ok(v) => v.sample_rate(),
        Err(e) => {
            eprintln!(
                "note: {e}; timing the time-line for {DIPHONE_RATE} Hz, the rate of the built-in voices"
            );
            DIPHONE_RATE
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let text = super::say::read_text(
        args.text.as_deref().or(args.text_option.as_deref()),
        args.file.as_deref(),
    )?;
    if let Some(audio) = &args.audio {
        return run_recording(&args, audio, &text);
    }
    if args.emotion.as_deref().map(str::trim) == Some("auto") {
        anyhow::bail!(
            "--emotion auto reads the emotion from a recording: give one with --audio FILE"
        );
    }
    let format = match args.input.as_str() {
        "auto" => InputFormat::detect(&text),
        other => other.parse()?,
    };
    if format == InputFormat::MaryXml && args.emotion.is_some() {
        eprintln!("warning: a MaryXML document keeps its own emotion; --emotion is not used");
    }
    let model = super::emotion_model()?;
    let emotion = match &args.emotion {
        Some(spec) => model.parse_point(spec)?,
        None => EmotionPoint::NEUTRAL,
    };
    let prosody = VoiceProsody::builtin(&args.voice)?;
    let docs: Vec<_> =
        talking_head::speech::frontend::sentence_documents(&text, format, &emotion, &prosody)?
            .collect();
    for d in &docs {
        for w in &d.warnings {
            super::warn(w);
        }
    }
    let mut budget = talking_head::speech::SpeechBudget::default();
    for d in &docs {
        budget.admit(&d.segments())?;
    }
    let utterance = Utterance::new(&docs, sample_rate(&args.voice));
    if utterance.segments.is_empty() {
        eprintln!("warning: there is nothing to say: the input has no words");
    }
    let idle = if format == InputFormat::MaryXml {
        EmotionPoint::NEUTRAL
    } else {
        emotion
    };
    let config = AnimationConfig {
        idle,
        seed: args.seed,
        ..AnimationConfig::default()
    };
    let animator = Animator::new(&utterance, &config, &model)?;
    let timeline = animator.timeline();
    let skin = simulate(&timeline)?;
    if args.json {
        print_json(&timeline, &skin, &utterance, args.seed)
    } else {
        print_table(&timeline, &skin)
    }
}

/// `animate --audio`: the face's time-line for a voice recording and its transcript.
fn run_recording(args: &Args, audio: &std::path::Path, text: &str) -> anyhow::Result<()> {
    let model = super::emotion_model()?;
    let mut spoken = super::recording::speak_recording(audio, text, &args.voice)?;
    let emotion = super::recording::recording_emotion(args.emotion.as_deref(), &model, &spoken)?;
    spoken.alignment.show_emotion(emotion);
    let utterance = Utterance::new(&spoken.alignment.documents, spoken.recording.sample_rate);
    let config = AnimationConfig {
        idle: emotion,
        seed: args.seed,
        ..AnimationConfig::default()
    };
    let animator = Animator::new(&utterance, &config, &model)?;
    let timeline = animator.timeline();
    let skin = simulate(&timeline)?;
    if args.json {
        print_json(&timeline, &skin, &utterance, args.seed)
    } else {
        print_table(&timeline, &skin)
    }
}

fn print_json(
    timeline: &Timeline,
    skin: &[Skin],
    utterance: &Utterance,
    seed: u64,
) -> anyhow::Result<()> {
    let frames = timeline
        .frames
        .iter()
        .zip(skin)
        .map(|(f, s)| JsonFrame {
            // The state's own time, which is the frame's (the step ends there).
            t_ms: s.t_ms,
            phone: f.phone.map(|p| p.name()),
            controls: f.controls.iter().map(|(c, v)| (c.name(), v)).collect(),
            lip_gap_mm: s.lip_gap_mm,
            jaw_drop_mm: s.jaw_drop_mm,
            jaw_open: s.jaw_open,
        })
        .collect();
    let out = JsonTimeline {
        step_ms: timeline.step_ms,
        audio_ms: timeline.audio_ms,
        sample_rate: utterance.sample_rate,
        samples: utterance.samples,
        seed,
        frames,
    };
    let text = serde_json::to_string(&out).context("cannot write the time-line as JSON")?;
    outln!("{text}");
    Ok(())
}

fn print_table(timeline: &Timeline, skin: &[Skin]) -> anyhow::Result<()> {
    outln!(
        "{} frames of {} ms; audio {:.1} ms",
        timeline.frames.len(),
        timeline.step_ms,
        timeline.audio_ms
    );
    outln!(
        "{:>8} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7}",
        "t_ms",
        "phone",
        "jaw",
        "round",
        "tongue",
        "brows",
        "smile",
        "lids",
        "gaze",
        "head",
        "gap_mm",
        "drop_mm"
    );
    for (f, s) in timeline.frames.iter().zip(skin) {
        let c = &f.controls;
        let brows = (c.get(Control::FrontalisMedialL)
            + c.get(Control::FrontalisMedialR)
            + c.get(Control::FrontalisLateralL)
            + c.get(Control::FrontalisLateralR))
            / 4.0;
        let smile = (c.get(Control::ZygomaticusMajorL) + c.get(Control::ZygomaticusMajorR)) / 2.0;
        let lids = c.get(Control::LidCloseL).max(c.get(Control::LidCloseR));
        outln!(
            "{:>8.0} {:>5} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>7.3} {:>7.3} {:>7.2} {:>7.2}",
            f.t_ms,
            f.phone.map_or("-", |p| p.name()),
            c.get(Control::JawOpen),
            c.get(Control::OrbicularisOris),
            c.get(Control::TongueTip).max(c.get(Control::TongueBody)),
            brows,
            smile,
            lids,
            c.get(Control::EyeYaw),
            c.get(Control::HeadPitch),
            s.lip_gap_mm,
            s.jaw_drop_mm,
        );
    }
    Ok(())
}
