//! The whole app window driven through egui_kittest (no GPU: the face area says so), with the
//! simulation thread on a mock clock: what the user does in the panels reaches the face.

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use std::sync::{Arc, OnceLock};
use std::time::Duration;
use talking_head::app::record::RecordStatus;
use talking_head::app::sim_thread::{Clock, MockClock, Published};
use talking_head::app::speech::{silent_audio, SpeechStatus};
use talking_head::app::{face_stepper, App, Settings};
use talking_head::controls::Control;
use talking_head::emotion::{BlendRule, EmotionModel};
use talking_head::face::HeadModel;
use talking_head::ui::{point_to_screen, slider_label, DebugView, DISC_LABEL};

const DT: Duration = Duration::from_millis(25);

fn head() -> Arc<HeadModel> {
    static HEAD: OnceLock<Arc<HeadModel>> = OnceLock::new();
    Arc::clone(HEAD.get_or_init(|| Arc::new(HeadModel::builtin().expect("built-in head"))))
}

fn app(clock: Arc<MockClock>) -> App {
    let model = EmotionModel::builtin().expect("emotion data");
    let settings = Settings::builtin().expect("settings");
    let mut app = App::new(model, settings, clock, Box::new(face_stepper));
    // A mock audio sink: consumes the samples in real time, silently.
    app.set_audio_opener(silent_audio());
    app.start_simulation(head()).expect("simulation thread");
    app
}

/// The emotion panel's word search: the window's first single-line text field (the speech
/// panel below has the recording's path field too).
fn word_search<'a>(h: &'a Harness<'_, App>) -> egui_kittest::Node<'a> {
    h.get_all_by_role(Role::TextInput)
        .next()
        .expect("the word search field")
}

fn harness(clock: Arc<MockClock>) -> Harness<'static, App> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), app(clock))
}

/// Moves the mock clock by `steps` simulation steps, one at a time, waiting each time for the
/// thread to run it, then draws a frame so the UI reads the newest state.
fn run_steps(h: &mut Harness<'static, App>, clock: &MockClock, steps: u64) {
    for _ in 0..steps {
        clock.advance(DT);
        let due = (clock.now().as_nanos() / DT.as_nanos()) as u64;
        assert!(
            h.state_mut()
                .sim()
                .expect("sim")
                .wait_for_step(due, Duration::from_secs(20)),
            "the simulation thread did not reach step {due}"
        );
    }
    h.step();
}

#[test]
fn clicking_anger_in_the_window_moves_the_face_there_smoothly() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    let rect = h.get_by_label(DISC_LABEL).rect();
    let anger = h
        .state()
        .model()
        .lexicon
        .lookup("anger")
        .expect("anger")
        .point;
    let pos = point_to_screen(rect, &anger);
    h.drag_at(pos);
    h.step();
    h.drop_at(pos);
    h.step();
    let p = h.state().emotion.point;
    assert!((p.activation - anger.activation).abs() < 1.0, "{p}");
    assert!((p.evaluation - anger.evaluation).abs() < 1.0, "{p}");
    let goal = h.state().model().blend(&p, BlendRule::Continuous).controls;
    assert_eq!(h.state().target(), goal);
    let muscle = Control::CorrugatorL;
    assert!(goal[muscle] > 0.3, "anger frowns");

    // Two steps later the face is on its way, not there yet: no jump.
    run_steps(&mut h, &clock, 2);
    let now = h.state_mut().sim().expect("sim").latest().clone();
    assert_eq!(now.target, goal, "the thread got the target");
    let v = now.current.controls[muscle];
    assert!(v > 0.0 && v < 0.3 * goal[muscle], "{v} of {}", goal[muscle]);
    // A second later it has arrived.
    run_steps(&mut h, &clock, 40);
    let now = h.state_mut().sim().expect("sim").latest().clone();
    // The face's own controls (breathing moves head and nostrils on top of them).
    assert!(
        now.current.face.max_abs_diff(&goal) < 1e-3,
        "{:?}",
        now.current.face
    );
}

#[test]
fn searching_a_word_in_the_window_sets_the_target() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    word_search(&h).focus();
    h.step();
    word_search(&h).type_text("nervous");
    h.step();
    h.step();
    let nervous = h
        .state()
        .model()
        .lexicon
        .lookup("nervous")
        .expect("nervous")
        .point;
    assert_eq!(h.state().emotion.point, nervous);
    run_steps(&mut h, &clock, 1);
    let goal = h
        .state()
        .model()
        .blend(&nervous, h.state().emotion.effective_rule())
        .controls;
    assert_eq!(h.state_mut().sim().expect("sim").latest().target, goal);
}

#[test]
fn the_window_sliders_show_the_blend_and_an_override_reaches_the_face() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let joy = h.state().model().lexicon.lookup("joy").expect("joy").point;
    h.state_mut().start_at(joy);
    let _ = h.run_ok();
    let blend = h.state().model().blend(&joy, BlendRule::Continuous);
    let label = slider_label(Control::ZygomaticusMajorR);
    let shown = h
        .get_by_role_and_label(Role::Slider, &label)
        .accesskit_node()
        .numeric_value()
        .expect("value");
    assert!((shown - f64::from(blend.controls[Control::ZygomaticusMajorR])).abs() < 1e-3);
    // Jaw, eyes and head have sliders too.
    for c in [Control::JawOpen, Control::EyeYaw, Control::HeadYaw] {
        h.get_by_role_and_label(Role::Slider, &slider_label(c));
    }
    h.get_by_role_and_label(Role::Slider, &slider_label(Control::JawOpen))
        .set_value_accesskit(0.6);
    h.step();
    h.step();
    assert_eq!(h.state().target()[Control::JawOpen], 0.6);
    run_steps(&mut h, &clock, 60);
    let now = h.state_mut().sim().expect("sim").latest().clone();
    assert!((now.current.face[Control::JawOpen] - 0.6).abs() < 1e-3);
    // The rest still follows the emotion.
    assert!(
        (now.current.face[Control::ZygomaticusMajorR] - blend.controls[Control::ZygomaticusMajorR])
            .abs()
            < 1e-3
    );
}

#[test]
fn the_debug_views_are_chosen_in_the_expert_panel() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock);
    let _ = h.run_ok();
    h.get_by_label("skull").click();
    h.step();
    assert_eq!(h.state().expert.view, DebugView::Skull);
    h.get_by_label("muscles").click();
    h.step();
    assert_eq!(h.state().expert.view, DebugView::Muscles);
    h.get_by_label("Neutral").click();
    h.step();
    assert!(h.state().target().is_neutral());
}

#[test]
fn shame_blushes_the_face_over_seconds_and_the_blush_fades_slower() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    assert!(h.state().blush_level() < 0.01, "neutral does not blush");
    word_search(&h).focus();
    h.step();
    word_search(&h).type_text("ashamed");
    h.step();
    // One frame per simulation step, as the window draws while the face moves.
    let mut levels = Vec::new();
    for _ in 0..120 {
        run_steps(&mut h, &clock, 1);
        levels.push(h.state().blush_level());
    }
    assert!(levels[4] < 0.3, "not at once: {}", levels[4]);
    assert!(
        levels[119] > 0.8,
        "after 3 s the face is red: {}",
        levels[119]
    );
    assert!(levels.windows(2).all(|w| w[1] >= w[0]), "rises smoothly");
    // Back to neutral: it fades, more slowly than it came.
    h.state_mut().emotion.point = talking_head::emotion::EmotionPoint::NEUTRAL;
    run_steps(&mut h, &clock, 48);
    let after = h.state().blush_level();
    assert!(
        after > 0.5 * levels[119] && after < levels[119],
        "fading: {after}"
    );
}

fn latest(h: &mut Harness<'static, App>) -> Published {
    h.state_mut().sim().expect("sim").latest().clone()
}

/// The distance between the lip landmarks in a published state, mm.
fn lip_gap_mm(p: &Published) -> f32 {
    let head = head();
    let node = |name: &str| p.current.nodes[head.landmark_nodes[name] as usize];
    node("upper_lip_mid").distance(node("lower_lip_mid")) * 1000.0
}

/// Waits (real time) until the utterance has reached `want`.
fn wait_for_status(h: &mut Harness<'static, App>, want: fn(&SpeechStatus) -> bool) -> SpeechStatus {
    let until = std::time::Instant::now() + Duration::from_secs(120);
    loop {
        h.step();
        let status = h.state().speech().expect("an utterance").status();
        if want(&status) || std::time::Instant::now() > until {
            return status;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn type_speech(h: &mut Harness<'static, App>, text: &str) {
    h.state_mut().speech_panel.text = text.into();
    h.step();
}

#[test]
fn the_speak_button_starts_an_utterance_and_the_face_speaks_it() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    run_steps(&mut h, &clock, 40);
    let before = latest(&mut h);
    assert!(before.speaking.is_none());
    type_speech(&mut h, "Papa bought a map. Bob, open the big box!");
    h.get_by_label("Speak").click();
    h.step();
    let status = wait_for_status(&mut h, |s| !matches!(s, SpeechStatus::Synthesizing));
    assert!(
        matches!(status, SpeechStatus::Speaking { .. }),
        "speaking: {status:?}"
    );
    // The audio plays in real time; the face follows its clock step by step.
    let joy = h.state().model().lexicon.lookup("joy").expect("joy").point;
    let (mut jaw_max, mut gap_min, mut gap_max, mut moved, mut smile) =
        (0.0f32, f32::MAX, 0.0f32, 0.0f32, 0.0f32);
    let mut spoken_at = Vec::new();
    let mut changed_emotion = false;
    let mut ended = false;
    let started = std::time::Instant::now();
    let until = started + Duration::from_secs(30);
    while std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(15));
        run_steps(&mut h, &clock, 1);
        let p = latest(&mut h);
        if let Some((_, t)) = p.speaking {
            spoken_at.push(t);
            // Halfway through, the user picks joy: the face smiles at once, mid-utterance.
            if t > 1200.0 && !changed_emotion {
                h.state_mut().emotion.point = joy;
                changed_emotion = true;
            }
        } else if !spoken_at.is_empty() {
            ended = true;
            break;
        }
        jaw_max = jaw_max.max(p.current.controls[Control::JawOpen]);
        let gap = lip_gap_mm(&p);
        gap_min = gap_min.min(gap);
        gap_max = gap_max.max(gap);
        moved = moved.max(
            p.current
                .nodes
                .iter()
                .zip(&before.current.nodes)
                .map(|(a, b)| a.distance(*b) * 1000.0)
                .fold(0.0, f32::max),
        );
        if p.speaking.is_some() && changed_emotion {
            smile = smile.max(p.current.face[Control::ZygomaticusMajorL]);
        }
    }
    eprintln!(
        "spoke {} steps, t {:.0}..{:.0} ms in {:.1} s; jaw max {jaw_max:.2}; lip gap {gap_min:.1}-{gap_max:.1} mm; skin moved {moved:.1} mm; smile {smile:.2}",
        spoken_at.len(),
        spoken_at.first().copied().unwrap_or(0.0),
        spoken_at.last().copied().unwrap_or(0.0),
        (started.elapsed()).as_secs_f64()
    );
    assert!(
        spoken_at.len() > 20,
        "the face spoke for {} steps",
        spoken_at.len()
    );
    assert!(
        spoken_at.windows(2).all(|w| w[1] >= w[0]),
        "the time-line follows the audio clock forward"
    );
    assert!(jaw_max > 0.2, "the jaw opens to speak: {jaw_max}");
    assert!(
        gap_max - gap_min > 3.0,
        "the lips open and close: {gap_min:.1}-{gap_max:.1} mm"
    );
    assert!(moved > 3.0, "the skin moves: {moved:.1} mm");
    assert!(changed_emotion, "the utterance lasted past 1.2 s");
    assert!(
        ended,
        "the face finished speaking (after the settling tail)"
    );
    assert!(smile > 0.3, "joy reaches the face while speaking: {smile}");
    let end = wait_for_status(&mut h, |s| matches!(s, SpeechStatus::Finished));
    assert_eq!(end, SpeechStatus::Finished);
}

#[test]
fn a_new_emotion_reaches_the_next_sentence_and_stop_ends_the_utterance() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    type_speech(
        &mut h,
        "This is a long sentence that goes on and on. And here is another one after it. \
         And a third one, so there is plenty left to stop.",
    );
    h.get_by_label("Speak").click();
    h.step();
    let status = wait_for_status(&mut h, |s| !matches!(s, SpeechStatus::Synthesizing));
    assert!(
        matches!(status, SpeechStatus::Speaking { .. }),
        "{status:?}"
    );
    let until = std::time::Instant::now() + Duration::from_secs(20);
    while latest(&mut h).speaking.is_none_or(|(_, t)| t < 300.0) {
        assert!(
            std::time::Instant::now() < until,
            "the face never started speaking"
        );
        std::thread::sleep(Duration::from_millis(15));
        run_steps(&mut h, &clock, 1);
    }
    // A new emotion while the first sentence plays: the next sentence is spoken with it.
    let joy = h.state().model().lexicon.lookup("joy").expect("joy").point;
    h.state_mut().emotion.point = joy;
    let until = std::time::Instant::now() + Duration::from_secs(30);
    while h.state().speech().expect("job").sentence_emotions().len() < 2 {
        assert!(
            std::time::Instant::now() < until,
            "the second sentence never came"
        );
        std::thread::sleep(Duration::from_millis(15));
        run_steps(&mut h, &clock, 1);
    }
    let planned = h.state().speech().expect("job").sentence_emotions();
    assert_eq!(planned[0], talking_head::emotion::EmotionPoint::NEUTRAL);
    assert_eq!(
        planned[1], joy,
        "the voice takes joy from the next sentence"
    );
    h.get_by_label("Stop").click();
    h.step();
    let status = wait_for_status(&mut h, |s| matches!(s, SpeechStatus::Stopped));
    assert_eq!(status, SpeechStatus::Stopped);
    run_steps(&mut h, &clock, 2);
    assert!(
        latest(&mut h).speaking.is_none(),
        "the face stopped speaking"
    );
    run_steps(&mut h, &clock, 40);
    let p = latest(&mut h);
    assert!(p.speaking.is_none());
    let rest = h.state().target()[Control::JawOpen];
    assert!(
        (p.current.face[Control::JawOpen] - rest).abs() < 0.02,
        "the mouth is back at the expression's {rest}: {}",
        p.current.face[Control::JawOpen]
    );
    assert!(!h.state().is_speaking());
}

#[test]
fn an_empty_text_says_so_and_starts_no_utterance() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    type_speech(&mut h, "   \n  ");
    h.get_by_label("Speak").click();
    h.step();
    let message = h.state().speech_panel.message.clone().expect("a message");
    assert!(message.contains("nothing to say"), "{message}");
    assert!(h.state().speech().is_none(), "no utterance");
    h.get_by_label(message.as_str());
    // Punctuation alone has no words: the worker says so, and nothing is played.
    type_speech(&mut h, "?! ...");
    h.get_by_label("Speak").click();
    h.step();
    let status = wait_for_status(&mut h, |s| !matches!(s, SpeechStatus::Synthesizing));
    match status {
        SpeechStatus::Failed(e) => assert!(e.contains("nothing to say"), "{e}"),
        other => panic!("expected a message, got {other:?}"),
    }
    run_steps(&mut h, &clock, 4);
    assert!(latest(&mut h).speaking.is_none());
}

#[test]
fn the_live_face_breathes_faster_when_excited() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    fn breaths(h: &mut Harness<'static, App>, clock: &MockClock, word: &str) -> usize {
        let point = h.state().model().lexicon.lookup(word).expect("word").point;
        h.state_mut().emotion.point = point;
        h.step();
        run_steps(h, clock, 80);
        // Breaths begun in 20 s, from the head's pitch over the face's own.
        let (mut last, mut rising, mut count) = (f32::NAN, false, 0);
        for _ in 0..800 {
            clock.advance(DT);
            let due = (clock.now().as_nanos() / DT.as_nanos()) as u64;
            assert!(h
                .state_mut()
                .sim()
                .expect("sim")
                .wait_for_step(due, Duration::from_secs(20)));
            let p = latest(h);
            let pitch = p.current.controls[Control::HeadPitch] - p.current.face[Control::HeadPitch];
            assert!(pitch >= -1e-6, "breathing only lifts the head: {pitch}");
            if last.is_finite() && (pitch - last).abs() > 1e-7 {
                let up = pitch > last;
                if up && !rising {
                    count += 1;
                }
                rising = up;
            }
            last = pitch;
        }
        count
    }
    let calm = breaths(&mut h, &clock, "relaxed");
    let excited = breaths(&mut h, &clock, "excited");
    eprintln!("breaths in 20 s: relaxed {calm}, excited {excited}");
    assert!(calm >= 2, "the face breathes when calm: {calm} in 20 s");
    assert!(
        excited > calm + 2,
        "{excited} breaths excited vs {calm} calm in 20 s"
    );
}

/// A fresh, empty folder for recordings.
fn record_folder(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("talking-head-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

fn small_recordings(h: &mut Harness<'static, App>, folder: &std::path::Path) {
    let app = h.state_mut();
    app.record_folder = folder.to_path_buf();
    app.record_settings.width = 96;
    app.record_settings.height = 64;
    app.record_settings.fps = 10;
    app.record_settings.settle_s = 0.2;
    app.record_settings.tail_ms = 100.0;
    app.speech_panel.voice = "formant".into();
}

fn wait_for_recording(
    h: &mut Harness<'static, App>,
    want: fn(&RecordStatus) -> bool,
) -> RecordStatus {
    let until = std::time::Instant::now() + Duration::from_secs(600);
    loop {
        h.step();
        let status = h.state().recording().expect("a recording").status();
        if want(&status) || std::time::Instant::now() > until {
            return status;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn the_record_button_writes_a_video_of_the_text_with_progress() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    let folder = record_folder("app-record");
    small_recordings(&mut h, &folder);
    type_speech(&mut h, "Hello there.");
    h.get_by_label("Record").click();
    h.step();
    let mut progress_seen = Vec::new();
    let status = loop {
        let status = wait_for_recording(&mut h, |_| true);
        if let RecordStatus::Rendering = status {
            progress_seen.push(h.state().recording().expect("job").progress());
        }
        if !matches!(status, RecordStatus::Planning | RecordStatus::Rendering) {
            break status;
        }
    };
    let RecordStatus::Done { path, note } = status else {
        panic!("the recording failed: {status:?}");
    };
    progress_seen.dedup();
    eprintln!(
        "recorded {} ({note:?}); progress seen {progress_seen:?}",
        path.display()
    );
    assert!(
        !progress_seen.is_empty() && progress_seen.windows(2).all(|w| w[1].0 >= w[0].0),
        "the bar moves forward: {progress_seen:?}"
    );
    assert!(path.starts_with(&folder), "{}", path.display());
    let name = path.file_name().and_then(|n| n.to_str()).expect("a name");
    assert!(name.starts_with("talking-head-20"), "named by date: {name}");
    // The path is shown in the window (from the next frame on).
    h.step();
    h.get_by_label(format!("saved {}", path.display()).as_str());
    let (done, total) = h.state().recording().expect("job").progress();
    assert!(total > 5 && done == total, "{done}/{total} frames");
    if path.extension().is_some_and(|e| e == "mp4") {
        let len = std::fs::metadata(&path).expect("the video").len();
        assert!(len > 1000, "{len} bytes");
    } else {
        // Without ffmpeg: PNG frames and the WAV.
        let pngs = std::fs::read_dir(&path)
            .expect("the folder")
            .filter_map(Result::ok)
            .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
            .count() as u64;
        assert_eq!(pngs, total);
        assert!(path.join("audio.wav").is_file());
    }
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn a_recording_can_be_cancelled_and_leaves_nothing_behind() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    let folder = record_folder("app-record-cancel");
    small_recordings(&mut h, &folder);
    type_speech(
        &mut h,
        "This is a much longer text, so that there is time to cancel it while it renders.",
    );
    h.get_by_label("Record").click();
    h.step();
    let status = wait_for_recording(&mut h, |s| !matches!(s, RecordStatus::Planning));
    assert_eq!(status, RecordStatus::Rendering);
    h.get_by_label("Cancel").click();
    h.step();
    let status = wait_for_recording(&mut h, |s| !matches!(s, RecordStatus::Rendering));
    assert_eq!(status, RecordStatus::Cancelled);
    let out = h.state().recording().expect("job").out().to_path_buf();
    assert!(!out.exists(), "no output: {}", out.display());
    let left: Vec<_> = std::fs::read_dir(&folder)
        .expect("folder")
        .filter_map(Result::ok)
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "nothing left behind: {left:?}");
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn play_recording_names_a_missing_file_and_starts_nothing() {
    let clock = Arc::new(MockClock::new());
    let mut h = harness(clock.clone());
    let _ = h.run_ok();
    h.get_by_label("Play recording").click();
    h.step();
    let message = h.state().speech_panel.message.clone().expect("a message");
    assert!(message.contains("path"), "{message}");
    h.state_mut().speech_panel.recording_path = "no-such-recording.wav".into();
    h.get_by_label("Play recording").click();
    h.step();
    let message = h.state().speech_panel.message.clone().expect("a message");
    assert!(message.contains("no-such-recording.wav"), "{message}");
    assert!(h.state().speech().is_none(), "no utterance");
    // Shown under the buttons from the next frame on.
    h.step();
    h.get_by_label(message.as_str());
}
