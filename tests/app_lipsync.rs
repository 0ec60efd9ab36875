//! Lip sync in the app: the face the window draws is the face for the moment the listener
//! hears, not for the sample the audio device has just taken. A mock sound card with a known
//! latency (it takes 20 ms blocks and plays each after the 60 ms it already holds) runs on the
//! simulation thread's mock clock; at instants all over an utterance the state the window
//! would draw (interpolated at its clock's now, as `window.rs` does) stands for a time on the
//! utterance's time-line within 20 ms of the sample heard then. Also with the real clock and
//! the audio module's own mock device (`Output::mock_with_latency`), bounded loosely.

use std::sync::Arc;
use std::time::{Duration, Instant};
use talking_head::animation::clock::MediaClock;
use talking_head::animation::{AnimationConfig, Animator, Utterance};
use talking_head::app::sim_thread::{
    Clock, MockClock, RealClock, RestPose, SimCommand, SimConfig, SimThread, SpeechPart,
    SpeechStart,
};
use talking_head::audio::{Output, Pace};
use talking_head::controls::FaceControls;
use talking_head::emotion::{EmotionModel, EmotionPoint};
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::voice::VoiceProsody;

const WAIT: Duration = Duration::from_secs(20);

/// The device's block, and the audio it holds ahead of each block it takes.
const BLOCK: Duration = Duration::from_millis(20);
const QUEUED: Duration = Duration::from_millis(60);

/// A sound card on the mock clock: at every block boundary it takes the next block, so its
/// sample count jumps by a block at a time; what the listener hears at clock time t (from its
/// start) is the sample at t − QUEUED.
struct MockCard {
    clock: Arc<MockClock>,
    start: Duration,
}

impl MockCard {
    fn elapsed(&self) -> Duration {
        self.clock.now().saturating_sub(self.start)
    }

    /// The position heard, ms.
    fn heard_ms(&self) -> f64 {
        self.elapsed().as_secs_f64() * 1000.0 - QUEUED.as_secs_f64() * 1000.0
    }
}

impl MediaClock for MockCard {
    fn position_ms(&self) -> f64 {
        let blocks = (self.elapsed().as_nanos() / BLOCK.as_nanos()) as f64 + 1.0;
        blocks * BLOCK.as_secs_f64() * 1000.0
    }
}

fn animator() -> Arc<Animator> {
    let model = EmotionModel::builtin().expect("emotions");
    let voice = VoiceProsody::builtin("kal").expect("voice");
    let doc = Frontend::shared()
        .expect("front end")
        .process(
            "Papa bought a map of the moon.",
            InputFormat::Text,
            &EmotionPoint::NEUTRAL,
            &voice,
        )
        .expect("document");
    let utterance = Utterance::new(&[doc], 16_000);
    Arc::new(Animator::new(&utterance, &AnimationConfig::default(), &model).expect("animator"))
}

fn part(animator: &Arc<Animator>) -> Box<SpeechPart> {
    Box::new(SpeechPart {
        start_ms: 0.0,
        animator: Arc::clone(animator),
        base: FaceControls::neutral(),
        base_activation: 0.0,
    })
}

#[test]
fn the_window_shows_the_face_for_the_sample_the_listener_hears() {
    let clock = Arc::new(MockClock::new());
    let stepper = RestPose::new(vec![glam::Vec3::ZERO; 4]);
    let mut sim =
        SimThread::spawn(Box::new(stepper), clock.clone(), SimConfig::default()).expect("spawn");
    // Some time passes before the utterance: the card starts off the step grid.
    clock.advance(Duration::from_millis(113));
    let a = animator();
    let lead_ms = -a.start_ms();
    let card = Arc::new(MockCard {
        clock: clock.clone(),
        start: clock.now(),
    });
    sim.send(SimCommand::Speak(SpeechStart {
        id: 1,
        clock: card.clone(),
        lead_ms,
        latency_ms: (QUEUED + BLOCK).as_secs_f64() * 1000.0,
        block_ms: BLOCK.as_secs_f64() * 1000.0,
    }));
    sim.send(SimCommand::SpeechPart(1, part(&a)));
    sim.send(SimCommand::SpeechEnd(1));
    // Step the clock by 7 ms (off both the 25 ms steps and the 20 ms blocks) and look at what
    // the window would draw after each move.
    let mut worst = (0.0f64, 0.0f64);
    let mut looked = 0;
    for _ in 0..400 {
        clock.advance(Duration::from_millis(7));
        let now = sim.now();
        let due = (now.as_nanos() / Duration::from_millis(25).as_nanos()) as u64;
        assert!(sim.wait_for_step(due, WAIT), "the thread keeps up");
        let p = sim.latest().clone();
        let Some(shown) = p.speech_ms_at(now) else {
            continue;
        };
        let heard = card.heard_ms() - lead_ms;
        if heard < 0.0 || heard > a.audio_ms() {
            continue;
        }
        looked += 1;
        let off = shown - heard;
        if off.abs() > worst.0.abs() {
            worst = (off, heard);
        }
    }
    eprintln!(
        "{looked} instants; the face is at most {:+.1} ms off the sound heard (at {:.0} ms)",
        worst.0, worst.1
    );
    assert!(looked > 150, "{looked} instants in speech");
    assert!(
        worst.0.abs() <= 20.0,
        "the face shows {:+.1} ms off the sound heard at {:.0} ms",
        worst.0,
        worst.1
    );
}

#[test]
fn on_the_real_clock_with_the_mock_device_the_face_follows_the_ear() {
    let queued = Duration::from_millis(80);
    let (output, mut writer) =
        Output::mock_with_latency(16_000, Pace::RealTime, 1 << 16, queued).expect("mock device");
    let timing = output.timing();
    assert_eq!(timing.latency, queued + timing.block);
    let clock = Arc::new(RealClock::new());
    let stepper = RestPose::new(vec![glam::Vec3::ZERO; 4]);
    let mut sim =
        SimThread::spawn(Box::new(stepper), clock.clone(), SimConfig::default()).expect("spawn");
    let a = animator();
    let lead_ms = -a.start_ms();
    sim.send(SimCommand::Speak(SpeechStart {
        id: 1,
        clock: Arc::new(output.clock()),
        lead_ms,
        latency_ms: timing.latency.as_secs_f64() * 1000.0,
        block_ms: timing.block.as_secs_f64() * 1000.0,
    }));
    sim.send(SimCommand::SpeechPart(1, part(&a)));
    sim.send(SimCommand::SpeechEnd(1));
    let samples = ((lead_ms + a.duration_ms()) * 16.0) as usize;
    let feeder = std::thread::spawn(move || {
        let cancel = std::sync::atomic::AtomicBool::new(false);
        writer.push_all(&vec![0.0f32; samples], &cancel);
    });
    let mut offs = Vec::new();
    let until = Instant::now() + Duration::from_secs(20);
    while Instant::now() < until && offs.len() < 200 {
        std::thread::sleep(Duration::from_millis(9));
        let p = sim.latest().clone();
        let (now, at) = (sim.now(), Instant::now());
        let (Some(shown), Some(heard)) = (p.speech_ms_at(now), output.heard_at(at)) else {
            continue;
        };
        let heard = heard / 16.0 - lead_ms;
        if (0.0..a.audio_ms()).contains(&heard) {
            offs.push(shown - heard);
        }
    }
    feeder.join().expect("feeder");
    assert!(offs.len() > 50, "{} instants in speech", offs.len());
    offs.sort_by(f64::total_cmp);
    let median = offs[offs.len() / 2];
    eprintln!(
        "{} instants: median {median:+.1} ms, range {:+.1}..{:+.1} ms",
        offs.len(),
        offs[0],
        offs[offs.len() - 1]
    );
    // A loaded machine delays the thread now and then; the typical instant is in sync.
    assert!(median.abs() <= 20.0, "median {median:+.1} ms");
}
