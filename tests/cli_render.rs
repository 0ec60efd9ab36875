//! `talking-head render`, run as a user runs it: it writes a PNG of the asked size, and bad
//! input or a machine without a graphics adapter gives one clear line, never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

fn talking_head(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_talking-head"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn temp_png(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("talking-head-cli-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir.join(name)
}

#[test]
fn render_writes_a_png_of_the_asked_size() {
    let png = temp_png("face.png");
    let path = png.to_str().expect("utf-8 path");
    let args = [
        "render",
        "--png",
        path,
        "--size",
        "96x64",
        "--camera",
        "three-quarter",
        "--yaw-deg",
        "-10",
    ];
    let out = talking_head(&args, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let img = image::open(&png).expect("a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (96, 64));
    // Not a blank picture: the face in the middle is redder than the grey backdrop, and the
    // picture is opaque.
    let red = |x0: u32, y0: u32| {
        let mut sum = 0i64;
        for y in y0..y0 + 8 {
            for x in x0..x0 + 8 {
                let p = img.get_pixel(x, y).0;
                sum += p[0] as i64 - p[2] as i64;
            }
        }
        sum / 64
    };
    assert!(
        red(44, 36) > red(0, 0) + 30,
        "centre {} corner {}",
        red(44, 36),
        red(0, 0)
    );
    assert!(img.pixels().all(|p| p.0[3] == 255), "transparent pixels");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("wrote") && stdout.contains("96x64"),
        "{stdout}"
    );
}

#[test]
fn an_emotion_renders_its_settled_expression() {
    // `--emotion` simulates the face to rest under the expression: joy's mouth corners are
    // somewhere else than the neutral face's, so the two pictures differ around the mouth.
    let render = |emotion: &str| {
        let png = temp_png(&format!("{emotion}.png"));
        let path = png.to_str().expect("utf-8 path");
        let out = talking_head(
            &[
                "render",
                "--png",
                path,
                "--size",
                "128x128",
                "--emotion",
                emotion,
            ],
            &[],
        );
        assert!(out.status.success(), "{emotion}: {}", stderr(&out));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains(emotion) && stdout.contains("2.5 s simulated"),
            "{stdout}"
        );
        image::open(&png).expect("a PNG").to_rgba8()
    };
    let (neutral, joy) = (render("neutral"), render("joy"));
    // Mean difference over a box of the 128×128 front view: the mouth and the forehead.
    let diff = |(x0, x1): (u32, u32), (y0, y1): (u32, u32)| {
        let mut sum = 0i64;
        let mut n = 0i64;
        for y in y0..y1 {
            for x in x0..x1 {
                let (a, b) = (neutral.get_pixel(x, y).0, joy.get_pixel(x, y).0);
                sum += (0..3)
                    .map(|c| (a[c] as i64 - b[c] as i64).abs())
                    .sum::<i64>();
                n += 3;
            }
        }
        sum as f64 / n as f64
    };
    let (mouth, forehead) = (diff((44, 84), (98, 122)), diff((44, 84), (26, 42)));
    assert!(
        mouth > 2.0 && mouth > 5.0 * forehead,
        "mouth {mouth:.2}, forehead {forehead:.2}"
    );
}

#[test]
fn bad_arguments_are_explained_before_any_rendering() {
    let png = temp_png("never.png");
    let path = png.to_str().expect("utf-8 path");
    for (args, want) in [
        (vec!["--size", "512"], "WIDTHxHEIGHT"),
        (vec!["--size", "4x4"], "out of range"),
        (vec!["--camera", "side"], "three-quarter"),
        (vec!["--view", "xray"], "wireframe"),
        (vec!["--emotion", "jyo"], "unknown emotion word"),
        (
            vec!["--look", "/nonexistent/look.toml"],
            "the look file: cannot read the file /nonexistent/look.toml",
        ),
        (
            vec!["--quality", "ultra"],
            "not one of auto, high, balanced, fast",
        ),
    ] {
        let mut all = vec!["render", "--png", path];
        all.extend(args.iter().copied());
        let out = talking_head(&all, &[]);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err}"
        );
    }
    assert!(!png.exists());
}

#[test]
fn no_graphics_adapter_is_one_clear_line() {
    let png = temp_png("no-gpu.png");
    let path = png.to_str().expect("utf-8 path");
    // Metal does not exist on this platform: wgpu finds no adapter at all.
    let out = talking_head(&["render", "--png", path], &[("WGPU_BACKEND", "metal")]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert!(err.contains("no graphics adapter"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// Mean redness (red minus the mean of green and blue) over the two cheek boxes of a front
/// view.
fn cheek_redness(path: &std::path::Path) -> f64 {
    let img = image::open(path).expect("png").to_rgb8();
    let (w, h) = img.dimensions();
    let mut sum = 0.0;
    let mut n = 0.0;
    for (x0, x1) in [(0.33, 0.43), (0.58, 0.68)] {
        for y in (0.55 * h as f64) as u32..(0.66 * h as f64) as u32 {
            for x in (x0 * w as f64) as u32..(x1 * w as f64) as u32 {
                let p = img.get_pixel(x, y);
                sum += f64::from(p[0]) - (f64::from(p[1]) + f64::from(p[2])) / 2.0;
                n += 1.0;
            }
        }
    }
    sum / n
}

#[test]
fn shame_blushes_the_cheeks() {
    let mut redness = Vec::new();
    for emotion in ["neutral", "ashamed"] {
        let png = temp_png(&format!("blush-{emotion}.png"));
        let out = talking_head(
            &[
                "render",
                "--png",
                png.to_str().expect("utf-8 path"),
                "--size",
                "256x256",
                "--emotion",
                emotion,
            ],
            &[],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        redness.push(cheek_redness(&png));
    }
    assert!(
        redness[1] > redness[0] + 10.0,
        "the cheeks of a shame render are redder than neutral's: {redness:?}"
    );
}
