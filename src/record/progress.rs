//! A progress line on the terminal: frames done, frames per second and time left.
//!
//! On a terminal the line is redrawn in place (at most ten times a second); when standard
//! error is not a terminal (a log file, CI) a plain line is printed at every tenth of the work.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Reports rendering progress on standard error (and to an observer, if any).
pub struct Progress {
    total: u64,
    started: Instant,
    last_draw: Option<Instant>,
    last_tenth: u64,
    terminal: bool,
    quiet: bool,
    observer: Option<Arc<AtomicU64>>,
}

impl Progress {
    /// Progress over `total` frames; `quiet` prints nothing.
    pub fn new(total: u64, quiet: bool) -> Self {
        Self {
            total: total.max(1),
            started: Instant::now(),
            last_draw: None,
            last_tenth: 0,
            terminal: std::io::stderr().is_terminal(),
            quiet,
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
        let secs = elapsed.as_secs_f64();
        let fps = if secs > 0.0 { done as f64 / secs } else { 0.0 };
        let left = if fps > 0.0 {
            format!("{:.0} s left", (total - done) as f64 / fps)
        } else {
            "time left unknown".into()
        };
        format!(
            "[{}{}] {done}/{total} frames, {fps:.1} fps, {left}",
            "#".repeat(filled),
            "-".repeat(width - filled)
        )
    }

    /// Reports that `done` frames are finished.
    pub fn update(&mut self, done: u64) {
        if let Some(o) = &self.observer {
            o.store(done, Ordering::Release);
        }
        if self.quiet {
            return;
        }
        let now = Instant::now();
        let line = Self::line(done, self.total, now - self.started);
        if self.terminal {
            if self
                .last_draw
                .is_some_and(|t| now - t < Duration::from_millis(100))
                && done < self.total
            {
                return;
            }
            self.last_draw = Some(now);
            let mut err = std::io::stderr().lock();
            let _ = write!(err, "\r{line}");
            let _ = err.flush();
        } else {
            let tenth = done * 10 / self.total;
            if tenth > self.last_tenth || done == self.total {
                self.last_tenth = tenth;
                eprintln!("{line}");
            }
        }
    }

    /// Ends the line.
    pub fn finish(&mut self) {
        if !self.quiet && self.terminal {
            eprintln!();
        }
    }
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
