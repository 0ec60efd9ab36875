//! The `say` command, run as a user runs it: WAV files that last as long as the front end's
//! segments, at the three rates; MaryXML files spoken as they are; playback on the mock device;
//! and clear errors without an audio device or with bad arguments.

mod common;

use common::cli::{stderr, talking_head, talking_head_with, temp};
use talking_head::audio::wav::read_wav;
use talking_head::emotion::EmotionPoint;
use talking_head::speech::analysis::rms_db;
use talking_head::speech::frontend::Frontend;
use talking_head::speech::input::InputFormat;
use talking_head::speech::synth::diphone::sample_count;
use talking_head::speech::voice::VoiceProsody;

/// Samples the front end's sentences last at 16 kHz, sentence by sentence as `say` makes them.
fn expected_samples(text: &str, format: InputFormat, emotion: EmotionPoint) -> usize {
    expected_samples_for("kal", text, format, emotion)
}

/// The same for a named voice's pitch lines.
fn expected_samples_for(
    voice: &str,
    text: &str,
    format: InputFormat,
    emotion: EmotionPoint,
) -> usize {
    let voice = VoiceProsody::builtin(voice).expect("voice");
    let f = Frontend::shared().expect("front end");
    if format == InputFormat::MaryXml {
        let doc = f.process(text, format, &emotion, &voice).expect("document");
        return doc
            .sentences()
            .map(|s| {
                let one = talking_head::speech::document::Document {
                    paragraphs: vec![talking_head::speech::document::Paragraph {
                        sentences: vec![s.clone()],
                    }],
                    ..Default::default()
                };
                sample_count(&one.segments(), 16_000)
            })
            .sum();
    }
    f.stream(text, format, &emotion, &voice)
        .expect("stream")
        .map(|doc| sample_count(&doc.segments(), 16_000))
        .sum()
}

#[test]
fn say_writes_a_wav_as_long_as_the_text_at_each_rate() {
    let text = "Hello there. How are you today?";
    let n = expected_samples(text, InputFormat::Text, EmotionPoint::NEUTRAL);
    for rate in [16_000u32, 22_050, 48_000] {
        let path = temp(&format!("hello-{rate}.wav"));
        let p = path.to_str().expect("utf-8 path");
        let out = talking_head(&[
            "say",
            text,
            "--audio",
            "none",
            "--wav",
            p,
            "--rate",
            &rate.to_string(),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let pcm = read_wav(&path).expect("a WAV file");
        assert_eq!(pcm.sample_rate, rate);
        let want = (n as f64 * f64::from(rate) / 16_000.0).round() as usize;
        assert_eq!(pcm.samples.len(), want, "{rate} Hz");
        assert!(rms_db(&pcm.samples) > -35.0, "{rate} Hz: too quiet");
    }
}

#[test]
fn say_speaks_a_maryxml_file_as_it_is() {
    let doc = talking_head(&["maryxml", "Kick the ball straight.", "--emotion", "joy"]);
    assert!(doc.status.success(), "{}", stderr(&doc));
    let xml = String::from_utf8(doc.stdout).expect("text");
    let file = temp("kick.maryxml");
    std::fs::write(&file, &xml).expect("write");
    let wav = temp("kick.wav");
    let out = talking_head(&[
        "say",
        "--file",
        file.to_str().expect("path"),
        "--audio",
        "none",
        "--wav",
        wav.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let pcm = read_wav(&wav).expect("WAV");
    let want = expected_samples(&xml, InputFormat::MaryXml, EmotionPoint::NEUTRAL);
    assert_eq!(pcm.samples.len(), want);
}

#[test]
fn say_plays_sentence_by_sentence_on_the_mock_device() {
    let wav = temp("mock.wav");
    let out = talking_head(&[
        "say",
        "Rice is often served in round bowls.",
        "--audio",
        "mock",
        "--wav",
        wav.to_str().expect("path"),
        "--timing",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("first sample played"), "{err}");
    assert!(read_wav(&wav).expect("WAV").samples.len() > 16_000);
}

#[test]
fn without_a_device_say_explains_and_still_writes_the_wav() {
    // This machine (like CI) has no sound card; where one exists the sound just plays.
    if talking_head::audio::Output::open_default(16_000, 1024).is_ok() {
        return;
    }
    let out = talking_head(&["say", "Hello."]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("no audio output device") && err.contains("--wav"),
        "{err}"
    );
    let wav = temp("nodevice.wav");
    let out = talking_head(&["say", "Hello.", "--wav", wav.to_str().expect("path")]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("no audio output device"));
    assert!(read_wav(&wav).expect("WAV").samples.len() > 4_000);
}

#[test]
fn bad_arguments_are_one_clear_line() {
    let x = temp("never.wav");
    let x = x.to_str().expect("path");
    for (args, needle) in [
        (
            vec![
                "say", "Hi", "--voice", "nobody", "--audio", "none", "--wav", x,
            ],
            "nobody",
        ),
        (vec!["say", "Hi", "--rate", "44100", "--wav", x], "44100"),
        (vec!["say", "Hi", "--audio", "none"], "--wav"),
        (
            vec![
                "say",
                "--file",
                "no-such-file.txt",
                "--audio",
                "none",
                "--wav",
                x,
            ],
            "no-such-file.txt",
        ),
        (
            vec![
                "say",
                "Hi",
                "--emotion",
                "zzzqx",
                "--audio",
                "none",
                "--wav",
                x,
            ],
            "zzzqx",
        ),
    ] {
        let out = talking_head(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = stderr(&out);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(
            err.trim().lines().count() <= 1 || err.contains("ALSA"),
            "{args:?}: {err}"
        );
    }
    assert!(!std::path::Path::new(x).exists());
}

#[test]
fn the_voices_variable_is_searched_first() {
    // A broken copy of kal in a folder named by TALKING_HEAD_VOICES wins over the installed
    // one, and its fault is reported with its path.
    let dir = temp("voices");
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(
        dir.join("kallpc16k.group"),
        b"EST_File index\nNumEntries 1\n",
    )
    .expect("write");
    let wav = temp("env.wav");
    let out = talking_head_with(
        &[
            "say",
            "Hi.",
            "--audio",
            "none",
            "--wav",
            wav.to_str().expect("path"),
        ],
        &[("TALKING_HEAD_VOICES", dir.to_str().expect("path"))],
        None,
    );
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains(dir.to_str().expect("path")) && err.contains("EST_Header_End"),
        "{err}"
    );
}

/// Median F0 of the voiced frames of a WAV file.
fn median_f0(path: &std::path::Path) -> f32 {
    use talking_head::speech::analysis::{percentile, track_pitch, PitchConfig};
    let pcm = read_wav(path).expect("wav");
    let f0: Vec<f32> = track_pitch(&pcm.samples, pcm.sample_rate, &PitchConfig::default())
        .into_iter()
        .filter(|f| f.voiced)
        .map(|f| f.f0_hz)
        .collect();
    assert!(f0.len() > 50, "too few voiced frames: {}", f0.len());
    percentile(&f0, 50.0).expect("median")
}

#[test]
fn say_speaks_with_both_formant_speakers() {
    let text = "Hello there. How are you today?";
    let mut medians = Vec::new();
    for voice in ["formant-low", "formant-high"] {
        let wav = temp(&format!("{voice}.wav"));
        let out = talking_head(&[
            "say",
            text,
            "--voice",
            voice,
            "--audio",
            "none",
            "--wav",
            wav.to_str().expect("utf-8 path"),
        ]);
        assert!(out.status.success(), "{voice}: {}", stderr(&out));
        assert!(!stderr(&out).contains("note:"), "no fallback for {voice}");
        let pcm = read_wav(&wav).expect("wav");
        let samples = pcm.samples;
        assert_eq!(pcm.sample_rate, 16_000);
        assert_eq!(
            samples.len(),
            expected_samples_for(voice, text, InputFormat::Text, EmotionPoint::NEUTRAL),
            "{voice}: the audio lasts exactly as long as the segments"
        );
        assert!(rms_db(&samples) > -35.0, "{voice} is audible");
        let prosody = VoiceProsody::builtin(voice).expect("prosody");
        let m = median_f0(&wav);
        assert!(
            m > prosody.f0_min_hz as f32 && m < prosody.f0_max_hz as f32,
            "{voice}: median F0 {m} Hz outside its range"
        );
        medians.push(m);
    }
    assert!(
        medians[1] > medians[0] * 1.4,
        "the higher speaker speaks higher: {medians:?}"
    );
}

#[test]
fn an_unknown_voice_names_every_voice() {
    let wav = temp("klingon.wav");
    let out = talking_head(&[
        "say",
        "hello",
        "--voice",
        "klingon",
        "--audio",
        "none",
        "--wav",
        wav.to_str().expect("utf-8 path"),
    ]);
    assert!(!out.status.success());
    let err = stderr(&out);
    for name in ["kal", "ked", "formant-high"] {
        assert!(err.contains(name), "{err}");
    }
    assert!(!wav.exists(), "no file for a failed run");
}
