//! MaryXML written, read and written again is identical; a document edited by hand is spoken
//! as edited; a document with less in it is completed.

use talking_head::emotion::EmotionPoint;
use talking_head::speech::document::Document;
use talking_head::speech::frontend::process;
use talking_head::speech::input::InputFormat;
use talking_head::speech::maryxml::{read, write};
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::Phone;

fn voice() -> VoiceProsody {
    VoiceProsody::builtin("kal").expect("voice")
}

fn doc(text: &str, format: InputFormat, e: EmotionPoint) -> Document {
    process(text, format, &e, &voice()).unwrap_or_else(|err| panic!("{err}"))
}

fn angry() -> EmotionPoint {
    talking_head::emotion::EmotionModel::builtin()
        .expect("model")
        .parse_point("angry")
        .expect("angry")
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/tests/data/w3c/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("fixture")
}

#[test]
fn write_read_write_is_identical() {
    let cases = [
        doc(
            "Welcome to the talking head. Is it raining, or not? I paid $45.50 on 12/25/2024!",
            InputFormat::Text,
            EmotionPoint::NEUTRAL,
        ),
        doc(
            "Hello there, my friend. {sadness} Nothing is left {} now.",
            InputFormat::Text,
            EmotionPoint::new(30.0, 20.0, -10.0),
        ),
        doc(
            "The quick brown fox jumps over the lazy dog and runs away into the dark forest.",
            InputFormat::Text,
            EmotionPoint::new(90.0, 10.0, 0.0),
        ),
        doc(
            &fixture("ssml-E.1-simple.xml"),
            InputFormat::Ssml,
            EmotionPoint::NEUTRAL,
        ),
        doc(
            &fixture("ssml-3.2.4-prosody.xml"),
            InputFormat::Ssml,
            EmotionPoint::new(-40.0, -40.0, 40.0),
        ),
        doc(
            &fixture("ssml-E.4-ipa.xml"),
            InputFormat::Ssml,
            EmotionPoint::NEUTRAL,
        ),
        doc(
            &fixture("emotionml-tts.xml"),
            InputFormat::EmotionMl,
            EmotionPoint::NEUTRAL,
        ),
        // A lexicon word whose coordinates are not round numbers (rescaled rating norms).
        doc("Stop that at once!", InputFormat::Text, angry()),
        // Markup numbers with more decimals than MaryXML writes.
        doc(
            "<speak>A <prosody rate=\"+12.345%\" pitch=\"-3.333st\">precise</prosody> <break time=\"12.7ms\"/> test.</speak>",
            InputFormat::Ssml,
            EmotionPoint::NEUTRAL,
        ),
    ];
    for d in &cases {
        let xml = write(d).expect("writes");
        let back = read(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
        assert_eq!(write(&back).expect("writes"), xml);
        // What is spoken is the same, to the millisecond and the Hz.
        assert_eq!(back.segments(), d.segments());
        assert_eq!(back.text(), d.text());
    }
}

#[test]
fn an_edited_document_is_spoken_as_edited() {
    let d = doc("Hello world.", InputFormat::Text, EmotionPoint::NEUTRAL);
    let xml = write(&d).expect("writes");
    let first = d.segments()[0].clone();
    assert_eq!(first.phone, Phone::Hh);
    // Lengthen the first phone to 250 ms and give it a 200 Hz target.
    let old = format!(
        "<ph p=\"h\" d=\"{}\" end=\"{}\"/>",
        first.duration_ms, first.duration_ms
    );
    assert!(xml.contains(&old), "{xml}");
    let edited = xml.replacen(&old, "<ph p=\"h\" d=\"250\" end=\"0\" f0=\"(50,200)\"/>", 1);
    let e = process(
        &edited,
        InputFormat::MaryXml,
        &EmotionPoint::NEUTRAL,
        &voice(),
    )
    .expect("reads");
    let segs = e.segments();
    assert_eq!(segs[0].duration_ms, 250.0);
    assert_eq!(segs[0].f0[0].hz, 200.0);
    // Everything after moves by the difference (end is recomputed from d).
    let shift = 250.0 - first.duration_ms;
    assert_eq!(segs[1].start_ms, d.segments()[1].start_ms + shift);
}

#[test]
fn a_document_with_less_in_it_is_completed() {
    // Tokens only: pronounced, timed and given pitch.
    let raw = r#"<maryxml xmlns="http://mary.dfki.de/2002/MaryXML" version="0.4" xml:lang="en-US">
      <p><s><phrase><t accent="H*">Hello</t><t>world</t><boundary breakindex="5" tone="L-L%" duration="300"/></phrase></s></p></maryxml>"#;
    let d =
        process(raw, InputFormat::MaryXml, &EmotionPoint::NEUTRAL, &voice()).expect("completes");
    let segs = d.segments();
    let names: Vec<&str> = segs.iter().map(|s| s.phone.name()).collect();
    assert_eq!(names, ["hh", "ah", "l", "ow", "w", "er", "l", "d", "pau"]);
    assert!(segs.iter().all(|s| s.duration_ms >= 1.0));
    assert!(segs.iter().any(|s| !s.f0.is_empty()));
    assert!(segs[3].accented);
    // Durations stripped from a full document come back as they were.
    let full = doc(
        "Good morning, everybody.",
        InputFormat::Text,
        EmotionPoint::NEUTRAL,
    );
    let xml = write(&full).expect("writes");
    let mut stripped = String::new();
    for part in xml.split(" d=\"") {
        if stripped.is_empty() {
            stripped.push_str(part);
        } else {
            let rest = &part[part.find('"').map_or(0, |i| i + 1)..];
            stripped.push_str(rest);
        }
    }
    assert!(!stripped.contains(" d=\""));
    let completed = process(
        &stripped,
        InputFormat::MaryXml,
        &EmotionPoint::NEUTRAL,
        &voice(),
    )
    .expect("completes");
    let a: Vec<f64> = completed.segments().iter().map(|s| s.duration_ms).collect();
    let b: Vec<f64> = full.segments().iter().map(|s| s.duration_ms).collect();
    assert_eq!(a, b);
}
