//! Reading MaryXML back into a [`Document`], in SAMPA or ARPAbet, with less in it than the
//! writer writes.

use super::MARYXML_NS;
use crate::limits::MAX_SEGMENT_MS;
use crate::speech::alphabet;
use crate::speech::document::{
    Boundary, Document, Item, Mtu, Paragraph, Ph, Phrase, Punct, Sentence, SentenceKind, Syl, Word,
};
use crate::speech::error::SpeechError;
use crate::speech::phone::Phone;
use crate::speech::pronounce::G2pMethod;
use crate::speech::segment::F0Target;
use crate::speech::settings::{round2, ProsodyAttrs, SettingError};
use crate::speech::xml::{self, Element};
use std::sync::Arc;

fn err(e: &Element, message: String) -> SpeechError {
    SpeechError::Xml {
        format: "MaryXML",
        position: e.position,
        message,
    }
}

/// Which alphabet the document's `p` attributes use.
#[derive(Clone, Copy, PartialEq)]
enum PhoneSet {
    Sampa,
    Arpabet,
}

fn collect_p<'a>(e: &'a Element, out: &mut Vec<&'a str>) {
    if e.name == "ph" {
        if let Some(p) = e.attr("p") {
            out.push(p);
        }
    }
    for c in e.elements() {
        collect_p(c, out);
    }
}

/// A duration in ms: a finite number from 0 to [`MAX_SEGMENT_MS`] (what one segment of
/// speech may last).
fn duration_attr(e: &Element, what: &str, v: &str) -> Result<f64, SpeechError> {
    let shown = crate::limits::quote(v);
    let d = v
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x >= 0.0)
        .ok_or_else(|| err(e, format!("{what}=\"{shown}\" is not a number of ms")))?;
    if d > MAX_SEGMENT_MS {
        return Err(err(
            e,
            format!(
                "{what}=\"{shown}\" ms is longer than {} minutes, the limit of one segment of speech",
                MAX_SEGMENT_MS / 60_000.0
            ),
        ));
    }
    // Kept to the two decimals MaryXML writes, so that a document read, written and read
    // again has the same segments (a 1e-320 ms pause would otherwise be written as `0`).
    Ok(round2(d))
}

fn sampa_phone(s: &str) -> Option<Phone> {
    match s {
        "@" | "@r" => Some(if s == "@" { Phone::Ah } else { Phone::Er }),
        "AI" => Some(Phone::Ay),
        "_" => Some(Phone::Pau),
        _ => Phone::from_sampa(s),
    }
}

struct Reader {
    set: PhoneSet,
    warnings: Vec<String>,
    mtu_id: u32,
}

/// Reads a MaryXML document.
pub fn read(text: &str) -> Result<Document, SpeechError> {
    let root = xml::parse(text, "MaryXML")?;
    if root.name != "maryxml" {
        return Err(err(
            &root,
            format!(
                "the root element is <{}>; MaryXML documents start with <maryxml>",
                root.name
            ),
        ));
    }
    if root.ns.as_deref().is_some_and(|n| n != MARYXML_NS) {
        return Err(err(
            &root,
            format!(
                "<maryxml> is in namespace `{}`; MaryXML's is {MARYXML_NS}",
                root.ns.as_deref().unwrap_or("")
            ),
        ));
    }
    let mut ps = Vec::new();
    collect_p(&root, &mut ps);
    let set = if ps.iter().all(|p| sampa_phone(p).is_some()) {
        PhoneSet::Sampa
    } else if ps.iter().all(|p| p.parse::<Phone>().is_ok()) {
        PhoneSet::Arpabet
    } else {
        PhoneSet::Sampa
    };
    let mut r = Reader {
        set,
        warnings: Vec::new(),
        mtu_id: 0,
    };
    let mut doc = Document {
        lang: root.attr("xml:lang").unwrap_or("en-US").to_string(),
        ..Document::default()
    };
    let chain: Vec<ProsodyAttrs> = Vec::new();
    let mut loose = Paragraph::default();
    for e in root.elements() {
        match e.name.as_str() {
            "p" => {
                if !loose.sentences.is_empty() {
                    doc.paragraphs.push(std::mem::take(&mut loose));
                }
                let mut para = Paragraph::default();
                r.container(e, &chain, &mut para)?;
                doc.paragraphs.push(para);
            }
            _ => r.container_child(e, &chain, &mut loose)?,
        }
    }
    if !loose.sentences.is_empty() {
        doc.paragraphs.push(loose);
    }
    doc.warnings = r.warnings;
    Ok(doc)
}

impl Reader {
    fn prosody_attrs(&mut self, e: &Element) -> Result<ProsodyAttrs, SpeechError> {
        let mut a = ProsodyAttrs::default();
        for (k, v) in &e.attrs {
            if k.starts_with("xmlns") {
                continue;
            }
            match a.set(k, v) {
                Ok(()) => {}
                Err(m @ SettingError::Unknown { .. }) => {
                    self.warnings
                        .push(format!("{m} at {} is ignored", e.position));
                }
                Err(m) => {
                    return Err(err(
                        e,
                        format!("prosody {k}=\"{}\": {m}", crate::limits::quote(v)),
                    ));
                }
            }
        }
        Ok(a)
    }

    /// Paragraph content: sentences, possibly inside prosody or voice elements.
    fn container(
        &mut self,
        e: &Element,
        chain: &[ProsodyAttrs],
        para: &mut Paragraph,
    ) -> Result<(), SpeechError> {
        for c in e.elements() {
            self.container_child(c, chain, para)?;
        }
        Ok(())
    }

    fn container_child(
        &mut self,
        c: &Element,
        chain: &[ProsodyAttrs],
        para: &mut Paragraph,
    ) -> Result<(), SpeechError> {
        match c.name.as_str() {
            "s" => {
                let mut s = Sentence::new(SentenceKind::Statement);
                let mut phrase = Phrase::default();
                self.sentence_content(c, chain, &mut s, &mut phrase)?;
                if !phrase.items.is_empty() || phrase.boundary.is_some() {
                    s.phrases.push(phrase);
                }
                s.kind = sentence_kind(&s);
                para.sentences.push(s);
            }
            "prosody" => {
                let mut inner = chain.to_vec();
                inner.push(self.prosody_attrs(c)?);
                self.container(c, &inner, para)?;
            }
            "voice" | "p" | "div" => self.container(c, chain, para)?,
            other => {
                self.warnings.push(format!(
                    "<{other}> at {} is not expected here; ignored",
                    c.position
                ));
            }
        }
        Ok(())
    }

    /// Sentence content: phrases, or tokens and boundaries directly (an implicit phrase).
    fn sentence_content(
        &mut self,
        e: &Element,
        chain: &[ProsodyAttrs],
        s: &mut Sentence,
        phrase: &mut Phrase,
    ) -> Result<(), SpeechError> {
        for c in e.elements() {
            match c.name.as_str() {
                "phrase" => {
                    if !phrase.items.is_empty() {
                        s.phrases.push(std::mem::take(phrase));
                    }
                    let mut p = Phrase::default();
                    self.phrase_content(c, chain, &mut p, None)?;
                    // The last boundary of a phrase ends it.
                    if p.boundary.is_none() {
                        if let Some(Item::Break(_)) = p.items.last() {
                            if let Some(Item::Break(b)) = p.items.pop() {
                                p.boundary = Some(b);
                            }
                        }
                    }
                    s.phrases.push(p);
                }
                "prosody" => {
                    let mut inner = chain.to_vec();
                    inner.push(self.prosody_attrs(c)?);
                    self.sentence_content(c, &inner, s, phrase)?;
                }
                "voice" => self.sentence_content(c, chain, s, phrase)?,
                "t" | "mtu" => self.phrase_item(c, chain, phrase, None)?,
                "boundary" => {
                    let b = self.boundary(c)?;
                    if b.breakindex >= 3 && !phrase.items.is_empty() {
                        phrase.boundary = Some(b);
                        s.phrases.push(std::mem::take(phrase));
                    } else {
                        phrase.items.push(Item::Break(b));
                    }
                }
                other => self.warnings.push(format!(
                    "<{other}> at {} is not expected in a sentence; ignored",
                    c.position
                )),
            }
        }
        Ok(())
    }

    fn phrase_content(
        &mut self,
        e: &Element,
        chain: &[ProsodyAttrs],
        p: &mut Phrase,
        mtu: Option<&Mtu>,
    ) -> Result<(), SpeechError> {
        let kids: Vec<&Element> = e.elements().collect();
        for (i, c) in kids.iter().enumerate() {
            if c.name == "boundary" && i + 1 == kids.len() && e.name == "phrase" {
                p.boundary = Some(self.boundary(c)?);
                continue;
            }
            self.phrase_item(c, chain, p, mtu)?;
        }
        Ok(())
    }

    fn phrase_item(
        &mut self,
        c: &Element,
        chain: &[ProsodyAttrs],
        p: &mut Phrase,
        mtu: Option<&Mtu>,
    ) -> Result<(), SpeechError> {
        match c.name.as_str() {
            "t" => {
                if let Some(item) = self.token(c, chain, mtu)? {
                    p.items.push(item);
                }
            }
            "boundary" => {
                let b = self.boundary(c)?;
                p.items.push(Item::Break(b));
            }
            "mtu" => {
                self.mtu_id += 1;
                let m = Mtu {
                    id: self.mtu_id,
                    orig: Arc::from(c.attr("orig").unwrap_or("")),
                };
                for k in c.elements() {
                    self.phrase_item(k, chain, p, Some(&m))?;
                }
            }
            "prosody" => {
                let mut inner = chain.to_vec();
                inner.push(self.prosody_attrs(c)?);
                for k in c.elements() {
                    self.phrase_item(k, &inner, p, mtu)?;
                }
            }
            "voice" => {
                for k in c.elements() {
                    self.phrase_item(k, chain, p, mtu)?;
                }
            }
            other => self.warnings.push(format!(
                "<{other}> at {} is not expected in a phrase; ignored",
                c.position
            )),
        }
        Ok(())
    }

    fn boundary(&mut self, c: &Element) -> Result<Boundary, SpeechError> {
        let bi = match c.attr("breakindex") {
            Some(v) => v
                .trim()
                .parse::<u8>()
                .ok()
                .filter(|b| (1..=6).contains(b))
                .ok_or_else(|| err(c, format!("breakindex `{v}` is not 1-6")))?,
            None => 3,
        };
        let duration_ms = match c.attr("duration") {
            Some(v) => Some(duration_attr(c, "boundary duration", v)?),
            None => None,
        };
        Ok(Boundary {
            breakindex: bi,
            tone: c.attr("tone").map(str::to_string),
            duration_ms,
        })
    }

    fn phone(&self, e: &Element, p: &str) -> Result<Phone, SpeechError> {
        let found = match self.set {
            PhoneSet::Sampa => sampa_phone(p).or_else(|| p.parse().ok()),
            PhoneSet::Arpabet => p.parse().ok(),
        };
        found.ok_or_else(|| err(e, format!("unknown phone `{p}`; MaryXML phones are MARY's SAMPA (A, {{, V, …) or ARPAbet (aa, ae, …)")))
    }

    fn token(
        &mut self,
        c: &Element,
        chain: &[ProsodyAttrs],
        mtu: Option<&Mtu>,
    ) -> Result<Option<Item>, SpeechError> {
        let text = c.own_text().trim().to_string();
        let syl_elements: Vec<&Element> = c.elements().filter(|k| k.name == "syllable").collect();
        let ph_attr = c.attr("ph");
        if syl_elements.is_empty()
            && ph_attr.is_none()
            && !text.is_empty()
            && !text.chars().any(|ch| ch.is_alphanumeric())
        {
            return Ok(Some(Item::Punct(Punct { text })));
        }
        let mut syllables = Vec::new();
        for s in &syl_elements {
            let stress = match s.attr("stress") {
                Some(v) => v
                    .trim()
                    .parse::<u8>()
                    .ok()
                    .filter(|x| *x <= 2)
                    .ok_or_else(|| err(s, format!("stress `{v}` is not 0, 1 or 2")))?,
                None => 0,
            };
            let mut phones = Vec::new();
            for ph in s.elements().filter(|k| k.name == "ph") {
                let p = ph
                    .attr("p")
                    .ok_or_else(|| err(ph, "<ph> needs a p attribute".into()))?;
                let phone = self.phone(ph, p)?;
                let duration_ms = match ph.attr("d") {
                    Some(d) => duration_attr(ph, "d", d)?,
                    None => 0.0,
                };
                let f0 = match ph.attr("f0") {
                    Some(f) => parse_f0(f).map_err(|m| err(ph, m))?,
                    None => Vec::new(),
                };
                phones.push(Ph {
                    phone,
                    duration_ms,
                    f0,
                });
            }
            syllables.push(Syl {
                stress,
                accent: s.attr("accent").map(str::to_string),
                phones,
            });
        }
        if syllables.is_empty() {
            if let Some(ph) = ph_attr {
                syllables = transcription(ph).map_err(|e| err(c, e.to_string()))?;
            }
        }
        let g2p = c.attr("g2p_method").map_or(
            if syllables.is_empty() {
                G2pMethod::Rules
            } else {
                G2pMethod::Markup
            },
            G2pMethod::from_name,
        );
        Ok(Some(Item::Word(Word {
            text,
            pos: c.attr("pos").unwrap_or("NN").to_string(),
            accent: c.attr("accent").map(str::to_string),
            syllables,
            g2p,
            prosody: Arc::new(chain.to_vec()),
            mtu: mtu.cloned(),
            emphasis: None,
        })))
    }
}

/// A `t` element's `ph` transcription (SAMPA with `'`, `,` and `-`; phones may be
/// space-separated as MARY 5 writes them) as syllables.
pub fn transcription(ph: &str) -> Result<Vec<Syl>, SpeechError> {
    let mut out = Vec::new();
    for part in ph.split('-') {
        let part = part.trim();
        if part.is_empty() {
            continue;
        }
        let (stress, body) = if let Some(b) = part.strip_prefix('\'') {
            (1, b)
        } else if let Some(b) = part.strip_prefix(',') {
            (2, b)
        } else {
            (0, part)
        };
        let phones: Vec<Phone> = if body.contains(' ') {
            body.split_whitespace()
                .map(|s| {
                    sampa_phone(s).ok_or_else(|| {
                        SpeechError::BadValue(format!("unknown SAMPA phone `{s}` in ph=\"{ph}\""))
                    })
                })
                .collect::<Result<_, _>>()?
        } else {
            alphabet::parse(body, alphabet::Alphabet::Sampa)?
                .into_iter()
                .flatten()
                .map(|p| p.phone)
                .collect()
        };
        out.push(Syl {
            stress,
            accent: None,
            phones: phones.into_iter().map(Ph::new).collect(),
        });
    }
    Ok(out)
}

/// Parses `f0="(0,221) (50,232)"`.
pub fn parse_f0(s: &str) -> Result<Vec<F0Target>, String> {
    let mut out = Vec::new();
    let shown = crate::limits::quote(s);
    for part in s.split(')') {
        let part = part.trim();
        if part.is_empty() {
            continue;
        }
        let inner = part
            .strip_prefix('(')
            .ok_or_else(|| format!("f0=\"{shown}\": targets are written (percent,Hz)"))?;
        let (a, b) = inner
            .split_once(',')
            .ok_or_else(|| format!("f0=\"{shown}\": targets are written (percent,Hz)"))?;
        let percent: f32 = a.trim().parse().map_err(|_| {
            format!(
                "f0=\"{shown}\": `{}` is not a percentage",
                crate::limits::quote(a)
            )
        })?;
        let hz: f32 = b.trim().parse().map_err(|_| {
            format!(
                "f0=\"{shown}\": `{}` is not a frequency",
                crate::limits::quote(b)
            )
        })?;
        if !((0.0..=100.0).contains(&percent) && hz.is_finite() && hz > 0.0) {
            return Err(format!(
                "f0=\"{shown}\": percent must be 0-100 and Hz positive"
            ));
        }
        out.push(F0Target { percent, hz });
    }
    Ok(out)
}

fn sentence_kind(s: &Sentence) -> SentenceKind {
    let mut last: Option<&str> = None;
    for p in &s.phrases {
        for i in &p.items {
            match i {
                Item::Punct(pu) if !SentenceKind::looks_past(&pu.text) => last = Some(&pu.text),
                Item::Word(_) => last = Some(""),
                _ => {}
            }
        }
    }
    let first = s.words().next().map(|w| w.text.as_str());
    SentenceKind::from_ending(last, first)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_example_reads() {
        // REFERENCE §6's example of MARY's acoustic-parameters stage.
        let text = r#"<maryxml xmlns="http://mary.dfki.de/2002/MaryXML" version="0.4" xml:lang="en-US">
<p><s><prosody pitch="+27%" range="5.4st" rate="+20%" accent-prominence="+10%"><phrase>
 <t accent="H*" pos="UH" ph="'wEl-k@m">Welcome
  <syllable accent="H*" ph="wEl" stress="1">
   <ph p="w" d="61" end="61" f0="(0,221)"/><ph p="E" d="120" end="182" f0="(50,232)"/>
   <ph p="l" d="102" end="284"/></syllable>
  <syllable ph="k@m"><ph p="k" d="96" end="380"/>
   <ph p="@" d="59" end="440" f0="(50,176)"/><ph p="m" d="104" end="544" f0="(100,156)"/></syllable>
 </t><boundary breakindex="4" tone="L-L%" duration="200"/>
</phrase></prosody></s></p></maryxml>"#;
        let doc = read(text).expect("reads");
        let segs = doc.segments();
        assert_eq!(segs.len(), 7);
        // The example's own `end` values drift (61 + 120 is not 182); times follow `d`.
        assert_eq!(segs[5].end_ms(), 542.0);
        assert_eq!(segs[6].phone, Phone::Pau);
        assert_eq!(segs[6].duration_ms, 200.0);
        assert_eq!(segs[1].f0[0].hz, 232.0);
        assert!(segs[1].accented && segs[1].stress == 1);
        let w = doc.words().next().expect("word");
        assert_eq!(w.text, "Welcome");
        assert_eq!(
            crate::speech::settings::Settings::of(&w.prosody).rate,
            120.0
        );
    }

    #[test]
    fn malformed_documents_are_clear_errors() {
        let e =
            read("<maryxml><p><s><t><syllable><ph p='Q' d='5'/></syllable></t></s></p></maryxml>")
                .expect_err("phone")
                .to_string();
        assert!(
            e.contains("unknown phone `Q`") && e.contains("line 1"),
            "{e}"
        );
        let e = read(
            "<maryxml>\n<p><s><t><syllable><ph p='A' d='-5'/></syllable></t></s></p></maryxml>",
        )
        .expect_err("d")
        .to_string();
        assert!(e.contains("line 2") && e.contains("d=\"-5\""), "{e}");
        assert!(read("<speak/>").is_err());
        assert!(read("<maryxml><p><s><boundary breakindex='9'/></s></p></maryxml>").is_err());
        assert!(parse_f0("(50 232)").is_err());
        assert_eq!(parse_f0("(0,221) (50,232)").expect("f0").len(), 2);
    }

    #[test]
    fn arpabet_documents_and_transcriptions() {
        let doc = read("<maryxml><p><s><t>hi<syllable stress='1'><ph p='hh' d='50'/><ph p='ay' d='100'/></syllable></t></s></p></maryxml>")
            .expect("arpabet");
        let segs = doc.segments();
        assert_eq!((segs[0].phone, segs[1].phone), (Phone::Hh, Phone::Ay));
        let syls = transcription("h @ - ' l @U").expect("spaced");
        assert_eq!(syls.len(), 2);
        assert_eq!(syls[1].stress, 1);
        assert_eq!(
            syls[1].phones.iter().map(|p| p.phone).collect::<Vec<_>>(),
            [Phone::L, Phone::Ow]
        );
        let syls = transcription("t@-'mEI-t@U").expect("sampa");
        assert_eq!(syls.len(), 3);
    }
}
