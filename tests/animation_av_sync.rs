//! Audio/visual sync of the plan: the `jaw_open` control of the time-line leads the loudness
//! envelope of the speech our diphone voice synthesizes for the same input by the jaw's
//! response lead (`[channels.jaw]` in `assets/visemes.toml`, the time the simulated skin takes
//! to follow), within 20 ms (cross-correlation): lip sync plans the mouth on the sound, then
//! asks for it that much earlier. What the viewer sees, the skin and the pixels, is checked by
//! `tests/lipsync_skin.rs` and `tests/lipsync_pixels.rs`. Needs the Festvox voice `kal`
//! (`scripts/deps.sh` installs it).

use talking_head::animation::visemes::VisemeTable;
use talking_head::animation::{AnimationConfig, Animator, Utterance};
use talking_head::controls::Control;
use talking_head::emotion::{EmotionModel, EmotionPoint};
use talking_head::speech::document::Document;
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::synth::diphone::DiphoneVoice;
use talking_head::speech::synth::Synthesizer;
use talking_head::speech::voice::VoiceProsody;

/// Envelope and mouth are compared every 5 ms.
const HOP_MS: f64 = 5.0;

fn standardise(v: &mut [f64]) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n)
        .sqrt()
        .max(1e-12);
    for x in v.iter_mut() {
        *x = (*x - mean) / sd;
    }
}

/// The lag (ms) at which the mouth best matches the audio envelope: positive when the mouth
/// comes after the sound, negative when it leads.
fn best_lag_ms(text: &str, emotion: &str) -> (f64, f64) {
    let model = EmotionModel::builtin().expect("emotions");
    let e = if emotion.is_empty() {
        EmotionPoint::NEUTRAL
    } else {
        model.parse_point(emotion).expect("emotion")
    };
    let prosody = VoiceProsody::builtin("kal").expect("prosody");
    let docs: Vec<Document> = Frontend::shared()
        .expect("front end")
        .stream(text, InputFormat::Text, &e, &prosody)
        .expect("stream")
        .collect();
    let voice = DiphoneVoice::load("kal")
        .unwrap_or_else(|err| panic!("voice kal must be installed: {err}"));
    let rate = voice.sample_rate();
    let mut audio = Vec::new();
    for d in &docs {
        audio.extend(voice.synthesize(&d.segments()).expect("speech").samples);
    }
    let utterance = Utterance::new(&docs, rate);
    assert_eq!(
        audio.len(),
        utterance.samples,
        "audio and time-line have the same length"
    );
    let config = AnimationConfig {
        idle: e,
        ..AnimationConfig::default()
    };
    let a = Animator::new(&utterance, &config, &model).expect("animator");
    // Envelope: RMS over 20 ms windows every 5 ms; mouth: jaw opening at the same instants.
    let hop = (f64::from(rate) * HOP_MS / 1000.0) as usize;
    let win = hop * 4;
    let n = audio.len() / hop;
    let mut env: Vec<f64> = (0..n)
        .map(|k| {
            let c = k * hop;
            let lo = c.saturating_sub(win / 2);
            let hi = (c + win / 2).min(audio.len());
            let s = &audio[lo..hi];
            (s.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>() / s.len().max(1) as f64).sqrt()
        })
        .collect();
    let mut mouth: Vec<f64> = (0..n)
        .map(|k| f64::from(a.sample(k as f64 * HOP_MS).get(Control::JawOpen)))
        .collect();
    standardise(&mut env);
    standardise(&mut mouth);
    let max_lag = (200.0 / HOP_MS) as i64;
    let mut best = (0i64, f64::MIN);
    for lag in -max_lag..=max_lag {
        let mut sum = 0.0;
        let mut count = 0.0f64;
        for (k, e) in env.iter().enumerate() {
            let j = k as i64 + lag;
            if j >= 0 && (j as usize) < mouth.len() {
                sum += e * mouth[j as usize];
                count += 1.0;
            }
        }
        let r = sum / count.max(1.0);
        if r > best.1 {
            best = (lag, r);
        }
    }
    (best.0 as f64 * HOP_MS, best.1)
}

#[test]
fn the_jaw_control_leads_the_audio_envelope_by_the_jaws_response_time() {
    let lead = VisemeTable::builtin()
        .expect("visemes")
        .channel_of(Control::JawOpen)
        .expect("a jaw channel")
        .lead_ms();
    for (text, emotion) in [
        ("Papa bought a map of the moon, and mama made more jam.", ""),
        (
            "Is it raining in the garden today? I hope we can walk outside.",
            "joy",
        ),
        ("Nobody came to see the old man in the tower.", "sadness"),
    ] {
        let (lag, r) = best_lag_ms(text, emotion);
        eprintln!(
            "{text:?} ({emotion}): lag {lag} ms (the jaw's lead {lead} ms), correlation {r:.2}"
        );
        assert!(
            r > 0.4,
            "{text:?}: mouth and sound hardly correlate ({r:.2})"
        );
        assert!(
            (lag + lead).abs() <= 20.0,
            "{text:?}: the jaw control is {lag} ms off the sound, not {} ms",
            -lead
        );
    }
}
