//! `talking-head say TEXT`: speaks a text, SSML, EmotionML or MaryXML input with a diphone or
//! formant voice, on the default audio device and/or into a WAV file. A diphone voice whose
//! database is not installed falls back to the formant voice, with a note saying how to
//! install it.
//!
//! Streaming: the input is parsed at once, then a worker thread ("tts") realises and
//! synthesizes it sentence by sentence into the audio queue, so the first sentence plays while
//! the rest is still being made. Without an audio device the command says so and, given
//! `--wav`, still writes the file.

use anyhow::{anyhow, bail, Context};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use talking_head::audio::wav::{write_wav, OUTPUT_RATES};
use talking_head::audio::{Output, Pace};
use talking_head::emotion::EmotionPoint;
use talking_head::limits;
use talking_head::speech::frontend::sentence_documents;
use talking_head::speech::input::InputFormat;
use talking_head::speech::synth::open::open_voice;
use talking_head::speech::synth::Pcm;
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::{Segment, SpeechBudget};

/// Where the speech is played.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Audio {
    /// The default audio device.
    Device,
    /// No playback (write `--wav` only).
    None,
    /// A simulated device that plays in real time without sound (for tests).
    Mock,
}

/// Arguments of `talking-head say`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The text to speak, or `-` to read it from standard input.
    #[arg(allow_hyphen_values = true, required_unless_present = "file")]
    text: Option<String>,
    /// Read the input from this file instead (a text, SSML, EmotionML or MaryXML document).
    #[arg(long, conflicts_with = "text")]
    file: Option<PathBuf>,
    /// The emotion: a word (`upset`), coordinates (`a=25,e=-50[,p=10]`) or the disc's polar
    /// form (`r=55.9,w=296.6`). Markup may change it; MaryXML input keeps its own.
    #[arg(long, allow_hyphen_values = true)]
    emotion: Option<String>,
    /// What the input is: `auto` (default: markup is recognised by its root element, anything
    /// else is text), `text` (`{joy}` switches the emotion inline), `ssml`, `emotionml` or
    /// `maryxml`.
    #[arg(long, default_value = "auto")]
    input: String,
    /// The voice: `kal` (default) or `ked` (diphone voices, from Debian's Festvox packages), or
    /// `formant`, `formant-low`, `formant-high` (our formant synthesizer, no data needed).
    #[arg(long, default_value = talking_head::speech::voice::DEFAULT_VOICE)]
    voice: String,
    /// Also write the speech to this WAV file (16-bit mono).
    #[arg(long)]
    wav: Option<PathBuf>,
    /// Sample rate of the WAV file: 16000 (the voice's own), 22050 or 48000.
    #[arg(long, default_value_t = 16_000)]
    rate: u32,
    /// Where to play: `device` (default), `none`, or `mock` (real-time pace, no sound).
    #[arg(long, value_enum, default_value_t = Audio::Device)]
    audio: Audio,
    /// Print how long each stage took and when the first sample played.
    #[arg(long)]
    timing: bool,
}

/// Seconds of audio the queue to the device holds.
const QUEUE_SECONDS: usize = 4;

fn read_input(args: &Args) -> anyhow::Result<String> {
    read_text(args.text.as_deref(), args.file.as_deref())
}

/// The input text: a file's contents, standard input for `-`, or the text itself; each at
/// most `limits::MAX_INPUT_BYTES`, read with that bound.
pub(crate) fn read_text(
    text: Option<&str>,
    file: Option<&std::path::Path>,
) -> anyhow::Result<String> {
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

/// The sentences to synthesize, one segment run each, produced lazily.
type Sentences = Box<dyn Iterator<Item = (Vec<Segment>, Vec<String>)> + Send>;

fn sentences(
    text: &str,
    format: InputFormat,
    emotion: &EmotionPoint,
    voice: &VoiceProsody,
) -> anyhow::Result<Sentences> {
    let docs = sentence_documents(text, format, emotion, voice)?;
    Ok(Box::new(docs.map(|doc| (doc.segments(), doc.warnings))))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    if args.wav.is_some() && !OUTPUT_RATES.contains(&args.rate) {
        bail!(
            "--rate {} is not offered; use one of {}",
            args.rate,
            OUTPUT_RATES
                .iter()
                .map(|r| r.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if args.audio == Audio::None && args.wav.is_none() {
        bail!("with --audio none there is nothing to do: add --wav FILE");
    }
    let text = read_input(&args)?;
    let format = match args.input.as_str() {
        "auto" => InputFormat::detect(&text),
        other => other.parse()?,
    };
    if format == InputFormat::MaryXml && args.emotion.is_some() {
        eprintln!("warning: a MaryXML document keeps its own emotion; --emotion is not used");
    }
    let emotion = match &args.emotion {
        Some(spec) => super::emotion_model()?.parse_point(spec)?,
        None => EmotionPoint::NEUTRAL,
    };
    let prosody = talking_head::speech::voice::VoiceProsody::builtin(&args.voice)?;
    // The voice data loads while the front end reads the input.
    let voice_name = args.voice.clone();
    let loader = std::thread::Builder::new()
        .name("voice-load".into())
        .spawn(move || open_voice(&voice_name))
        .context("cannot start a thread")?;
    let mut runs = sentences(&text, format, &emotion, &prosody)?;
    let front_end_done = started.elapsed();
    let opened = loader
        .join()
        .map_err(|_| anyhow!("loading the voice failed unexpectedly"))??;
    for w in &opened.warnings {
        eprintln!("warning: voice {}: {w}", opened.name());
    }
    if let Some(note) = &opened.note {
        eprintln!("note: {note}");
        // The voice that speaks has its own pitch range: realise the input again for it.
        let prosody = VoiceProsody::builtin(opened.name())?;
        runs = sentences(&text, format, &emotion, &prosody)?;
    }
    let voice = opened.voice;
    let voice_done = started.elapsed();
    let rate = voice.sample_rate();

    // The output, if any.
    let capacity = rate as usize * QUEUE_SECONDS;
    let (output, writer) = match args.audio {
        Audio::None => (None, None),
        Audio::Mock => {
            let (o, w) = Output::mock(rate, Pace::RealTime, capacity)?;
            (Some(o), Some(w))
        }
        Audio::Device => match Output::open_default(rate, capacity) {
            Ok((o, w)) => (Some(o), Some(w)),
            Err(e) => match &args.wav {
                Some(path) => {
                    eprintln!("note: {e}; writing {} only", path.display());
                    (None, None)
                }
                None => bail!("{e}; to write the speech to a file instead, add --wav FILE"),
            },
        },
    };
    let keep = args.wav.is_some();

    // The "tts" worker: sentence by sentence into the queue (and the file's buffer).
    let worker = std::thread::Builder::new()
        .name("tts".into())
        .spawn(move || -> anyhow::Result<(Vec<f32>, Vec<Duration>)> {
            let mut writer = writer;
            let cancel = AtomicBool::new(false);
            let mut all = Vec::new();
            let mut ready = Vec::new();
            let mut budget = SpeechBudget::default();
            for (segments, warnings) in runs {
                for w in warnings {
                    super::warn(&w);
                }
                budget.admit(&segments)?;
                let Pcm { samples, .. } = voice.synthesize(&segments)?;
                ready.push(started.elapsed());
                if let Some(w) = writer.as_mut() {
                    w.push_all(&samples, &cancel);
                }
                if keep {
                    all.extend_from_slice(&samples);
                }
            }
            // Dropping the writer ends the stream.
            drop(writer);
            Ok((all, ready))
        })
        .context("cannot start the synthesis thread")?;

    // Wait for the first sample to play (or for the stream to end with nothing to play: the
    // worker drops its writer when it is done or fails).
    let mut first_sample = None;
    if let Some(o) = &output {
        let clock = o.clock();
        while clock.samples_played() == 0 && !o.is_done() {
            std::thread::sleep(Duration::from_micros(250));
        }
        if clock.samples_played() > 0 {
            first_sample = Some(started.elapsed());
        }
    }
    let (samples, ready) = worker
        .join()
        .map_err(|_| anyhow!("the synthesis thread failed unexpectedly"))??;
    if let Some(o) = output {
        o.wait()?;
    }
    if ready.is_empty() {
        eprintln!("warning: there is nothing to say: the input has no words");
    }
    if let Some(path) = &args.wav {
        let pcm = Pcm {
            sample_rate: rate,
            samples,
        };
        write_wav(path, &pcm, Some(args.rate))?;
    }
    if args.timing {
        let ms = |d: Duration| d.as_secs_f64() * 1000.0;
        eprintln!(
            "timing: front end {:.1} ms, voice loaded {:.1} ms, first sentence synthesized {:.1} ms, {} sentences by {:.1} ms{}",
            ms(front_end_done),
            ms(voice_done),
            ready.first().map_or(0.0, |d| ms(*d)),
            ready.len(),
            ready.last().map_or(0.0, |d| ms(*d)),
            first_sample.map_or(String::new(), |d| format!(", first sample played {:.1} ms", ms(d)))
        );
    }
    Ok(())
}
