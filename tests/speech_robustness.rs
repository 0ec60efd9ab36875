//! Bad or odd input gets a clear result or a clear error, never a panic: empty text, only
//! punctuation, emoji, other scripts, a megabyte of text, random strings in every format.

use proptest::prelude::*;
use talking_head::emotion::EmotionPoint;
use talking_head::speech::document::Document;
use talking_head::speech::frontend::{process, Frontend};
use talking_head::speech::input::InputFormat;
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::{maryxml, Phone};

fn voice() -> VoiceProsody {
    VoiceProsody::builtin("ked").expect("voice")
}

fn text(t: &str) -> Document {
    process(t, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice()).expect("plain text never fails")
}

#[test]
fn empty_and_punctuation_only() {
    for t in ["", "   \n\t ", ".", "?!?!", "... --- ,,,", "“”‘’()[]"] {
        let d = text(t);
        assert!(d.is_empty(), "{t:?}");
        assert!(
            d.warnings.iter().any(|w| w.contains("nothing to say")),
            "{t:?}: {:?}",
            d.warnings
        );
        // Even an empty document is valid MaryXML that reads back.
        let xml = maryxml::write(&d).expect("writes");
        assert!(maryxml::read(&xml).expect("reads").is_empty());
    }
}

#[test]
fn emoji_and_other_scripts_are_dropped_with_a_warning() {
    let d = text("Great 👍🏽 job! Привет мир. 你好. مرحبا. Now in English.");
    assert_eq!(d.text(), "Great job Now in English");
    let w = d.warnings.join("\n");
    assert!(
        w.contains("U+1F44D") && w.contains("cannot be spoken"),
        "{w}"
    );
    // Nothing but emoji: nothing to say, and the warning names them.
    let d = text("🎉🎉🎉");
    assert!(d.is_empty());
    assert!(d.warnings.iter().any(|w| w.contains("U+1F389")));
    // Combining marks, zero-width joiners, control characters.
    let d = text("e\u{301}cole\u{200d} a\u{0007}b\u{feff}c");
    assert!(!d.is_empty());
}

#[test]
fn a_megabyte_of_text() {
    let paragraph = "The quick brown fox jumps over the lazy dog, and 42 people paid $3.50 each on 12/25/2024. \
                     Dr. Smith asked: is it raining? Nobody knew! ";
    let mut big = String::with_capacity(1 << 20);
    while big.len() < 1 << 20 {
        big.push_str(paragraph);
    }
    let d = text(&big);
    let sentences = d.sentences().count();
    assert!(sentences > 10_000, "{sentences}");
    let segs = d.segments();
    assert!(segs
        .iter()
        .all(|s| s.duration_ms >= 1.0 && s.start_ms.is_finite()));
    // One long unpunctuated line is also fine (phrases are split inside it).
    let long: String = std::iter::repeat_n("word ", 20_000).collect();
    let d = text(&long);
    assert_eq!(d.sentences().count(), 1);
    assert!(d.sentences().next().map_or(0, |s| s.phrases.len()) > 100);
}

#[test]
fn streaming_starts_before_the_rest_is_processed() {
    let f = Frontend::shared().expect("data");
    let big: String = std::iter::repeat_n("This is one more sentence to say. ", 20_000).collect();
    let mut stream = f
        .stream(&big, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice())
        .expect("stream");
    // The first sentence is a complete, timed document of its own.
    let first = stream.next().expect("a first sentence");
    let segs = first.segments();
    assert_eq!(segs.first().map(|s| s.start_ms), Some(0.0));
    assert_eq!(segs.last().map(|s| s.phone), Some(Phone::Pau));
    assert_eq!(first.text(), "This is one more sentence to say");
    assert_eq!(stream.count(), 19_999);
}

#[test]
fn bad_emotions_and_voices_are_errors() {
    let v = voice();
    let nan = EmotionPoint::new(f64::NAN, 0.0, 0.0);
    assert!(process("hi", InputFormat::Text, &nan, &v)
        .expect_err("nan")
        .to_string()
        .contains("finite"));
    // Out-of-range coordinates are clamped into the space, not rejected.
    assert!(process(
        "hi",
        InputFormat::Text,
        &EmotionPoint::new(500.0, -500.0, 900.0),
        &v
    )
    .is_ok());
    assert!(VoiceProsody::builtin("nobody")
        .expect_err("voice")
        .to_string()
        .contains("kal, ked"));
    let e = process(
        "{nosuchfeeling} hi",
        InputFormat::Text,
        &EmotionPoint::NEUTRAL,
        &v,
    )
    .expect_err("word")
    .to_string();
    assert!(
        e.contains("nosuchfeeling") && e.contains("line 1, column 1"),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn random_text_never_panics(s in "\\PC{0,200}") {
        let d = process(&s, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice());
        // Plain text fails only on a malformed inline emotion.
        if let Ok(d) = d {
            let xml = maryxml::write(&d).expect("writes");
            let back = maryxml::read(&xml).expect("our own output reads back");
            prop_assert_eq!(maryxml::write(&back).expect("writes"), xml);
        }
    }

    #[test]
    fn random_markup_never_panics(s in "[<>/a-z =\"'&;#x0-9:.!?-]{0,120}") {
        for format in [InputFormat::Ssml, InputFormat::EmotionMl, InputFormat::MaryXml] {
            let _ = process(&s, format, &EmotionPoint::NEUTRAL, &voice());
            let wrapped = format!("<speak>{s}</speak>");
            let _ = process(&wrapped, InputFormat::Ssml, &EmotionPoint::NEUTRAL, &voice());
        }
    }

    #[test]
    fn random_emotions_give_finite_output(a in -150.0f64..150.0, e in -150.0f64..150.0, p in -150.0f64..150.0) {
        let d = process("Well, is it raining or not? It is!", InputFormat::Text, &EmotionPoint::new(a, e, p), &voice()).expect("doc");
        for s in d.segments() {
            prop_assert!(s.duration_ms.is_finite() && s.duration_ms >= 1.0);
            for t in &s.f0 {
                prop_assert!(t.hz.is_finite() && t.hz >= 60.0 && t.hz <= 280.0);
            }
        }
    }
}
