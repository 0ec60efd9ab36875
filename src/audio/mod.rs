//! Audio out: playback on the default device through rodio, a mock device for tests and
//! benchmarks, WAV files, recordings in WAV, FLAC, MP3 or Ogg Vorbis ([`decode`]), resampling, and the playback clock the face follows.
//!
//! Samples travel from the synthesis thread to the device through a bounded lock-free queue
//! ([`ring::stream`]): the synthesis side holds the [`ring::StreamWriter`], the device's
//! callback the [`ring::StreamReader`], which neither locks nor allocates and advances a
//! [`ring::PlaybackClock`] (an atomic count of the samples played) that any thread can read.
//!
//! - [`Output::open_default`] opens the default device (rodio). Without one it returns
//!   [`AudioError::NoDevice`], and the caller can still write a WAV file.
//! - [`Output::mock`] consumes the stream on its own thread at real-time pace (or as fast as
//!   possible) and records what it played and when the first sample came, for tests and
//!   benchmarks on machines with no sound card.
//! - A device that goes away mid-stream (unplugged, its server gone) is noticed by the
//!   output's "audio-watch" thread: when samples are waiting and the clock has not moved for
//!   [`STALL`], it takes the stream over ([`ring::StreamReader::handover`]) and plays it on
//!   silently at real-time pace, so the clock (and the face that follows it) goes on;
//!   [`Output::device_lost`] tells the caller, who says so. [`Pace::RealTimeThenStall`] makes
//!   the mock device fail that way, for tests.
//!
//! ```
//! use talking_head::audio::{Output, Pace};
//! use talking_head::speech::synth::Pcm;
//! let (output, mut writer) = Output::mock(16_000, Pace::AsFastAsPossible, 4096).unwrap();
//! let cancel = std::sync::atomic::AtomicBool::new(false);
//! writer.push_all(&Pcm::silence(16_000, 0.1).samples, &cancel);
//! drop(writer); // end of stream
//! let played = output.wait().unwrap();
//! assert_eq!(played.len(), 1600);
//! ```

pub mod decode;
pub mod resample;
pub mod ring;
pub mod wav;

use ring::{PlaybackClock, StreamReader, StreamWriter};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What can go wrong with audio output.
#[derive(Debug, thiserror::Error)]
pub enum AudioError {
    /// No audio device could be opened.
    #[error("no audio output device: {0}")]
    NoDevice(String),
    /// A WAV file could not be written or read.
    #[error("WAV file {path}: {message}")]
    Wav {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A recording that cannot be read or used.
    #[error("cannot use the recording {path}: {message}")]
    Decode {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A sample rate that cannot be used.
    #[error("sample rate {0} Hz is not supported")]
    BadRate(u32),
    /// A sample-rate conversion failed.
    #[error("cannot convert {from} Hz to {to} Hz: {message}")]
    Resample {
        /// The input's rate.
        from: u32,
        /// The rate asked for.
        to: u32,
        /// What the resampler said.
        message: String,
    },
    /// The mock device's thread failed.
    #[error("the audio thread could not start or stopped unexpectedly")]
    ThreadFailed,
}

/// How fast the mock device consumes samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pace {
    /// Like a sound card: in blocks of 10 ms, in real time.
    RealTime,
    /// As fast as samples arrive.
    AsFastAsPossible,
    /// Like `RealTime` until this many samples were played, then the device stops calling,
    /// as one that was unplugged (tests of [`Output::device_lost`]).
    RealTimeThenStall(u64),
}

/// How long a device may leave waiting samples untouched before it counts as gone.
pub const STALL: Duration = Duration::from_millis(500);

/// What an output's watch thread shares with it.
#[derive(Clone)]
struct Watch {
    done: Arc<AtomicBool>,
    lost: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
}

impl Watch {
    fn new() -> Self {
        Watch {
            done: Arc::new(AtomicBool::new(false)),
            lost: Arc::new(AtomicBool::new(false)),
            stop: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Starts the "audio-watch" thread over a second reader of the stream.
    fn spawn(&self, reader: StreamReader) -> Result<(), AudioError> {
        let w = self.clone();
        std::thread::Builder::new()
            .name("audio-watch".into())
            .spawn(move || w.run(reader))
            .map(|_| ())
            .map_err(|_| AudioError::ThreadFailed)
    }

    fn run(self, mut reader: StreamReader) {
        let clock = reader.clock();
        let mut last = clock.samples_played();
        let mut since = Instant::now();
        loop {
            if self.stop.load(Ordering::Acquire) || self.done.load(Ordering::Acquire) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
            let now = clock.samples_played();
            if now != last || reader.pending() == 0 {
                last = now;
                since = Instant::now();
            } else if since.elapsed() >= STALL {
                break;
            }
        }
        // The device has gone: play the rest silently on the wall clock.
        self.lost.store(true, Ordering::Release);
        let rate = reader.sample_rate().max(100) as usize;
        let mut buf = vec![0.0f32; rate / 100];
        let start = Instant::now();
        let mut blocks = 0u32;
        while !reader.is_done() && !self.stop.load(Ordering::Acquire) {
            reader.pull(&mut buf);
            blocks += 1;
            let due = start + Duration::from_millis(10) * blocks;
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
        self.done.store(true, Ordering::Release);
    }
}

/// What the mock device recorded.
#[derive(Debug, Default)]
struct MockLog {
    samples: Vec<f32>,
    first_sample_at: Option<Instant>,
    /// Every block it took: when, and the clock's count before it.
    pulls: Vec<(Instant, u64)>,
}

/// How an output's clock relates to what the listener hears.
///
/// The device takes samples from the queue in blocks (one callback's buffer) and the clock
/// ([`ring::PlaybackClock`]) jumps by a block at a time. Between two callbacks the samples
/// taken run on at the sample rate, on a line through the count just after each callback (the
/// clock's *front*, within one block above the count); a sample is heard `latency` after the
/// front passes it: the block it came in plays after what the device had queued before it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputTiming {
    /// From the clock's front to the listener.
    pub latency: Duration,
    /// The longest block the device takes at once.
    pub block: Duration,
    /// Where the numbers come from, in words.
    pub source: &'static str,
}

/// The block assumed for a device that does not say (rodio aims at 50 ms buffers).
pub const DEFAULT_DEVICE_BLOCK: Duration = Duration::from_millis(50);

/// The mock device's block: it takes 10 ms at a time.
const MOCK_BLOCK: Duration = Duration::from_millis(10);

enum Backend {
    Device(rodio::MixerDeviceSink),
    Mock {
        thread: std::thread::JoinHandle<()>,
        log: Arc<Mutex<MockLog>>,
    },
    /// Already waited for.
    Closed,
}

/// An audio output playing one stream.
pub struct Output {
    backend: Backend,
    clock: PlaybackClock,
    done: Arc<AtomicBool>,
    watch: Watch,
    started: Instant,
    timing: OutputTiming,
}

/// The rodio source that plays a [`StreamReader`]: each sample is one lock-free pull.
struct RingSource {
    reader: StreamReader,
    rate: rodio::SampleRate,
    done: Arc<AtomicBool>,
    lost: Arc<AtomicBool>,
}

impl Iterator for RingSource {
    type Item = rodio::Sample;

    fn next(&mut self) -> Option<rodio::Sample> {
        // Taken over after the device stalled: should it come back, it plays nothing more.
        if self.lost.load(Ordering::Relaxed) {
            return None;
        }
        match self.reader.next_sample() {
            Some(s) => Some(s),
            None if self.reader.is_done() => {
                self.done.store(true, Ordering::Release);
                None
            }
            // Underrun: play silence and keep the stream alive.
            None => Some(0.0),
        }
    }
}

impl rodio::Source for RingSource {
    fn current_span_len(&self) -> Option<usize> {
        None
    }

    fn channels(&self) -> rodio::ChannelCount {
        rodio::ChannelCount::MIN
    }

    fn sample_rate(&self) -> rodio::SampleRate {
        self.rate
    }

    fn total_duration(&self) -> Option<Duration> {
        None
    }
}

impl Output {
    /// Opens the default output device for a stream at `sample_rate`, with a queue of
    /// `capacity` samples; returns the output and the writer to feed it.
    pub fn open_default(
        sample_rate: u32,
        capacity: usize,
    ) -> Result<(Output, StreamWriter), AudioError> {
        let rate = rodio::SampleRate::new(sample_rate).ok_or(AudioError::BadRate(sample_rate))?;
        let mut sink = rodio::DeviceSinkBuilder::open_default_sink()
            .map_err(|e| AudioError::NoDevice(e.to_string()))?;
        sink.log_on_drop(false);
        let (writer, reader) = ring::stream(capacity, sample_rate);
        let clock = reader.clock();
        let timing = device_timing(sink.config());
        let watch = Watch::new();
        let done = Arc::clone(&watch.done);
        watch.spawn(reader.handover())?;
        sink.mixer().add(RingSource {
            reader,
            rate,
            done: Arc::clone(&done),
            lost: Arc::clone(&watch.lost),
        });
        Ok((
            Output {
                backend: Backend::Device(sink),
                clock,
                done,
                watch,
                started: Instant::now(),
                timing,
            },
            writer,
        ))
    }

    /// A mock device consuming the stream on its own thread at the given pace. (Unlike a
    /// real callback it records what it plays, so it allocates; it is for tests.) It hears
    /// what it takes at once: see [`Output::mock_with_latency`].
    pub fn mock(
        sample_rate: u32,
        pace: Pace,
        capacity: usize,
    ) -> Result<(Output, StreamWriter), AudioError> {
        Output::mock_with_latency(sample_rate, pace, capacity, Duration::ZERO)
    }

    /// A mock device with a known latency: each block it takes (10 ms in real time) plays
    /// over the 10 ms that begin `queued` after it was taken, as a sound card plays a buffer
    /// after the audio it already holds. [`Output::heard_at`] says which sample is heard when.
    pub fn mock_with_latency(
        sample_rate: u32,
        pace: Pace,
        capacity: usize,
        queued: Duration,
    ) -> Result<(Output, StreamWriter), AudioError> {
        let (writer, mut reader) = ring::stream(capacity, sample_rate);
        let clock = reader.clock();
        let watch = Watch::new();
        let done = Arc::clone(&watch.done);
        if pace != Pace::AsFastAsPossible {
            watch.spawn(reader.handover())?;
        }
        let log = Arc::new(Mutex::new(MockLog::default()));
        let (log2, done2) = (Arc::clone(&log), Arc::clone(&done));
        let lost = Arc::clone(&watch.lost);
        let block = (sample_rate as usize / 100).max(1);
        let thread = std::thread::Builder::new()
            .name("audio-mock".into())
            .spawn(move || {
                let mut buf = vec![0.0f32; block];
                let start = Instant::now();
                let mut blocks = 0u32;
                let mut played = 0u64;
                loop {
                    if let Pace::RealTimeThenStall(limit) = pace {
                        if played >= limit {
                            // The device is gone: no more calls, and no end of stream seen.
                            return;
                        }
                    }
                    if lost.load(Ordering::Relaxed) {
                        return;
                    }
                    let before = reader.clock().samples_played();
                    let n = reader.pull(&mut buf);
                    played += n as u64;
                    if n > 0 {
                        if let Ok(mut l) = log2.lock() {
                            let now = Instant::now();
                            if l.first_sample_at.is_none() {
                                l.first_sample_at = Some(now);
                            }
                            l.samples.extend_from_slice(&buf[..n]);
                            l.pulls.push((now, before));
                        }
                    }
                    if reader.is_done() {
                        break;
                    }
                    match pace {
                        Pace::RealTime | Pace::RealTimeThenStall(_) => {
                            blocks += 1;
                            let due = start + Duration::from_millis(10) * blocks;
                            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                                std::thread::sleep(wait);
                            }
                        }
                        Pace::AsFastAsPossible => {
                            if n == 0 {
                                std::thread::sleep(Duration::from_micros(200));
                            }
                        }
                    }
                }
                done2.store(true, Ordering::Release);
            });
        let thread = thread.map_err(|_| AudioError::ThreadFailed)?;
        let block = match pace {
            Pace::RealTime | Pace::RealTimeThenStall(_) => MOCK_BLOCK,
            Pace::AsFastAsPossible => Duration::ZERO,
        };
        Ok((
            Output {
                backend: Backend::Mock { thread, log },
                clock,
                done,
                watch,
                started: Instant::now(),
                timing: OutputTiming {
                    latency: queued + block,
                    block,
                    source: "mock device",
                },
            },
            writer,
        ))
    }

    /// The playback clock.
    pub fn clock(&self) -> PlaybackClock {
        self.clock.clone()
    }

    /// How the clock relates to what is heard.
    pub fn timing(&self) -> OutputTiming {
        self.timing
    }

    /// The mock device's position, in samples, that the listener hears at `at` (`None` before
    /// the first sample is heard, and for a real device).
    pub fn heard_at(&self, at: Instant) -> Option<f64> {
        let Backend::Mock { log, .. } = &self.backend else {
            return None;
        };
        let queued = self.timing.latency.saturating_sub(self.timing.block);
        let rate = f64::from(self.clock.sample_rate());
        let log = log.lock().ok()?;
        let i = log
            .pulls
            .partition_point(|(t, _)| *t + queued <= at)
            .checked_sub(1)?;
        let (t, before) = log.pulls[i];
        let after = log
            .pulls
            .get(i + 1)
            .map_or(self.clock.samples_played(), |p| p.1);
        let since = at.duration_since(t + queued).as_secs_f64();
        Some((before as f64 + since * rate).min(after as f64))
    }

    /// Whether the stream has ended and everything was played.
    pub fn is_done(&self) -> bool {
        self.done.load(Ordering::Acquire)
    }

    /// Whether the device went away mid-stream and the rest plays silently on the wall clock.
    pub fn device_lost(&self) -> bool {
        self.watch.lost.load(Ordering::Acquire)
    }

    /// Time from opening the output to its first real sample (mock only).
    pub fn first_sample_after(&self) -> Option<Duration> {
        match &self.backend {
            Backend::Mock { log, .. } => log
                .lock()
                .ok()
                .and_then(|l| l.first_sample_at)
                .map(|t| t.duration_since(self.started)),
            Backend::Device(_) | Backend::Closed => None,
        }
    }

    /// Waits until the stream ended (the writer finished or was dropped) and everything was
    /// played; returns what the mock device played (empty for a real device).
    pub fn wait(mut self) -> Result<Vec<f32>, AudioError> {
        while !self.done.load(Ordering::Acquire) {
            std::thread::sleep(Duration::from_millis(5));
        }
        let backend = std::mem::replace(&mut self.backend, Backend::Closed);
        match backend {
            Backend::Device(sink) => {
                // Let the device's own buffer drain before closing it.
                if !self.device_lost() {
                    std::thread::sleep(Duration::from_millis(150));
                }
                drop(sink);
                Ok(Vec::new())
            }
            Backend::Mock { thread, log } => {
                thread.join().map_err(|_| AudioError::ThreadFailed)?;
                let mut l = log.lock().map_err(|_| AudioError::ThreadFailed)?;
                Ok(std::mem::take(&mut l.samples))
            }
            Backend::Closed => Ok(Vec::new()),
        }
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // The watch thread ends within one of its 20 ms naps.
        self.watch.stop.store(true, Ordering::Release);
    }
}

/// The timing of a rodio device from the configuration it reports: its buffer is the block,
/// and a sample is heard after the buffer it came in and the one before it (the device plays
/// one buffer while the next is filled).
fn device_timing(config: &rodio::stream::DeviceSinkConfig) -> OutputTiming {
    let rate = config.sample_rate().get();
    match config.buffer_size() {
        rodio::cpal::BufferSize::Fixed(frames) if rate > 0 && *frames > 0 => {
            let block = Duration::from_secs_f64(f64::from(*frames) / f64::from(rate));
            OutputTiming {
                latency: 2 * block,
                block,
                source: "the device's buffer size",
            }
        }
        _ => OutputTiming {
            latency: 2 * DEFAULT_DEVICE_BLOCK,
            block: DEFAULT_DEVICE_BLOCK,
            source: "assumed (the device does not say)",
        },
    }
}
