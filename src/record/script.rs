//! Demo scripts: a TOML file listing what the head says, with which emotion, and the pauses in
//! between, rendered into one video.
//!
//! ```toml
//! voice = "kal"            # optional; the command line's --voice wins
//! emotion = "neutral"      # the emotion at the start (optional)
//!
//! [[part]]
//! emotion = "joy"
//! text = "Hello! I am so glad to see you."
//!
//! [[part]]
//! pause_ms = 800           # silence; the face holds its emotion
//!
//! [[part]]
//! emotion = "sadness"      # the face changes emotion during the silence
//! pause_ms = 1200
//!
//! [[part]]
//! text = "But now I have to go."   # spoken with the emotion in force (sadness)
//! input = "text"                   # text (default), ssml or emotionml
//! ```
//!
//! Every part has text, a pause or both (text first, then the pause); an `emotion` changes the
//! emotion from that part on.

use super::RecordError;
use serde::Deserialize;
use std::path::Path;

/// The longest pause a part may ask for, in milliseconds.
pub const MAX_PAUSE_MS: f64 = 60_000.0;

/// A parsed script.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Script {
    /// The voice, unless the command line names one.
    #[serde(default)]
    pub voice: Option<String>,
    /// The emotion at the start.
    #[serde(default)]
    pub emotion: Option<String>,
    /// The parts in order.
    #[serde(default, rename = "part")]
    pub parts: Vec<Part>,
}

/// One part of a script.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// What to say (optional).
    #[serde(default)]
    pub text: Option<String>,
    /// How the text is marked up: `text` (default), `ssml` or `emotionml`.
    #[serde(default)]
    pub input: Option<String>,
    /// The emotion from this part on (a word, `a=..,e=..[,p=..]` or `r=..,w=..`).
    #[serde(default)]
    pub emotion: Option<String>,
    /// Silence after the text, in milliseconds.
    #[serde(default)]
    pub pause_ms: Option<f64>,
}

impl Script {
    /// Parses a script; `name` names it in errors.
    pub fn parse(text: &str, name: &str) -> Result<Script, RecordError> {
        let bad = |reason: String| RecordError::Script {
            name: name.to_string(),
            reason,
        };
        let script: Script = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
        if script.parts.is_empty() {
            return Err(bad("it has no [[part]]".into()));
        }
        for (i, part) in script.parts.iter().enumerate() {
            let n = i + 1;
            let text = part.text.as_deref().map(str::trim).unwrap_or("");
            if text.is_empty() && part.pause_ms.is_none() {
                return Err(bad(format!("part {n} has neither text nor pause_ms")));
            }
            if let Some(p) = part.pause_ms {
                if !p.is_finite() || !(0.0..=MAX_PAUSE_MS).contains(&p) {
                    return Err(bad(format!(
                        "part {n}: pause_ms {p} is not between 0 and {MAX_PAUSE_MS}"
                    )));
                }
            }
            if let Some(input) = part.input.as_deref() {
                if !matches!(input, "text" | "ssml" | "emotionml") {
                    return Err(bad(format!(
                        "part {n}: input `{input}` is not one of text, ssml, emotionml"
                    )));
                }
            }
        }
        Ok(script)
    }

    /// Reads and parses a script file.
    pub fn load(path: &Path) -> Result<Script, RecordError> {
        let text = crate::limits::read_text_file(path).map_err(|e| RecordError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Script::parse(&text, &path.display().to_string())
    }

    /// A script of one utterance.
    pub fn single(text: &str, input: &str, emotion: Option<&str>) -> Script {
        Script {
            voice: None,
            emotion: emotion.map(str::to_string),
            parts: vec![Part {
                text: Some(text.to_string()),
                input: Some(input.to_string()),
                emotion: None,
                pause_ms: None,
            }],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_example_parses() {
        let doc = r#"
voice = "kal"
[[part]]
emotion = "joy"
text = "Hello!"
[[part]]
pause_ms = 800
[[part]]
emotion = "sadness"
pause_ms = 1200
[[part]]
text = "Bye."
input = "text"
"#;
        let s = Script::parse(doc, "demo.toml").expect("parses");
        assert_eq!(s.parts.len(), 4);
        assert_eq!(s.parts[2].pause_ms, Some(1200.0));
    }

    #[test]
    fn bad_scripts_name_the_problem() {
        for (doc, want) in [
            ("", "no [[part]]"),
            ("[[part]]\nemotion = \"joy\"\n", "neither text nor pause_ms"),
            ("[[part]]\npause_ms = -5\n", "not between"),
            (
                "[[part]]\ntext = \"hi\"\ninput = \"maryxml\"\n",
                "input `maryxml`",
            ),
            ("[[part]]\ntxt = \"hi\"\n", "unknown field"),
            ("[[part]\n", "demo.toml"),
        ] {
            let e = Script::parse(doc, "demo.toml")
                .expect_err("an error")
                .to_string();
            assert!(e.contains(want), "{doc:?}: {e}");
            assert!(e.contains("demo.toml"), "{e}");
        }
    }
}
