//! The animation time-line as a viewer sees it: continuous for any MaryXML, lips closed at
//! every bilabial whatever the emotion, brows up at accents, the gaze on the listener at the
//! end of a question, smooth emotion changes with the idle emotion before and after, blinks
//! at the rate people blink while talking, reproducible from a seed, and clocked by the audio.

use proptest::prelude::*;
use std::sync::Arc;
use talking_head::animation::clock::{ManualClock, Playback};
use talking_head::animation::visemes::VisemeTable;
use talking_head::animation::{AnimationConfig, Animator, Timeline, Utterance, STEP_MS};
use talking_head::controls::{Control, FaceControls};
use talking_head::emotion::{BlendRule, EmotionModel, EmotionPoint};
use talking_head::speech::document::Document;
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::maryxml;
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::Phone;

const RATE: u32 = 16_000;

fn model() -> &'static EmotionModel {
    static M: std::sync::OnceLock<EmotionModel> = std::sync::OnceLock::new();
    M.get_or_init(|| EmotionModel::builtin().expect("emotion model"))
}

fn doc(text: &str, emotion: EmotionPoint) -> Document {
    let voice = VoiceProsody::builtin("kal").expect("voice");
    Frontend::shared()
        .expect("front end")
        .process(text, InputFormat::Text, &emotion, &voice)
        .expect("document")
}

fn animate(text: &str, emotion: EmotionPoint, seed: u64) -> Animator {
    let d = doc(text, emotion);
    let config = AnimationConfig {
        idle: emotion,
        seed,
        ..AnimationConfig::default()
    };
    Animator::new(&Utterance::new(&[d], RATE), &config, model()).expect("animator")
}

fn brow(c: &FaceControls) -> f32 {
    (c.get(Control::FrontalisMedialL)
        + c.get(Control::FrontalisMedialR)
        + c.get(Control::FrontalisLateralL)
        + c.get(Control::FrontalisLateralR))
        / 4.0
}

/// The largest change of any control between two neighbouring frames, and where.
fn largest_step(t: &Timeline) -> (f32, f64, &'static str) {
    let mut worst = (0.0f32, 0.0, "");
    for w in t.frames.windows(2) {
        for &c in Control::ALL {
            let d = (w[1].controls.get(c) - w[0].controls.get(c)).abs();
            if d > worst.0 {
                worst = (d, w[1].t_ms, c.name());
            }
        }
    }
    worst
}

/// The bound on any control's change in one 25 ms step: a blink closes the lid in 100 ms, the
/// fastest deliberate movement; articulation is slower.
const STEP_BOUND: f32 = 0.4;

const WORDS: &[&str] = &[
    "papa", "bought", "a", "map", "the", "moon", "is", "bright", "tonight", "we", "will", "visit",
    "five", "old", "friends", "by", "boat", "three", "thin", "thieves", "should", "you", "come",
    "home", "early", "cheap", "jam", "judge", "yellow", "wagon",
];
const EMOTIONS: &[&str] = &[
    "",
    "{joy}",
    "{sadness}",
    "{anger}",
    "{fear}",
    "{}",
    "{a=60,e=-20}",
];
const ENDS: &[&str] = &[".", "?", "!", ",", "..."];

fn random_text() -> impl Strategy<Value = String> {
    prop::collection::vec(
        (
            0..EMOTIONS.len(),
            prop::collection::vec(0..WORDS.len(), 1..7),
            0..ENDS.len(),
        ),
        1..4,
    )
    .prop_map(|sentences| {
        sentences
            .into_iter()
            .map(|(e, words, end)| {
                let w: Vec<&str> = words.into_iter().map(|i| WORDS[i]).collect();
                format!("{} {}{}", EMOTIONS[e], w.join(" "), ENDS[end])
            })
            .collect::<Vec<_>>()
            .join(" ")
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    /// Random documents, written as MaryXML and read back as a user's MaryXML input would be,
    /// animate without jumps, without leaving any control's range, and end at rest.
    #[test]
    fn trajectories_are_continuous_for_random_maryxml(text in random_text(), seed in 0u64..1000) {
        let d = doc(&text, EmotionPoint::NEUTRAL);
        let xml = maryxml::write(&d).expect("writes");
        let voice = VoiceProsody::builtin("kal").expect("voice");
        let back = Frontend::shared().expect("front end")
            .process(&xml, InputFormat::MaryXml, &EmotionPoint::NEUTRAL, &voice)
            .expect("MaryXML reads back");
        let config = AnimationConfig { seed, ..AnimationConfig::default() };
        let a = Animator::new(&Utterance::new(&[back], RATE), &config, model()).expect("animator");
        let t = a.timeline();
        prop_assert!(t.frames.len() as f64 >= a.audio_ms() / STEP_MS);
        prop_assert!(t.frames.windows(2).all(|w| (w[1].t_ms - w[0].t_ms - STEP_MS).abs() < 1e-9));
        for f in &t.frames {
            for (c, v) in f.controls.iter() {
                prop_assert!(v.is_finite());
                prop_assert!(v >= c.info().min && v <= c.info().max);
            }
        }
        let (step, at, name) = largest_step(&t);
        let around: Vec<String> = t.frames.iter().filter(|f| (f.t_ms - at).abs() <= 50.0)
            .map(|f| format!("{} {:?} {}", f.t_ms, f.phone, Control::from_name(name).map_or(0.0, |c| f.controls.get(c))))
            .collect();
        prop_assert!(step <= STEP_BOUND, "{name} jumps by {step} at {at} ms in {text:?}: {around:?}");
        // Before speech (the lead-in) and after the tail the face is at rest.
        prop_assert!(t.frames[0].t_ms < 0.0);
        let first = &t.frames[0].controls;
        prop_assert!(first.get(Control::JawOpen) < 0.01, "{first:?}");
        let last = &t.frames[t.frames.len() - 1].controls;
        prop_assert!(last.get(Control::JawOpen) < 0.01, "{last:?}");
    }
}

#[test]
fn the_lips_close_at_every_bilabial_even_in_a_broad_smile() {
    let joy = model().parse_point("joy").expect("joy");
    let table = VisemeTable::builtin().expect("visemes");
    let lips = table
        .closures
        .iter()
        .find(|c| c.name == "lips")
        .expect("lip closure");
    for emotion in [EmotionPoint::NEUTRAL, joy.with_radius(100.0)] {
        let a = animate(
            "Bob, maybe bring more pumpkin pie by the boat, mom.",
            emotion,
            3,
        );
        let mut count = 0;
        for s in &a.utterance().segments {
            if !matches!(s.phone, Phone::P | Phone::B | Phone::M) {
                continue;
            }
            count += 1;
            let centre = s.start_ms + s.duration_ms / 2.0;
            // Each control is planned its channel's response leads ahead (so that the skin
            // closes at the centre), each end of its hold by the lead of its move: every held
            // control's hold is centred on the middle of the lip-sync hold less the mean of
            // the two leads and lasts at least `min_hold_ms`, so the frame nearest that, as
            // the simulation samples it, holds the closure.
            let at = |ctl: Control| {
                let lead = table.lead_ms + table.channel_of(ctl).map_or(0.0, |c| c.lead_ms());
                let middle = centre + (lips.lag_ms - lips.lead_ms) / 2.0;
                let t = ((middle - lead) / STEP_MS).round() * STEP_MS;
                (t, a.sample(t).get(ctl))
            };
            for &(ctl, lim) in &lips.at_most {
                let (t, v) = at(ctl);
                assert!(v <= lim + 1e-6, "{} at {t} ms: {ctl} = {v}", s.phone);
            }
            for &(ctl, lim) in &lips.at_least {
                let (t, v) = at(ctl);
                assert!(v >= lim - 1e-6, "{} at {t} ms: {ctl} = {v}", s.phone);
            }
        }
        assert!(count >= 12, "{count} bilabials");
    }
    // The smile survives the closure: the lip corners stay pulled.
    let a = animate("Mom", joy.with_radius(100.0), 3);
    let m = &a.utterance().segments[0];
    let c = a.sample(m.start_ms + m.duration_ms / 2.0);
    assert!(c.get(Control::ZygomaticusMajorL) > 0.3, "{c:?}");
}

#[test]
fn open_vowels_open_the_jaw_rounded_vowels_round_the_lips() {
    let a = animate("Pa. Pea. Pooh.", EmotionPoint::NEUTRAL, 1);
    let at = |p: Phone| {
        let s = a
            .utterance()
            .segments
            .iter()
            .find(|s| s.phone == p)
            .expect("phone");
        a.sample(s.start_ms + s.duration_ms / 2.0)
    };
    let (aa, iy, uw) = (at(Phone::Aa), at(Phone::Iy), at(Phone::Uw));
    assert!(aa.get(Control::JawOpen) > iy.get(Control::JawOpen) + 0.2);
    assert!(uw.get(Control::OrbicularisOris) > aa.get(Control::OrbicularisOris) + 0.4);
    assert!(iy.get(Control::RisoriusL) > uw.get(Control::RisoriusL));
}

#[test]
fn brows_rise_within_100_ms_of_accented_syllables_most_on_the_nuclear_accent() {
    let a = animate(
        "The quick brown fox jumps over the lazy dog near the river bank.",
        EmotionPoint::NEUTRAL,
        5,
    );
    let t = a.timeline();
    let accents: Vec<_> = a
        .utterance()
        .sentences
        .iter()
        .flat_map(|s| s.phrases.iter())
        .flat_map(|p| p.accents.iter())
        .cloned()
        .collect();
    assert!(accents.len() >= 3, "{accents:?}");
    for acc in &accents {
        let s0 = acc.syllable_start_ms;
        // Some frame within 100 ms of the syllable's start has the brows rising.
        let rising = t.frames.windows(2).any(|w| {
            (w[1].t_ms - s0).abs() <= 100.0 && brow(&w[1].controls) > brow(&w[0].controls) + 0.01
        });
        assert!(rising, "no brow rise near the accent at {s0} ms");
        // And they are clearly up 150 ms after it.
        let before = brow(&a.sample(s0 - 150.0));
        let after = brow(&a.sample(s0 + 150.0));
        assert!(after > 0.15, "brows at {} ms: {after}", s0 + 150.0);
        assert!(after > before || before > 0.15);
    }
    // The nuclear accents raise the brows more than the least raised prenuclear one.
    let raise =
        |acc: &talking_head::animation::Accent| brow(&a.sample(acc.syllable_start_ms + 100.0));
    let weakest = |nuclear: bool| {
        accents
            .iter()
            .filter(|a| a.nuclear == nuclear)
            .map(raise)
            .fold(f32::MAX, f32::min)
    };
    let (nuclear, prenuclear) = (weakest(true), weakest(false));
    assert!(
        nuclear < 1.0 && prenuclear < 1.0,
        "both kinds of accent occur"
    );
    assert!(nuclear > prenuclear + 0.1, "{nuclear} vs {prenuclear}");
    // Away from accents the brows are down.
    let quiet = brow(&a.sample(a.duration_ms()));
    assert!(quiet < 0.01, "{quiet}");
}

#[test]
fn a_question_ends_with_the_gaze_on_the_listener_and_the_brows_up() {
    let mut glanced = false;
    for seed in 0..30 {
        let a = animate(
            "Well, after all these years of travelling, are you really coming home tomorrow?",
            EmotionPoint::NEUTRAL,
            seed,
        );
        let s = &a.utterance().sentences[0];
        assert!(s.kind.is_question());
        let end = s.speech_end_ms;
        let c = a.sample(end);
        assert!(c.get(Control::EyeYaw).abs() < 0.01, "seed {seed}: {c:?}");
        assert!(c.get(Control::EyePitch).abs() < 0.01, "seed {seed}: {c:?}");
        assert!(c.get(Control::HeadYaw).abs() < 0.01, "seed {seed}");
        assert!(brow(&c) > 0.2, "seed {seed}: brows {}", brow(&c));
        glanced |= (0..(end / 25.0) as usize)
            .any(|k| a.sample(k as f64 * 25.0).get(Control::EyeYaw).abs() > 0.1);
    }
    assert!(
        glanced,
        "the gaze never leaves the listener during the question"
    );
}

#[test]
fn emotions_change_smoothly_and_the_idle_emotion_frames_the_utterance() {
    let joy = model().parse_point("joy").expect("joy");
    let sad = model().parse_point("sadness").expect("sadness");
    let a = animate(
        "{joy} What a wonderful morning this is. {sadness} But it rained all day long.",
        EmotionPoint::NEUTRAL,
        2,
    );
    let spans = &a.utterance().emotion_spans;
    assert_eq!(spans.len(), 2);
    let joy_face = model().blend(&joy, BlendRule::Continuous).controls;
    let sad_face = model().blend(&sad, BlendRule::Continuous).controls;
    let smile = |c: &FaceControls| c.get(Control::ZygomaticusMajorL);
    // Idle (neutral) at the start, joy in the first span, sadness in the second, idle at the end.
    assert!(smile(&a.sample(0.0)) < 0.01);
    let mid0 = (spans[0].start_ms + spans[0].end_ms) / 2.0;
    let mid1 = (spans[1].start_ms + spans[1].end_ms) / 2.0;
    let track = a.emotion();
    assert!((smile(&track.controls_at(mid0)) - smile(&joy_face)).abs() < 1e-4);
    assert!(
        smile(&a.sample(mid0)) > 0.5 * smile(&joy_face),
        "speaking keeps the smile"
    );
    let p = track.point_at(mid1);
    assert!(p.space_distance(&sad) < 1e-9, "{p} vs {sad}");
    assert!(
        (track.controls_at(mid1).get(Control::DepressorAnguliOrisL)
            - sad_face.get(Control::DepressorAnguliOrisL))
        .abs()
            < 1e-4
    );
    assert_eq!(track.point_at(a.duration_ms()), EmotionPoint::NEUTRAL);
    // The switch takes a few hundred ms, not one frame.
    let b = spans[1].start_ms;
    let during = track.controls_at(b);
    let s = smile(&during);
    assert!(
        s > 0.2 * smile(&joy_face) && s < 0.8 * smile(&joy_face),
        "{s}"
    );
    let moving: Vec<f64> = (-20..=20)
        .map(|i| b + f64::from(i) * 25.0)
        .filter(|&t| {
            (smile(&track.controls_at(t + 25.0)) - smile(&track.controls_at(t))).abs() > 1e-3
        })
        .collect();
    let span_ms = moving.last().expect("moves") - moving.first().expect("moves") + 25.0;
    assert!(
        (200.0..=500.0).contains(&span_ms),
        "transition lasts {span_ms} ms"
    );
}

#[test]
fn sad_speech_looks_down_and_moves_less_than_active_speech() {
    let text = "I went to the market and bought some apples and pears for the children.";
    let sad = model().parse_point("sadness").expect("sadness");
    let active = EmotionPoint::new(80.0, 10.0, 0.0);
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    // Mean gaze pitch, and how much the eyes and head move (standard deviations of gaze yaw
    // and head pitch) while speaking.
    let stats = |e: EmotionPoint| {
        let (mut pitch, mut yaw, mut head) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 0..10 {
            let a = animate(text, e, seed);
            for f in a.timeline().frames {
                if f.t_ms < 0.0 || f.t_ms > a.audio_ms() {
                    continue;
                }
                pitch.push(f64::from(f.controls.get(Control::EyePitch)));
                yaw.push(f64::from(f.controls.get(Control::EyeYaw)));
                head.push(f64::from(f.controls.get(Control::HeadPitch)));
            }
        }
        let mean_pitch = pitch.iter().sum::<f64>() / pitch.len() as f64;
        (mean_pitch, sd(&yaw) + sd(&head))
    };
    let (sad_pitch, sad_moves) = stats(sad);
    let (active_pitch, active_moves) = stats(active);
    assert!(
        sad_pitch < active_pitch - 0.1,
        "{sad_pitch} vs {active_pitch}"
    );
    assert!(
        sad_moves < 0.75 * active_moves,
        "{sad_moves} vs {active_moves}"
    );
}

#[test]
fn blinks_come_at_the_rate_people_blink_while_talking() {
    let text = "Once upon a time there lived a king who had three daughters. \
        The youngest was so beautiful that the sun itself was astonished whenever it shone on her face. \
        Near the castle there was a great dark forest, and in the forest under an old lime tree was a well. \
        When the day was very warm, the king's child went out into the forest and sat down by the cool well.";
    let mut blinks = 0usize;
    let mut minutes = 0.0;
    for seed in 0..20 {
        let a = animate(text, EmotionPoint::NEUTRAL, seed);
        let t = a.timeline();
        // A blink: the lids cross 0.9 closed.
        blinks += t
            .frames
            .windows(2)
            .filter(|w| {
                w[0].controls.get(Control::LidCloseL) < 0.9
                    && w[1].controls.get(Control::LidCloseL) >= 0.9
            })
            .count();
        minutes += t.frames.len() as f64 * STEP_MS / 60_000.0;
        // Every blink is over within 400 ms.
        let mut closed_run = 0;
        for f in &t.frames {
            if f.controls.get(Control::LidCloseL) > 0.1 {
                closed_run += 1;
                assert!(
                    closed_run as f64 * STEP_MS <= 400.0,
                    "a blink lasts too long"
                );
            } else {
                closed_run = 0;
            }
        }
    }
    let per_min = blinks as f64 / minutes;
    assert!(
        (18.0..=40.0).contains(&per_min),
        "{per_min} blinks per minute"
    );
}

#[test]
fn the_same_seed_gives_the_same_time_line_and_another_seed_another() {
    let text = "Hello there. How are you today? I hope you slept well.";
    let a = animate(text, EmotionPoint::NEUTRAL, 42).timeline();
    let b = animate(text, EmotionPoint::NEUTRAL, 42).timeline();
    assert_eq!(a, b);
    let c = animate(text, EmotionPoint::NEUTRAL, 43).timeline();
    assert_ne!(a, c);
    // Lip sync does not depend on the seed.
    for (x, y) in a.frames.iter().zip(c.frames.iter()) {
        assert_eq!(
            x.controls.get(Control::JawOpen),
            y.controls.get(Control::JawOpen)
        );
    }
}

#[test]
fn playback_follows_the_clock_even_when_frames_are_dropped() {
    let a = Arc::new(animate(
        "Papa bought a map of the moon.",
        EmotionPoint::NEUTRAL,
        1,
    ));
    let clock = ManualClock::default();
    let playback = Playback::new(a.clone(), clock.clone());
    // A renderer that stalls: asked at irregular times, it shows exactly what the audio has.
    for t in [0.0, 25.0, 180.0, 185.0, 640.0, 641.5, 1100.0] {
        clock.set_ms(t);
        let (at, c) = playback.now();
        assert_eq!(at, t);
        assert_eq!(c, a.sample(t));
    }
    assert!(!playback.is_finished());
    clock.set_ms(a.duration_ms() + 1.0);
    assert!(playback.is_finished());
}

#[test]
fn playback_reads_the_audio_devices_clock() {
    use talking_head::audio::{Output, Pace};
    let a = Arc::new(animate("Mama made more jam.", EmotionPoint::NEUTRAL, 1));
    let (output, mut writer) = Output::mock(RATE, Pace::RealTime, 1 << 16).expect("mock device");
    let playback = Playback::new(a.clone(), output.clock());
    let samples = vec![0.0f32; (a.audio_ms() * f64::from(RATE) / 1000.0) as usize];
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut seen = Vec::new();
    std::thread::scope(|s| {
        s.spawn(|| {
            writer.push_all(&samples, &cancel);
            drop(writer);
        });
        for _ in 0..8 {
            std::thread::sleep(std::time::Duration::from_millis(60));
            let (t, c) = playback.now();
            assert_eq!(c, a.sample(t));
            seen.push(t);
        }
    });
    output.wait().expect("played");
    assert!(seen.windows(2).all(|w| w[1] >= w[0]), "{seen:?}");
    assert!(seen.last().copied().unwrap_or(0.0) > 100.0, "{seen:?}");
}

#[test]
fn documents_spoken_one_after_another_are_timed_on_the_sample_grid() {
    let voice = VoiceProsody::builtin("kal").expect("voice");
    let f = Frontend::shared().expect("front end");
    let text = "First sentence here. And a second one? Yes, a third!";
    let docs: Vec<Document> = f
        .stream(text, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice)
        .expect("stream")
        .collect();
    let u = Utterance::new(&docs, RATE);
    let expected: usize = docs
        .iter()
        .map(|d| talking_head::speech::synth::diphone::sample_count(&d.segments(), RATE))
        .sum();
    assert_eq!(u.samples, expected);
    // The whole document gives the same utterance as its streamed sentences.
    let whole = Utterance::new(&[doc(text, EmotionPoint::NEUTRAL)], RATE);
    assert_eq!(whole.samples, u.samples);
    assert_eq!(whole.segments.len(), u.segments.len());
}
