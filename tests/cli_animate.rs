//! The `animate` command as a user runs it: JSON with one frame per 25 ms step, the phones in
//! the order they are spoken, every control named; the same arguments given to `say --wav`
//! write audio of exactly the time-line's length, whose loud stretches are where the mouth is
//! open; clear errors for bad input.

mod common;

use common::cli::{stderr, talking_head, temp};
use talking_head::audio::wav::read_wav;
use talking_head::controls::Control;

fn json(args: &[&str]) -> serde_json::Value {
    let out = talking_head(args);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn animate_json_has_a_frame_per_step_and_matches_the_audio_of_say() {
    let text = "Hello there. Are you {joy} happy today?";
    let v = json(&["animate", text, "--json", "--emotion", "a=-20,e=30"]);
    assert_eq!(v["step_ms"], 25.0);
    let frames = v["frames"].as_array().expect("frames");
    let samples = v["samples"].as_u64().expect("samples") as usize;
    let audio_ms = v["audio_ms"].as_f64().expect("audio_ms");
    assert_eq!(v["sample_rate"], 16_000);
    assert!((audio_ms - samples as f64 / 16.0).abs() < 1e-6);
    assert!(frames.len() as f64 * 25.0 > audio_ms);
    // The frames start a little before the audio (the mouth anticipates the first phone).
    let first = frames[0]["t_ms"].as_f64().expect("t_ms");
    assert!((-400.0..0.0).contains(&first), "{first}");
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f["t_ms"].as_f64(), Some(first + k as f64 * 25.0));
        assert!(f["phone"].is_null() || f["phone"].is_string());
        let controls = f["controls"].as_object().expect("controls");
        assert_eq!(controls.len(), Control::ALL.len());
        for c in Control::ALL {
            assert!(controls[c.name()].is_number(), "{}", c.name());
        }
        let gap = f["lip_gap_mm"].as_f64().expect("lip_gap_mm");
        assert!((0.0..40.0).contains(&gap), "{gap}");
        let jaw = f["jaw_open"].as_f64().expect("jaw_open");
        assert!((0.0..=1.0).contains(&jaw), "{jaw}");
        assert!(f["jaw_drop_mm"].is_number());
    }
    // The phones run in the order spoken: hh first, the last spoken phone of "today".
    let phones: Vec<&str> = frames.iter().filter_map(|f| f["phone"].as_str()).collect();
    assert_eq!(phones.first(), Some(&"hh"));
    assert!(
        frames.last().expect("frames")["phone"].is_null(),
        "the tail is silent"
    );

    // `say --wav` with the same arguments writes the audio this time-line belongs to.
    let wav = temp("hello.wav");
    let out = talking_head(&[
        "say",
        text,
        "--emotion",
        "a=-20,e=30",
        "--audio",
        "none",
        "--wav",
        wav.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let pcm = read_wav(&wav).expect("WAV");
    assert_eq!(pcm.samples.len(), samples, "sample-aligned");
    // Where the mouth is wide open, the audio is loud; where the frames say silence, it is quiet.
    let rms = |t_ms: f64| {
        let c = (t_ms * 16.0) as usize;
        let s = &pcm.samples[c.saturating_sub(160)..(c + 160).min(pcm.samples.len())];
        (s.iter().map(|x| x * x).sum::<f32>() / s.len().max(1) as f32).sqrt()
    };
    let (mut open, mut shut) = (Vec::new(), Vec::new());
    for f in frames {
        let t = f["t_ms"].as_f64().expect("t");
        if t < 0.0 {
            continue;
        }
        if t >= audio_ms {
            break;
        }
        let jaw = f["controls"]["jaw_open"].as_f64().expect("jaw");
        if jaw > 0.35 {
            open.push(rms(t));
        } else if f["phone"] == "pau" {
            shut.push(rms(t));
        }
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len().max(1) as f32;
    assert!(!open.is_empty() && !shut.is_empty());
    assert!(
        mean(&open) > 5.0 * mean(&shut),
        "{} vs {}",
        mean(&open),
        mean(&shut)
    );
    // On the simulated skin the lips part while speaking and are together at the end.
    let widest = frames
        .iter()
        .map(|f| f["lip_gap_mm"].as_f64().unwrap_or(0.0))
        .fold(0.0, f64::max);
    assert!(widest > 4.0, "the lips never part: {widest} mm");
    let last = frames.last().expect("frames")["lip_gap_mm"]
        .as_f64()
        .expect("gap");
    assert!(last < 1.5, "lips {last} mm apart after speaking");
}

#[test]
fn animate_reads_maryxml_and_is_reproducible_from_its_seed() {
    let doc = talking_head(&["maryxml", "Kick the ball straight."]);
    assert!(doc.status.success(), "{}", stderr(&doc));
    let file = temp("kick.maryxml");
    std::fs::write(&file, &doc.stdout).expect("write");
    let f = file.to_str().expect("path");
    let a = json(&["animate", "--file", f, "--json", "--seed", "7"]);
    let b = json(&["animate", "--file", f, "--json", "--seed", "7"]);
    assert_eq!(a, b);
    let table = talking_head(&["animate", "--file", f]);
    assert!(table.status.success(), "{}", stderr(&table));
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("jaw") && text.contains(" k "), "{text}");
}

#[test]
fn animate_refuses_bad_input_clearly() {
    let out = talking_head(&["animate", "Hello.", "--emotion", "hapy"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("unknown emotion word `hapy`"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let out = talking_head(&["animate", "<maryxml><p><s>", "--input", "maryxml"]);
    assert!(!out.status.success());
    assert!(stderr(&out).starts_with("error: "), "{}", stderr(&out));
    let out = talking_head(&["animate", "Hi.", "--voice", "nobody"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("nobody"), "{}", stderr(&out));
    let out = talking_head(&["animate", "!!!", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("nothing to say"), "{}", stderr(&out));
}
