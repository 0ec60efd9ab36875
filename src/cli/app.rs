//! `talking-head app` (and `talking-head` alone): the desktop app.

use std::path::PathBuf;
use talking_head::app::{AppError, AppOptions};

/// Arguments of `talking-head app`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {
    /// Inner window size in points, WIDTHxHEIGHT (default 1280x720).
    #[arg(long, value_name = "WxH")]
    size: Option<String>,
    /// The emotion to start with (a word, `a=..,e=..[,p=..]` or `r=..,w=..`), shown at once.
    #[arg(long, allow_hyphen_values = true)]
    emotion: Option<String>,
    /// Write a PNG of the whole window once the face has settled, then quit (for tests).
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// Quality tier: auto (the default: the fastest readable tier on a software renderer,
    /// high on a GPU, then moved with the frame time), high, balanced or fast (kept as
    /// chosen). Default: `[render] quality` of the configuration file.
    #[arg(long, value_name = "TIER")]
    quality: Option<String>,
}

/// Parses `WIDTHxHEIGHT` in points.
fn parse_size(s: &str) -> anyhow::Result<[f32; 2]> {
    let (w, h) = super::parse_size(s, "1280x720")?;
    if !(640..=8192).contains(&w) || !(400..=8192).contains(&h) {
        anyhow::bail!("--size {w}x{h} is out of range: 640-8192 wide, 400-8192 high");
    }
    Ok([w as f32, h as f32])
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let size = args.size.as_deref().map(parse_size).transpose()?;
    let quality = match args.quality.as_deref() {
        Some(q) => {
            let choice: talking_head::render::QualityChoice = q.parse()?;
            // Named before a window opens.
            talking_head::render::Look::builtin()?
                .quality
                .resolve(&choice, false)?;
            Some(choice)
        }
        None => None,
    };
    let options = AppOptions {
        size,
        emotion: args.emotion,
        screenshot: args.screenshot,
        quality,
    };
    match talking_head::app::run(options) {
        Ok(()) => Ok(()),
        // These already say everything, with what to do instead.
        Err(e @ (AppError::NoDisplay | AppError::NoGpu(_))) => Err(anyhow::anyhow!("{e}")),
        Err(e) => Err(anyhow::Error::from(e).context("the desktop app")),
    }
}
