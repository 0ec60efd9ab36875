//! What passes between the thread and the others: [`SimCommand`]s in (with the speech's
//! [`SpeechStart`] and [`SpeechPart`]s), [`Published`] out (two [`FaceSample`]s and the
//! schedule's [`SimStats`]).

#[cfg(doc)]
use super::SimThread;
use crate::animation::clock::MediaClock;
use crate::animation::Animator;
use crate::controls::FaceControls;
use crate::emotion::bodily::BreathingRules;
use glam::Vec3;
use std::sync::Arc;
use std::time::Duration;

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
