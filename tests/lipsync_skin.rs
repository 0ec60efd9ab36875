//! Lip sync on the simulated skin, as a user gets it: `animate --json` gives the face's
//! time-line with the simulated `lip_gap_mm` of every state at its time, `say --wav` with the
//! same arguments the sound it belongs to. The lip gap, cross-correlated with the sound's RMS
//! envelope (20 ms windows, 5 ms hops), lines up within ±20 ms (ITU-R BT.1359: a sound ahead
//! of the picture is noticed from about 45 ms) with a correlation of at least 0.3: neutral, in
//! joy and in sadness; at an x-fast rate the lag is in the window but the correlation is not
//! there yet (an ignored test keeps that goal). At every /p b/ the lips meet when the sound
//! stops and part when it comes back, within 20 ms (the medians over sentences full of them).
//! Needs the Festvox voice `kal` (`scripts/deps.sh`).

mod common;

use common::av_sync::{best_lag, on_grid, rms_envelope, Sync, HOP_MS};
use std::path::PathBuf;
use std::process::Command;
use talking_head::audio::wav::read_wav;

const TEXT: &str = "Papa bought a map of the moon, and mama made more jam. \
    Bob may buy a big boat by the bay.";

fn talking_head(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_talking-head"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "talking-head {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("th-lipsync-skin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// The face's time-line (`animate --json`) and the sound (`say --wav`) of the same input.
fn face_and_sound(input: &[&str], name: &str) -> (serde_json::Value, Vec<f64>) {
    let mut args = vec!["animate", "--json"];
    args.extend_from_slice(input);
    let v: serde_json::Value = serde_json::from_slice(&talking_head(&args).stdout).expect("JSON");
    let wav = temp(&format!("{name}.wav"));
    let mut args = vec![
        "say",
        "--audio",
        "none",
        "--wav",
        wav.to_str().expect("path"),
    ];
    args.extend_from_slice(input);
    talking_head(&args);
    let pcm = read_wav(&wav).expect("the WAV");
    assert_eq!(Some(pcm.samples.len() as u64), v["samples"].as_u64());
    (v, rms_envelope(&pcm.samples, pcm.sample_rate))
}

/// The first time (ms, on the envelope's 5 ms grid) in `range` (ms) where `track` crosses
/// `level`: downward, or upward.
fn crossing(track: &[f64], level: f64, range: (f64, f64), down: bool) -> Option<f64> {
    let k0 = ((range.0 / HOP_MS).floor().max(1.0)) as usize;
    let k1 = ((range.1 / HOP_MS).ceil().max(0.0) as usize).min(track.len());
    (k0..k1)
        .find(|&k| {
            let (a, b) = (track[k - 1], track[k]);
            if down {
                a >= level && b < level
            } else {
                a < level && b >= level
            }
        })
        .map(|k| k as f64 * HOP_MS)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// At every /p/ and /b/ (stops, whose closure silences the sound) the skin's lips meet when
/// the sound stops and part when it comes back: the lip gap falls below 1 mm, and rises above
/// it, within 20 ms of the sound's envelope falling below, and rising above, a tenth of its
/// loud level (its 95th percentile), in the median over the 30 Harvard sentences of lists 1-3
/// (`tools/harvard.txt`, `tools/harvard-list3.txt`; single events scatter over ±50 ms, a voiced
/// /b/ keeping some sound through its closure). With one lead per response channel (the mean
/// of its rising and falling delays) the lips met 30 ms before the sound stopped and parted
/// 15 ms after it came back.
#[test]
fn at_every_p_and_b_the_lips_meet_when_the_sound_stops_and_part_when_it_comes_back() {
    let lists = [
        include_str!("../tools/harvard.txt"),
        include_str!("../tools/harvard-list3.txt"),
    ];
    let texts: Vec<&str> = lists
        .iter()
        .flat_map(|l| l.lines())
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    assert_eq!(texts.len(), 30, "the Harvard sentences of lists 1-3");
    let (mut closing, mut opening) = (Vec::new(), Vec::new());
    for (i, text) in texts.iter().enumerate() {
        let (v, env) = face_and_sound(&[text], &format!("events{i}"));
        let frames = v["frames"].as_array().expect("frames");
        let times: Vec<f64> = frames
            .iter()
            .map(|f| f["t_ms"].as_f64().expect("t"))
            .collect();
        let gap: Vec<f64> = frames
            .iter()
            .map(|f| f["lip_gap_mm"].as_f64().expect("gap"))
            .collect();
        let gap = on_grid(&times, &gap, env.len());
        let mut sorted = env.clone();
        sorted.sort_by(f64::total_cmp);
        let quiet = 0.1 * sorted[sorted.len() * 95 / 100];
        // Each run of frames under a /p/ or /b/ is one stop (a frame every 25 ms).
        let phone = |f: &serde_json::Value| f["phone"].as_str().unwrap_or("").to_string();
        let mut k = 0;
        while k < frames.len() {
            let p = phone(&frames[k]);
            if times[k] < 0.0 || !(p == "p" || p == "b") {
                k += 1;
                continue;
            }
            let mut j = k;
            while j < frames.len() && phone(&frames[j]) == p {
                j += 1;
            }
            let (start, end) = (times[k], times[j - 1] + 25.0);
            let mid = 0.5 * (start + end);
            let sound_stops = crossing(&env, quiet, (start - 60.0, mid), true);
            let lips_meet = crossing(&gap, 1.0, (start - 150.0, mid + 20.0), true);
            if let (Some(s), Some(l)) = (sound_stops, lips_meet) {
                closing.push(l - s);
            }
            let sound_back = crossing(&env, quiet, (mid, end + 60.0), false);
            let lips_part = crossing(&gap, 1.0, (mid - 20.0, end + 100.0), false);
            if let (Some(s), Some(l)) = (sound_back, lips_part) {
                opening.push(l - s);
            }
            k = j;
        }
    }
    assert!(
        closing.len() >= 25 && opening.len() >= 25,
        "{} closings and {} openings found",
        closing.len(),
        opening.len()
    );
    let (c, o) = (median(&mut closing), median(&mut opening));
    eprintln!(
        "{} closings: the lips meet {c:+.0} ms from the sound's stop (median); {} openings: they part {o:+.0} ms from its return",
        closing.len(),
        opening.len()
    );
    assert!(
        c.abs() <= 20.0 && o.abs() <= 20.0,
        "the lips meet {c:+.0} ms and part {o:+.0} ms off the sound (medians)"
    );
}

/// The skin's lip gap and the `jaw_open` control against the sound of `say`.
fn measure(input: &[&str], name: &str) -> (Sync, Sync) {
    let (v, env) = face_and_sound(input, name);
    let frames = v["frames"].as_array().expect("frames");
    let num = |f: &serde_json::Value, k: &str| f[k].as_f64().expect(k);
    let times: Vec<f64> = frames.iter().map(|f| num(f, "t_ms")).collect();
    let gap: Vec<f64> = frames.iter().map(|f| num(f, "lip_gap_mm")).collect();
    let jaw: Vec<f64> = frames
        .iter()
        .map(|f| f["controls"]["jaw_open"].as_f64().expect("jaw_open"))
        .collect();
    let skin = best_lag(&env, &on_grid(&times, &gap, env.len()));
    let control = best_lag(&env, &on_grid(&times, &jaw, env.len()));
    (skin, control)
}

/// Measures each case and fails with every case that is off.
fn check(cases: &[(&str, Vec<&str>)]) {
    let mut failures = Vec::new();
    for (name, input) in cases {
        let (skin, control) = measure(input, name);
        eprintln!(
            "{name}: lip gap lag {:+.0} ms, r {:.2} (the jaw_open control: {:+.0} ms, r {:.2})",
            skin.lag_ms, skin.r, control.lag_ms, control.r
        );
        if skin.lag_ms.abs() > 20.0 || skin.r < 0.3 {
            failures.push(format!(
                "{name}: the lip gap is {:+.0} ms off the sound (r {:.2})",
                skin.lag_ms, skin.r
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_simulated_lips_meet_the_sound_within_20_ms() {
    check(&[
        ("neutral", vec![TEXT]),
        ("joy", vec![TEXT, "--emotion", "joy"]),
        ("sadness", vec![TEXT, "--emotion", "sadness"]),
    ]);
}

/// At an x-fast rate the lag is in the window (+20 ms), but the lip gap correlates with the
/// sound less than the goal's 0.3 (r 0.26; 0.27 with one lead per channel and the lips held
/// together only from 2 mm apart, 0.20 before the closures' holds let the jaw open at its own
/// speed): the lips, which must close at every bilabial, open their middle only a little for
/// the short vowels between them (the mouth's open area, in the pixels, does reach the goal:
/// `tests/lipsync_pixels.rs`). Lip sync does not reach the goal there yet.
#[test]
#[ignore = "not reached yet: at x-fast speech the lip gap correlates with the sound at r 0.26"]
fn at_a_fast_rate_too() {
    let fast = format!("<speak><prosody rate=\"x-fast\">{TEXT}</prosody></speak>");
    check(&[("fast", vec![fast.as_str(), "--input", "ssml"])]);
}
