//! Lip sync as the viewer sees it, end to end on pixels: `talking-head record` renders a short
//! clip offscreen at a small size (numbered PNG frames and the WAV the video would carry);
//! the mouth's place in the frame comes from the head's landmarks projected by the camera;
//! every frame's open-mouth pixels there (the dark inside and the teeth), cross-correlated
//! with the sound's RMS envelope (20 ms windows, 5 ms hops), line up within ±20 ms with a
//! correlation of at least 0.3: neutral, in joy, in sadness and at an x-fast rate. The same
//! holds for recorded voices that are not ours, aligned with their transcript
//! (`record --audio`): one at about our rate (clean, and in white noise 20 dB under it) and two
//! faster ones.
//! Needs the Festvox voice `kal` (`scripts/deps.sh`); runs on the software renderer.

mod common;

use common::av_sync::{pixel_track, MouthRegion, PixelTrack};
use common::noise::{add_noise, speech_of, NoiseKind};
use std::path::PathBuf;
use std::process::Command;
use talking_head::face::HeadModel;
use talking_head::render::CameraPreset;

/// Small frames keep the software renderer quick; the mouth is still some 30 pixels wide.
const WIDTH: u32 = 192;
const HEIGHT: u32 = 144;
const FPS: u32 = 25;

/// Two sentences full of bilabials and open vowels.
const TEXT: &str = "Papa bought a map of the moon, and mama made more jam. \
    My mom and dad walked down to the park by the pond.";

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("th-lipsync-pixels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn record(name: &str, input: &[&str], region: &MouthRegion) -> PixelTrack {
    let out = temp(name);
    let size = format!("{WIDTH}x{HEIGHT}");
    let fps = FPS.to_string();
    let mut args = vec![
        "record",
        "--quiet",
        "--size",
        &size,
        "--fps",
        &fps,
        "--out",
        out.to_str().expect("path"),
    ];
    args.extend_from_slice(input);
    let o = Command::new(env!("CARGO_BIN_EXE_talking-head"))
        .args(&args)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "record: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let track = pixel_track(&out, f64::from(FPS), region);
    let _ = std::fs::remove_dir_all(&out);
    track
}

/// The mouth's region in the frame, checked to be the mouth's.
fn mouth_region() -> MouthRegion {
    let head = HeadModel::builtin().expect("head");
    let region = MouthRegion::of_head(&head, CameraPreset::Front, WIDTH, HEIGHT);
    // The region is the mouth's: in the lower middle of the frame, a small part of it.
    assert!(
        region.x0 > WIDTH / 4 && region.x1 < WIDTH * 3 / 4 && region.y0 > HEIGHT / 2,
        "{region:?}"
    );
    assert!(region.area() < WIDTH * HEIGHT / 12, "{region:?}");
    eprintln!("the mouth's region in a {WIDTH}x{HEIGHT} frame: {region:?}");
    region
}

/// Records and measures each case and fails with every case that is off.
fn check(cases: &[(&str, Vec<&str>)]) {
    let region = mouth_region();
    let mut failures = Vec::new();
    for (name, input) in cases {
        let track = record(name, input, &region);
        // The mouth is shut before speech and opens wide while speaking.
        let rest = track.open[0];
        let widest = track.open.iter().cloned().fold(0.0, f64::max);
        assert!(
            widest > rest + 20.0,
            "{name}: the mouth never opens in the pixels ({rest} → {widest} of {} pixels)",
            region.area()
        );
        let sync = track.sync();
        eprintln!(
            "{name}: {} frames, open-mouth pixels {rest}..{widest}; lag {:+.0} ms, r {:.2}",
            track.open.len(),
            sync.lag_ms,
            sync.r
        );
        if sync.lag_ms.abs() > 20.0 || sync.r < 0.3 {
            failures.push(format!(
                "{name}: the mouth in the pixels is {:+.0} ms off the sound (r {:.2})",
                sync.lag_ms, sync.r
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_mouth_in_the_pixels_meets_the_sound_within_20_ms() {
    check(&[
        ("neutral", vec![TEXT]),
        ("joy", vec![TEXT, "--emotion", "joy"]),
        ("sadness", vec![TEXT, "--emotion", "sadness"]),
    ]);
}

/// A recording of the two sentences, `tests/data/align/VOICE-lipsync.flac` (made by
/// `tools/make_align_clips.py --test-clips`).
fn clip(voice: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/align")
        .join(format!("{voice}-lipsync.flac"));
    path.to_str().expect("path").to_owned()
}

/// A voice that is not ours, recorded (`record --audio`): the face is lip-synced from the
/// recording and its transcript, the recording is the video's sound, and the same measure
/// holds. Festival's ked diphone voice, a man speaking at about our voice's rate.
#[test]
fn a_recorded_voice_that_is_not_ours_too() {
    let ked = clip("ked");
    check(&[("ked", vec![TEXT, "--audio", ked.as_str()])]);
}

/// A faster foreign voice: espeak-ng (22 % faster than ked). Its short vowels between
/// bilabials ("mama made more", "My mom") open the mouth because a closure's hold lets the jaw
/// go as fast as it may move after the bilabial (`opening_per_s` in `assets/visemes.toml`);
/// with a fixed 70 ms fade they stayed nearly shut and the correlation was just under 0.3.
#[test]
fn a_faster_recorded_voice_too() {
    let espeak = clip("espeak");
    check(&[("espeak-ng", vec![TEXT, "--audio", espeak.as_str()])]);
}

/// The ked recording as a laptop's microphone would give it: white noise 20 dB under the
/// speech (by mean power over the reference's phones), written as a WAV and recorded with.
/// The video's sound is that noisy recording, and the mouth still meets it.
#[test]
fn a_recorded_voice_in_noise_too() {
    let flac = clip("ked");
    let mut pcm = talking_head::audio::decode::read_audio(std::path::Path::new(&flac))
        .expect("decode")
        .mono();
    let json = std::fs::read_to_string(std::path::Path::new(&flac).with_extension("json"))
        .expect("reference");
    let reference: serde_json::Value = serde_json::from_str(&json).expect("reference JSON");
    let phones: Vec<(String, f64, f64)> =
        serde_json::from_value(reference["phones"].clone()).expect("phones");
    let speech = speech_of(&phones, pcm.sample_rate);
    add_noise(&mut pcm.samples, &speech, NoiseKind::White, 20.0, 5);
    let wav = temp("ked-in-noise.wav");
    talking_head::audio::wav::write_wav(&wav, &pcm, None).expect("write");
    check(&[(
        "ked in noise",
        vec![TEXT, "--audio", wav.to_str().expect("path")],
    )]);
}

/// Festival's HTS slt (a woman, 15 % faster than ked). The mouth in the pixels led her by
/// 25 ms (r 0.34, on a broad peak) while the skin's lips met 30 ms before the sound stopped at
/// her bilabials: the open area the pixels count closed with the jaw and the pursing lips before
/// the lips' middle met. With each channel's rise and fall leads (`assets/visemes.toml`) and
/// lips that hold together from 3 mm apart (`assets/head/physics.toml` [mouth]) the lead is
/// 15 ms (r 0.32).
#[test]
fn slt_too() {
    let slt = clip("slt");
    check(&[("slt", vec![TEXT, "--audio", slt.as_str()])]);
}

/// At an x-fast rate too (with the fixed 70 ms fade of the closures' holds the mouth led the
/// sound by 25 ms there, r 0.39: the short vowels opened late and little).
#[test]
fn at_a_fast_rate_too() {
    let fast = format!("<speak><prosody rate=\"x-fast\">{TEXT}</prosody></speak>");
    check(&[("fast", vec![fast.as_str(), "--input", "ssml"])]);
}
