//! `talking-head say TEXT`: speaks a text, SSML, EmotionML or MaryXML input with a diphone or
//! formant voice, on the default audio device and/or into a WAV file. A diphone voice whose
//! database is not installed falls back to the formant voice, with a note saying how to
//! install it.
//!
//! Streaming: the input is parsed at once, then a worker thread ("tts") realises and
//! synthesizes it sentence by sentence into the audio queue, so the first sentence plays while
//! the rest is still being made. Without an audio device the command says so and, given
//! `--wav`, still writes the file.

use super::input::InputArgs;
use anyhow::{anyhow, bail, Context};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use talking_head::audio::ring::StreamWriter;
use talking_head::audio::wav::{write_wav, OUTPUT_RATES};
use talking_head::audio::{Output, Pace};
use talking_head::emotion::EmotionPoint;
use talking_head::speech::frontend::sentence_documents;
use talking_head::speech::input::InputFormat;
use talking_head::speech::synth::open::open_voice;
use talking_head::speech::synth::{Pcm, Synthesizer};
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
#[command(mut_arg("text", |a| a.required_unless_present("file")))]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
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
    check_outputs(&args)?;
    let input = read_input(&args.input)?;
    let (runs, front_end_done, voice) = load_voice_while_parsing(&input, started)?;
    let mut times = Times {
        front_end_done,
        voice_done: started.elapsed(),
        ..Times::default()
    };
    let rate = voice.sample_rate();
    let (output, writer) = open_output(args.audio, args.wav.as_deref(), rate)?;
    let worker = start_tts(runs, voice, writer, args.wav.is_some(), started)?;
    times.first_sample = wait_for_first_sample(output.as_ref(), started);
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
    times.ready = ready;
    if args.timing {
        times.print();
    }
    Ok(())
}

/// Refuses output options that cannot work, before any work starts.
fn check_outputs(args: &Args) -> anyhow::Result<()> {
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
    Ok(())
}

/// The input as read: its text, format and emotion, and the voice asked for.
struct ReadInput {
    text: String,
    format: InputFormat,
    emotion: EmotionPoint,
    prosody: VoiceProsody,
    voice: String,
}

fn read_input(input: &InputArgs) -> anyhow::Result<ReadInput> {
    let text = input.read(None)?;
    let format = input.input.format(&text);
    let emotion = input.emotion_point(format, None)?;
    let prosody = VoiceProsody::builtin(input.voice())?;
    Ok(ReadInput {
        text,
        format,
        emotion,
        prosody,
        voice: input.voice().to_string(),
    })
}

/// The voice that speaks.
type Voice = Box<dyn Synthesizer>;

/// Starts the front end on the input while a "voice-load" thread loads the voice; a voice
/// that falls back to another (with a note) has the input realised again for its pitch
/// range. Also gives when, after `started`, the front end had the input.
fn load_voice_while_parsing(
    input: &ReadInput,
    started: Instant,
) -> anyhow::Result<(Sentences, Duration, Voice)> {
    let voice_name = input.voice.clone();
    let loader = std::thread::Builder::new()
        .name("voice-load".into())
        .spawn(move || open_voice(&voice_name))
        .context("cannot start a thread")?;
    let mut runs = sentences(&input.text, input.format, &input.emotion, &input.prosody)?;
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
        runs = sentences(&input.text, input.format, &input.emotion, &prosody)?;
    }
    Ok((runs, front_end_done, opened.voice))
}

/// The device (or mock) the speech plays on, and the writer into its queue; none with
/// `--audio none`, or without a device when `--wav` still has somewhere to go.
fn open_output(
    audio: Audio,
    wav: Option<&Path>,
    rate: u32,
) -> anyhow::Result<(Option<Output>, Option<StreamWriter>)> {
    let capacity = rate as usize * QUEUE_SECONDS;
    Ok(match audio {
        Audio::None => (None, None),
        Audio::Mock => {
            let (o, w) = Output::mock(rate, Pace::RealTime, capacity)?;
            (Some(o), Some(w))
        }
        Audio::Device => match Output::open_default(rate, capacity) {
            Ok((o, w)) => (Some(o), Some(w)),
            Err(e) => match wav {
                Some(path) => {
                    eprintln!("note: {e}; writing {} only", path.display());
                    (None, None)
                }
                None => bail!("{e}; to write the speech to a file instead, add --wav FILE"),
            },
        },
    })
}

/// What the "tts" worker gives back: every sample (when they are kept for the WAV) and when
/// each sentence was ready.
type Synthesized = (Vec<f32>, Vec<Duration>);

/// The "tts" worker: sentence by sentence into the queue (and, with `keep`, the file's buffer).
fn start_tts(
    runs: Sentences,
    voice: Voice,
    writer: Option<StreamWriter>,
    keep: bool,
    started: Instant,
) -> anyhow::Result<JoinHandle<anyhow::Result<Synthesized>>> {
    std::thread::Builder::new()
        .name("tts".into())
        .spawn(move || -> anyhow::Result<Synthesized> {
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
        .context("cannot start the synthesis thread")
}

/// Waits for the first sample to play (or for the stream to end with nothing to play: the
/// worker drops its writer when it is done or fails); when it played, after `started`.
fn wait_for_first_sample(output: Option<&Output>, started: Instant) -> Option<Duration> {
    let o = output?;
    let clock = o.clock();
    while clock.samples_played() == 0 && !o.is_done() {
        std::thread::sleep(Duration::from_micros(250));
    }
    (clock.samples_played() > 0).then(|| started.elapsed())
}

/// When each stage was done, after the start (`--timing`).
#[derive(Default)]
struct Times {
    front_end_done: Duration,
    voice_done: Duration,
    first_sample: Option<Duration>,
    ready: Vec<Duration>,
}

impl Times {
    fn print(&self) {
        let ms = |d: Duration| d.as_secs_f64() * 1000.0;
        eprintln!(
            "timing: front end {:.1} ms, voice loaded {:.1} ms, first sentence synthesized {:.1} ms, {} sentences by {:.1} ms{}",
            ms(self.front_end_done),
            ms(self.voice_done),
            self.ready.first().map_or(0.0, |d| ms(*d)),
            self.ready.len(),
            self.ready.last().map_or(0.0, |d| ms(*d)),
            self.first_sample
                .map_or(String::new(), |d| format!(", first sample played {:.1} ms", ms(d)))
        );
    }
}
