//! The window's frames, counted: the whole window drawn headless (egui, the face through its
//! paint callback, on whatever adapter wgpu finds: Mesa's lavapipe on CI) with the simulation
//! thread on a mock clock, and frames run the way eframe runs them: when the delay the last
//! frame asked for has passed, or at once on input.

use std::sync::Arc;
use std::time::Duration;
use talking_head::app::headless::HeadlessWindow;
use talking_head::app::sim_thread::{Clock, MockClock, SimCommand};
use talking_head::app::speech::silent_audio;
use talking_head::app::window::LoadedHead;
use talking_head::app::{face_stepper, App, Settings};
use talking_head::emotion::EmotionModel;
use talking_head::render::{Gpu, GpuOptions, Look, QualityChoice};

const TICK: Duration = Duration::from_millis(1);

struct Run {
    /// Frames run, faces drawn anew, simulation steps published.
    frames: u64,
    faces: u64,
    steps: u64,
}

/// Moves the mock clock 1 ms at a time for `ms`, letting the simulation thread step on time,
/// and runs a frame whenever the window asked for one by then (or when `input` gives an event
/// for that millisecond).
fn run(
    w: &mut HeadlessWindow,
    clock: &MockClock,
    ms: u64,
    input: &mut dyn FnMut(u64, &mut HeadlessWindow) -> bool,
) -> Run {
    let before = w.app.frame_counts();
    let steps_before = w.app.sim().expect("sim").steps();
    let mut next = w.repaint_after().map(|d| clock.now() + d);
    for t in 0..ms {
        clock.advance(TICK);
        let dt = Duration::from_millis(25);
        let due = (clock.now().as_nanos() / dt.as_nanos()) as u64;
        assert!(
            w.app
                .sim()
                .expect("sim")
                .wait_for_step(due, Duration::from_secs(20)),
            "the simulation thread did not reach step {due}"
        );
        let woken = input(t, w);
        if woken || next.is_some_and(|n| clock.now() >= n) {
            w.frame().expect("frame");
            next = w.repaint_after().map(|d| clock.now() + d);
        }
    }
    let after = w.app.frame_counts();
    Run {
        frames: after.frames - before.frames,
        faces: after.faces - before.faces,
        steps: w.app.sim().expect("sim").steps() - steps_before,
    }
}

#[test]
fn the_window_draws_no_more_often_than_the_simulation_publishes() {
    let gpu = Gpu::new(&GpuOptions::from_env()).unwrap_or_else(|e| {
        panic!("this test needs a graphics adapter (a software one will do): {e}")
    });
    let clock = Arc::new(MockClock::new());
    let look = Look::builtin().expect("look");
    let model = EmotionModel::builtin().expect("emotions");
    let joy = model.lexicon.lookup("joy").expect("joy").point;
    let mut app = App::new(
        model,
        Settings::builtin().expect("settings"),
        clock.clone(),
        Box::new(face_stepper),
    );
    app.set_audio_opener(silent_audio());
    app.set_quality(QualityChoice::Tier("fast".into()))
        .expect("fast");
    let head = LoadedHead::builtin(&look).expect("head");
    let mut w = HeadlessWindow::new(app, head, look, gpu, [960, 600]).expect("window");
    w.app.start_at(joy);
    let mut no_input = |_: u64, _: &mut HeadlessWindow| false;
    // egui lays the window out over its first frames.
    let _start = run(&mut w, &clock, 200, &mut no_input);

    // Moving (the face settles into joy and breathes): the window draws when a new state is
    // due, so it draws as often as states arrive, and never more often.
    let moving = run(&mut w, &clock, 1000, &mut no_input);
    eprintln!(
        "moving: {} frames, {} faces, {} steps in 1 s",
        moving.frames, moving.faces, moving.steps
    );
    assert!(
        moving.frames <= moving.steps + 1,
        "{} frames for {} simulation steps",
        moving.frames,
        moving.steps
    );
    assert!(moving.faces <= moving.frames);
    assert!(
        moving.frames * 10 >= moving.steps * 9,
        "the window fell behind the simulation: {} frames for {} steps",
        moving.frames,
        moving.steps
    );

    // Still: no breathing, the face settles; then the window does not draw at all.
    w.app.sim().expect("sim").send(SimCommand::Breathing(None));
    w.app.start_at(talking_head::emotion::EmotionPoint::NEUTRAL);
    let _settling = run(&mut w, &clock, 8000, &mut no_input);
    let still = run(&mut w, &clock, 1000, &mut no_input);
    eprintln!("still: {} frames in 1 s", still.frames);
    assert_eq!(still.frames, 0, "the window drew while nothing moved");

    // The pointer moves over the expert panel's sliders: egui draws the window for it, but
    // the face, which has not moved, is not drawn again.
    let expert = 960.0 - w.app.settings().window.expert_panel_width;
    let mut hover = |t: u64, w: &mut HeadlessWindow| {
        if t % 40 == 0 {
            w.move_pointer(egui::pos2(expert + 40.0 + t as f32 / 10.0, 300.0));
            true
        } else {
            false
        }
    };
    let panels = run(&mut w, &clock, 1000, &mut hover);
    eprintln!(
        "pointer over the panels: {} frames, {} faces",
        panels.frames, panels.faces
    );
    assert!(panels.frames >= 25, "{} frames", panels.frames);
    assert_eq!(panels.faces, 0, "the face was drawn again for the panels");
}
