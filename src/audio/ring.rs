//! A bounded single-producer, single-consumer sample queue that neither locks nor allocates
//! after it is made, for feeding the audio callback from the synthesis thread; and the
//! playback clock the callback advances.
//!
//! The queue is an [`rtrb`] ring buffer (the ecosystem's real-time-safe SPSC queue: wait-free
//! push and pop, copying whole slices, its indices on separate cache lines); this module adds
//! what the face needs around it: an end-of-stream mark, silence on underrun, and the
//! [`PlaybackClock`], an atomic count of the samples the device has taken.
//!
//! ```
//! use talking_head::audio::ring::stream;
//! let (mut tx, mut rx) = stream(8, 16_000);
//! assert_eq!(tx.push(&[0.1, 0.2, 0.3]), 3);
//! let mut out = [0.0; 4];
//! assert_eq!(rx.pull(&mut out), 3); // the fourth sample is silence (an underrun)
//! assert_eq!(out, [0.1, 0.2, 0.3, 0.0]);
//! assert_eq!(rx.clock().samples_played(), 3);
//! ```

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// How far playback has got: the number of real samples the output has taken (underrun
/// silence does not count), readable from any thread without locking.
#[derive(Debug, Clone)]
pub struct PlaybackClock {
    played: Arc<AtomicU64>,
    sample_rate: u32,
}

impl PlaybackClock {
    /// A clock at zero.
    pub fn new(sample_rate: u32) -> Self {
        Self {
            played: Arc::new(AtomicU64::new(0)),
            sample_rate,
        }
    }

    /// Samples played so far.
    pub fn samples_played(&self) -> u64 {
        self.played.load(Ordering::Acquire)
    }

    /// Seconds played so far.
    pub fn seconds(&self) -> f64 {
        if self.sample_rate == 0 {
            0.0
        } else {
            self.samples_played() as f64 / f64::from(self.sample_rate)
        }
    }

    /// The stream's sample rate.
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    fn advance(&self, n: u64) {
        self.played.fetch_add(n, Ordering::AcqRel);
    }
}

/// The producing end (the synthesis side).
pub struct StreamWriter {
    tx: rtrb::Producer<f32>,
    /// No more samples will come (set by [`StreamWriter::finish`] or on drop).
    finished: Arc<AtomicBool>,
    sample_rate: u32,
}

/// The consuming end (the audio callback).
pub struct StreamReader {
    rx: rtrb::Consumer<f32>,
    finished: Arc<AtomicBool>,
    clock: PlaybackClock,
}

/// A queue of `capacity` samples at `sample_rate` (capacity at least 1).
pub fn stream(capacity: usize, sample_rate: u32) -> (StreamWriter, StreamReader) {
    let (tx, rx) = rtrb::RingBuffer::new(capacity.max(1));
    let finished = Arc::new(AtomicBool::new(false));
    (
        StreamWriter {
            tx,
            finished: Arc::clone(&finished),
            sample_rate,
        },
        StreamReader {
            rx,
            finished,
            clock: PlaybackClock::new(sample_rate),
        },
    )
}

impl StreamWriter {
    /// Queues as many of `samples` as fit; returns how many.
    pub fn push(&mut self, samples: &[f32]) -> usize {
        let (pushed, _) = self.tx.push_partial_slice(samples);
        pushed.len()
    }

    /// Queues all of `samples`, waiting (1 ms naps) while the queue is full. Returns false if
    /// `cancel` was set before everything was queued.
    pub fn push_all(&mut self, mut samples: &[f32], cancel: &AtomicBool) -> bool {
        while !samples.is_empty() {
            if cancel.load(Ordering::Relaxed) {
                return false;
            }
            let n = self.push(samples);
            samples = &samples[n..];
            if !samples.is_empty() {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
        true
    }

    /// Samples queued but not yet taken.
    pub fn pending(&self) -> usize {
        self.tx.buffer().capacity() - self.tx.slots()
    }

    /// Marks the end of the stream: once the queue drains, the reader reports the end.
    pub fn finish(&self) {
        self.finished.store(true, Ordering::Release);
    }

    /// The stream's sample rate.
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }
}

impl Drop for StreamWriter {
    fn drop(&mut self) {
        self.finish();
    }
}

impl StreamReader {
    /// Fills `out` with queued samples, padding with silence when the queue runs dry; returns
    /// how many real samples it took. Never blocks, locks or allocates.
    pub fn pull(&mut self, out: &mut [f32]) -> usize {
        let (popped, rest) = self.rx.pop_partial_slice(out);
        let n = popped.len();
        rest.fill(0.0);
        self.clock.advance(n as u64);
        n
    }

    /// One sample, or `None` when nothing is queued (an underrun, or the end).
    pub fn next_sample(&mut self) -> Option<f32> {
        match self.rx.pop() {
            Ok(s) => {
                self.clock.advance(1);
                Some(s)
            }
            Err(_) => None,
        }
    }

    /// Whether the writer has finished and every sample has been taken.
    pub fn is_done(&self) -> bool {
        // Every push happened before the mark was set, so once it is seen an empty queue
        // is the end.
        self.finished.load(Ordering::Acquire) && self.rx.is_empty()
    }

    /// The clock this reader advances.
    pub fn clock(&self) -> PlaybackClock {
        self.clock.clone()
    }

    /// The stream's sample rate.
    pub fn sample_rate(&self) -> u32 {
        self.clock.sample_rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_around_and_bounds_the_producer() {
        let (mut tx, mut rx) = stream(4, 8_000);
        assert_eq!(tx.push(&[1.0, 2.0, 3.0, 4.0, 5.0]), 4);
        let mut out = [0.0; 3];
        assert_eq!(rx.pull(&mut out), 3);
        assert_eq!(tx.push(&[5.0, 6.0, 7.0, 8.0]), 3);
        let mut out = [0.0; 5];
        assert_eq!(rx.pull(&mut out), 4);
        assert_eq!(out, [4.0, 5.0, 6.0, 7.0, 0.0]);
        assert!(!rx.is_done());
        tx.finish();
        assert!(rx.is_done());
        assert_eq!(rx.clock().samples_played(), 7);
    }

    #[test]
    fn threads_pass_every_sample_in_order() {
        let (mut tx, mut rx) = stream(64, 16_000);
        let producer = std::thread::spawn(move || {
            let data: Vec<f32> = (0..10_000).map(|i| i as f32).collect();
            let cancel = AtomicBool::new(false);
            assert!(tx.push_all(&data, &cancel));
        });
        let mut got = Vec::with_capacity(10_000);
        let mut buf = [0.0f32; 37];
        while !rx.is_done() {
            let n = rx.pull(&mut buf);
            got.extend_from_slice(&buf[..n]);
        }
        producer.join().expect("producer thread");
        assert_eq!(got.len(), 10_000);
        assert!(got.iter().enumerate().all(|(i, &v)| v == i as f32));
    }
}
