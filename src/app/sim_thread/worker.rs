//! The thread's work: [`SimState::tick`], a pure function of the state and the tick's
//! inputs (the time, the commands, the UI's stop and activation) that runs the steps due,
//! eases the controls, plays the speech against its audio clock and breathes; and the
//! "sim" thread's loop around it.

use super::clock::Clock;
use super::messages::{FaceSample, Published, SimCommand, SimStats, SpeechPart, SpeechStart};
use super::stepper::FaceStepper;
use super::SimConfig;
#[cfg(doc)]
use super::SimThread;
use crate::animation::clock::MediaClock;
use crate::controls::{Control, FaceControls, CONTROL_COUNT};
use crate::emotion::bodily::{BreathingRules, LiveBreathing};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};
use triple_buffer::Input;

/// What the UI sets without a message: read by the thread at every tick.
#[derive(Debug, Default)]
pub(super) struct Inputs {
    /// The activation of the emotion shown (f64 bits).
    pub(super) activation: AtomicU64,
    /// Utterances with an id up to this are stopped.
    pub(super) stopped: AtomicU64,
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

impl Speech {
    /// The utterance `start` begins, with no sentence yet.
    fn new(start: SpeechStart) -> Self {
        Speech {
            id: start.id,
            clock: start.clock,
            lead_ms: start.lead_ms,
            latency_ms: start.latency_ms,
            block_ms: start.block_ms,
            front: None,
            parts: Vec::new(),
            ended: false,
        }
    }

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
            c = before.lerp(&c, crate::curves::smoothstep(0.0, 1.0, since / join) as f32);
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

/// What one tick is given: the thread's time, the commands that arrived since the last tick and
/// what the UI sets without a message.
#[derive(Debug)]
pub struct TickInputs<'a> {
    /// The clock's time since the schedule's start ([`SimThread::origin`]).
    pub now: Duration,
    /// Commands received since the last tick, in order (drained by the tick).
    pub commands: &'a mut Vec<SimCommand>,
    /// Utterances with an id up to this are stopped ([`SimThread::stop_speech`]).
    pub stopped: u64,
    /// The activation of the emotion shown ([`SimThread::set_activation`]).
    pub activation: f64,
}

/// What one tick did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickOutput {
    /// No step was due: wait until this time (since the schedule's start), then tick again.
    Wait {
        /// When the next step is due.
        until: Duration,
    },
    /// Steps ran (and older owed ones may have been dropped, [`SimStats::dropped`]): publish
    /// [`SimState::published`].
    Stepped {
        /// Steps run so far.
        done: u64,
    },
}

/// Everything the simulation thread keeps between wake-ups, with [`SimState::tick`], the
/// thread's whole work as a function of its inputs: no thread, no clock, no channel, so a test
/// drives it step by step (the "sim" thread is a thin loop around it).
///
/// ```
/// use std::time::Duration;
/// use talking_head::app::sim_thread::*;
/// use talking_head::controls::{Control, FaceControls};
/// let stepper = RestPose::new(vec![glam::Vec3::ZERO; 4]);
/// let mut state = SimState::new(Box::new(stepper), SimConfig::default());
/// let mut commands = vec![SimCommand::Jump(FaceControls::neutral().with(Control::JawOpen, 0.5))];
/// let inputs = TickInputs {
///     now: Duration::from_millis(100),
///     commands: &mut commands,
///     stopped: 0,
///     activation: 0.0,
/// };
/// assert_eq!(state.tick(inputs), TickOutput::Stepped { done: 4 });
/// assert_eq!(state.published().current.controls[Control::JawOpen], 0.5);
/// ```
pub struct SimState {
    stepper: Box<dyn FaceStepper>,
    config: SimConfig,
    target: FaceControls,
    easing: Easing,
    stats: SimStats,
    previous: FaceSample,
    current: FaceSample,
    done: u64,
    speech: Option<Speech>,
    breathing: Option<Arc<BreathingRules>>,
    breath: LiveBreathing,
    phrases: Vec<(f64, f64)>,
    position: Option<(u64, f64)>,
}

impl std::fmt::Debug for SimState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimState")
            .field("config", &self.config)
            .field("done", &self.done)
            .field("stats", &self.stats)
            .finish()
    }
}

impl SimState {
    /// The state before the first step: the stepper's skin, neutral controls.
    pub fn new(stepper: Box<dyn FaceStepper>, config: SimConfig) -> SimState {
        let previous = FaceSample {
            nodes: stepper.skin_nodes().to_vec(),
            ..FaceSample::default()
        };
        SimState {
            stepper,
            config,
            target: FaceControls::neutral(),
            easing: Easing::new(config.transition_s),
            stats: SimStats::default(),
            current: previous.clone(),
            previous,
            done: 0,
            speech: None,
            breathing: None,
            breath: LiveBreathing::new(),
            phrases: Vec::new(),
            position: None,
        }
    }

    /// The fixed step.
    fn dt_ns(&self) -> u64 {
        (self.config.dt().as_nanos() as u64).max(1)
    }

    /// When step `n` is due (and, one step later, the time the state of step `n - 1` stands
    /// for): computed from `n`, so no error builds up.
    fn at(&self, n: u64) -> Duration {
        Duration::from_nanos(self.dt_ns().saturating_mul(n))
    }

    /// Takes the commands, then runs the steps due at `inputs.now` (at most
    /// [`SimConfig::max_catch_up`]; older owed ones are dropped and counted).
    pub fn tick(&mut self, inputs: TickInputs<'_>) -> TickOutput {
        for command in inputs.commands.drain(..) {
            self.command(command, inputs.stopped);
        }
        if self
            .speech
            .as_ref()
            .is_some_and(|sp| sp.id <= inputs.stopped)
        {
            // Stopped: the face eases back from where the speech left it.
            self.speech = None;
            self.easing.jump(&self.current.face);
        }
        let elapsed = inputs.now;
        let due = (elapsed.as_nanos() / u128::from(self.dt_ns())) as u64;
        if due <= self.done {
            return TickOutput::Wait {
                until: self.at(self.done + 1),
            };
        }
        let owed = self.schedule(elapsed, due);
        if let Some(sp) = &mut self.speech {
            sp.read_clock(elapsed);
        }
        for _ in 0..owed {
            self.step(inputs.activation);
        }
        TickOutput::Stepped { done: self.done }
    }

    /// One command from the UI or the speech worker.
    fn command(&mut self, command: SimCommand, stopped: u64) {
        match command {
            SimCommand::Target(c) => self.target = c,
            SimCommand::Jump(c) => {
                self.target = c;
                self.easing.jump(&c);
            }
            SimCommand::Breathing(rules) => self.breathing = rules,
            SimCommand::Speak(start) if start.id > stopped => {
                self.speech = Some(Speech::new(start));
            }
            SimCommand::Speak(_) => {}
            SimCommand::SpeechPart(id, part) => {
                if let Some(sp) = self.speech.as_mut().filter(|sp| sp.id == id) {
                    sp.parts.push(*part);
                }
            }
            SimCommand::SpeechEnd(id) => {
                if let Some(sp) = self.speech.as_mut().filter(|sp| sp.id == id) {
                    sp.ended = true;
                }
            }
        }
    }

    /// Counts the wake-up (its lateness, a late wake) and returns how many steps to run, the
    /// ones beyond the catch-up limit dropped.
    fn schedule(&mut self, elapsed: Duration, due: u64) -> u64 {
        let lateness = elapsed.saturating_sub(self.at(self.done + 1));
        let stats = &mut self.stats;
        stats.wakes += 1;
        stats.lateness_sum_s += lateness.as_secs_f64();
        stats.lateness_max_s = stats.lateness_max_s.max(lateness.as_secs_f64());
        let mut owed = due - self.done;
        if owed > 1 {
            stats.late_wakes += 1;
        }
        let limit = u64::from(self.config.max_catch_up.max(1));
        if owed > limit {
            stats.dropped += owed - limit;
            self.done = due - limit;
            owed = limit;
        }
        owed
    }

    /// One step: the controls for the moment the step's state stands for (eased target or
    /// speech, then breathing), the stepper, and the new sample.
    fn step(&mut self, user_activation: f64) {
        // This step runs for the clock's (done + 1)·dt and ends at (done + 2)·dt: the moment
        // its state stands for, and the one its controls are taken at.
        let represents = self.at(self.done + 2);
        if self
            .speech
            .as_ref()
            .is_some_and(|sp| sp.over(sp.time_ms(represents)))
        {
            self.speech = None;
            self.easing.jump(&self.current.face);
        }
        let eased = self
            .easing
            .step(&self.target, self.config.dt().as_secs_f32());
        let (face, activation, speech_ms) =
            self.speech_controls(eased, user_activation, represents);
        let mut controls = face;
        let mut volume = 0.0;
        if let Some(rules) = &self.breathing {
            volume = self
                .breath
                .update(rules, represents.as_secs_f64(), activation, &self.phrases);
            rules.apply(volume, activation, &mut controls);
        }
        let t0 = Instant::now();
        self.stepper.step(&controls);
        let took = t0.elapsed().as_secs_f64();
        self.stats.step_time_sum_s += took;
        self.stats.step_time_max_s = self.stats.step_time_max_s.max(took);
        self.done += 1;
        self.stats.steps += 1;
        std::mem::swap(&mut self.previous, &mut self.current);
        let current = &mut self.current;
        current.step = self.done;
        current.time = represents;
        current.speech_ms = speech_ms;
        current.nodes.clear();
        current.nodes.extend_from_slice(self.stepper.skin_nodes());
        current.controls = controls;
        current.face = face;
        current.breath = volume;
    }

    /// The face's controls and activation at `represents`: the speech's at the moment the
    /// listener hears then (its phrases kept for breathing), else the eased target; and the
    /// position on the utterance's time-line.
    fn speech_controls(
        &mut self,
        eased: FaceControls,
        user_activation: f64,
        represents: Duration,
    ) -> (FaceControls, f64, Option<f64>) {
        self.phrases.clear();
        let Some(sp) = &self.speech else {
            self.position = None;
            return (eased, user_activation, None);
        };
        let t = sp.time_ms(represents);
        let (face, activation) = sp
            .sample(t, &eased, user_activation)
            .unwrap_or((eased, user_activation));
        sp.phrases(t, represents.as_secs_f64(), &mut self.phrases);
        self.position = Some((sp.id, t));
        (face, activation, Some(t))
    }

    /// Writes what the thread publishes into `out` (reusing its allocations).
    pub fn publish_into(&self, out: &mut Published) {
        out.previous.clone_from(&self.previous);
        out.current.clone_from(&self.current);
        out.target = self.target;
        out.stats = self.stats;
        out.speaking = self.position;
    }

    /// What the thread publishes now.
    pub fn published(&self) -> Published {
        let mut out = Published::default();
        self.publish_into(&mut out);
        out
    }

    /// Steps run so far (dropped ones included: the schedule's position).
    pub fn done(&self) -> u64 {
        self.done
    }
}

/// The "sim" thread: a thin loop around [`SimState::tick`] that reads the channel, the UI's
/// atomics and the clock, sleeps when no step is due and publishes after steps.
pub(super) struct Worker {
    pub(super) start: Duration,
    pub(super) state: SimState,
    pub(super) clock: Arc<dyn Clock>,
    pub(super) commands: Receiver<SimCommand>,
    pub(super) out: Input<Published>,
    pub(super) stop: Arc<AtomicBool>,
    pub(super) step: Arc<AtomicU64>,
    pub(super) inputs: Arc<Inputs>,
}

impl Worker {
    pub(super) fn run(mut self) {
        let dt = self.state.config.dt();
        let mut commands = Vec::with_capacity(self.state.config.channel_capacity.max(1));
        while !self.stop.load(Ordering::Acquire) {
            loop {
                match self.commands.try_recv() {
                    Ok(c) => commands.push(c),
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            let inputs = TickInputs {
                now: self.clock.now().saturating_sub(self.start),
                commands: &mut commands,
                stopped: self.inputs.stopped.load(Ordering::Acquire),
                activation: f64::from_bits(self.inputs.activation.load(Ordering::Acquire)),
            };
            match self.state.tick(inputs) {
                TickOutput::Wait { until } => self.clock.sleep_until(self.start + until, dt),
                TickOutput::Stepped { done } => {
                    // The back buffer holds what was published two swaps ago, so the copy
                    // reuses its allocations.
                    self.state.publish_into(self.out.input_buffer_mut());
                    self.out.publish();
                    self.step.store(done, Ordering::Release);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::sim_thread::RestPose;
    use glam::Vec3;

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

    /// One tick at `now_ms` with these commands.
    fn tick(state: &mut SimState, now_ms: u64, commands: Vec<SimCommand>) -> TickOutput {
        let mut commands = commands;
        state.tick(TickInputs {
            now: Duration::from_millis(now_ms),
            commands: &mut commands,
            stopped: 0,
            activation: 0.0,
        })
    }

    fn rest_state(config: SimConfig) -> SimState {
        SimState::new(Box::new(RestPose::new(vec![Vec3::ZERO; 3])), config)
    }

    #[test]
    fn a_tick_runs_the_steps_due_and_stamps_each_state_with_the_end_of_its_step() {
        let mut s = rest_state(SimConfig::default());
        // Before the first step is due (25 ms) nothing runs.
        assert_eq!(
            tick(&mut s, 10, Vec::new()),
            TickOutput::Wait {
                until: Duration::from_millis(25)
            }
        );
        assert_eq!(s.done(), 0);
        let jaw = FaceControls::neutral().with(Control::JawOpen, 0.5);
        assert_eq!(
            tick(&mut s, 60, vec![SimCommand::Jump(jaw)]),
            TickOutput::Stepped { done: 2 }
        );
        let p = s.published();
        assert_eq!((p.previous.step, p.current.step), (1, 2));
        // Step 2 runs at 50 ms and stands for 75 ms.
        assert_eq!(p.current.time, Duration::from_millis(75));
        assert_eq!(p.current.controls[Control::JawOpen], 0.5);
        assert_eq!(p.stats.steps, 2);
        assert_eq!(p.stats.late_wakes, 1);
        // The same time again: nothing more is due.
        assert_eq!(
            tick(&mut s, 60, Vec::new()),
            TickOutput::Wait {
                until: Duration::from_millis(75)
            }
        );
    }

    #[test]
    fn a_late_tick_catches_up_at_most_the_limit_and_counts_the_dropped_steps() {
        let mut s = rest_state(SimConfig::default());
        // One second late: 40 steps owed, 8 run, 32 dropped, the schedule back on time.
        assert_eq!(
            tick(&mut s, 1000, Vec::new()),
            TickOutput::Stepped { done: 40 }
        );
        let stats = s.published().stats;
        assert_eq!((stats.steps, stats.dropped, stats.wakes), (8, 32, 1));
        assert!((stats.lateness_max_s - 0.975).abs() < 1e-9, "{stats:?}");
        assert_eq!(s.published().current.time, Duration::from_millis(1025));
    }

    #[test]
    fn a_target_is_eased_toward_step_by_step() {
        let mut s = rest_state(SimConfig::default());
        let smile = FaceControls::neutral().with(Control::ZygomaticusMajorL, 1.0);
        tick(&mut s, 25, vec![SimCommand::Target(smile)]);
        let first = s.published().current.controls[Control::ZygomaticusMajorL];
        assert!(first > 0.0 && first < 0.05, "{first}");
        // Half a second later, woken on time for every step, the face is 95 % of the way
        // there (one late wake would run at most the catch-up limit of steps).
        for t in (50..=525).step_by(25) {
            tick(&mut s, t, Vec::new());
        }
        let later = s.published().current.controls[Control::ZygomaticusMajorL];
        assert!((0.93..=1.0).contains(&later), "{later}");
        assert_eq!(s.published().target, smile);
    }
}
