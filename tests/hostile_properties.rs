//! Generated hostile inputs for every markup format: nesting of any depth, digit runs of any
//! length, and huge, tiny and non-finite numbers in every numeric attribute of SSML,
//! EmotionML, MaryXML and the plain-text emotion switch. Whatever comes in, the front end
//! answers with a document or a typed error, never a panic; a document holds only finite
//! durations and pitch targets, its MaryXML is written without error and reads back, and the
//! speech budget either admits its segments or names the limit.
//!
//! Six properties of [`CASES`] cases each: 768 generated inputs a run (RELIABILITY.md).

use proptest::prelude::*;
use talking_head::emotion::EmotionPoint;
use talking_head::speech::document::Document;
use talking_head::speech::frontend::process;
use talking_head::speech::input::InputFormat;
use talking_head::speech::voice::VoiceProsody;
use talking_head::speech::{maryxml, SpeechBudget};

/// Cases per property (each case one generated input, or one per format where noted).
const CASES: u32 = 128;

fn voice() -> VoiceProsody {
    VoiceProsody::builtin("kal").expect("voice")
}

/// Every outcome a hostile input may have: an error, or a sound document.
fn check_outcome(input: &str, format: InputFormat) -> Result<(), TestCaseError> {
    let doc = match process(input, format, &EmotionPoint::NEUTRAL, &voice()) {
        Ok(d) => d,
        Err(e) => {
            // A typed error, on one line that is not enormous once tidied.
            let shown = talking_head::limits::tidy_message(&e.to_string());
            prop_assert!(shown.len() < 2000, "{}", &shown[..200]);
            return Ok(());
        }
    };
    check_document(&doc)
}

fn check_document(doc: &Document) -> Result<(), TestCaseError> {
    let segments = doc.segments();
    for s in &segments {
        prop_assert!(s.start_ms.is_finite() && s.duration_ms.is_finite() && s.duration_ms >= 0.0);
        prop_assert!(s.volume.is_finite());
        for t in &s.f0 {
            prop_assert!(t.hz.is_finite() && t.percent.is_finite(), "{t:?}");
        }
    }
    let xml = maryxml::write(doc).map_err(|e| TestCaseError::fail(e.to_string()))?;
    // A document nested near the limit (SSML prosody ~250 deep) is written with its phrase,
    // word, syllable and phone levels below that, deeper than markup is read: reading it back
    // is refused by name (RELIABILITY.md); anything else reads back.
    let back = match maryxml::read(&xml) {
        Ok(back) => back,
        Err(e) if e.to_string().contains("nested more than 256 deep") => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(format!("{e}\n{xml}"))),
    };
    prop_assert_eq!(back.segments().len(), segments.len());
    // The budget admits the speech or names its limit; it never panics.
    let _ = SpeechBudget::default().admit(&segments);
    Ok(())
}

/// Numbers as a hostile user types them: ordinary, huge, tiny, subnormal, non-finite words,
/// long digit runs, signs, exponents.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-500.0f64..500.0).prop_map(|x| format!("{x}")),
        (-308i32..=308).prop_map(|e| format!("1e{e}")),
        (-308i32..=308).prop_map(|e| format!("-9.99e{e}")),
        Just("1e-320".to_string()),
        Just("-0".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1.7976931348623157e308".to_string()),
        (1usize..400).prop_map(|n| "9".repeat(n)),
        (1usize..40).prop_map(|n| format!("0.{}1", "0".repeat(n))),
        "[-+]?[0-9]{0,6}\\.?[0-9]{0,6}(e[-+]?[0-9]{1,4})?",
    ]
}

fn signed(n: String) -> String {
    if n.starts_with(['-', '+']) {
        n
    } else {
        format!("+{n}")
    }
}

/// An SSML `prosody` attribute with a hostile value in one of its forms.
fn ssml_prosody_attr() -> impl Strategy<Value = String> {
    (
        prop_oneof![Just("pitch"), Just("range"), Just("rate"), Just("volume")],
        number(),
        prop_oneof![Just("%"), Just("st"), Just("Hz"), Just("dB"), Just("")],
        any::<bool>(),
    )
        .prop_map(|(name, n, unit, sign)| {
            let n = if sign { signed(n) } else { n };
            format!("{name}=\"{n}{unit}\"")
        })
}

/// A MaryXML `prosody` attribute (every one the reader knows) with a hostile value.
fn mary_prosody_attr() -> impl Strategy<Value = String> {
    let names = prop_oneof![
        Just("pitch"),
        Just("range"),
        Just("pitch-dynamics"),
        Just("range-dynamics"),
        Just("accent-prominence"),
        Just("accent-slope"),
        Just("rate"),
        Just("number-of-pauses"),
        Just("pause-duration"),
        Just("vowel-duration"),
        Just("nasal-duration"),
        Just("liquid-duration"),
        Just("plosive-duration"),
        Just("fricative-duration"),
        Just("glide-duration"),
        Just("volume"),
    ];
    (
        names,
        number(),
        prop_oneof![Just("%"), Just("st"), Just("Hz"), Just("")],
        any::<bool>(),
    )
        .prop_map(|(name, n, unit, sign)| {
            let n = if sign { signed(n) } else { n };
            format!("{name}=\"{n}{unit}\"")
        })
}

fn mary_document(prosody: &str, d: &str, f0: &str, boundary: &str, emotion: &str) -> String {
    format!(
        r#"<maryxml xmlns="http://mary.dfki.de/2002/MaryXML" version="0.4"><p><s><prosody {prosody} emotion="{emotion}"><phrase><t>Hi<syllable ph="haI" stress="1"><ph p="h" d="{d}"/><ph p="aI" d="140" f0="{f0}"/></syllable></t><t>there</t><boundary breakindex="5" duration="{boundary}"/></phrase></prosody></s></p></maryxml>"#
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CASES))]

    /// Elements nested to any depth in every markup format: refused past the limit by name,
    /// spoken within it.
    #[test]
    fn nesting_of_any_depth(depth in 0usize..600, which in 0usize..4) {
        let (open, close, head, tail, format) = match which {
            0 => ("<s>", "</s>", "<speak>", "</speak>", InputFormat::Ssml),
            1 => ("<prosody rate=\"+10%\" pitch=\"+50%\">", "</prosody>", "<speak>", "</speak>", InputFormat::Ssml),
            2 => (
                "<emotion><category name=\"happiness\"/>",
                "</emotion>",
                "<emotionml xmlns=\"http://www.w3.org/2009/10/emotionml\" category-set=\"http://www.w3.org/TR/emotion-voc/xml#big6\">",
                "</emotionml>",
                InputFormat::EmotionMl,
            ),
            _ => (
                "<prosody pitch=\"+20%\" range=\"+2st\">",
                "</prosody>",
                "<maryxml xmlns=\"http://mary.dfki.de/2002/MaryXML\" version=\"0.4\"><p><s>",
                "</s></p></maryxml>",
                InputFormat::MaryXml,
            ),
        };
        let words = if which == 3 { "<t>Hello</t><t>there</t>" } else { "Hello there." };
        let input = format!("{head}{}{words}{}{tail}", open.repeat(depth), close.repeat(depth));
        let outcome = process(&input, format, &EmotionPoint::NEUTRAL, &voice());
        // Levels besides the repeated one: `speak` or `emotionml` (the text is no element),
        // and the `category` inside the innermost `emotion`; or MaryXML's `maryxml`, `p`, `s`
        // and the words' `t`.
        let total_depth = depth
            + match which {
                3 => 4,
                2 if depth > 0 => 2,
                _ => 1,
            };
        if total_depth > talking_head::limits::MAX_NESTING_DEPTH {
            let e = outcome.expect_err("too deep").to_string();
            prop_assert!(e.contains("nested more than 256 deep"), "{}", e);
        } else {
            let doc = outcome.map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(!doc.is_empty());
            check_document(&doc)?;
        }
    }

    /// Digit runs of any length, alone, signed, in words, in SSML say-as.
    #[test]
    fn digit_runs_of_any_length(n in 1usize..3000, digit in 0u8..10, form in 0usize..4) {
        let digits: String = (0..n).map(|i| char::from(b'0' + (digit + i as u8) % 10)).collect();
        let (input, format) = match form {
            0 => (digits.clone(), InputFormat::Text),
            1 => (format!("I paid ${digits}.{digits} for -{digits}%."), InputFormat::Text),
            2 => (format!("<speak><say-as interpret-as=\"cardinal\">{digits}</say-as> <say-as interpret-as=\"ordinal\">{digits}</say-as> <say-as interpret-as=\"date\">{digits}/{digits}/{digits}</say-as></speak>"), InputFormat::Ssml),
            _ => (format!("a{digits}b {digits}th {digits}s {digits}:{digits}"), InputFormat::Text),
        };
        check_outcome(&input, format)?;
    }

    /// Hostile numbers in every SSML prosody attribute and in break times, nested a few deep.
    #[test]
    fn ssml_numbers(attrs in proptest::collection::vec(ssml_prosody_attr(), 1..4), time in number(), unit in prop_oneof![Just("ms"), Just("s")]) {
        let open: String = attrs.iter().map(|a| format!("<prosody {a}>")).collect();
        let close = "</prosody>".repeat(attrs.len());
        let input = format!("<speak>{open}Hello <break time=\"{time}{unit}\"/> there, how are you?{close}</speak>");
        check_outcome(&input, InputFormat::Ssml)?;
    }

    /// Hostile numbers in EmotionML dimensions, category values and traces.
    #[test]
    fn emotionml_numbers(a in number(), v in number(), samples in proptest::collection::vec(number(), 1..4)) {
        let input = format!(
            "<emotionml xmlns=\"http://www.w3.org/2009/10/emotionml\" dimension-set=\"http://www.w3.org/TR/emotion-voc/xml#pad-dimensions\"><emotion><dimension name=\"arousal\" value=\"{a}\"/><dimension name=\"pleasure\" value=\"{v}\"/><dimension name=\"dominance\"><trace freq=\"10Hz\" samples=\"{}\"/></dimension>Hello there.</emotion></emotionml>",
            samples.join(" ")
        );
        check_outcome(&input, InputFormat::EmotionMl)?;
    }

    /// Hostile numbers in every numeric MaryXML attribute: prosody settings, emotion
    /// coordinates, phone durations, pitch targets, boundary durations.
    #[test]
    fn maryxml_numbers(
        prosody in mary_prosody_attr(),
        d in number(),
        pct in number(),
        hz in number(),
        boundary in number(),
        e in proptest::collection::vec(number(), 3),
    ) {
        let emotion = format!("a={},e={},p={}", e[0], e[1], e[2]);
        let input = mary_document(&prosody, &d, &format!("({pct},{hz})"), &boundary, &emotion);
        check_outcome(&input, InputFormat::MaryXml)?;
    }

    /// Hostile coordinates in the plain-text emotion switch.
    #[test]
    fn inline_emotion_numbers(a in number(), e in number(), p in number(), polar in any::<bool>()) {
        let switch = if polar { format!("{{r={a},w={e}}}") } else { format!("{{a={a},e={e},p={p}}}") };
        check_outcome(&format!("Hello {switch} there. {{}} And again."), InputFormat::Text)?;
    }
}
