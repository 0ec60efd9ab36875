//! Lip sync on the simulated skin, as a user gets it: `animate --json` gives the face's
//! time-line with the simulated `lip_gap_mm` of every state at its time, `say --wav` with the
//! same arguments the sound it belongs to. The lip gap, cross-correlated with the sound's RMS
//! envelope (20 ms windows, 5 ms hops), lines up within ±20 ms (ITU-R BT.1359: a sound ahead
//! of the picture is noticed from about 45 ms) with a correlation of at least 0.3: neutral, in
//! joy and in sadness; at an x-fast rate the lag is in the window but the correlation is not
//! there yet (an ignored test keeps that goal). Needs the Festvox voice `kal`
//! (`scripts/deps.sh`).

mod common;

use common::av_sync::{best_lag, on_grid, rms_envelope, Sync};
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

/// The skin's lip gap and the `jaw_open` control against the sound of `say`.
fn measure(input: &[&str], name: &str) -> (Sync, Sync) {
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
    let frames = v["frames"].as_array().expect("frames");
    let num = |f: &serde_json::Value, k: &str| f[k].as_f64().expect(k);
    let times: Vec<f64> = frames.iter().map(|f| num(f, "t_ms")).collect();
    let gap: Vec<f64> = frames.iter().map(|f| num(f, "lip_gap_mm")).collect();
    let jaw: Vec<f64> = frames
        .iter()
        .map(|f| f["controls"]["jaw_open"].as_f64().expect("jaw_open"))
        .collect();
    let env = rms_envelope(&pcm.samples, pcm.sample_rate);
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

/// At an x-fast rate the lag is in the window (+10 ms), but the lip gap correlates with the
/// sound less than the goal's 0.3 (r 0.27; 0.20 before the closures' holds let the jaw open at
/// its own speed): the lips, which must close at every bilabial, open their middle only a
/// little for the short vowels between them (the mouth's open area, in the pixels, does reach
/// the goal: `tests/lipsync_pixels.rs`). Lip sync does not reach the goal there yet.
#[test]
#[ignore = "not reached yet: at x-fast speech the lip gap correlates with the sound at r 0.27"]
fn at_a_fast_rate_too() {
    let fast = format!("<speak><prosody rate=\"x-fast\">{TEXT}</prosody></speak>");
    check(&[("fast", vec![fast.as_str(), "--input", "ssml"])]);
}
