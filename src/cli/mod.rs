//! Command-line interface: one file per subcommand, each with a clap `Args` struct and a `run`
//! function. Errors are printed as one clear line and give a non-zero exit status.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Writes to standard output like `print!`, returning the error (from the enclosing function
/// returning `anyhow::Result`) instead of panicking when stdout is closed.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

/// Writes a line to standard output like `println!`, returning the error instead of
/// panicking: a closed pipe (`talking-head emotions | head -3`) ends the program quietly.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

mod align;
mod animate;
mod app;
mod emotions;
mod expression;
mod head;
mod maryxml;
mod record;
mod recording;
mod render;
mod say;
mod simulate;

/// A physics-based talking head that speaks typed text and shows pure and mixed emotions.
#[derive(Debug, Parser)]
#[command(name = "talking-head", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open the desktop app (what the program does with no subcommand).
    App(app::Args),
    /// Find where each word and phone of a voice recording is (JSON, Praat TextGrid).
    Align(align::Args),
    /// Print the point, generating basics and muscle contractions of an emotion.
    Expression(expression::Args),
    /// List the known emotion words with their coordinates and sources.
    Emotions(emotions::Args),
    /// Build the anatomical head and summarise it (or write its parts as OBJ files).
    Head(head::Args),
    /// Print the MaryXML document (phones, durations, F0 targets) of a text, SSML or EmotionML.
    Maryxml(maryxml::Args),
    /// Record a video (MP4 with sound, or PNG frames and WAV) of the head speaking.
    Record(record::Args),
    /// Speak a text, SSML, EmotionML or MaryXML input aloud and/or into a WAV file.
    Say(say::Args),
    /// Print the face's time-line (controls every 25 ms) for a text, SSML, EmotionML or MaryXML.
    Animate(animate::Args),
    /// Render one still of the head offscreen into a PNG file.
    Render(render::Args),
    /// Simulate the face from rest under an emotion's expression and print its landmarks.
    Simulate(simulate::Args),
}

/// Parses the command line, runs the command and turns errors into an exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::App(args)) => app::run(args),
        Some(Command::Align(args)) => align::run(args),
        Some(Command::Expression(args)) => expression::run(args),
        Some(Command::Emotions(args)) => emotions::run(args),
        Some(Command::Head(args)) => head::run(args),
        Some(Command::Maryxml(args)) => maryxml::run(args),
        Some(Command::Record(args)) => record::run(args),
        Some(Command::Say(args)) => say::run(args),
        Some(Command::Animate(args)) => animate::run(args),
        Some(Command::Render(args)) => render::run(args),
        Some(Command::Simulate(args)) => simulate::run(args),
        None => app::run(app::Args::default()),
    };
    let result = result.and_then(|()| {
        use std::io::Write as _;
        std::io::stdout().flush().map_err(anyhow::Error::from)
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our output has gone (`| head`): stop quietly, with the status a
        // program killed by SIGPIPE has (128 + 13), as other command-line tools do.
        Err(err) if is_broken_pipe(&err) => ExitCode::from(BROKEN_PIPE_STATUS),
        Err(err) => {
            eprintln!("error: {}", one_line(&err));
            ExitCode::FAILURE
        }
    }
}

/// The exit status after a closed standard output: that of a program ended by SIGPIPE.
pub const BROKEN_PIPE_STATUS: u8 = 141;

/// Whether an error comes from writing to a closed pipe.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Prints a warning on one short line (long runs of input cut, long numbers compact).
pub(crate) fn warn(w: &str) {
    eprintln!(
        "warning: {}",
        talking_head::limits::tidy_message(&w.replace('\n', " "))
    );
}

/// An error and its causes on one line.
fn one_line(err: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in err.chain() {
        let s = cause.to_string();
        if !parts.iter().any(|p| p.contains(&s)) {
            parts.push(s);
        }
    }
    talking_head::limits::tidy_message(&parts.join(": ").replace('\n', " "))
}

/// The emotion model built into the program, with its data warnings printed once.
pub(crate) fn emotion_model() -> anyhow::Result<talking_head::emotion::EmotionModel> {
    let model = talking_head::emotion::EmotionModel::builtin()?;
    for w in &model.warnings {
        warn(&w.to_string());
    }
    Ok(model)
}

/// Reads a `--size WIDTHxHEIGHT` value (each side a whole number); each command checks its own
/// ranges. `example` is shown in the error.
pub(crate) fn parse_size(s: &str, example: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || anyhow::anyhow!("--size must be WIDTHxHEIGHT, such as {example}; got `{s}`");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    Ok((w, h))
}

/// The head model: the built-in one, or a user's glTF head (with `landmarks.toml` beside it).
pub(crate) fn head_model(
    path: Option<&std::path::Path>,
) -> anyhow::Result<talking_head::face::HeadModel> {
    Ok(match path {
        Some(p) => talking_head::face::HeadModel::load(p)?,
        None => talking_head::face::HeadModel::builtin()?,
    })
}
