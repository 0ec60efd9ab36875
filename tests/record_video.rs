//! `talking-head record`, run as a user runs it: frame counts that match the audio, frames
//! that move with speech and hold still in a pause, identical output for identical input,
//! breathing that follows activation, and clear errors that leave no half-written file.

mod common;

use common::cli::{stderr, talking_head_with, temp};
use std::path::{Path, PathBuf};
use std::process::Command;
use talking_head::audio::wav::read_wav;
use talking_head::controls::Control;
use talking_head::emotion::EmotionModel;
use talking_head::record::pipeline::{Plan, RecordSettings};
use talking_head::record::script::Script;

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).expect("write");
}

fn frames_in(folder: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(folder)
        .expect("folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    v.sort();
    v
}

fn record(args: &[&str]) -> std::process::Output {
    let mut all = vec!["record", "--quiet", "--size", "160x120"];
    all.extend_from_slice(args);
    talking_head_with(&all, &[], None)
}

#[test]
fn two_seconds_at_25_fps_is_50_frames_and_as_much_audio() {
    // 0.3 s lead-in + 1.1 s pause + 0.6 s tail = 2 s.
    let script = temp("two.toml");
    write(&script, "[[part]]\npause_ms = 1100\n");
    let out_dir = temp("two");
    let out = record(&[
        "--script",
        script.to_str().expect("path"),
        "--fps",
        "25",
        "--out",
        out_dir.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let frames = frames_in(&out_dir);
    assert!((49..=51).contains(&frames.len()), "{} frames", frames.len());
    let audio = read_wav(&out_dir.join("audio.wav")).expect("wav");
    let audio_s = audio.samples.len() as f64 / f64::from(audio.sample_rate);
    assert!((audio_s - 2.0).abs() < 0.04, "audio {audio_s} s");
    assert!(
        (frames.len() as f64 / 25.0 - audio_s).abs() <= 1.0 / 25.0 + 1e-9,
        "video and audio lengths agree within one frame"
    );
    let img = image::open(&frames[0]).expect("png").to_rgba8();
    assert_eq!(img.dimensions(), (160, 120));
}

#[test]
fn an_mp4_has_the_frames_and_the_sound() {
    if Command::new("ffprobe").arg("-version").output().is_err() {
        eprintln!("ffprobe is not installed: skipping the MP4 read-back");
        return;
    }
    let video = temp("hello.mp4");
    let out = record(&[
        "Hello.",
        "--fps",
        "25",
        "--out",
        video.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let probe = |entry: &str, stream: &str| -> String {
        let o = Command::new("ffprobe")
            .args(["-v", "error", "-select_streams", stream, "-count_frames"])
            .args(["-show_entries", entry, "-of", "default=nw=1:nk=1"])
            .arg(&video)
            .output()
            .expect("ffprobe");
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    let frames: f64 = probe("stream=nb_read_frames", "v:0")
        .parse()
        .expect("frames");
    let audio_s: f64 = probe("stream=duration", "a:0").parse().expect("duration");
    assert!(frames > 10.0);
    assert!(
        (frames / 25.0 - audio_s).abs() <= 1.5 / 25.0,
        "{frames} frames vs {audio_s} s of audio"
    );
}

fn mean_abs_diff(a: &image::RgbaImage, b: &image::RgbaImage, region: (f32, f32, f32, f32)) -> f64 {
    let (w, h) = a.dimensions();
    let (x0, x1) = ((region.0 * w as f32) as u32, (region.1 * w as f32) as u32);
    let (y0, y1) = ((region.2 * h as f32) as u32, (region.3 * h as f32) as u32);
    let mut sum = 0.0;
    let mut n = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
            for c in 0..3 {
                sum += (f64::from(p[c]) - f64::from(q[c])).abs();
                n += 1.0;
            }
        }
    }
    sum / n
}

#[test]
fn frames_move_while_speaking_hold_still_in_a_pause_and_repeat_exactly() {
    let script = temp("speak.toml");
    write(
        &script,
        "[[part]]\ntext = \"Papa bought a map.\"\npause_ms = 2500\n",
    );
    let mut runs = Vec::new();
    for name in ["speak-a", "speak-b"] {
        let dir = temp(name);
        let out = record(&[
            "--script",
            script.to_str().expect("path"),
            "--fps",
            "20",
            "--out",
            dir.to_str().expect("path"),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        runs.push(frames_in(&dir));
    }
    // Byte-identical frames for the same input.
    assert_eq!(runs[0].len(), runs[1].len());
    for (a, b) in runs[0].iter().zip(&runs[1]) {
        assert_eq!(
            std::fs::read(a).expect("png"),
            std::fs::read(b).expect("png"),
            "{} differs between runs",
            a.display()
        );
    }
    let frames: Vec<image::RgbaImage> = runs[0]
        .iter()
        .map(|p| image::open(p).expect("png").to_rgba8())
        .collect();
    // The mouth region: lower middle of the front view.
    let mouth = (0.38, 0.62, 0.55, 0.85);
    let motion = |i: usize| mean_abs_diff(&frames[i], &frames[i + 1], mouth);
    // Speech runs from 0.3 s to about 1.4 s; the pause's last second is 2.6-3.6 s (20 fps).
    let speaking = (8..24).map(motion).fold(0.0, f64::max);
    let n = frames.len();
    let still = (n - 22..n - 14).map(motion).fold(0.0, f64::max);
    assert!(speaking > 1.0, "the mouth moves while speaking: {speaking}");
    assert!(
        still < speaking / 5.0,
        "the mouth holds still in the pause: {still} vs {speaking}"
    );
}

#[test]
fn breathing_rate_rises_with_activation() {
    let model = EmotionModel::builtin().expect("emotions");
    let settings = RecordSettings {
        voice: Some("formant".into()),
        ..RecordSettings::default()
    };
    let rate = |emotion: &str| {
        let script = Script::parse(
            &format!("emotion = \"{emotion}\"\n[[part]]\npause_ms = 30000\n"),
            "breath.toml",
        )
        .expect("script");
        let plan = Plan::new(&script, &settings, &model).expect("plan");
        // Count rising crossings of the head pitch's mean over 30 s.
        let pitch: Vec<f32> = (0..1200)
            .map(|k| {
                plan.sim_controls_at(f64::from(k) * 25.0, settings.settle_s)
                    .get(Control::HeadPitch)
            })
            .collect();
        let mean = pitch.iter().sum::<f32>() / pitch.len() as f32;
        let crossings = pitch
            .windows(2)
            .filter(|w| w[0] < mean && w[1] >= mean)
            .count();
        crossings as f64 * 2.0 // per minute
    };
    let calm = rate("relaxed");
    let excited = rate("a=90,e=40");
    assert!((6.0..=16.0).contains(&calm), "calm {calm} per minute");
    assert!(excited > calm * 1.4, "excited {excited} vs calm {calm}");
}

#[test]
fn bad_outputs_are_clear_errors_and_leave_no_file() {
    // A folder that does not exist.
    let out = record(&["Hi.", "--out", "/no/such/folder/x.mp4"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("does not exist"), "{}", stderr(&out));
    // A folder that cannot be written.
    let out = record(&["Hi.", "--out", "/proc/x.wav"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("cannot"), "{}", stderr(&out));
    assert!(!Path::new("/proc/x.wav").exists());
    // Unknown extension, bad size, bad colour.
    for (args, want) in [
        (vec!["Hi.", "--out", "x.avi"], ".avi"),
        (vec!["Hi.", "--out", "x.mp4", "--size", "161x120"], "even"),
        (
            vec!["Hi.", "--out", "x.mp4", "--background", "mauve"],
            "#rrggbb",
        ),
        (vec!["Hi.", "--out", "x.mp4", "--camera", "top"], "front"),
        (vec!["Hi.", "--out", "x.mp4", "--emotion", "hapy"], "happy"),
    ] {
        let mut all = vec!["record", "--quiet"];
        all.extend_from_slice(&args);
        let o = talking_head_with(&all, &[], None);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert_eq!(
            stderr(&o).trim().lines().count(),
            1,
            "one line: {}",
            stderr(&o)
        );
    }
    // ffmpeg missing.
    let video = temp("missing.mp4");
    let o = talking_head_with(
        &[
            "record",
            "Hi.",
            "--quiet",
            "--out",
            video.to_str().expect("path"),
        ],
        &[("TALKING_HEAD_FFMPEG", "/no/such/ffmpeg")],
        None,
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("apt-get install ffmpeg"),
        "{}",
        stderr(&o)
    );
    assert!(!video.exists());
    // ffmpeg that fails while encoding: an error, and neither the video nor a partial file.
    let fake = temp("fake-ffmpeg.sh");
    write(
        &fake,
        "#!/bin/sh\nif [ \"$1\" = \"-version\" ]; then exit 0; fi\necho 'disk full' >&2\nexit 1\n",
    );
    Command::new("chmod")
        .args(["+x", fake.to_str().expect("path")])
        .status()
        .expect("chmod");
    let video = temp("broken.mp4");
    let o = talking_head_with(
        &[
            "record",
            "Hi.",
            "--quiet",
            "--size",
            "160x120",
            "--out",
            video.to_str().expect("path"),
        ],
        &[("TALKING_HEAD_FFMPEG", fake.to_str().expect("path"))],
        None,
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("disk full"), "{}", stderr(&o));
    assert!(!video.exists());
    let leftovers: Vec<_> = std::fs::read_dir(video.parent().expect("dir"))
        .expect("dir")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn ctrl_c_stops_a_recording_and_leaves_nothing_behind() {
    let dir = temp("interrupted");
    std::fs::create_dir_all(&dir).expect("dir");
    let out = dir.join("frames");
    let mut child = Command::new(env!("CARGO_BIN_EXE_talking-head"))
        .args([
            "record",
            "--quiet",
            "--size",
            "160x120",
            "--fps",
            "10",
            "--out",
            out.to_str().expect("path"),
            "This is a long sentence that keeps the renderer busy for a good many frames, \
             so that there is time to interrupt it in the middle of its work.",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    // Wait until frames are being written into the hidden partial folder.
    let started = std::time::Instant::now();
    let writing = loop {
        let partial_frames = std::fs::read_dir(&dir)
            .expect("dir")
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().contains("partial"))
            .any(|e| e.path().is_dir() && !frames_in(&e.path()).is_empty());
        if partial_frames {
            break true;
        }
        if child.try_wait().expect("child").is_some()
            || started.elapsed() > std::time::Duration::from_secs(120)
        {
            break false;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(writing, "the recording never started writing frames");
    let pid = child.id().to_string();
    Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .expect("kill");
    let o = child.wait_with_output().expect("the recording ends");
    assert!(!o.status.success(), "an interrupted recording is a failure");
    assert!(stderr(&o).contains("cancelled"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn a_simulation_step_the_animation_is_not_made_for_is_refused_and_leaves_no_file() {
    use std::sync::Arc;
    use talking_head::face::sim::params::Physics;
    use talking_head::face::{HeadModel, Simulator};
    use talking_head::record::encode::Sink;
    use talking_head::record::pipeline::{render_plan, FrameRenderer};
    use talking_head::record::progress::Progress;
    use talking_head::record::RecordError;

    let model = EmotionModel::builtin().expect("emotions");
    let settings = RecordSettings {
        width: 160,
        height: 120,
        voice: Some("formant".into()),
        ..RecordSettings::default()
    };
    let script = Script::parse("[[part]]\npause_ms = 200\n", "short.toml").expect("script");
    let plan = Plan::new(&script, &settings, &model).expect("plan");
    let head = Arc::new(HeadModel::builtin().expect("head"));
    // `[solver] step_ms` edited from 25 to 20 in the physics.
    let mut physics = Physics::builtin().expect("physics");
    physics.solver.step_ms = 20.0;
    let mut sim = Simulator::with_physics(head.clone(), physics).expect("simulator");
    let out = temp("twenty-ms");
    let sink = Sink::open(&out, 160, 120, settings.fps, &plan.audio).expect("sink");
    let mut frames = FrameRenderer::new(head, &settings).expect("renderer");
    let mut progress = Progress::new(plan.frame_count(settings.fps), true);
    let err = render_plan(
        &plan,
        &settings,
        &mut sim,
        &mut frames,
        sink,
        &mut progress,
        &|| false,
    )
    .expect_err("a 20 ms simulation cannot drive the 25 ms animation");
    assert!(
        matches!(err, RecordError::StepMismatch { simulation_ms, animation_ms }
            if (simulation_ms - 20.0).abs() < 1e-6 && animation_ms == 25.0),
        "{err}"
    );
    assert!(err.to_string().contains("step_ms"), "{err}");
    assert!(!out.exists(), "no output is left behind");
}
