//! The window's quality tier, its frame-time governor and frame pacing.
//!
//! [`FaceQuality`] holds what the user chose (auto or a tier: the window's Quality choice,
//! `--quality`, `[render] quality` in the settings or the user's configuration file) and the
//! tier in force: on auto, the adapter's tier at start (the software tier on a CPU renderer,
//! `high` on a GPU), then wherever the governor moves it.
//!
//! [`Pacer`] decides when the window should draw next: when the next simulation state is due
//! (the face cannot change before), not at all while nothing moves, and at once when asked to
//! (a probe, see below). It also tells how long each frame really took: a frame that started as
//! soon as the one before had finished (late behind its pace, or wanted at once) measures that
//! one's cost exactly; one that waited for its pace only gives an upper bound.
//!
//! [`Governor`] watches those costs while the quality is automatic. When more than
//! `miss_share` of the frames of the last `window_s` missed the budget (1 / `target_fps`), it
//! steps down one tier, never past the fastest. When the frames have fitted for `up_after_s`,
//! it asks for a probe: a few frames drawn back to back, whose mean cost must be under
//! `headroom` × the budget before it steps up again. A tier it had to leave soon after stepping
//! up to it is tried again only after `retry_s`, doubled each time, so the picture does not
//! flicker between tiers. The governor reads time only from its callers (the app's clock), so
//! tests drive it with a mock clock.

use super::settings::RenderSettings;
use crate::render::{QualityChoice, QualityLook, QualityTier};
use std::collections::VecDeque;
use std::time::Duration;

/// The window's quality: the choice, the tier in force, the governor on auto, the pacing.
#[derive(Debug, Clone)]
pub struct FaceQuality {
    look: QualityLook,
    choice: QualityChoice,
    software: bool,
    index: usize,
    config: GovernorConfig,
    governor: Option<Governor>,
    /// When the window should draw next.
    pub pacer: Pacer,
    /// Tier changes the governor made.
    changes: u32,
}

impl FaceQuality {
    /// The quality of `settings` over `look`'s tiers, on an adapter that is (or is not) a
    /// software renderer, from time `now`. A choice that names no tier falls back to auto and
    /// says why.
    pub fn new(
        look: QualityLook,
        settings: &RenderSettings,
        software: bool,
        now: Duration,
    ) -> (FaceQuality, Option<String>) {
        let mut q = FaceQuality {
            look,
            choice: QualityChoice::Auto,
            software,
            index: 0,
            config: GovernorConfig::from_settings(settings),
            governor: None,
            pacer: Pacer::default(),
            changes: 0,
        };
        let choice = settings.quality_choice().unwrap_or_default();
        let problem = q.choose(choice, now).err();
        if problem.is_some() {
            let _ = q.choose(QualityChoice::Auto, now);
        }
        (q, problem)
    }

    /// Takes a new choice at time `now` (auto starts the governor anew from the adapter's tier).
    pub fn choose(&mut self, choice: QualityChoice, now: Duration) -> Result<(), String> {
        let tier = self
            .look
            .resolve(&choice, self.software)
            .map_err(|e| e.to_string())?;
        self.index = self.look.index(&tier.name).unwrap_or(0);
        self.governor = (choice == QualityChoice::Auto)
            .then(|| Governor::new(self.config, self.look.tiers.len(), self.index, now));
        self.choice = choice;
        Ok(())
    }

    /// Says whether the adapter is a software renderer (known once the window is open); on
    /// auto, the tier starts again from that adapter's.
    pub fn set_software(&mut self, software: bool, now: Duration) {
        self.software = software;
        if self.choice == QualityChoice::Auto {
            let _ = self.choose(QualityChoice::Auto, now);
        }
    }

    /// Uses another look's tiers (keeping the choice when it still names one).
    pub fn set_look(&mut self, look: QualityLook, now: Duration) {
        self.look = look;
        let choice = self.choice.clone();
        if self.choose(choice, now).is_err() {
            let _ = self.choose(QualityChoice::Auto, now);
        }
    }

    /// The choice.
    pub fn choice(&self) -> &QualityChoice {
        &self.choice
    }

    /// The tiers.
    pub fn look(&self) -> &QualityLook {
        &self.look
    }

    /// The tier in force (none only when the look has no tiers).
    pub fn tier(&self) -> Option<&QualityTier> {
        self.look.tiers.get(self.index)
    }

    /// Its position in the list of tiers (0: the best).
    pub fn index(&self) -> usize {
        self.index
    }

    /// Whether the next frames are a probe, to be drawn back to back (with the face drawn
    /// anew each time, so that they cost what a frame costs).
    pub fn probing(&self) -> bool {
        self.governor.as_ref().is_some_and(|g| g.probing())
    }

    /// A frame starts at `now`: the pacer measures the one before, the governor judges it.
    /// `moving`: the face was moving, so the frame was wanted (idle frames are not judged).
    pub fn frame_started(&mut self, now: Duration, moving: bool) -> Option<Step> {
        let cost = self.pacer.start(now)?;
        if !moving {
            return None;
        }
        let g = self.governor.as_mut()?;
        let step = g.frame(now, cost)?;
        self.index = g.index();
        self.changes += 1;
        Some(step)
    }

    /// The status line's words: the tier, and how it was chosen.
    pub fn status(&self) -> String {
        let Some(tier) = self.tier().map(|t| &t.name) else {
            return "no quality tiers".into();
        };
        match &self.choice {
            QualityChoice::Tier(_) => format!("quality {tier}"),
            QualityChoice::Auto => {
                let why = if self.software {
                    "software renderer"
                } else {
                    "GPU"
                };
                match self.look.automatic(self.software) {
                    Some(start) if start.name != *tier => {
                        format!("quality {tier} (auto, {why}: started on {})", start.name)
                    }
                    _ => format!("quality {tier} (auto, {why})"),
                }
            }
        }
    }
}

/// What a frame cost, as far as the window can tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameCost {
    /// From the frame's start to the next frame's start.
    pub cost: Duration,
    /// Whether that is the frame's own time (the next frame started as soon as it could), not
    /// only an upper bound (the next frame waited for its pace).
    pub exact: bool,
}

/// A change of tier.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// To the next faster tier (index + 1).
    Down,
    /// To the next better tier (index − 1).
    Up,
}

/// The governor's knobs (`[render]` in `assets/app.toml`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GovernorConfig {
    /// Time a frame may take.
    pub budget: Duration,
    /// The stretch of recent frames judged for a step down.
    pub window: Duration,
    /// Share of the frames in the window that must miss the budget for a step down.
    pub miss_share: f64,
    /// Share of the budget the probe's frames may use for a step up.
    pub headroom: f64,
    /// How long frames must fit before a probe.
    pub up_after: Duration,
    /// Frames drawn back to back in a probe.
    pub probe_frames: usize,
    /// First wait before a tier that had to be left is tried again (doubled each time).
    pub retry: Duration,
    /// Frames right after a change are not judged (new pipelines, new attachments).
    pub settle: Duration,
}

impl GovernorConfig {
    /// The governor of the app's settings.
    pub fn from_settings(s: &RenderSettings) -> GovernorConfig {
        GovernorConfig {
            budget: Duration::from_secs_f64(1.0 / s.target_fps),
            window: Duration::from_secs_f64(s.window_s),
            miss_share: s.miss_share,
            headroom: s.headroom,
            up_after: Duration::from_secs_f64(s.up_after_s),
            probe_frames: s.probe_frames as usize,
            retry: Duration::from_secs_f64(s.retry_s),
            settle: Duration::from_secs_f64(s.settle_s),
        }
    }
}

/// Steps the quality tier down on sustained misses and up with headroom, with hysteresis.
#[derive(Debug, Clone)]
pub struct Governor {
    config: GovernorConfig,
    /// Number of tiers; index 0 is the best.
    tiers: usize,
    index: usize,
    /// Recent frames: when each ended, and whether it missed the budget.
    recent: VecDeque<(Duration, bool)>,
    /// Frames are judged from here on (after a change).
    judged_from: Duration,
    /// Since when every frame has fitted.
    fitting_since: Duration,
    /// Probe frames measured so far, when probing.
    probe: Option<Vec<Duration>>,
    /// Per tier: not tried again before this time.
    not_before: Vec<Duration>,
    /// Per tier: the next wait after leaving it soon after coming to it.
    retry: Vec<Duration>,
    /// When the last step up happened, and to which tier.
    last_up: Option<(Duration, usize)>,
}

impl Governor {
    /// A governor over `tiers` tiers, starting on tier `index` at time `now`.
    pub fn new(config: GovernorConfig, tiers: usize, index: usize, now: Duration) -> Governor {
        let tiers = tiers.max(1);
        Governor {
            config,
            tiers,
            index: index.min(tiers - 1),
            recent: VecDeque::new(),
            judged_from: now + config.settle,
            fitting_since: now,
            probe: None,
            not_before: vec![Duration::ZERO; tiers],
            retry: vec![config.retry; tiers],
            last_up: None,
        }
    }

    /// The tier in force (0: the best).
    pub fn index(&self) -> usize {
        self.index
    }

    /// Whether the next frames should be drawn back to back, to measure what they cost.
    pub fn probing(&self) -> bool {
        self.probe.is_some()
    }

    /// Takes the cost of a frame that ended at `now`. Returns the step to take, if any (the
    /// governor has already moved its own index).
    pub fn frame(&mut self, now: Duration, cost: FrameCost) -> Option<Step> {
        if now < self.judged_from {
            self.fitting_since = now;
            return None;
        }
        if let Some(probe) = &mut self.probe {
            if cost.exact {
                probe.push(cost.cost);
            }
            if probe.len() >= self.config.probe_frames.max(1) {
                let mean = probe.iter().sum::<Duration>() / probe.len() as u32;
                self.probe = None;
                self.fitting_since = now;
                if mean.as_secs_f64() <= self.config.headroom * self.config.budget.as_secs_f64()
                    && self.index > 0
                {
                    return Some(self.change(now, Step::Up));
                }
            }
            return None;
        }
        let missed = cost.exact && cost.cost > self.config.budget;
        self.recent.push_back((now, missed));
        while self
            .recent
            .front()
            .is_some_and(|(t, _)| now.saturating_sub(*t) > self.config.window)
        {
            self.recent.pop_front();
        }
        if missed {
            self.fitting_since = now;
        }
        // Judge a full window only, and one that holds at least a few frames.
        let full = self.recent.front().is_some_and(|(t, _)| {
            now.saturating_sub(*t) + self.config.window / 10 >= self.config.window
        }) && self.recent.len() >= 4;
        if full && self.index + 1 < self.tiers {
            let misses = self.recent.iter().filter(|(_, m)| *m).count();
            if misses as f64 > self.config.miss_share * self.recent.len() as f64 {
                return Some(self.change(now, Step::Down));
            }
        }
        if self.index > 0
            && now.saturating_sub(self.fitting_since) >= self.config.up_after
            && now >= self.not_before[self.index - 1]
        {
            self.probe = Some(Vec::new());
        }
        None
    }

    fn change(&mut self, now: Duration, step: Step) -> Step {
        match step {
            Step::Down => {
                // Leaving a tier soon after stepping up to it: wait longer before the next try.
                if let Some((when, tier)) = self.last_up {
                    if tier == self.index
                        && now.saturating_sub(when) < self.config.up_after + self.config.window
                    {
                        self.not_before[tier] = now + self.retry[tier];
                        self.retry[tier] *= 2;
                    }
                }
                self.index += 1;
                self.last_up = None;
            }
            Step::Up => {
                self.index -= 1;
                self.last_up = Some((now, self.index));
            }
        }
        self.recent.clear();
        self.probe = None;
        self.judged_from = now + self.config.settle;
        self.fitting_since = now;
        step
    }
}

/// When the window should draw next, and what the last frame cost.
#[derive(Debug, Clone, Default)]
pub struct Pacer {
    /// When the frame now being drawn started.
    started: Option<Duration>,
    /// When the previous frame asked the next one to start (`None`: it asked for none), and
    /// whether it asked for it at once.
    wanted: Option<(Duration, bool)>,
}

/// How late a frame may start behind its pace and still count as paced.
const PACE_SLACK: Duration = Duration::from_millis(2);

impl Pacer {
    /// A frame starts at `now`: returns what the previous one cost, when there was one that
    /// asked for this one.
    pub fn start(&mut self, now: Duration) -> Option<FrameCost> {
        let previous = self.started.replace(now);
        let wanted = self.wanted.take();
        let (Some(previous), Some((wanted, immediate))) = (previous, wanted) else {
            return None;
        };
        let cost = now.saturating_sub(previous);
        // Wanted at once, or started after its time: the frame before was busy until now.
        let exact = immediate || now >= wanted + PACE_SLACK;
        Some(FrameCost { cost, exact })
    }

    /// The delay before the next frame, from `now`: at once when `immediate`, when the next
    /// simulation state is due when the face moves (`next_state`), otherwise none (`None`:
    /// draw again only on input).
    pub fn next(
        &mut self,
        now: Duration,
        immediate: bool,
        next_state: Option<Duration>,
    ) -> Option<Duration> {
        let delay = if immediate {
            Some(Duration::ZERO)
        } else {
            next_state.map(|t| t.saturating_sub(now))
        };
        self.wanted = delay.map(|d| (now + d, immediate));
        delay
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::sim_thread::{Clock, MockClock};

    fn config() -> GovernorConfig {
        GovernorConfig {
            budget: Duration::from_micros(33_333),
            window: Duration::from_secs(2),
            miss_share: 0.5,
            headroom: 0.6,
            up_after: Duration::from_secs(5),
            probe_frames: 4,
            retry: Duration::from_secs(20),
            settle: Duration::from_millis(500),
        }
    }

    /// Runs frames of `cost` each for `seconds` on the mock clock: with `paced`, frames that
    /// fit wait for the 25 ms pace (their cost is then only an upper bound); probes run back
    /// to back. Returns the steps taken and when.
    fn run(
        g: &mut Governor,
        clock: &MockClock,
        seconds: f64,
        cost: Duration,
    ) -> Vec<(Duration, Step)> {
        let pace = Duration::from_millis(25);
        let end = clock.now() + Duration::from_secs_f64(seconds);
        let mut steps = Vec::new();
        while clock.now() < end {
            let probing = g.probing();
            let (interval, exact) = if probing || cost >= pace {
                (cost, true)
            } else {
                (pace, false)
            };
            clock.advance(interval);
            let sample = FrameCost {
                cost: interval,
                exact,
            };
            if let Some(s) = g.frame(clock.now(), sample) {
                steps.push((clock.now(), s));
            }
        }
        steps
    }

    #[test]
    fn sustained_slow_frames_step_down_but_never_past_the_fastest_tier() {
        let clock = MockClock::new();
        let mut g = Governor::new(config(), 3, 0, clock.now());
        // A single slow frame now and then is no reason to step down.
        for _ in 0..200 {
            clock.advance(Duration::from_millis(25));
            let slow = clock.now().as_millis() % 500 == 0;
            let cost = FrameCost {
                cost: Duration::from_millis(if slow { 80 } else { 25 }),
                exact: slow,
            };
            assert_eq!(g.frame(clock.now(), cost), None);
        }
        // Frames of 60 ms, all the time: down within a window and a settle, then again.
        let steps = run(&mut g, &clock, 10.0, Duration::from_millis(60));
        assert_eq!(
            steps.iter().map(|s| s.1).collect::<Vec<_>>(),
            [Step::Down, Step::Down],
            "{steps:?}"
        );
        assert!(
            steps[1].0 - steps[0].0 >= Duration::from_secs(2),
            "{steps:?}"
        );
        assert_eq!(g.index(), 2);
        // Still slow on the fastest tier: it stays there.
        assert!(run(&mut g, &clock, 10.0, Duration::from_millis(60)).is_empty());
        assert_eq!(g.index(), 2);
    }

    #[test]
    fn headroom_steps_up_after_a_probe_and_a_failed_step_up_waits_longer() {
        let clock = MockClock::new();
        let mut g = Governor::new(config(), 3, 2, clock.now());
        // Frames that fit the pace but not with the headroom: no step up, however long.
        let steps = run(&mut g, &clock, 30.0, Duration::from_millis(24));
        assert!(steps.is_empty(), "{steps:?}");
        // Cheap frames (10 ms): at the next probe (frames have fitted for five seconds), up.
        let steps = run(&mut g, &clock, 5.2, Duration::from_millis(10));
        assert_eq!(steps.iter().map(|s| s.1).collect::<Vec<_>>(), [Step::Up]);
        assert_eq!(g.index(), 1);
        // The better tier turns out too slow: down again, and no new try for 20 s.
        let steps = run(&mut g, &clock, 3.5, Duration::from_millis(50));
        assert_eq!(steps.iter().map(|s| s.1).collect::<Vec<_>>(), [Step::Down]);
        let left = steps[0].0;
        let until = (left + Duration::from_millis(19_500)).saturating_sub(clock.now());
        let steps = run(
            &mut g,
            &clock,
            until.as_secs_f64(),
            Duration::from_millis(10),
        );
        assert!(steps.is_empty(), "tried again too soon: {steps:?}");
        let steps = run(&mut g, &clock, 5.0, Duration::from_millis(10));
        assert_eq!(steps.iter().map(|s| s.1).collect::<Vec<_>>(), [Step::Up]);
        assert!(steps[0].0 - left >= Duration::from_secs(20));
        assert_eq!(g.index(), 1);
        // Failing again doubles the wait: 40 s.
        let steps = run(&mut g, &clock, 3.5, Duration::from_millis(50));
        assert_eq!(steps.iter().map(|s| s.1).collect::<Vec<_>>(), [Step::Down]);
        let left = steps[0].0;
        let steps = run(&mut g, &clock, 45.0, Duration::from_millis(10));
        assert!(
            !steps.is_empty() && steps.iter().all(|s| s.1 == Step::Up),
            "{steps:?}"
        );
        assert!(steps[0].0 - left >= Duration::from_secs(40), "{steps:?}");
    }

    #[test]
    fn the_best_tier_is_never_left_upward_and_frames_after_a_change_settle() {
        let clock = MockClock::new();
        let mut g = Governor::new(config(), 3, 0, clock.now());
        assert!(run(&mut g, &clock, 20.0, Duration::from_millis(5)).is_empty());
        assert!(!g.probing());
        // One tier only: nothing to change.
        let mut one = Governor::new(config(), 1, 0, clock.now());
        assert!(run(&mut one, &clock, 10.0, Duration::from_millis(90)).is_empty());
        // Slow frames inside the settle time right after the start are not judged.
        let mut g = Governor::new(config(), 3, 0, clock.now());
        clock.advance(Duration::from_millis(400));
        let slow = FrameCost {
            cost: Duration::from_millis(400),
            exact: true,
        };
        assert_eq!(g.frame(clock.now(), slow), None);
    }

    #[test]
    fn the_pacer_waits_for_the_next_state_and_measures_late_frames_exactly() {
        let mut p = Pacer::default();
        let ms = Duration::from_millis;
        assert_eq!(p.start(ms(0)), None);
        // The next state is due at 25 ms: wait for it.
        assert_eq!(p.next(ms(5), false, Some(ms(25))), Some(ms(20)));
        // Drawn on time: the cost is only known to be under 25 ms.
        assert_eq!(
            p.start(ms(25)),
            Some(FrameCost {
                cost: ms(25),
                exact: false
            })
        );
        // The face stands still: no frame until something happens.
        assert_eq!(p.next(ms(30), false, None), None);
        assert_eq!(p.start(ms(900)), None);
        // A frame that overran its pace: its successor measures it.
        assert_eq!(p.next(ms(910), false, Some(ms(925))), Some(ms(15)));
        assert_eq!(
            p.start(ms(960)),
            Some(FrameCost {
                cost: ms(60),
                exact: true
            })
        );
        // Wanted at once: exact.
        assert_eq!(p.next(ms(965), true, Some(ms(975))), Some(Duration::ZERO));
        assert_eq!(
            p.start(ms(972)),
            Some(FrameCost {
                cost: ms(12),
                exact: true
            })
        );
    }
}
