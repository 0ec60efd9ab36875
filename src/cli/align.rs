//! `talking-head align --audio FILE --text TEXT|--file TRANSCRIPT`: where each word and phone
//! of a recording is, found by aligning it with our voice speaking its transcript; printed as
//! a table or as JSON, and written as a Praat TextGrid with `--textgrid`.

use super::recording::{speak_recording, TranscriptArgs};
use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};
use talking_head::align::Alignment;

/// Arguments of `talking-head align`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The recording: WAV (any common rate and channel count), FLAC, MP3 or Ogg Vorbis.
    #[arg(long, value_name = "FILE")]
    audio: PathBuf,
    #[command(flatten)]
    transcript: TranscriptArgs,
    /// Our voice that speaks the transcript to align against: kal (default), ked, formant.
    #[arg(long, default_value = talking_head::speech::voice::DEFAULT_VOICE)]
    voice: String,
    /// Print JSON: `duration_s`, `sample_rate`, `voice`, `warp`, `words` (`text`, `start_s`,
    /// `end_s`) and `phones` (`phone`, `start_s`, `end_s`, `word`).
    #[arg(long)]
    json: bool,
    /// Also write a Praat TextGrid (long text format, tiers `words` and `phones`).
    #[arg(long, value_name = "OUT.TextGrid")]
    textgrid: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let transcript = args.transcript.read()?;
    if let Some(out) = &args.textgrid {
        check_writable(out)?;
    }
    let spoken = speak_recording(&args.audio, &transcript, &args.voice)?;
    let a = &spoken.alignment;
    if let Some(out) = &args.textgrid {
        write_atomically(out, a.textgrid().as_bytes())?;
    }
    if args.json {
        let text = serde_json::to_string(&a.json(&args.voice))
            .context("cannot write the alignment as JSON")?;
        outln!("{text}");
    } else {
        print_table(a)?;
    }
    if let Some(out) = &args.textgrid {
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

fn print_table(a: &Alignment) -> anyhow::Result<()> {
    outln!(
        "{} words, {} phones in {:.3} s (vocal-tract warp {:.2})",
        a.words.len(),
        a.phones.iter().filter(|p| p.word.is_some()).count(),
        a.duration_s,
        a.warp
    );
    for (k, w) in a.words.iter().enumerate() {
        let phones: Vec<String> = a
            .phones
            .iter()
            .filter(|p| p.word == Some(k))
            .map(|p| format!("{} {:.3}", p.phone, p.start_s))
            .collect();
        outln!(
            "{:>8.3} {:>8.3}  {:<16} {}",
            w.start_s,
            w.end_s,
            w.text,
            phones.join(", ")
        );
    }
    Ok(())
}

/// The output's folder must exist and be writable before any work starts.
fn check_writable(out: &Path) -> anyhow::Result<()> {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        anyhow::bail!(
            "cannot write {}: the folder {} does not exist",
            out.display(),
            parent.display()
        );
    }
    if out.is_dir() {
        anyhow::bail!("cannot write {}: it is a folder", out.display());
    }
    Ok(())
}

/// Writes `bytes` under a temporary name beside `out` and renames it, so a failure never
/// leaves half a file.
fn write_atomically(out: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "alignment".into());
    let partial = out.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    let result = std::fs::File::create(&partial)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&partial, out));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&partial);
        return Err(e).with_context(|| format!("cannot write {}", out.display()));
    }
    Ok(())
}
