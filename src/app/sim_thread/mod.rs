//! The simulation thread: the face stepped at a fixed rate (40 Hz) on its own named thread, on a
//! drift-free schedule, talking to the UI only through a bounded command channel and a triple
//! buffer of snapshots.
//!
//! - [`SimThread::spawn`] starts the thread ("sim") around a [`FaceStepper`] (the mass-spring
//!   simulation, or the head at rest) and a [`Clock`] ([`RealClock`], or `MockClock` in
//!   tests).
//! - The thread's work is [`SimState::tick`]: a pure function of the state and the tick's
//!   inputs (time, commands, stop, activation), which tests drive without a thread; the
//!   thread is a loop around it that reads the channel and the clock, sleeps and publishes.
//! - The UI sends [`SimCommand`]s with [`SimThread::send`], which never blocks: when the channel
//!   is full the newest target is kept and sent on the next call.
//! - Step `n` is due at `start + n·dt`: deadlines come from the step count, never from the time
//!   the last step took, so lateness never accumulates. A thread that wakes late runs the steps it
//!   owes (at most [`SimConfig::max_catch_up`] of them; older ones are dropped and counted).
//! - Controls move toward the target through a critically damped second-order filter, so the
//!   face eases into a new expression instead of jumping.
//! - Speech: the "tts" worker starts an utterance with [`SimCommand::Speak`] (its audio clock
//!   and the output's latency) and sends it sentence by sentence ([`SimCommand::SpeechPart`]);
//!   each step the thread reads the audio position and samples the sentence at the moment the
//!   listener hears when the step's state is drawn: the clock's front (the device takes its
//!   samples in blocks, the front runs on between them) carried on to the end of the step,
//!   less the output's latency. The expression is shifted by however far the user's eased
//!   target has moved since the sentence was planned (a new emotion shows at once).
//!   [`SimThread::stop_speech`] ends it at the next step.
//! - Time stamps: every state carries the time it stands for ([`FaceSample::time`], the end
//!   of its step): step n runs at n·dt and gives the face for (n + 1)·dt, so the window,
//!   which draws at its clock's now, finds states on both sides of now
//!   ([`Published::interpolate`]) and shows the face of now, with no interpolation delay.
//! - Breathing ([`SimCommand::Breathing`]): a [`LiveBreathing`](crate::emotion::bodily::LiveBreathing) cycle at the activation of the
//!   emotion shown ([`SimThread::set_activation`]), in-breaths only in the pauses of speech,
//!   added on top of the face's controls by [`BreathingRules::apply`](crate::emotion::bodily::BreathingRules::apply).
//! - Every wake-up publishes a [`Published`] value: the last two states with their times, and
//!   the schedule's statistics. [`Published::interpolate`] gives the state to draw at a given
//!   time, between the two.
//!
//! ```
//! use std::sync::Arc;
//! use std::time::Duration;
//! use talking_head::app::sim_thread::*;
//! use talking_head::controls::{Control, FaceControls};
//! let clock = Arc::new(MockClock::new());
//! let stepper = RestPose::new(vec![glam::Vec3::ZERO; 4]);
//! let mut sim = SimThread::spawn(Box::new(stepper), clock.clone(), SimConfig::default()).unwrap();
//! sim.send(SimCommand::Jump(FaceControls::neutral().with(Control::JawOpen, 0.5)));
//! clock.advance(Duration::from_millis(100));
//! assert!(sim.wait_for_step(4, Duration::from_secs(5)));
//! assert_eq!(sim.latest().current.controls[Control::JawOpen], 0.5);
//! ```

mod clock;
mod messages;
mod stepper;
mod worker;

#[cfg(any(test, feature = "test-support"))]
pub use clock::MockClock;
pub use clock::{Clock, RealClock};
pub use messages::{FaceSample, Published, SimCommand, SimStats, SpeechPart, SpeechStart};
pub use stepper::{FaceStepper, RestPose};
pub use worker::{SimState, TickInputs, TickOutput};

use crate::controls::FaceControls;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::Arc;
use std::time::{Duration, Instant};
use triple_buffer::{triple_buffer, Output};
use worker::{Inputs, Worker};

/// Settings of the thread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Steps per second (the paper's 40 Hz).
    pub rate_hz: f64,
    /// Time for the controls to cover 95 % of the way to a new target, seconds.
    pub transition_s: f64,
    /// Most steps run at one wake-up to catch up; older missed steps are dropped.
    pub max_catch_up: u32,
    /// Commands the channel holds.
    pub channel_capacity: usize,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            rate_hz: 40.0,
            transition_s: 0.5,
            max_catch_up: 8,
            channel_capacity: 16,
        }
    }
}

impl SimConfig {
    /// The fixed step.
    pub fn dt(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.rate_hz)
    }
}

/// Why the thread could not start.
#[derive(Debug, thiserror::Error)]
pub enum SimThreadError {
    /// The configuration is unusable.
    #[error("simulation settings: {0}")]
    BadConfig(String),
    /// The operating system would not start the thread.
    #[error("cannot start the simulation thread: {0}")]
    Spawn(#[from] std::io::Error),
}

/// The handle the UI holds.
pub struct SimThread {
    commands: SyncSender<SimCommand>,
    pending: Option<SimCommand>,
    snapshots: Output<Published>,
    stop: Arc<AtomicBool>,
    step: Arc<AtomicU64>,
    inputs: Arc<Inputs>,
    clock: Arc<dyn Clock>,
    origin: Duration,
    config: SimConfig,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for SimThread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimThread")
            .field("config", &self.config)
            .field("step", &self.step.load(Ordering::Relaxed))
            .finish()
    }
}

impl SimThread {
    /// Starts the "sim" thread.
    pub fn spawn(
        stepper: Box<dyn FaceStepper>,
        clock: Arc<dyn Clock>,
        config: SimConfig,
    ) -> Result<SimThread, SimThreadError> {
        if !(config.rate_hz.is_finite() && config.rate_hz >= 1.0 && config.rate_hz <= 1000.0) {
            return Err(SimThreadError::BadConfig(format!(
                "rate {} Hz is outside 1-1000 Hz",
                config.rate_hz
            )));
        }
        if !(config.transition_s.is_finite() && config.transition_s >= 0.0) {
            return Err(SimThreadError::BadConfig(format!(
                "transition time {} s is not a time",
                config.transition_s
            )));
        }
        if let Some(step_s) = stepper.step_s() {
            let dt = config.dt().as_secs_f64();
            if (step_s - dt).abs() > 1e-6 {
                return Err(SimThreadError::BadConfig(format!(
                    "the simulation steps {:.1} ms at a time but the thread runs at {} Hz ({:.1} ms)",
                    step_s * 1e3,
                    config.rate_hz,
                    dt * 1e3
                )));
            }
        }
        let (tx, rx) = sync_channel(config.channel_capacity.max(1));
        // The face before the first step: what is shown until the first step's end.
        let start = FaceSample {
            step: 0,
            time: config.dt(),
            speech_ms: None,
            nodes: stepper.skin_nodes().to_vec(),
            controls: FaceControls::neutral(),
            face: FaceControls::neutral(),
            breath: 0.0,
        };
        let first = Published {
            previous: start.clone(),
            current: start,
            target: FaceControls::neutral(),
            stats: SimStats::default(),
            speaking: None,
        };
        let (writer, reader) = triple_buffer(&first);
        let stop = Arc::new(AtomicBool::new(false));
        let step = Arc::new(AtomicU64::new(0));
        let inputs = Arc::new(Inputs::default());
        // The schedule starts now, on the caller's thread, so a test's clock cannot move
        // before the thread has read it.
        let start = clock.now();
        let worker = Worker {
            start,
            state: SimState::new(stepper, config),
            clock: Arc::clone(&clock),
            commands: rx,
            out: writer,
            stop: Arc::clone(&stop),
            step: Arc::clone(&step),
            inputs: Arc::clone(&inputs),
        };
        let thread = std::thread::Builder::new()
            .name("sim".into())
            .spawn(move || worker.run())?;
        Ok(SimThread {
            commands: tx,
            pending: None,
            snapshots: reader,
            stop,
            step,
            inputs,
            clock,
            origin: start,
            config,
            thread: Some(thread),
        })
    }

    /// When step `n` is due on the thread's clock (it is published soon after).
    pub fn step_due(&self, n: u64) -> Duration {
        let dt_ns = self.config.dt().as_nanos() as u64;
        self.origin + Duration::from_nanos(dt_ns.saturating_mul(n))
    }

    /// A sender for the speech worker: it may wait (the thread drains the channel every step),
    /// the UI never does.
    pub fn speech_sender(&self) -> SyncSender<SimCommand> {
        self.commands.clone()
    }

    /// Sets the activation of the emotion shown (breathing follows it).
    pub fn set_activation(&self, activation: f64) {
        let a = if activation.is_finite() {
            activation
        } else {
            0.0
        };
        self.inputs.activation.store(a.to_bits(), Ordering::Release);
    }

    /// Stops utterance `id` (and any older one) at the next step; its later commands are
    /// ignored.
    pub fn stop_speech(&self, id: u64) {
        self.inputs.stopped.fetch_max(id, Ordering::AcqRel);
    }

    /// Sends a command without waiting. When the channel is full the command is kept (a newer
    /// one replaces it) and sent on a later call. Returns whether it went out now.
    pub fn send(&mut self, command: SimCommand) -> bool {
        self.pending = Some(command);
        self.flush()
    }

    /// Tries again to send a command that found the channel full. Returns whether nothing is
    /// left waiting.
    pub fn flush(&mut self) -> bool {
        let Some(c) = self.pending.take() else {
            return true;
        };
        match self.commands.try_send(c) {
            Ok(()) => true,
            Err(TrySendError::Full(c)) => {
                self.pending = Some(c);
                false
            }
            // The thread is gone; nothing will ever read it.
            Err(TrySendError::Disconnected(_)) => true,
        }
    }

    /// The newest published value (never waits for the thread).
    pub fn latest(&mut self) -> &Published {
        self.snapshots.read()
    }

    /// Steps run so far.
    pub fn steps(&self) -> u64 {
        self.step.load(Ordering::Acquire)
    }

    /// The clock the thread runs on.
    pub fn clock(&self) -> &Arc<dyn Clock> {
        &self.clock
    }

    /// The clock's time when the schedule started: [`FaceSample::time`] counts from it.
    pub fn origin(&self) -> Duration {
        self.origin
    }

    /// The clock's time now on the schedule's time-line (as [`FaceSample::time`] counts): what
    /// to draw the face for.
    pub fn now(&self) -> Duration {
        self.clock.now().saturating_sub(self.origin)
    }

    /// The settings.
    pub fn config(&self) -> SimConfig {
        self.config
    }

    /// Waits (real time, at most `timeout`) until `step` steps have run; for tests and tools.
    pub fn wait_for_step(&self, step: u64, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        while self.steps() < step {
            if Instant::now() > until {
                return false;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        true
    }

    /// Whether the thread has stopped (it stops only when told to, or if the stepper panicked).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }
}

impl Drop for SimThread {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controls::Control;
    use glam::Vec3;

    #[test]
    fn interpolation_places_states_by_their_time() {
        let mut p = Published::default();
        p.previous.nodes = vec![Vec3::ZERO];
        p.previous.step = 3;
        p.previous.time = Duration::from_millis(100);
        p.previous.speech_ms = Some(40.0);
        p.current.nodes = vec![Vec3::X];
        p.current.step = 4;
        p.current.time = Duration::from_millis(125);
        p.current.speech_ms = Some(65.0);
        p.current.controls = FaceControls::neutral().with(Control::JawOpen, 1.0);
        let dt = Duration::from_millis(25);
        let mut nodes = Vec::new();
        // Step 4 ran at 100 ms and stands for 125 ms: at 110 ms the face is 40 % of the way.
        let (c, a) = p.interpolate(Duration::from_millis(110), dt, &mut nodes);
        assert!((a - 0.4).abs() < 1e-5);
        assert!((nodes[0].x - 0.4).abs() < 1e-5);
        assert!((c[Control::JawOpen] - 0.4).abs() < 1e-5);
        let heard = p
            .speech_ms_at(Duration::from_millis(110))
            .expect("speaking");
        assert!((heard - 50.0).abs() < 1e-9, "{heard}");
        // A late thread: the newest state holds.
        let (_, a) = p.interpolate(Duration::from_millis(500), dt, &mut nodes);
        assert_eq!(a, 1.0);
        assert_eq!(nodes[0], Vec3::X);
    }

    #[test]
    fn a_bad_rate_is_refused() {
        let err = SimThread::spawn(
            Box::new(RestPose::new(Vec::new())),
            Arc::new(MockClock::new()),
            SimConfig {
                rate_hz: 0.0,
                ..SimConfig::default()
            },
        )
        .expect_err("zero rate");
        assert!(err.to_string().contains("rate 0 Hz"), "{err}");
    }
}
