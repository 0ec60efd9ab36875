//! A bounded single-producer, single-consumer sample queue that neither locks nor allocates
//! after it is made, for feeding the audio callback from the synthesis thread; and the
//! playback clock the callback advances.
//!
//! Slots are `AtomicU32` holding `f32` bits, so the queue needs no `unsafe`. The producer
//! owns the write index and the consumer the read index; each publishes its index with
//! release ordering and reads the other's with acquire ordering.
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

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;

struct Shared {
    slots: Box<[AtomicU32]>,
    /// Total samples written (producer).
    written: AtomicUsize,
    /// Total samples read (consumer).
    read: AtomicUsize,
    /// No more samples will come.
    finished: AtomicBool,
}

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
    shared: Arc<Shared>,
    sample_rate: u32,
}

/// The consuming end (the audio callback).
pub struct StreamReader {
    shared: Arc<Shared>,
    clock: PlaybackClock,
}

/// A queue of `capacity` samples at `sample_rate` (capacity at least 1).
pub fn stream(capacity: usize, sample_rate: u32) -> (StreamWriter, StreamReader) {
    let slots: Box<[AtomicU32]> = (0..capacity.max(1)).map(|_| AtomicU32::new(0)).collect();
    let shared = Arc::new(Shared {
        slots,
        written: AtomicUsize::new(0),
        read: AtomicUsize::new(0),
        finished: AtomicBool::new(false),
    });
    (
        StreamWriter {
            shared: Arc::clone(&shared),
            sample_rate,
        },
        StreamReader {
            shared,
            clock: PlaybackClock::new(sample_rate),
        },
    )
}

impl StreamWriter {
    /// Queues as many of `samples` as fit; returns how many.
    pub fn push(&mut self, samples: &[f32]) -> usize {
        let cap = self.shared.slots.len();
        let w = self.shared.written.load(Ordering::Relaxed);
        let r = self.shared.read.load(Ordering::Acquire);
        let free = cap - (w - r);
        let n = free.min(samples.len());
        for (i, &s) in samples[..n].iter().enumerate() {
            self.shared.slots[(w + i) % cap].store(s.to_bits(), Ordering::Relaxed);
        }
        self.shared.written.store(w + n, Ordering::Release);
        n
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
        let w = self.shared.written.load(Ordering::Relaxed);
        w - self.shared.read.load(Ordering::Acquire)
    }

    /// Marks the end of the stream: once the queue drains, the reader reports the end.
    pub fn finish(&self) {
        self.shared.finished.store(true, Ordering::Release);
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
    ///
    /// The samples are claimed by one compare-and-swap of the read index, so a second reader
    /// made by [`StreamReader::handover`] may take over from a device that stopped calling
    /// (each sample is still taken once, and counted once by the clock).
    pub fn pull(&mut self, out: &mut [f32]) -> usize {
        let cap = self.shared.slots.len();
        loop {
            let r = self.shared.read.load(Ordering::Acquire);
            let w = self.shared.written.load(Ordering::Acquire);
            let n = (w - r).min(out.len());
            for (i, o) in out[..n].iter_mut().enumerate() {
                *o = f32::from_bits(self.shared.slots[(r + i) % cap].load(Ordering::Relaxed));
            }
            if self
                .shared
                .read
                .compare_exchange(r, r + n, Ordering::AcqRel, Ordering::Acquire)
                .is_ok()
            {
                out[n..].iter_mut().for_each(|o| *o = 0.0);
                self.clock.advance(n as u64);
                return n;
            }
            // Another reader took these samples first: read again from where it stopped.
        }
    }

    /// A second reader of the same stream and clock, for taking over when the device that
    /// holds this one has gone (see [`crate::audio::Output`]).
    pub fn handover(&self) -> StreamReader {
        StreamReader {
            shared: Arc::clone(&self.shared),
            clock: self.clock.clone(),
        }
    }

    /// Samples queued but not yet taken.
    pub fn pending(&self) -> usize {
        let w = self.shared.written.load(Ordering::Acquire);
        w - self.shared.read.load(Ordering::Acquire)
    }

    /// One sample, or `None` when nothing is queued (an underrun, or the end).
    pub fn next_sample(&mut self) -> Option<f32> {
        let mut one = [0.0f32];
        (self.pull(&mut one) == 1).then_some(one[0])
    }

    /// Whether the writer has finished and every sample has been taken.
    pub fn is_done(&self) -> bool {
        self.shared.finished.load(Ordering::Acquire)
            && self.shared.read.load(Ordering::Relaxed)
                == self.shared.written.load(Ordering::Acquire)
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
