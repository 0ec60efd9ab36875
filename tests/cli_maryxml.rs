//! The `maryxml` command, run as a user runs it.

mod common;

use common::cli::{stderr, stdout, talking_head_with};

#[test]
fn prints_a_document_with_the_emotion() {
    let o = talking_head_with(
        &["maryxml", "Hello world.", "--emotion", "a=50,e=0"],
        &[],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let xml = stdout(&o);
    assert!(xml.starts_with("<?xml"));
    assert!(
        xml.contains("pitch=\"+15%\"")
            && xml.contains("range=\"6st\"")
            && xml.contains("rate=\"+25%\""),
        "{xml}"
    );
    assert!(xml.contains("<ph p=\"h\" d=\""), "{xml}");
    // An emotion word works too.
    let o = talking_head_with(&["maryxml", "Hello.", "--emotion", "sorry for"], &[], None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("preferred-accent-shape=\"falling\""));
}

#[test]
fn reads_standard_input_and_every_format() {
    let o = talking_head_with(&["maryxml", "-"], &[], Some("From standard input."));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains(">standard<"));
    let ssml = r#"<speak version="1.1" xmlns="http://www.w3.org/2001/10/synthesis">Say <break time="1s"/> this.</speak>"#;
    let o = talking_head_with(&["maryxml", "--input", "ssml", ssml], &[], None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("duration=\"1000\""));
    let eml = r#"<emotionml version="1.0" xmlns="http://www.w3.org/2009/10/emotionml"><emotion><category name="joy"/>Yes!</emotion></emotionml>"#;
    let o = talking_head_with(&["maryxml", "--input", "emotionml", eml], &[], None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("emotion=\"a=17.3,e=42.2,p=12.5\""),
        "{}",
        stdout(&o)
    );
    // Its own output is valid input.
    let first = stdout(&talking_head_with(
        &["maryxml", "Round trip, please."],
        &[],
        None,
    ));
    let again = talking_head_with(&["maryxml", "--input", "maryxml", "-"], &[], Some(&first));
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(stdout(&again), first);
    // The other voice has its own pitch.
    let ked = stdout(&talking_head_with(
        &["maryxml", "Round trip, please.", "--voice", "ked"],
        &[],
        None,
    ));
    assert_ne!(ked, first);
}

#[test]
fn errors_are_one_clear_line() {
    for (args, needle) in [
        (
            vec!["maryxml", "x", "--voice", "nobody"],
            "unknown voice `nobody`",
        ),
        (
            vec!["maryxml", "x", "--input", "html"],
            "unknown input format",
        ),
        (vec!["maryxml", "x", "--emotion", "angr"], "did you mean"),
        (
            vec!["maryxml", "--input", "ssml", "<speak><s>x</speak>"],
            "line 1, column",
        ),
    ] {
        let o = talking_head_with(&args, &[], None);
        assert!(!o.status.success(), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.starts_with("error: ") && e.contains(needle) && e.trim().lines().count() == 1,
            "{args:?}: {e}"
        );
    }
    // Unpronounceable input: a warning on stderr, an empty document on stdout.
    let o = talking_head_with(&["maryxml", "😀"], &[], None);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("warning: dropped 1 character"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("<maryxml"));
}
