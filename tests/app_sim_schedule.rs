//! The simulation thread keeps its 40 Hz schedule whatever the UI does: a mock clock checks the
//! schedule step by step while the "UI" holds its snapshot or floods the command channel; a
//! bounded real-time run checks it on the real clock while another thread keeps a core busy.

use glam::Vec3;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use talking_head::app::sim_thread::{
    Clock, FaceStepper, MockClock, RealClock, SimCommand, SimConfig, SimThread,
};
use talking_head::controls::{Control, FaceControls};

const DT: Duration = Duration::from_millis(25);
const WAIT: Duration = Duration::from_secs(20);

/// A stepper that records the clock time and controls of every step.
struct Recorder {
    clock: Arc<dyn Clock>,
    log: Arc<Mutex<Vec<(Duration, FaceControls)>>>,
    nodes: Vec<Vec3>,
    steps: Arc<AtomicU64>,
}

impl FaceStepper for Recorder {
    fn step(&mut self, controls: &FaceControls) {
        let n = self.steps.fetch_add(1, Ordering::Relaxed) + 1;
        // The skin moves with the step count, so states can be told apart.
        self.nodes[0] = Vec3::new(n as f32, 0.0, 0.0);
        if let Ok(mut l) = self.log.lock() {
            l.push((self.clock.now(), *controls));
        }
    }

    fn skin_nodes(&self) -> &[Vec3] {
        &self.nodes
    }
}

type Log = Arc<Mutex<Vec<(Duration, FaceControls)>>>;

fn recorder(clock: Arc<dyn Clock>) -> (Box<Recorder>, Log) {
    let log: Log = Arc::new(Mutex::new(Vec::new()));
    (
        Box::new(Recorder {
            clock,
            log: Arc::clone(&log),
            nodes: vec![Vec3::ZERO; 3],
            steps: Arc::new(AtomicU64::new(0)),
        }),
        log,
    )
}

fn jaw(v: f32) -> FaceControls {
    FaceControls::neutral().with(Control::JawOpen, v)
}

#[test]
fn every_step_runs_at_its_deadline_while_the_ui_holds_its_snapshot() {
    let clock = Arc::new(MockClock::new());
    let (stepper, log) = recorder(clock.clone());
    let mut sim = SimThread::spawn(stepper, clock.clone(), SimConfig::default()).expect("spawn");
    // A slow UI frame: the UI keeps the snapshot it is drawing for the whole run.
    let held = sim.latest().clone();
    {
        let _drawing = sim.latest();
        for k in 1..=200u64 {
            clock.advance(DT);
            // The step must happen although the reader never lets go of its buffer.
            let until = Instant::now() + WAIT;
            while log.lock().expect("log").len() < k as usize {
                assert!(Instant::now() < until, "step {k} never ran");
                std::thread::sleep(Duration::from_micros(100));
            }
        }
    }
    assert_eq!(held.current.step, 0);
    let log = log.lock().expect("log").clone();
    assert_eq!(log.len(), 200);
    for (i, (t, _)) in log.iter().enumerate() {
        // Step n runs when the clock reaches n·25 ms: never early, never a step late.
        assert_eq!(*t, DT * (i as u32 + 1), "step {}", i + 1);
    }
    assert!(sim.wait_for_step(200, WAIT));
    let p = sim.latest().clone();
    assert_eq!(p.current.step, 200);
    // Step 200 ran at 5 s and stands for the end of its step.
    assert_eq!(p.current.time, Duration::from_secs(5) + DT);
    assert_eq!(p.previous.step, 199);
    assert_eq!(p.current.nodes[0].x, 200.0);
    assert_eq!(p.stats.dropped, 0);
    assert_eq!(p.stats.late_wakes, 0);
    assert_eq!(p.stats.lateness_max_s, 0.0);
}

#[test]
fn a_flooded_channel_never_blocks_and_the_newest_target_wins() {
    let clock = Arc::new(MockClock::new());
    let (stepper, log) = recorder(clock.clone());
    let config = SimConfig {
        channel_capacity: 4,
        transition_s: 0.0,
        ..SimConfig::default()
    };
    let mut sim = SimThread::spawn(stepper, clock.clone(), config).expect("spawn");
    // The UI sends far more than the channel holds, in one frame, without waiting.
    let started = Instant::now();
    let mut refused = 0;
    for i in 0..10_000 {
        if !sim.send(SimCommand::Target(jaw(i as f32 / 10_000.0))) {
            refused += 1;
        }
    }
    let last = jaw(0.9);
    sim.send(SimCommand::Target(last));
    assert!(refused > 0, "the channel is bounded");
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "sending never waits for the thread"
    );
    // Later frames deliver the kept command; the thread takes the newest target.
    for k in 1..=20u64 {
        sim.flush();
        clock.advance(DT);
        assert!(sim.wait_for_step(k, WAIT), "step {k}");
    }
    assert!(sim.flush());
    clock.advance(DT);
    assert!(sim.wait_for_step(21, WAIT));
    let p = sim.latest().clone();
    assert_eq!(p.target, last);
    assert_eq!(p.current.controls, last, "no easing with transition_s = 0");
    assert_eq!(log.lock().expect("log").len(), 21);
}

#[test]
fn a_late_thread_catches_up_and_stays_on_the_grid() {
    let clock = Arc::new(MockClock::new());
    let (stepper, log) = recorder(clock.clone());
    let mut sim = SimThread::spawn(stepper, clock.clone(), SimConfig::default()).expect("spawn");
    sim.send(SimCommand::Jump(jaw(0.5)));
    // The thread wakes 5 steps late: it runs all five at once.
    clock.advance(DT * 5);
    assert!(sim.wait_for_step(5, WAIT));
    let p = sim.latest().clone();
    assert_eq!(p.current.time, DT * 6);
    assert_eq!(
        (p.stats.steps, p.stats.dropped, p.stats.late_wakes),
        (5, 0, 1)
    );
    // 20 steps late: at most 8 are run, 12 dropped, and the schedule goes on from the clock.
    clock.advance(DT * 20);
    assert!(sim.wait_for_step(25, WAIT));
    let p = sim.latest().clone();
    assert_eq!(p.current.time, DT * 26, "state time stays (n + 1)·dt");
    assert_eq!((p.stats.steps, p.stats.dropped), (13, 12));
    clock.advance(DT);
    assert!(sim.wait_for_step(26, WAIT));
    assert_eq!(sim.latest().current.time, DT * 27);
    assert_eq!(log.lock().expect("log").len(), 14);
    assert!(
        (p.stats.lateness_max_s - 0.475).abs() < 1e-9,
        "{:?}",
        p.stats
    );
}

#[test]
fn the_face_eases_toward_a_new_target() {
    let clock = Arc::new(MockClock::new());
    let (stepper, _log) = recorder(clock.clone());
    let mut sim = SimThread::spawn(stepper, clock.clone(), SimConfig::default()).expect("spawn");
    sim.send(SimCommand::Target(jaw(1.0)));
    let mut values = Vec::new();
    for k in 1..=40u64 {
        clock.advance(DT);
        assert!(sim.wait_for_step(k, WAIT));
        values.push(sim.latest().current.controls[Control::JawOpen]);
    }
    // No jump: the first step moves a few per cent; half a second later it is nearly there.
    assert!(values[0] > 0.0 && values[0] < 0.05, "{}", values[0]);
    assert!(values.windows(2).all(|w| w[1] >= w[0]), "monotone");
    assert!(values[19] > 0.93 && values[19] < 0.97, "{}", values[19]);
    assert!(values[39] > 0.999);
}

#[test]
fn on_the_real_clock_the_schedule_holds_while_a_core_is_busy() {
    let clock: Arc<dyn Clock> = Arc::new(RealClock::new());
    let (stepper, log) = recorder(Arc::clone(&clock));
    let started = clock.now();
    let mut sim =
        SimThread::spawn(stepper, Arc::clone(&clock), SimConfig::default()).expect("spawn");
    // A "UI" that never rests: reads every snapshot it can and sends a new target each time.
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop2 = Arc::clone(&stop);
    let ui = std::thread::spawn(move || {
        let mut frames = 0u64;
        let mut x = 0.0f32;
        while !stop2.load(Ordering::Relaxed) {
            let p = sim.latest().clone();
            x = (x + 0.37).fract();
            sim.send(SimCommand::Target(jaw(x)));
            frames += 1;
            std::hint::black_box(&p);
        }
        (sim, frames)
    });
    std::thread::sleep(Duration::from_millis(1500));
    stop.store(true, Ordering::Relaxed);
    let (mut sim, frames) = ui.join().expect("ui thread");
    let p = sim.latest().clone();
    let now = clock.now() - started;
    assert!(frames > 100, "the UI thread ran ({frames} frames)");
    // Every state sits on the 25 ms grid, counted from the start, dropped steps included: step
    // n stands for the end of its step, (n + 1)·dt.
    assert_eq!(p.current.time, DT * (p.current.step as u32 + 1));
    assert_eq!(p.current.step, p.stats.steps + p.stats.dropped);
    // Bounded check: the thread is not behind the clock by more than its catch-up window,
    // and did not run ahead of it (generous bounds: the machine may be loaded).
    assert!(
        p.current.time <= now + DT,
        "{:?} ran ahead of {now:?}",
        p.current.time
    );
    assert!(
        (now + DT).saturating_sub(p.current.time) < Duration::from_millis(500),
        "{:?} behind {now:?}",
        p.current.time
    );
    // The stepper ran exactly the steps the thread counted.
    assert_eq!(log.lock().expect("log").len() as u64, p.stats.steps);
    assert!(p.stats.steps >= 20, "{:?}", p.stats);
}
