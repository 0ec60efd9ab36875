//! Rendering progress: frames done, frames per second and time left.
//!
//! On a terminal it is an [`indicatif`] bar on standard error (redrawn in place at most ten
//! times a second); when standard error is not a terminal (a log file, CI), where a redrawn
//! bar would only fill the log with carriage returns, a plain line is printed at every tenth of
//! the work. The app reads the frames done from an observer instead.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Reports rendering progress on standard error (and to an observer, if any).
pub struct Progress {
    total: u64,
    started: Instant,
    last_tenth: u64,
    /// Where the report goes: a bar on a terminal, plain lines elsewhere, or nothing.
    out: Out,
    observer: Option<Arc<AtomicU64>>,
}

enum Out {
    Bar(ProgressBar),
    Lines,
    Quiet,
}

impl Progress {
    /// Progress over `total` frames; `quiet` prints nothing.
    pub fn new(total: u64, quiet: bool) -> Self {
        let total = total.max(1);
        let out = if quiet {
            Out::Quiet
        } else if std::io::stderr().is_terminal() {
            Out::Bar(bar(total))
        } else {
            Out::Lines
        };
        Self {
            total,
            started: Instant::now(),
            last_tenth: 0,
            out,
            observer: None,
        }
    }

    /// Progress over `total` frames that prints nothing and stores the frames done in `done`
    /// (the app's progress bar reads it from another thread).
    pub fn observed(total: u64, done: Arc<AtomicU64>) -> Self {
        Self {
            observer: Some(done),
            ..Self::new(total, true)
        }
    }

    /// The text of the line after `done` frames in `elapsed`.
    pub fn line(done: u64, total: u64, elapsed: Duration) -> String {
        let total = total.max(1);
        let done = done.min(total);
        let width = 30usize;
        let filled = (done as usize * width) / total as usize;
        format!(
            "[{}{}] {done}/{total} frames, {}",
            "#".repeat(filled),
            "-".repeat(width - filled),
            rate_and_time_left(done, total, elapsed)
        )
    }

    /// Reports that `done` frames are finished.
    pub fn update(&mut self, done: u64) {
        if let Some(o) = &self.observer {
            o.store(done, Ordering::Release);
        }
        match &self.out {
            Out::Bar(b) => b.set_position(done.min(self.total)),
            Out::Lines => {
                let tenth = done * 10 / self.total;
                if tenth > self.last_tenth || done == self.total {
                    self.last_tenth = tenth;
                    eprintln!("{}", Self::line(done, self.total, self.started.elapsed()));
                }
            }
            Out::Quiet => {}
        }
    }

    /// Ends the report (the bar stays on the terminal with its last state).
    pub fn finish(&mut self) {
        if let Out::Bar(b) = &self.out {
            b.abandon();
        }
    }
}

/// "12.5 fps, 8 s left" after `done` of `total` frames in `elapsed`.
fn rate_and_time_left(done: u64, total: u64, elapsed: Duration) -> String {
    let secs = elapsed.as_secs_f64();
    let fps = if secs > 0.0 { done as f64 / secs } else { 0.0 };
    let left = if fps > 0.0 {
        format!("{:.0} s left", total.saturating_sub(done) as f64 / fps)
    } else {
        "time left unknown".into()
    };
    format!("{fps:.1} fps, {left}")
}

/// The terminal bar: the same text as [`Progress::line`].
fn bar(total: u64) -> ProgressBar {
    let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr_with_hz(10));
    let rate = |state: &ProgressState, w: &mut dyn std::fmt::Write| {
        let total = state.len().unwrap_or(state.pos());
        let _ = w.write_str(&rate_and_time_left(state.pos(), total, state.elapsed()));
    };
    if let Ok(style) = ProgressStyle::with_template("[{bar:30}] {pos}/{len} frames, {rate}") {
        b.set_style(style.progress_chars("#-").with_key("rate", rate));
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_shows_frames_rate_and_time_left() {
        let l = Progress::line(25, 100, Duration::from_secs(5));
        assert!(l.contains("25/100 frames"), "{l}");
        assert!(l.contains("5.0 fps"), "{l}");
        assert!(l.contains("15 s left"), "{l}");
        let l = Progress::line(0, 0, Duration::ZERO);
        assert!(l.contains("time left unknown"), "{l}");
    }
}
