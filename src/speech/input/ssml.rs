//! SSML 1.1 input: `speak p s prosody break emphasis say-as sub phoneme`, and the elements
//! around them that carry text (`voice`, `lang`, `audio` fallback text, `token`, `w`) or none
//! (`mark`, `metadata`, `meta`, `lexicon`, `desc`). EmotionML `emotion` elements may be
//! embedded and set the emotion of their content.
//!
//! SSML `prosody` values become MaryXML `prosody` settings: `pitch` and `range` keep their
//! percent, semitone and Hz forms (keywords x-low … x-high are −40 … +40 % for pitch and
//! −60 … +60 % for range); `rate` keywords x-slow … x-fast are −50 … +50 %, an unsigned
//! percentage or number is a fraction of the normal rate (`50%` = half as fast); `volume`
//! keywords set MARY's 0-100 scale and decibels scale it around 50.
//!
//! ```
//! use talking_head::emotion::{EmotionModel, EmotionPoint};
//! use talking_head::speech::input::{parse, InputFormat, Piece};
//! let model = EmotionModel::builtin().unwrap();
//! let ssml = r#"<speak version="1.1" xmlns="http://www.w3.org/2001/10/synthesis">
//!   Hello <break time="300ms"/> <sub alias="World Wide Web Consortium">W3C</sub></speak>"#;
//! let m = parse(ssml, InputFormat::Ssml, &model.lexicon, &EmotionPoint::NEUTRAL).unwrap();
//! assert!(m.pieces.iter().any(|p| p.piece == Piece::Break { breakindex: 4, time_ms: Some(300.0) }));
//! assert!(m.pieces.iter().any(|p| matches!(&p.piece, Piece::Text { text, .. } if text.contains("Consortium"))));
//! ```

use super::emotionml::{self, EMOTIONML_NS};
use super::{Context, Markup, Piece};
use crate::emotion::Lexicon;
use crate::speech::emotion_prosody::EmotionRules;
use crate::speech::error::SpeechError;
use crate::speech::settings::{PitchValue, ProsodyAttrs, RangeValue, SettingError, VolumeValue};
use crate::speech::xml::{self, Element, Node};
use std::sync::Arc;

/// The SSML namespace.
pub const SSML_NS: &str = "http://www.w3.org/2001/10/synthesis";

struct Walker<'a> {
    lexicon: &'a Lexicon,
    rules: &'a EmotionRules,
    out: Markup,
}

fn err(e: &Element, message: String) -> SpeechError {
    SpeechError::Xml {
        format: "SSML",
        position: e.position,
        message,
    }
}

/// Parses an SSML document.
pub fn parse(
    text: &str,
    lexicon: &Lexicon,
    rules: &EmotionRules,
    base: &Arc<Context>,
) -> Result<Markup, SpeechError> {
    let root = xml::parse(text, "SSML")?;
    if root.name != "speak" {
        return Err(err(
            &root,
            format!(
                "the root element is <{}>; SSML documents start with <speak>",
                root.name
            ),
        ));
    }
    if root.ns.as_deref().is_some_and(|n| n != SSML_NS) {
        return Err(err(
            &root,
            format!(
                "<speak> is in namespace `{}`; SSML's is {SSML_NS}",
                root.ns.as_deref().unwrap_or("")
            ),
        ));
    }
    let mut w = Walker {
        lexicon,
        rules,
        out: Markup::default(),
    };
    check_lang(&root, &mut w.out);
    w.children(&root, base)?;
    Ok(w.out)
}

fn check_lang(e: &Element, out: &mut Markup) {
    if let Some(lang) = e.attr("xml:lang") {
        if !lang.to_ascii_lowercase().starts_with("en") {
            out.warnings.push(format!(
                "text marked xml:lang=\"{lang}\" at {} is read with English rules",
                e.position
            ));
        }
    }
}

impl Walker<'_> {
    fn children(&mut self, e: &Element, ctx: &Arc<Context>) -> Result<(), SpeechError> {
        for c in &e.children {
            match c {
                Node::Text(t, offset) => self.out.push(
                    Piece::Text {
                        text: t.clone(),
                        offset: *offset,
                    },
                    ctx,
                ),
                Node::Element(child) => self.element(child, ctx)?,
            }
        }
        Ok(())
    }

    fn element(&mut self, e: &Element, ctx: &Arc<Context>) -> Result<(), SpeechError> {
        if e.ns.as_deref() == Some(EMOTIONML_NS) {
            return self.emotion(e, ctx);
        }
        if e.ns.as_deref().is_some_and(|n| n != SSML_NS) {
            self.out.warnings.push(format!(
                "element <{}> at {} is not SSML; its text is read, the element ignored",
                e.name, e.position
            ));
            return self.children(e, ctx);
        }
        match e.name.as_str() {
            "p" | "paragraph" => {
                check_lang(e, &mut self.out);
                self.children(e, ctx)?;
                self.out.push(Piece::ParagraphEnd, ctx);
            }
            "s" | "sentence" => {
                check_lang(e, &mut self.out);
                self.children(e, ctx)?;
                self.out.push(Piece::SentenceEnd, ctx);
            }
            "prosody" => {
                let attrs = prosody_attrs(e, &mut self.out.warnings)?.quantized();
                let inner = Arc::new(ctx.with_prosody(attrs));
                self.children(e, &inner)?;
            }
            "break" => {
                let time_ms = match e.attr("time") {
                    Some(t) => Some(parse_time(t).map_err(|m| err(e, m.to_string()))?),
                    None => None,
                };
                let breakindex = match e.attr("strength") {
                    Some("none") => 0,
                    Some("x-weak") => 1,
                    Some("weak") => 2,
                    Some("medium") => 3,
                    Some("strong") => 4,
                    Some("x-strong") => 5,
                    Some(other) => {
                        return Err(err(e, format!("break strength `{other}` is not one of none, x-weak, weak, medium, strong, x-strong")))
                    }
                    None => {
                        if time_ms.is_some() {
                            4
                        } else {
                            3
                        }
                    }
                };
                self.out.push(
                    Piece::Break {
                        breakindex,
                        time_ms,
                    },
                    ctx,
                );
            }
            "emphasis" => {
                let level = e.attr("level").unwrap_or("moderate");
                let (emph, delta) = match level {
                    "strong" => (Some(true), Some(30.0)),
                    "moderate" => (Some(true), Some(15.0)),
                    "none" => (Some(false), None),
                    "reduced" => (Some(false), Some(-20.0)),
                    other => {
                        return Err(err(e, format!("emphasis level `{other}` is not one of strong, moderate, none, reduced")))
                    }
                };
                let mut inner = match delta {
                    Some(d) => ctx.with_prosody(ProsodyAttrs {
                        accent_prominence: Some(d),
                        ..ProsodyAttrs::default()
                    }),
                    None => (**ctx).clone(),
                };
                inner.emphasis = emph;
                self.children(e, &Arc::new(inner))?;
            }
            "say-as" => {
                let interpret_as = e
                    .attr("interpret-as")
                    .ok_or_else(|| err(e, "<say-as> needs an interpret-as attribute".into()))?
                    .to_string();
                self.out.push(
                    Piece::SayAs {
                        text: e.text(),
                        interpret_as,
                        format: e.attr("format").map(str::to_string),
                        offset: e.offset,
                    },
                    ctx,
                );
            }
            "sub" => {
                let alias = e
                    .attr("alias")
                    .ok_or_else(|| err(e, "<sub> needs an alias attribute".into()))?;
                self.out.push(
                    Piece::Text {
                        text: format!(" {alias} "),
                        offset: e.offset,
                    },
                    ctx,
                );
            }
            "phoneme" => {
                let ph = e
                    .attr("ph")
                    .ok_or_else(|| err(e, "<phoneme> needs a ph attribute".into()))?
                    .to_string();
                self.out.push(
                    Piece::Phoneme {
                        text: e.text(),
                        alphabet: e.attr("alphabet").unwrap_or("ipa").to_string(),
                        ph,
                        offset: e.offset,
                    },
                    ctx,
                );
            }
            "voice" | "lang" | "token" | "w" | "speak" => {
                check_lang(e, &mut self.out);
                self.children(e, ctx)?;
            }
            "audio" => {
                // No audio files are played; the fallback content is spoken instead.
                self.out.warnings.push(format!(
                    "<audio> at {} is not played; its fallback text is spoken",
                    e.position
                ));
                self.children(e, ctx)?;
            }
            "lookup" => {
                // SSML 1.1: the text inside is spoken with the lexicon `ref` names; no
                // external lexicon is loaded, so it is read with the built-in one.
                if !e.text().trim().is_empty() {
                    self.out.warnings.push(format!(
                        "<lookup ref=\"{}\"> at {}: external lexicons are not loaded; its text is read with the built-in pronunciations",
                        crate::limits::quote(e.attr("ref").unwrap_or("")),
                        e.position
                    ));
                }
                self.children(e, ctx)?;
            }
            "mark" | "metadata" | "meta" | "lexicon" | "desc" => {}
            other => {
                self.out.warnings.push(format!(
                    "unknown SSML element <{other}> at {}; its text is read",
                    e.position
                ));
                self.children(e, ctx)?;
            }
        }
        Ok(())
    }

    fn emotion(&mut self, e: &Element, ctx: &Arc<Context>) -> Result<(), SpeechError> {
        match e.name.as_str() {
            "emotion" => {
                let point = emotionml::emotion_point(
                    e,
                    None,
                    None,
                    &[],
                    self.lexicon,
                    &mut self.out.warnings,
                    "SSML",
                )?;
                let inner = match point {
                    Some(p) => Arc::new(ctx.with_emotion(self.rules, &p)),
                    None => Arc::clone(ctx),
                };
                for c in &e.children {
                    match c {
                        Node::Text(t, offset) => self.out.push(
                            Piece::Text {
                                text: t.clone(),
                                offset: *offset,
                            },
                            &inner,
                        ),
                        Node::Element(child) if child.ns.as_deref() == Some(EMOTIONML_NS) => {}
                        Node::Element(child) => self.element(child, &inner)?,
                    }
                }
                Ok(())
            }
            // Descriptors and info outside an emotion carry no text to speak.
            _ => Ok(()),
        }
    }
}

/// An SSML time (`300ms`, `1.5s`).
pub fn parse_time(t: &str) -> Result<f64, SettingError> {
    let t = t.trim();
    let shown = crate::limits::quote(t);
    let (num, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1000.0)
    } else {
        return Err(format!("time `{shown}` needs a unit, `ms` or `s`").into());
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("time `{shown}` is not a number of ms or s"))?;
    if !v.is_finite() || v < 0.0 {
        return Err(format!("time `{shown}` must be a non-negative duration").into());
    }
    // Whole milliseconds, as MaryXML writes them; longer than a minute is surely a mistake,
    // so it is capped.
    Ok((v * scale).min(60_000.0).round())
}

fn number(s: &str, what: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{what} `{}` is not a number", crate::limits::quote(s)))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "{what} `{}` is not a finite number",
            crate::limits::quote(s)
        ))
    }
}

/// The MaryXML settings of an SSML `prosody` element.
fn prosody_attrs(e: &Element, warnings: &mut Vec<String>) -> Result<ProsodyAttrs, SpeechError> {
    let mut a = ProsodyAttrs::default();
    let bad = |m: String| err(e, m);
    for (name, value) in &e.attrs {
        let v = value.trim();
        match name.as_str() {
            "pitch" => {
                a.pitch = match v {
                    "x-low" => Some(PitchValue::Percent(-40.0)),
                    "low" => Some(PitchValue::Percent(-20.0)),
                    "medium" => Some(PitchValue::Percent(0.0)),
                    "high" => Some(PitchValue::Percent(20.0)),
                    "x-high" => Some(PitchValue::Percent(40.0)),
                    "default" => None,
                    _ => {
                        Some(if let Some(n) = v.strip_suffix('%') {
                            PitchValue::Percent(number(n, "pitch").map_err(bad)?)
                        } else if let Some(n) = v.strip_suffix("st") {
                            PitchValue::Semitones(number(n, "pitch").map_err(bad)?)
                        } else if let Some(n) = v.strip_suffix("Hz") {
                            if n.starts_with(['+', '-']) {
                                PitchValue::HzDelta(number(n, "pitch").map_err(bad)?)
                            } else {
                                let hz = number(n, "pitch").map_err(bad)?;
                                if hz <= 0.0 {
                                    return Err(bad(format!("pitch `{v}` must be positive")));
                                }
                                PitchValue::Hz(hz)
                            }
                        } else {
                            return Err(bad(format!("pitch `{v}` is not x-low … x-high, a percentage, semitones (st) or Hz")));
                        })
                    }
                }
            }
            "range" => {
                a.range = match v {
                    "x-low" => Some(RangeValue::Percent(-60.0)),
                    "low" => Some(RangeValue::Percent(-30.0)),
                    "medium" => Some(RangeValue::Percent(0.0)),
                    "high" => Some(RangeValue::Percent(30.0)),
                    "x-high" => Some(RangeValue::Percent(60.0)),
                    "default" => None,
                    _ => {
                        Some(if let Some(n) = v.strip_suffix('%') {
                            RangeValue::Percent(number(n, "range").map_err(bad)?)
                        } else if let Some(n) = v.strip_suffix("st") {
                            if n.starts_with(['+', '-']) {
                                RangeValue::SemitonesDelta(number(n, "range").map_err(bad)?)
                            } else {
                                RangeValue::Semitones(number(n, "range").map_err(bad)?)
                            }
                        } else if let Some(n) = v.strip_suffix("Hz") {
                            if n.starts_with(['+', '-']) {
                                RangeValue::HzDelta(number(n, "range").map_err(bad)?)
                            } else {
                                RangeValue::Hz(number(n, "range").map_err(bad)?)
                            }
                        } else {
                            return Err(bad(format!("range `{v}` is not x-low … x-high, a percentage, semitones (st) or Hz")));
                        })
                    }
                }
            }
            "rate" => {
                a.rate = match v {
                    "x-slow" => Some(-50.0),
                    "slow" => Some(-25.0),
                    "medium" => Some(0.0),
                    "fast" => Some(25.0),
                    "x-fast" => Some(50.0),
                    "default" => None,
                    _ => {
                        let (n, pct) = match v.strip_suffix('%') {
                            Some(n) => (n, true),
                            None => (v, false),
                        };
                        let x = number(n, "rate").map_err(bad)?;
                        Some(if n.starts_with(['+', '-']) {
                            if pct {
                                x
                            } else {
                                return Err(bad(format!("rate `{v}`: a signed rate needs `%`")));
                            }
                        } else {
                            // SSML 1.1: a non-negative percentage or number is a multiple
                            // of the normal rate.
                            let factor = if pct { x / 100.0 } else { x };
                            if factor <= 0.0 {
                                return Err(bad(format!("rate `{v}` must be positive")));
                            }
                            (factor.clamp(0.1, 10.0) - 1.0) * 100.0
                        })
                    }
                }
            }
            "volume" => {
                a.volume = match v {
                    "silent" => Some(VolumeValue::Absolute(0.0)),
                    "x-soft" => Some(VolumeValue::Absolute(10.0)),
                    "soft" => Some(VolumeValue::Absolute(25.0)),
                    "medium" => Some(VolumeValue::Absolute(50.0)),
                    "loud" => Some(VolumeValue::Absolute(75.0)),
                    "x-loud" => Some(VolumeValue::Absolute(100.0)),
                    "default" => None,
                    _ => Some(if let Some(n) = v.strip_suffix("dB") {
                        let db = number(n, "volume").map_err(bad)?;
                        VolumeValue::Delta(50.0 * (10f64.powf(db / 20.0) - 1.0))
                    } else if let Some(n) = v.strip_suffix('%') {
                        VolumeValue::Delta(number(n, "volume").map_err(bad)?)
                    } else {
                        let x = number(v, "volume").map_err(bad)?;
                        if v.starts_with(['+', '-']) {
                            VolumeValue::Delta(x)
                        } else {
                            VolumeValue::Absolute(x.clamp(0.0, 100.0))
                        }
                    }),
                }
            }
            "duration" | "contour" => warnings.push(format!(
                "prosody {name}=\"{v}\" at {} is not supported and is ignored",
                e.position
            )),
            n if n.starts_with("xmlns") || n.contains(':') => {}
            other => warnings.push(format!(
                "unknown prosody attribute `{other}` at {} is ignored",
                e.position
            )),
        }
    }
    // Checked after the unit arithmetic (decibels, rates), so nothing infinite goes on.
    a.check().map_err(|m| err(e, format!("<prosody>: {m}")))?;
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emotion::{EmotionModel, EmotionPoint};
    use crate::speech::input::{parse as parse_input, InputFormat};

    fn ssml(s: &str) -> Result<Markup, SpeechError> {
        let model = EmotionModel::builtin().expect("model");
        parse_input(s, InputFormat::Ssml, &model.lexicon, &EmotionPoint::NEUTRAL)
    }

    #[test]
    fn elements_become_pieces() {
        let m = ssml(
            r#"<speak version="1.1" xmlns="http://www.w3.org/2001/10/synthesis" xml:lang="en-US">
               <p><s>You have <say-as interpret-as="cardinal">4</say-as> messages.</s>
               <s><prosody rate="slow" pitch="+10%">Slowly</prosody> <emphasis>now</emphasis>
               <phoneme alphabet="ipa" ph="təˈmeɪtoʊ">tomato</phoneme></s></p></speak>"#,
        )
        .expect("parses");
        let kinds: Vec<&str> = m
            .pieces
            .iter()
            .map(|p| match &p.piece {
                Piece::Text { .. } => "text",
                Piece::SayAs { .. } => "say-as",
                Piece::Phoneme { .. } => "phoneme",
                Piece::Break { .. } => "break",
                Piece::ParagraphEnd => "p",
                Piece::SentenceEnd => "s",
            })
            .filter(|k| *k != "text")
            .collect();
        assert_eq!(kinds, ["say-as", "s", "phoneme", "s", "p"]);
        let slow = m
            .pieces
            .iter()
            .find(|p| matches!(&p.piece, Piece::Text { text, .. } if text.contains("Slowly")))
            .expect("slow text");
        let s = crate::speech::settings::Settings::of(&slow.context.prosody);
        assert_eq!(s.rate, 75.0);
        let now = m
            .pieces
            .iter()
            .find(|p| matches!(&p.piece, Piece::Text { text, .. } if text.contains("now")))
            .expect("emphasis");
        assert_eq!(now.context.emphasis, Some(true));
    }

    #[test]
    fn errors_are_positioned() {
        let e = ssml(
            "<speak xmlns='http://www.w3.org/2001/10/synthesis'>\n<break time='fast'/></speak>",
        )
        .expect_err("bad time")
        .to_string();
        assert!(e.contains("line 2, column 1") && e.contains("unit"), "{e}");
        let e = ssml("<html/>").expect_err("not ssml").to_string();
        assert!(e.contains("<speak>"), "{e}");
        let e = ssml("<speak><prosody rate='+x%'>a</prosody></speak>")
            .expect_err("bad rate")
            .to_string();
        assert!(e.contains("rate"), "{e}");
    }

    #[test]
    fn rates_follow_ssml_1_1() {
        let rate = |v: &str| {
            let m = ssml(&format!("<speak><prosody rate='{v}'>a</prosody></speak>")).expect(v);
            crate::speech::settings::Settings::of(&m.pieces[0].context.prosody).rate
        };
        assert_eq!(rate("50%"), 50.0);
        assert_eq!(rate("+20%"), 120.0);
        assert_eq!(rate("2"), 200.0);
        assert_eq!(rate("x-fast"), 150.0);
    }
}
