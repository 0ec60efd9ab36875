//! The simulation thread: the face stepped at a fixed rate (40 Hz) on its own named thread, on a
//! drift-free schedule, talking to the UI only through a bounded command channel and a triple
//! buffer of snapshots.
//!
//! - [`SimThread::spawn`] starts the thread ("sim") around a [`FaceStepper`] (the mass-spring
//!   simulation, or the head at rest) and a [`Clock`] ([`RealClock`], or [`MockClock`] in
//!   tests).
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
//! - Breathing ([`SimCommand::Breathing`]): a [`LiveBreathing`] cycle at the activation of the
//!   emotion shown ([`SimThread::set_activation`]), in-breaths only in the pauses of speech,
//!   added on top of the face's controls by [`BreathingRules::apply`].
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

use crate::animation::clock::MediaClock;
use crate::animation::Animator;
use crate::controls::{Control, FaceControls, CONTROL_COUNT};
use crate::emotion::bodily::{BreathingRules, LiveBreathing};
use glam::Vec3;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};
use triple_buffer::{triple_buffer, Input, Output};

/// What the thread needs to know about time.
pub trait Clock: Send + Sync {
    /// Time since some fixed origin.
    fn now(&self) -> Duration;
    /// Sleeps until `deadline` or for at most `max_wait`, whichever comes first (the thread
    /// wakes now and then to look at its commands).
    fn sleep_until(&self, deadline: Duration, max_wait: Duration);
}

/// The real monotonic clock.
#[derive(Debug, Clone, Copy)]
pub struct RealClock {
    origin: Instant,
}

impl RealClock {
    /// A clock whose origin is now.
    pub fn new() -> Self {
        RealClock {
            origin: Instant::now(),
        }
    }
}

impl Default for RealClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for RealClock {
    fn now(&self) -> Duration {
        self.origin.elapsed()
    }

    fn sleep_until(&self, deadline: Duration, max_wait: Duration) {
        let wait = deadline.saturating_sub(self.now()).min(max_wait);
        if !wait.is_zero() {
            std::thread::sleep(wait);
        }
    }
}

/// A clock that only moves when told to ([`MockClock::advance`]), for tests: a sleeping thread
/// wakes when the time it waits for has come.
#[derive(Debug, Default)]
pub struct MockClock {
    now: Mutex<Duration>,
    moved: Condvar,
}

impl MockClock {
    /// A mock clock at time zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Moves the clock forward and wakes sleepers.
    pub fn advance(&self, by: Duration) {
        if let Ok(mut now) = self.now.lock() {
            *now += by;
        }
        self.moved.notify_all();
    }
}

impl Clock for MockClock {
    fn now(&self) -> Duration {
        self.now.lock().map(|n| *n).unwrap_or_default()
    }

    fn sleep_until(&self, deadline: Duration, max_wait: Duration) {
        let Ok(guard) = self.now.lock() else {
            return;
        };
        // `max_wait` is real time here: the mock clock may never reach the deadline.
        let _ = self
            .moved
            .wait_timeout_while(guard, max_wait, |now| *now < deadline);
    }
}

/// One step of the face: the seam between the thread and whatever moves the skin.
pub trait FaceStepper: Send {
    /// Advances the face by one fixed step under `controls`.
    fn step(&mut self, controls: &FaceControls);
    /// Skin node positions after the last step (head frame, metres).
    fn skin_nodes(&self) -> &[Vec3];
    /// The fixed step it was built for, seconds, if it has one (the thread refuses to run it
    /// at another rate).
    fn step_s(&self) -> Option<f64> {
        None
    }
}

/// The head at rest: the skin never moves (jaw, eyes and head still follow their controls,
/// which the renderer applies rigidly). Used where no simulation is available.
#[derive(Debug, Clone)]
pub struct RestPose {
    nodes: Vec<Vec3>,
}

impl RestPose {
    /// The skin held at these node positions.
    pub fn new(nodes: Vec<Vec3>) -> Self {
        RestPose { nodes }
    }
}

impl FaceStepper for RestPose {
    fn step(&mut self, _controls: &FaceControls) {}

    fn skin_nodes(&self) -> &[Vec3] {
        &self.nodes
    }
}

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

/// One sentence of an utterance, planned and synthesized, ready to play.
#[derive(Debug, Clone)]
pub struct SpeechPart {
    /// Where the sentence's time-line has its 0 on the utterance's time-line, ms (the length
    /// of the sentences before it).
    pub start_ms: f64,
    /// The sentence's animation.
    pub animator: Arc<Animator>,
    /// The blended expression (without the expert overrides) of the emotion it was planned
    /// with: while it plays, the expression is shifted by the user's eased target minus this.
    pub base: FaceControls,
    /// The activation it was planned with.
    pub base_activation: f64,
}

/// The start of an utterance.
#[derive(Clone)]
pub struct SpeechStart {
    /// Which utterance (increasing).
    pub id: u64,
    /// Where playback is (the audio device's clock, or a silent one paced by the wall clock).
    pub clock: Arc<dyn MediaClock>,
    /// Audio before the time-line's 0 (the silence the animation's lead-in plays over), ms.
    pub lead_ms: f64,
    /// From the clock's front to the listener's ear, ms ([`crate::audio::OutputTiming`]).
    pub latency_ms: f64,
    /// The most the clock jumps at once (the device's block), ms.
    pub block_ms: f64,
}

impl std::fmt::Debug for SpeechStart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpeechStart")
            .field("id", &self.id)
            .field("position_ms", &self.clock.position_ms())
            .field("lead_ms", &self.lead_ms)
            .field("latency_ms", &self.latency_ms)
            .field("block_ms", &self.block_ms)
            .finish()
    }
}

/// What the UI (and the speech worker) ask of the thread.
#[derive(Debug, Clone)]
pub enum SimCommand {
    /// Move toward these controls (eased).
    Target(FaceControls),
    /// Take these controls at once, without easing (start-up, tests).
    Jump(FaceControls),
    /// Breathe by these rules (`None`: no breathing).
    Breathing(Option<Arc<BreathingRules>>),
    /// Start playing an utterance (replacing one under way).
    Speak(SpeechStart),
    /// The next sentence of utterance `id`.
    SpeechPart(u64, Box<SpeechPart>),
    /// Utterance `id` has no more sentences: it ends after the last one's tail.
    SpeechEnd(u64),
}

/// One simulated state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FaceSample {
    /// The step that produced it (0: the start).
    pub step: u64,
    /// The time it represents on the thread's clock, from the schedule's start
    /// ([`SimThread::origin`]): the end of its step. Step n runs when the clock reaches n·dt
    /// and gives the face for (n + 1)·dt (its controls are those of that moment), so the
    /// window, drawing at [`SimThread::now`], has a state on either side of now and
    /// interpolates without a delay.
    pub time: Duration,
    /// The position on the utterance's time-line this state shows, ms: the moment the
    /// listener hears at `time` (None out of speech).
    pub speech_ms: Option<f64>,
    /// Skin node positions.
    pub nodes: Vec<Vec3>,
    /// The controls it was stepped with (the face's and breathing).
    pub controls: FaceControls,
    /// The face's controls before breathing was added (eased target or speech).
    pub face: FaceControls,
    /// Lung volume of the breathing cycle, 0-1.
    pub breath: f32,
}

/// The schedule's record, kept by the thread.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimStats {
    /// Steps run.
    pub steps: u64,
    /// Steps dropped because the thread woke too late to catch up.
    pub dropped: u64,
    /// Wake-ups that ran steps.
    pub wakes: u64,
    /// Wake-ups that had to run more than one step.
    pub late_wakes: u64,
    /// Sum of each wake-up's lateness behind its first due step, seconds.
    pub lateness_sum_s: f64,
    /// The largest lateness, seconds.
    pub lateness_max_s: f64,
    /// Sum of the stepper's own time, seconds.
    pub step_time_sum_s: f64,
    /// The longest step, seconds.
    pub step_time_max_s: f64,
}

impl SimStats {
    /// Mean lateness of a wake-up behind its deadline (the schedule's jitter), seconds.
    pub fn mean_lateness_s(&self) -> f64 {
        if self.wakes == 0 {
            0.0
        } else {
            self.lateness_sum_s / self.wakes as f64
        }
    }

    /// Mean time of one step, seconds.
    pub fn mean_step_s(&self) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            self.step_time_sum_s / self.steps as f64
        }
    }
}

/// What the thread publishes after every wake-up.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Published {
    /// The state before the newest one.
    pub previous: FaceSample,
    /// The newest state.
    pub current: FaceSample,
    /// The target the controls are moving toward.
    pub target: FaceControls,
    /// The schedule so far.
    pub stats: SimStats,
    /// The utterance being played, if any, and the position on its time-line, ms.
    pub speaking: Option<(u64, f64)>,
}

impl Published {
    /// The blend factor of the newest state at time `now` (same clock as the thread's): where
    /// `now` lies between the two states' times, clamped to them (a late thread shows its
    /// newest state until the next one comes).
    pub fn alpha_at(&self, now: Duration) -> f32 {
        self.fraction_at(now) as f32
    }

    /// [`Published::alpha_at`] in full precision.
    fn fraction_at(&self, now: Duration) -> f64 {
        let (a, b) = (self.previous.time, self.current.time);
        if self.current.step == self.previous.step || b <= a {
            return 1.0;
        }
        (now.saturating_sub(a).as_secs_f64() / (b - a).as_secs_f64()).clamp(0.0, 1.0)
    }

    /// The utterance's time-line position the face drawn at `now` shows, ms (None out of
    /// speech).
    pub fn speech_ms_at(&self, now: Duration) -> Option<f64> {
        let alpha = self.fraction_at(now);
        match (self.previous.speech_ms, self.current.speech_ms) {
            (Some(a), Some(b)) => Some(a + (b - a) * alpha),
            (None, b) => b,
            (a, None) => a,
        }
    }

    /// The state to draw at time `now` ([`SimThread::now`]): each state carries the
    /// time it represents, the newest one a step ahead of the clock, so `now` falls between the
    /// two and the skin is interpolated there, with no delay. Writes the skin into `nodes`
    /// (reusing its allocation) and returns the controls and the blend factor used. (`dt` is
    /// the thread's step: with no step taken yet, the newest state is shown.)
    pub fn interpolate(
        &self,
        now: Duration,
        dt: Duration,
        nodes: &mut Vec<Vec3>,
    ) -> (FaceControls, f32) {
        let alpha = if dt.is_zero() {
            1.0
        } else {
            self.alpha_at(now)
        };
        nodes.clear();
        let (a, b) = (&self.previous.nodes, &self.current.nodes);
        if a.len() == b.len() {
            nodes.extend(a.iter().zip(b).map(|(p, q)| p.lerp(*q, alpha)));
        } else {
            nodes.extend_from_slice(b);
        }
        (
            self.previous.controls.lerp(&self.current.controls, alpha),
            alpha,
        )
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

/// What the UI sets without a message: read by the thread at every step.
#[derive(Debug, Default)]
struct Inputs {
    /// The activation of the emotion shown (f64 bits).
    activation: AtomicU64,
    /// Utterances with an id up to this are stopped.
    stopped: AtomicU64,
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
            stepper,
            clock: Arc::clone(&clock),
            config,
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

struct Worker {
    start: Duration,
    stepper: Box<dyn FaceStepper>,
    clock: Arc<dyn Clock>,
    config: SimConfig,
    commands: Receiver<SimCommand>,
    out: Input<Published>,
    stop: Arc<AtomicBool>,
    step: Arc<AtomicU64>,
    inputs: Arc<Inputs>,
}

/// An utterance being played.
struct Speech {
    id: u64,
    clock: Arc<dyn MediaClock>,
    lead_ms: f64,
    latency_ms: f64,
    block_ms: f64,
    /// The clock's front as last estimated: (thread time, position ms).
    front: Option<(Duration, f64)>,
    parts: Vec<SpeechPart>,
    ended: bool,
}

fn smoothstep(x: f64) -> f32 {
    let x = x.clamp(0.0, 1.0);
    (x * x * (3.0 - 2.0 * x)) as f32
}

impl Speech {
    /// Reads the audio clock at thread time `now` and estimates its front (see
    /// [`crate::audio::OutputTiming`]): the clock jumps a block at a time, the front runs on
    /// between jumps, so the estimate runs on with the thread's clock from the last one, kept
    /// within a block above the count (no drift, never backwards while the count grows).
    fn read_clock(&mut self, now: Duration) {
        let p = self.clock.position_ms();
        let p = if p.is_finite() { p } else { 0.0 };
        let predicted = match self.front {
            Some((t, f)) => f + now.saturating_sub(t).as_secs_f64() * 1000.0,
            None => p,
        };
        self.front = Some((now, predicted.clamp(p, p + self.block_ms.max(0.0))));
    }

    /// The position on the utterance's time-line that the listener hears at thread time
    /// `at`, ms: the clock's front (read at `read_clock`'s time, carried on to `at`), less
    /// the output's latency and the silence before the time-line's 0.
    fn time_ms(&self, at: Duration) -> f64 {
        let front = match self.front {
            Some((t, f)) => f + (at.as_secs_f64() - t.as_secs_f64()) * 1000.0,
            None => self.clock.position_ms(),
        };
        let t = front - self.latency_ms - self.lead_ms;
        if t.is_finite() {
            t
        } else {
            -self.lead_ms
        }
    }

    /// Whether everything has been played, tails included.
    fn over(&self, t: f64) -> bool {
        self.ended
            && self
                .parts
                .last()
                .is_none_or(|p| t >= p.start_ms + p.animator.duration_ms())
    }

    /// One part's controls at `t` with the expression shifted by `user - base`.
    fn part_sample(p: &SpeechPart, t: f64, user: &FaceControls) -> FaceControls {
        p.animator.sample_adjusted(t - p.start_ms, &|ch| {
            for &c in Control::ALL {
                let v = ch.expression.get(c) + user.get(c) - p.base.get(c);
                ch.expression.set(c, c.clamp(v));
            }
        })
    }

    /// The face's controls and activation at `t`, given the user's eased target; `None` before
    /// the first sentence's time-line begins.
    fn sample(&self, t: f64, user: &FaceControls, activation: f64) -> Option<(FaceControls, f64)> {
        let begins = |p: &SpeechPart| p.start_ms + p.animator.start_ms();
        let i = self.parts.partition_point(|p| begins(p) <= t);
        if i == 0 {
            return None;
        }
        let p = &self.parts[i - 1];
        let mut c = Self::part_sample(p, t, user);
        // The next sentence's lead-in cross-fades from the end of the one before.
        let join = (-p.animator.start_ms()).max(1.0);
        let since = t - begins(p);
        if i >= 2 && since < join {
            let before = Self::part_sample(&self.parts[i - 2], t, user);
            c = before.lerp(&c, smoothstep(since / join));
        }
        let a = p.animator.emotion().point_at(t - p.start_ms).activation + activation
            - p.base_activation;
        Some((c, a))
    }

    /// The phrases under way or ahead, as (start, end) in seconds on the breathing clock
    /// (`now_s` is `t` there).
    fn phrases(&self, t: f64, now_s: f64, out: &mut Vec<(f64, f64)>) {
        for p in &self.parts {
            for s in &p.animator.utterance().sentences {
                for ph in &s.phrases {
                    let (a, b) = (p.start_ms + ph.start_ms, p.start_ms + ph.end_ms);
                    if b >= t {
                        out.push((now_s + (a - t) / 1000.0, now_s + (b - t) / 1000.0));
                    }
                }
            }
        }
    }
}

/// Critically damped easing of every control toward its target.
struct Easing {
    value: [f32; CONTROL_COUNT],
    velocity: [f32; CONTROL_COUNT],
    omega: f32,
}

impl Easing {
    fn new(transition_s: f64) -> Self {
        // A critically damped response covers 95 % of a step in about 4.74 / ω.
        let omega = if transition_s > 0.0 {
            (4.74 / transition_s) as f32
        } else {
            f32::INFINITY
        };
        Easing {
            value: [0.0; CONTROL_COUNT],
            velocity: [0.0; CONTROL_COUNT],
            omega,
        }
    }

    fn jump(&mut self, to: &FaceControls) {
        self.value = *to.as_slice();
        self.velocity = [0.0; CONTROL_COUNT];
    }

    /// One step of `dt` seconds toward `target`, solved exactly for the critically damped
    /// oscillator (stable at any step).
    fn step(&mut self, target: &FaceControls, dt: f32) -> FaceControls {
        if !self.omega.is_finite() {
            self.jump(target);
            return *target;
        }
        let w = self.omega;
        let e = (-w * dt).exp();
        for (i, &c) in Control::ALL.iter().enumerate() {
            let x0 = self.value[i] - target.as_slice()[i];
            let v0 = self.velocity[i];
            let b = v0 + w * x0;
            let x = (x0 + b * dt) * e;
            let v = (v0 - w * b * dt) * e;
            self.value[i] = c.clamp(target.as_slice()[i] + x);
            self.velocity[i] = if v.is_finite() { v } else { 0.0 };
        }
        FaceControls::from_values(self.value)
    }
}

impl Worker {
    fn run(mut self) {
        let dt = self.config.dt();
        let dt_s = dt.as_secs_f32();
        let dt_ns = (dt.as_nanos() as u64).max(1);
        // Step n is due n·dt after the start: computed from n, so no error builds up.
        let at = |n: u64| Duration::from_nanos(dt_ns.saturating_mul(n));
        let start = self.start;
        let mut target = FaceControls::neutral();
        let mut easing = Easing::new(self.config.transition_s);
        let mut stats = SimStats::default();
        let mut previous = FaceSample {
            nodes: self.stepper.skin_nodes().to_vec(),
            ..FaceSample::default()
        };
        let mut current = previous.clone();
        let mut done: u64 = 0;
        let mut speech: Option<Speech> = None;
        let mut breathing: Option<Arc<BreathingRules>> = None;
        let mut breath = LiveBreathing::new();
        let mut phrases: Vec<(f64, f64)> = Vec::new();
        while !self.stop.load(Ordering::Acquire) {
            let stopped = self.inputs.stopped.load(Ordering::Acquire);
            loop {
                match self.commands.try_recv() {
                    Ok(SimCommand::Target(c)) => target = c,
                    Ok(SimCommand::Jump(c)) => {
                        target = c;
                        easing.jump(&c);
                    }
                    Ok(SimCommand::Breathing(rules)) => breathing = rules,
                    Ok(SimCommand::Speak(start)) if start.id > stopped => {
                        speech = Some(Speech {
                            id: start.id,
                            clock: start.clock,
                            lead_ms: start.lead_ms,
                            latency_ms: start.latency_ms,
                            block_ms: start.block_ms,
                            front: None,
                            parts: Vec::new(),
                            ended: false,
                        });
                    }
                    Ok(SimCommand::SpeechPart(id, part)) => {
                        if let Some(sp) = speech.as_mut().filter(|sp| sp.id == id) {
                            sp.parts.push(*part);
                        }
                    }
                    Ok(SimCommand::SpeechEnd(id)) => {
                        if let Some(sp) = speech.as_mut().filter(|sp| sp.id == id) {
                            sp.ended = true;
                        }
                    }
                    Ok(SimCommand::Speak(_)) => {}
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            if speech.as_ref().is_some_and(|sp| sp.id <= stopped) {
                // Stopped: the face eases back from where the speech left it.
                speech = None;
                easing.jump(&current.face);
            }
            let elapsed = self.clock.now().saturating_sub(start);
            let due = (elapsed.as_nanos() / u128::from(dt_ns)) as u64;
            if due <= done {
                self.clock.sleep_until(start + at(done + 1), dt);
                continue;
            }
            let lateness = elapsed.saturating_sub(at(done + 1));
            stats.wakes += 1;
            stats.lateness_sum_s += lateness.as_secs_f64();
            stats.lateness_max_s = stats.lateness_max_s.max(lateness.as_secs_f64());
            let mut owed = due - done;
            if owed > 1 {
                stats.late_wakes += 1;
            }
            let limit = u64::from(self.config.max_catch_up.max(1));
            if owed > limit {
                stats.dropped += owed - limit;
                done = due - limit;
                owed = limit;
            }
            let user_activation = f64::from_bits(self.inputs.activation.load(Ordering::Acquire));
            let mut position = None;
            if let Some(sp) = &mut speech {
                sp.read_clock(elapsed);
            }
            for _ in 0..owed {
                // This step runs for the clock's (done + 1)·dt and ends at (done + 2)·dt: the
                // moment its state stands for, and the one its controls are taken at.
                let represents = at(done + 2);
                if speech
                    .as_ref()
                    .is_some_and(|sp| sp.over(sp.time_ms(represents)))
                {
                    speech = None;
                    easing.jump(&current.face);
                }
                let eased = easing.step(&target, dt_s);
                let mut face = eased;
                let mut activation = user_activation;
                let mut speech_ms = None;
                phrases.clear();
                if let Some(sp) = &speech {
                    let t = sp.time_ms(represents);
                    if let Some((c, a)) = sp.sample(t, &eased, user_activation) {
                        face = c;
                        activation = a;
                    }
                    sp.phrases(t, represents.as_secs_f64(), &mut phrases);
                    position = Some((sp.id, t));
                    speech_ms = Some(t);
                }
                if speech.is_none() {
                    position = None;
                }
                let mut controls = face;
                let mut volume = 0.0;
                if let Some(rules) = &breathing {
                    volume = breath.update(rules, represents.as_secs_f64(), activation, &phrases);
                    rules.apply(volume, activation, &mut controls);
                }
                let t0 = Instant::now();
                self.stepper.step(&controls);
                let took = t0.elapsed().as_secs_f64();
                stats.step_time_sum_s += took;
                stats.step_time_max_s = stats.step_time_max_s.max(took);
                done += 1;
                stats.steps += 1;
                std::mem::swap(&mut previous, &mut current);
                current.step = done;
                current.time = represents;
                current.speech_ms = speech_ms;
                current.nodes.clear();
                current.nodes.extend_from_slice(self.stepper.skin_nodes());
                current.controls = controls;
                current.face = face;
                current.breath = volume;
            }
            {
                // The back buffer holds what was published two swaps ago, so `clone_from`
                // reuses its allocations.
                let back = self.out.input_buffer_mut();
                back.previous.clone_from(&previous);
                back.current.clone_from(&current);
                back.target = target;
                back.stats = stats;
                back.speaking = position;
            }
            self.out.publish();
            self.step.store(done, Ordering::Release);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn easing_reaches_the_target_smoothly_without_overshoot() {
        let mut e = Easing::new(0.5);
        let target = FaceControls::neutral().with(Control::ZygomaticusMajorL, 1.0);
        let mut last = 0.0;
        let mut steps_to_95 = None;
        for i in 1..=80 {
            let c = e.step(&target, 0.025);
            let v = c[Control::ZygomaticusMajorL];
            assert!(v >= last - 1e-6 && v <= 1.0, "monotone, no overshoot");
            if v >= 0.95 && steps_to_95.is_none() {
                steps_to_95 = Some(i);
            }
            last = v;
        }
        // 95 % after about 0.5 s (20 steps of 25 ms).
        let n = steps_to_95.expect("reaches 95 %");
        assert!((18..=22).contains(&n), "{n} steps");
        // The first step moves only a little: no jump.
        let mut e = Easing::new(0.5);
        let first = e.step(&target, 0.025)[Control::ZygomaticusMajorL];
        assert!(first < 0.05, "{first}");
    }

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
