//! The time-line played through the face simulation, measured on the simulated skin in mm: the
//! lips meet at the centre of every /p b m/ (gap under 1 mm), also with a wide smile, an open
//! surprised jaw, a sad face, fast speech and the closure's hold starting 20 ms earlier or
//! ending 10 ms later than the data says (on top of the response leads, which plan the mouth
//! earlier by the skin's delay), and part again for the open vowel after it; /aa/ drops the jaw
//! more than /iy/, /uw/ pushes the lips forward. Each state is the face at the time of the
//! frame whose controls drove the step that ends in it, as in `animate` and `record`.

use glam::Vec3;
use std::sync::{Arc, OnceLock};
use talking_head::animation::visemes::{VisemeTable, BUILTIN_VISEMES};
use talking_head::animation::{AnimationConfig, Animator, Timeline, Utterance};
use talking_head::emotion::{EmotionModel, EmotionPoint};
use talking_head::face::{HeadModel, Simulator};
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::Phone;

fn head() -> Arc<HeadModel> {
    static HEAD: OnceLock<Arc<HeadModel>> = OnceLock::new();
    HEAD.get_or_init(|| Arc::new(HeadModel::builtin().expect("built-in head")))
        .clone()
}

/// Landmark positions (mm) after each frame's step.
struct Played {
    animator: Animator,
    timeline: Timeline,
    upper: Vec<Vec3>,
    lower: Vec<Vec3>,
    chin: Vec<Vec3>,
}

impl Played {
    fn frame_at(&self, t_ms: f64) -> usize {
        let first = self.timeline.frames[0].t_ms;
        (((t_ms - first) / self.timeline.step_ms).round() as usize)
            .min(self.timeline.frames.len() - 1)
    }
    fn gap_mm(&self, k: usize) -> f32 {
        self.upper[k].distance(self.lower[k])
    }
}

fn play(text: &str, emotion: EmotionPoint) -> Played {
    play_with(text, InputFormat::Text, emotion, None)
}

fn play_with(
    text: &str,
    format: InputFormat,
    emotion: EmotionPoint,
    visemes: Option<Arc<VisemeTable>>,
) -> Played {
    let model = EmotionModel::builtin().expect("emotions");
    let voice = VoiceProsody::builtin("kal").expect("voice");
    let doc = Frontend::shared()
        .expect("front end")
        .process(text, format, &emotion, &voice)
        .expect("document");
    let config = AnimationConfig {
        idle: emotion,
        visemes,
        ..AnimationConfig::default()
    };
    let animator =
        Animator::new(&Utterance::new(&[doc], 16_000), &config, &model).expect("animator");
    let timeline = animator.timeline();
    let h = head();
    let mut sim = Simulator::new(h.clone()).expect("simulator");
    let mut state = sim.rest_state();
    let (mut upper, mut lower, mut chin) = (Vec::new(), Vec::new(), Vec::new());
    for f in &timeline.frames {
        sim.step(&mut state, &f.controls);
        let lm = |n: &str| state.landmark(&h, n).expect(n) * 1000.0;
        upper.push(lm("upper_lip_mid"));
        lower.push(lm("lower_lip_mid"));
        chin.push(lm("chin"));
    }
    Played {
        animator,
        timeline,
        upper,
        lower,
        chin,
    }
}

fn centres(p: &Played, phones: &[Phone]) -> Vec<(Phone, f64)> {
    p.animator
        .utterance()
        .segments
        .iter()
        .filter(|s| phones.contains(&s.phone))
        .map(|s| (s.phone, s.start_ms + s.duration_ms / 2.0))
        .collect()
}

#[test]
fn the_lips_meet_at_the_centre_of_every_bilabial() {
    for (text, emotion) in [
        (
            "Papa bought a map of the moon, and mama made more jam.",
            EmotionPoint::NEUTRAL,
        ),
        (
            "Bob maybe brought the empty bottle by boat.",
            EmotionPoint::new(40.0, 70.0, 0.0),
        ),
    ] {
        let p = play(text, emotion);
        let bilabials = centres(&p, &[Phone::P, Phone::B, Phone::M]);
        assert!(bilabials.len() >= 8);
        let gaps: Vec<(Phone, f64, f32)> = bilabials
            .iter()
            .map(|&(phone, t)| (phone, t, p.gap_mm(p.frame_at(t))))
            .collect();
        let report: Vec<String> = gaps
            .iter()
            .map(|(ph, t, g)| format!("{ph}@{t:.0}: {g:.2}"))
            .collect();
        eprintln!("{text:?}: {report:?}");
        for (phone, t, gap) in gaps {
            assert!(
                gap < 1.0,
                "{text:?}: lips {gap:.2} mm apart at /{phone}/ ({t:.0} ms); {report:?}"
            );
        }
        // Between the closures the mouth does open.
        let widest = (0..p.timeline.frames.len())
            .map(|k| p.gap_mm(k))
            .fold(0.0f32, f32::max);
        assert!(
            widest > 5.0,
            "{text:?}: the mouth never opens ({widest:.2} mm)"
        );
    }
}

#[test]
fn aa_drops_the_jaw_more_than_iy_and_uw_pushes_the_lips_forward() {
    let p = play("Pa, pea, pooh. Pa, pea, pooh.", EmotionPoint::NEUTRAL);
    let rest_chin = p.chin[0];
    let rest_lip = p.upper[0];
    let mean = |phone: Phone, f: &dyn Fn(usize) -> f32| {
        let c = centres(&p, &[phone]);
        assert!(!c.is_empty(), "{phone}");
        c.iter().map(|&(_, t)| f(p.frame_at(t))).sum::<f32>() / c.len() as f32
    };
    let drop = |k: usize| rest_chin.y - p.chin[k].y;
    let forward = |k: usize| p.upper[k].z - rest_lip.z;
    let (aa, iy) = (mean(Phone::Aa, &drop), mean(Phone::Iy, &drop));
    eprintln!("chin drop: aa {aa:.2} mm, iy {iy:.2} mm");
    assert!(aa > iy + 2.0, "aa {aa:.2} mm vs iy {iy:.2} mm");
    let (uw, iy_f) = (mean(Phone::Uw, &forward), mean(Phone::Iy, &forward));
    eprintln!("upper lip forward: uw {uw:.2} mm, iy {iy_f:.2} mm");
    // The simulation's orbicularis oris pushes the lips about 1 mm out at full contraction.
    assert!(
        uw > 0.6 && uw > iy_f + 0.5,
        "uw {uw:.2} mm vs iy {iy_f:.2} mm"
    );
}

/// The built-in viseme table with the bilabial closure's lead and lag replaced.
fn with_lip_timing(lead_ms: f64, lag_ms: f64) -> Arc<VisemeTable> {
    let mut inside = false;
    let text: Vec<String> = BUILTIN_VISEMES
        .lines()
        .map(|l| {
            let t = l.trim();
            if t.starts_with('[') {
                inside = t == "[closures.lips]";
            }
            if inside && t.starts_with("lead_ms") {
                format!("lead_ms = {lead_ms:.1}")
            } else if inside && t.starts_with("lag_ms") {
                format!("lag_ms = {lag_ms:.1}")
            } else {
                l.to_string()
            }
        })
        .collect();
    let table = VisemeTable::from_toml(&text.join("\n"), "visemes with another closure timing")
        .expect("visemes");
    assert!(
        table
            .closures
            .iter()
            .any(|c| c.name == "lips" && c.lead_ms == lead_ms && c.lag_ms == lag_ms),
        "the timing was not replaced"
    );
    Arc::new(table)
}

/// Whether a closure hold (p b m, or f v to the teeth) of a segment after segment `i` is in
/// force at t (the lips are closing again).
fn next_hold_begun(p: &Played, i: usize, t: f64) -> bool {
    let table = p.animator.lips().table();
    // The jaw's controls at t are planned for t + its response lead.
    let jaw_lead = table
        .channel_of(talking_head::controls::Control::JawOpen)
        .map_or(0.0, |c| c.lead_ms());
    let after = p.animator.utterance().segments[i].end_ms();
    p.animator
        .lips()
        .holds(t + jaw_lead)
        .iter()
        .any(|&(start, _)| start >= after - 1e-9)
}

fn builtin_lips() -> talking_head::animation::visemes::Closure {
    VisemeTable::builtin()
        .expect("visemes")
        .closures
        .iter()
        .find(|c| c.name == "lips")
        .cloned()
        .expect("the lips' closure")
}

fn is_open_vowel(p: Phone) -> bool {
    matches!(
        p,
        Phone::Aa | Phone::Ae | Phone::Ah | Phone::Ao | Phone::Aw | Phone::Ay | Phone::Eh
    )
}

#[test]
fn bilabials_close_and_release_under_every_emotion_rate_and_lead() {
    let model = EmotionModel::builtin().expect("emotions");
    let text = "Papa bought a map, and Bob maybe brought the bottle by boat.";
    let mut failures = Vec::new();
    let mut released = 0;
    for emotion in ["neutral", "joy", "surprise", "sadness"] {
        let point = model.parse_point(emotion).expect(emotion);
        for (rate, input, format) in [
            ("default rate", text.to_string(), InputFormat::Text),
            (
                "fast",
                format!("<speak><prosody rate=\"x-fast\">{text}</prosody></speak>"),
                InputFormat::Ssml,
            ),
        ] {
            // The data's timing, and a longer lead or lag.
            let lips = builtin_lips();
            for (lead, lag) in [
                (lips.lead_ms, lips.lag_ms),
                (lips.lead_ms + 20.0, lips.lag_ms),
                (lips.lead_ms, lips.lag_ms + 10.0),
            ] {
                let p = play_with(&input, format, point, Some(with_lip_timing(lead, lag)));
                let segs = &p.animator.utterance().segments;
                let mut report = Vec::new();
                let mut count = 0;
                for (i, s) in segs.iter().enumerate() {
                    if !matches!(s.phone, Phone::P | Phone::B | Phone::M) {
                        continue;
                    }
                    count += 1;
                    let centre = s.start_ms + s.duration_ms / 2.0;
                    let gap = p.gap_mm(p.frame_at(centre));
                    report.push(format!("{}@{centre:.0}: {gap:.2}", s.phone));
                    if gap >= 1.0 {
                        failures.push(format!(
                            "{emotion}, {rate}, lead {lead}, lag {lag}: lips {gap:.2} mm apart at /{}/ ({centre:.0} ms)",
                            s.phone
                        ));
                    }
                    // The open vowel after it opens the lips again, unless the next closure's
                    // hold (p b m, or f v to the teeth) has already begun.
                    let after = s.start_ms + s.duration_ms + 60.0;
                    let next = segs.get(i + 1).map(|n| n.phone);
                    if next.is_some_and(is_open_vowel) && !next_hold_begun(&p, i, after) {
                        released += 1;
                        let open = p.gap_mm(p.frame_at(after));
                        report.push(format!("then {open:.2}"));
                        if open < 1.5 {
                            failures.push(format!(
                                "{emotion}, {rate}, lead {lead}, lag {lag}: lips only {open:.2} mm apart 60 ms after /{}/ ({after:.0} ms) before an open vowel",
                                s.phone
                            ));
                        }
                    }
                }
                assert!(count >= 9, "{emotion}, {rate}: {count} bilabials");
                eprintln!("{emotion}, {rate}, lead {lead}, lag {lag}: {report:?}");
            }
        }
    }
    assert!(released >= 24, "only {released} releases checked");
    assert!(failures.is_empty(), "{failures:#?}");
}
