//! The whole app window under a virtual X display (Xvfb), 1280×720, with the face showing joy:
//! the program takes a screenshot of its own window, which is compared with a stored image.
//!
//! Needs `xvfb-run` (Debian `xvfb xauth`; `scripts/deps.sh test` installs them). Regenerate the
//! stored image after a deliberate change of the window with
//! `TALKING_HEAD_BLESS=1 cargo test --release --test app_screenshot`.
#![cfg(feature = "app")]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use talking_head::render::image_difference;

/// A channel differing by more than this counts a pixel as different.
const PIXEL_THRESHOLD: u8 = 24;
/// Most mean absolute difference per channel allowed.
const MEAN_ABS: f64 = 2.0;
/// Most share of pixels allowed to differ.
const DIFFERING: f64 = 0.02;
/// The program must have written its screenshot within this.
const TIMEOUT: Duration = Duration::from_secs(300);

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/app_window_joy_1280x720.png")
}

fn xvfb_run() -> PathBuf {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join("xvfb-run"))
            .find(|p| p.is_file())
    });
    found.unwrap_or_else(|| {
        panic!(
            "xvfb-run is not installed: the window test needs a virtual display \
             (Debian: apt-get install xvfb xauth, or scripts/deps.sh test)"
        )
    })
}

#[test]
fn the_whole_window_matches_its_stored_image() {
    let dir = std::env::temp_dir().join(format!("talking-head-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let runtime = dir.join("runtime");
    std::fs::create_dir_all(&runtime).expect("runtime folder");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700))
            .expect("runtime folder mode");
    }
    let shot = dir.join("window.png");
    let _ = std::fs::remove_file(&shot);
    let mut child = Command::new(xvfb_run())
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_talking-head"))
        .args([
            "app",
            "--size",
            "1280x720",
            "--emotion",
            "joy",
            "--screenshot",
        ])
        .arg(&shot)
        .env("XDG_RUNTIME_DIR", &runtime)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start xvfb-run");
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            panic!("the app did not write its screenshot within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let out = child.wait_with_output().expect("output");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(status.success(), "the app failed: {stderr}");
    let image = image::open(&shot)
        .unwrap_or_else(|e| panic!("no screenshot {} ({e}); stderr: {stderr}", shot.display()))
        .to_rgba8();
    assert_eq!(image.dimensions(), (1280, 720), "the whole window");

    let path = golden();
    if std::env::var_os("TALKING_HEAD_BLESS").is_some() {
        image.save(&path).expect("write the stored image");
        return;
    }
    let stored = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "no stored image {} ({e}); create it with TALKING_HEAD_BLESS=1 cargo test --release --test app_screenshot",
                path.display()
            )
        })
        .to_rgba8();
    let d = image_difference(&image, &stored, PIXEL_THRESHOLD).expect("same size");
    if d.mean_abs > MEAN_ABS || d.differing_fraction > DIFFERING {
        let keep = dir.join("window-differs.png");
        let _ = image.save(&keep);
        panic!(
            "the window differs from {}: mean {:.2} (limit {MEAN_ABS}), {:.2}% of pixels (limit {:.2}%); this one is in {}",
            path.display(),
            d.mean_abs,
            100.0 * d.differing_fraction,
            100.0 * DIFFERING,
            keep.display()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
