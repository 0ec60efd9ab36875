//! The limits on what the program takes in, each kept in one place, and the helpers that
//! enforce them: bounded reads of files and standard input, and error messages that quote at
//! most a short piece of the offending input.
//!
//! | limit | value | where it is enforced |
//! |---|---|---|
//! | input size (text, files, standard input, the app's text box) | [`MAX_INPUT_BYTES`] (10 MiB) | [`read_text_file`], [`read_stdin_text`], [`read_bytes`], [`check_text_size`] |
//! | markup nesting depth (SSML, EmotionML, MaryXML) | [`MAX_NESTING_DEPTH`] (256) | `speech::xml::parse` |
//! | one segment of speech (a phone or a pause) | [`MAX_SEGMENT_MS`] (10 minutes) | `speech::SpeechBudget` |
//! | all speech of one input | [`MAX_SPEECH_MS`] (30 minutes) | `speech::SpeechBudget` |
//! | digits read as one group (longer digit strings are read in groups) | [`DIGIT_GROUP`] | `speech::normalize` |
//! | input quoted in an error | [`QUOTE_CHARS`] (60 characters, then "…") | [`quote`], [`tidy_message`] |
//!
//! Whoever reads an input the user names (a text, a transcript, an audio file) reads it
//! through [`read_text_file`] / [`read_bytes`] (or [`read_bounded`] for any reader), so no
//! input is read past its limit and a larger one is refused by name.
//!
//! ```
//! use talking_head::limits::{compact, quote, read_bounded, InputError};
//! assert_eq!(quote("short"), "short");
//! assert_eq!(quote(&"9".repeat(1000)).chars().count(), 61);
//! assert_eq!(compact(1e308), "1e308");
//! assert_eq!(compact(12.5), "12.5");
//! let err = read_bounded(std::io::repeat(0), "the input", 1000).unwrap_err();
//! assert!(matches!(err, InputError::TooLarge { .. }));
//! assert!(err.to_string().contains("larger than 1000 bytes"));
//! ```

use std::io::Read;
use std::path::Path;

/// The largest text, file or standard input read, in bytes (10 MiB).
pub const MAX_INPUT_BYTES: usize = 10 * 1024 * 1024;

/// The deepest markup nesting accepted (elements inside elements).
pub const MAX_NESTING_DEPTH: usize = 256;

/// The longest single segment (a phone or a pause) of speech planned, ms (10 minutes).
pub const MAX_SEGMENT_MS: f64 = 10.0 * 60.0 * 1000.0;

/// The longest speech planned from one input, ms (30 minutes).
pub const MAX_SPEECH_MS: f64 = 30.0 * 60.0 * 1000.0;

/// A string of more digits than a number is read by (more than 15) is read digit by digit in
/// groups of this many, one group per token, so its cost grows linearly with its length.
pub const DIGIT_GROUP: usize = 3;

/// How many characters of an offending input an error message quotes.
pub const QUOTE_CHARS: usize = 60;

/// Why an input could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The input is larger than its limit; nothing past the limit was read.
    #[error("{what} is larger than {limit} bytes ({}), the limit of an input", human_bytes(*limit))]
    TooLarge {
        /// What was read (`standard input`, `the file notes.txt`).
        what: String,
        /// The limit in bytes.
        limit: usize,
    },
    /// Reading failed.
    #[error("cannot read {what}: {source}")]
    Io {
        /// What was read.
        what: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// The input is not UTF-8 text.
    #[error("{what} is not UTF-8 text (byte {at} is not valid)")]
    NotText {
        /// What was read.
        what: String,
        /// Where the first bad byte is.
        at: usize,
    },
}

fn human_bytes(n: usize) -> String {
    const MIB: usize = 1024 * 1024;
    if n >= MIB && n % MIB == 0 {
        format!("{} MiB", n / MIB)
    } else if n >= 1024 && n % 1024 == 0 {
        format!("{} KiB", n / 1024)
    } else {
        format!("{n} B")
    }
}

/// Reads everything from `reader`, at most `limit` bytes: one byte more is refused as
/// [`InputError::TooLarge`] without reading further (so `/dev/zero` or an endless pipe is
/// refused, not read until memory runs out).
pub fn read_bounded(reader: impl Read, what: &str, limit: usize) -> Result<Vec<u8>, InputError> {
    let mut buf = Vec::new();
    let cap = u64::try_from(limit).unwrap_or(u64::MAX).saturating_add(1);
    reader
        .take(cap)
        .read_to_end(&mut buf)
        .map_err(|source| InputError::Io {
            what: what.to_string(),
            source,
        })?;
    if buf.len() > limit {
        return Err(InputError::TooLarge {
            what: what.to_string(),
            limit,
        });
    }
    Ok(buf)
}

fn into_text(bytes: Vec<u8>, what: &str) -> Result<String, InputError> {
    String::from_utf8(bytes).map_err(|e| InputError::NotText {
        what: what.to_string(),
        at: e.utf8_error().valid_up_to(),
    })
}

/// A file's bytes, at most `limit` of them (a larger file is refused before it is read).
pub fn read_bytes(path: &Path, limit: usize) -> Result<Vec<u8>, InputError> {
    let what = format!("the file {}", path.display());
    let file = std::fs::File::open(path).map_err(|source| InputError::Io {
        what: what.clone(),
        source,
    })?;
    // A regular file says its size: refuse at once. (Devices and pipes say 0; the bounded read
    // refuses those at the limit.)
    if let Ok(meta) = file.metadata() {
        if meta.is_file() && meta.len() > u64::try_from(limit).unwrap_or(u64::MAX) {
            return Err(InputError::TooLarge { what, limit });
        }
    }
    read_bounded(file, &what, limit)
}

/// A text file of at most [`MAX_INPUT_BYTES`].
pub fn read_text_file(path: &Path) -> Result<String, InputError> {
    let bytes = read_bytes(path, MAX_INPUT_BYTES)?;
    into_text(bytes, &format!("the file {}", path.display()))
}

/// Standard input as text, at most [`MAX_INPUT_BYTES`].
pub fn read_stdin_text() -> Result<String, InputError> {
    let what = "standard input";
    let bytes = read_bounded(std::io::stdin().lock(), what, MAX_INPUT_BYTES)?;
    into_text(bytes, what)
}

/// Refuses a text (typed or given on the command line) larger than [`MAX_INPUT_BYTES`].
pub fn check_text_size(text: &str, what: &str) -> Result<(), InputError> {
    if text.len() > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge {
            what: what.to_string(),
            limit: MAX_INPUT_BYTES,
        });
    }
    Ok(())
}

/// At most [`QUOTE_CHARS`] characters of `s`, then "…" when there was more.
pub fn quote(s: &str) -> String {
    match s.char_indices().nth(QUOTE_CHARS) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// A number in a short form for messages: up to four significant decimals for everyday
/// magnitudes, scientific notation for very large or small ones (`1e308`, `2.5e-7`), and
/// `inf`, `-inf`, `NaN` as such.
pub fn compact(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e9).contains(&a) {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return s.to_string();
    }
    let s = format!("{x:.3e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        None => s,
    }
}

/// A message made safe to show on one line: every run of more than [`QUOTE_CHARS`]
/// characters without a space is cut to that many and "…", and every number written with
/// more than 15 digits is written in compact form ([`compact`]). Applied to every error the
/// program shows, so no input, however large, makes a long error line.
pub fn tidy_message(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(4096));
    for (i, piece) in msg.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push_str(&tidy_piece(piece));
    }
    out
}

fn tidy_piece(piece: &str) -> String {
    // Long numbers (possibly with a sign, a fraction and an exponent) in compact form.
    let mut shortened = String::new();
    let mut rest = piece;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let tail = &rest[start..];
        let end = tail
            .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E')))
            .unwrap_or(tail.len());
        let number = &tail[..end];
        shortened.push_str(&rest[..start]);
        let digits = number.bytes().filter(u8::is_ascii_digit).count();
        match number.parse::<f64>() {
            Ok(v) if digits > 15 && v.is_finite() => shortened.push_str(&compact(v)),
            _ if digits > 15 => shortened.push_str(&format!("[a number of {digits} digits]")),
            _ => shortened.push_str(number),
        }
        rest = &tail[end..];
    }
    shortened.push_str(rest);
    if shortened.chars().count() > QUOTE_CHARS {
        // Keep a closing quote mark so `…` spans still read as quoted.
        let closing = shortened
            .chars()
            .last()
            .filter(|c| matches!(c, '`' | '"' | '\'' | ')' | '>'))
            .map(String::from)
            .unwrap_or_default();
        return format!("{}{closing}", quote(&shortened));
    }
    shortened
}

/// The first number in a TOML document that is not finite (`nan`, `inf`), by its key path
/// (`lights[1].intensity`), and the first colour (a key ending in `_srgb`) that is not three
/// components between 0 and 1: what every TOML file a user may give is checked for, besides
/// its own rules.
pub fn check_toml_numbers(value: &toml::Value) -> Result<(), BadTomlValue> {
    first_bad_number(value).map_err(BadTomlValue)
}

/// A number or colour in a TOML file that cannot be used, named by its key path (what
/// [`check_toml_numbers`] finds).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BadTomlValue(pub String);

fn first_bad_number(value: &toml::Value) -> Result<(), String> {
    let mut stack: Vec<(String, &toml::Value)> = vec![(String::new(), value)];
    while let Some((path, v)) = stack.pop() {
        match v {
            toml::Value::Float(x) if !x.is_finite() => {
                return Err(format!("{path} is {x}, not a finite number"));
            }
            toml::Value::Table(t) => {
                for (k, child) in t {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    if k.ends_with("_srgb") {
                        check_colour(&p, child)?;
                    }
                    stack.push((p, child));
                }
            }
            toml::Value::Array(a) => {
                for (i, child) in a.iter().enumerate() {
                    stack.push((format!("{path}[{i}]"), child));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

fn check_colour(path: &str, v: &toml::Value) -> Result<(), String> {
    let bad =
        || format!("{path} must be three sRGB components between 0 and 1, such as [0.8, 0.6, 0.5]");
    let toml::Value::Array(a) = v else {
        return Err(bad());
    };
    if a.len() != 3 {
        return Err(bad());
    }
    for c in a {
        let x = match c {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            _ => return Err(bad()),
        };
        if !(0.0..=1.0).contains(&x) {
            return Err(format!("{} (got {})", bad(), compact(x)));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_reads_refuse_past_the_limit() {
        assert_eq!(read_bounded(&b"abc"[..], "x", 3).expect("fits").len(), 3);
        let e = read_bounded(&b"abcd"[..], "standard input", 3).expect_err("too large");
        assert_eq!(
            e.to_string(),
            "standard input is larger than 3 bytes (3 B), the limit of an input"
        );
        let e = read_bounded(std::io::repeat(1), "x", MAX_INPUT_BYTES).expect_err("endless");
        assert!(e.to_string().contains("10 MiB"), "{e}");
        let e = into_text(vec![b'a', 0xff], "the file f").expect_err("not text");
        assert!(e.to_string().contains("byte 1"), "{e}");
    }

    #[test]
    fn files_larger_than_the_limit_are_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("th-limits-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let f = dir.join("big.txt");
        std::fs::write(&f, vec![b'a'; 2048]).expect("write");
        let e = read_bytes(&f, 1024).expect_err("too large");
        assert!(e.to_string().contains("big.txt") && e.to_string().contains("1 KiB"));
        assert_eq!(read_bytes(&f, 4096).expect("fits").len(), 2048);
        let e = read_text_file(&dir.join("none.txt")).expect_err("missing");
        assert!(e.to_string().starts_with("cannot read the file"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn numbers_and_quotes_are_short() {
        assert_eq!(compact(1e12), "1e12");
        assert_eq!(compact(-2.5e-7), "-2.5e-7");
        assert_eq!(compact(140.0), "140");
        assert_eq!(compact(0.125), "0.125");
        assert_eq!(compact(f64::INFINITY), "inf");
        assert_eq!(quote("é".repeat(100).as_str()).chars().count(), 61);
        let big = format!("lasts {} ms; `{}`", "1".repeat(309), "x".repeat(1_000_000));
        let t = tidy_message(&big);
        assert!(t.len() < 120, "{t}");
        assert!(t.starts_with("lasts 1.111e308 ms; `xxx"), "{t}");
        assert!(t.ends_with("…`"), "{t}");
        assert_eq!(tidy_message("line 2, column 7: ok"), "line 2, column 7: ok");
    }

    #[test]
    fn toml_numbers_must_be_finite_and_colours_in_range() {
        let v = |s: &str| toml::from_str::<toml::Value>(s).expect("toml");
        assert!(check_toml_numbers(&v("a = 1.5\nb_srgb = [0.1, 0.2, 1]")).is_ok());
        let e = check_toml_numbers(&v("[x]\ny = [1.0, nan]")).expect_err("nan");
        assert_eq!(e.0, "x.y[1] is NaN, not a finite number");
        let e = check_toml_numbers(&v("[skin]\nbase_srgb = [0.5, -0.1, 0.2]")).expect_err("neg");
        assert!(
            e.0.starts_with("skin.base_srgb must be") && e.0.contains("-0.1"),
            "{e}"
        );
        assert!(check_toml_numbers(&v("c_srgb = [0.5, 0.5]")).is_err());
    }
}
