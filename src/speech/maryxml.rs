//! MaryXML (version 0.4, namespace `http://mary.dfki.de/2002/MaryXML`) written with
//! quick-xml, and read back into the same types, so a user can edit a document and have it
//! spoken.
//!
//! Structure: `maryxml > p > s > prosody* > phrase > prosody* > [mtu] > t > syllable > ph`,
//! with `boundary` elements inside phrases (the last one ends the phrase). Phones are written
//! in MARY's SAMPA for American English (`p="EI"`, schwa `@`; stress marks `'` and `,` and
//! syllable separators `-` in the `ph` transcriptions of `t` and `syllable`). Every `ph` has
//! `d` (ms) and `end` (ms from the start of the document) and, where there are targets, `f0`
//! as `(percent,Hz)` pairs. The `prosody` element that realises an emotion carries MARY's
//! attributes computed from it plus our `emotion="a=…,e=…,p=…"` attribute, so a read document
//! knows which emotion is in force.
//!
//! The reader accepts phones in SAMPA or ARPAbet (decided per document: SAMPA when every
//! symbol is SAMPA), recomputes `end` from `d`, and accepts documents with less in them (no
//! `phrase`, `t` with only a `ph` transcription, `ph` without `d`):
//! [`crate::speech::frontend::Frontend::complete`] fills in what is missing.
//!
//! ```
//! use talking_head::emotion::EmotionPoint;
//! use talking_head::speech::{frontend::process, input::InputFormat, maryxml, voice::VoiceProsody};
//! let voice = VoiceProsody::builtin("kal").unwrap();
//! let doc = process("Welcome!", InputFormat::Text, &EmotionPoint::NEUTRAL, &voice).unwrap();
//! let xml = maryxml::write(&doc).unwrap();
//! assert!(xml.contains("<t ph=\"'wEl-k@m\""));
//! let back = maryxml::read(&xml).unwrap();
//! assert_eq!(maryxml::write(&back).unwrap(), xml);
//! assert_eq!(back.segments(), doc.segments());
//! ```

use super::alphabet;
use super::document::{
    Boundary, Document, Item, Mtu, Paragraph, Ph, Phrase, ProsodyChain, Punct, Sentence,
    SentenceKind, Syl, Word,
};
use super::error::SpeechError;
use super::phone::Phone;
use super::pronounce::G2pMethod;
use super::segment::F0Target;
use super::settings::{fmt_num, round2, ProsodyAttrs, SettingError};
use super::xml::{self, Element};
use crate::limits::MAX_SEGMENT_MS;
use quick_xml::events::attributes::Attribute;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::name::QName;
use quick_xml::Writer;
use std::borrow::Cow;
use std::sync::Arc;

/// The MaryXML namespace.
pub const MARYXML_NS: &str = "http://mary.dfki.de/2002/MaryXML";
/// The version written.
pub const MARYXML_VERSION: &str = "0.4";

// ---------------------------------------------------------------------------------------
// Writing

/// The SAMPA symbol of a phone in a syllable (unstressed ah is the schwa `@`).
pub fn sampa(phone: Phone, stress: u8) -> &'static str {
    if phone == Phone::Ah && stress == 0 {
        "@"
    } else {
        phone.sampa()
    }
}

fn syllable_ph(s: &Syl) -> String {
    s.phones.iter().map(|p| sampa(p.phone, s.stress)).collect()
}

fn word_ph(w: &Word) -> String {
    w.syllables
        .iter()
        .map(|s| {
            let mark = match s.stress {
                1 => "'",
                2 => ",",
                _ => "",
            };
            format!("{mark}{}", syllable_ph(s))
        })
        .collect::<Vec<_>>()
        .join("-")
}

fn fmt_f0(f0: &[F0Target]) -> String {
    f0.iter()
        .map(|t| {
            format!(
                "({},{})",
                fmt_num(f64::from(t.percent)),
                fmt_num(f64::from(t.hz))
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

struct Out {
    w: Writer<Vec<u8>>,
    t: f64,
    /// The first value that could not be written (not finite).
    error: Option<SpeechError>,
}

/// Escapes an attribute value for double quotes: only `&`, `<` and `"` (so SAMPA's `'` stays
/// readable).
fn escape_attr(v: &str) -> String {
    v.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('"', "&quot;")
}

fn element<'a>(name: &'a str, attrs: &[(&str, String)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute(Attribute {
            key: QName(k),
            value: Cow::Owned(escape_attr(v)),
        });
    }
    e
}

impl Out {
    fn start(&mut self, name: &str, attrs: &[(&str, String)]) {
        // Writing into a Vec cannot fail.
        let _ = self.w.write_event(Event::Start(element(name, attrs)));
    }

    fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        let _ = self.w.write_event(Event::Empty(element(name, attrs)));
    }

    fn end(&mut self, name: &str) {
        let _ = self.w.write_event(Event::End(BytesEnd::new(name)));
    }

    fn text(&mut self, s: &str) {
        // Only `&`, `<` and `>` need escaping in text; apostrophes stay readable.
        let escaped = s
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let _ = self
            .w
            .write_event(Event::Text(BytesText::from_escaped(escaped)));
    }

    /// `x` written as MaryXML writes numbers, or, when it is not finite, the writer's error
    /// noted (the first one is returned by [`write`]).
    fn num(&mut self, x: f64, what: impl FnOnce() -> String) -> String {
        if !x.is_finite() && self.error.is_none() {
            self.error = Some(SpeechError::NotFinite {
                what: what(),
                value: x,
            });
        }
        fmt_num(x)
    }

    fn open_prosody(&mut self, a: &ProsodyAttrs) {
        if let Some((name, value)) = a.first_non_finite() {
            if self.error.is_none() {
                self.error = Some(SpeechError::NotFinite {
                    what: format!("the prosody attribute `{name}`"),
                    value,
                });
            }
        }
        let attrs = a.to_attributes();
        self.start("prosody", &attrs);
    }

    fn boundary(&mut self, b: &Boundary) {
        let mut attrs = vec![("breakindex", b.breakindex.to_string())];
        if let Some(t) = &b.tone {
            attrs.push(("tone", t.clone()));
        }
        if let Some(d) = b.duration_ms {
            let text = self.num(d, || "a boundary's duration".into());
            attrs.push(("duration", text));
            self.t += d;
        }
        self.empty("boundary", &attrs);
    }

    fn word(&mut self, w: &Word) {
        let mut attrs = Vec::new();
        if !w.syllables.is_empty() {
            attrs.push(("ph", word_ph(w)));
        }
        attrs.push(("pos", w.pos.clone()));
        if let Some(a) = &w.accent {
            attrs.push(("accent", a.clone()));
        }
        attrs.push(("g2p_method", w.g2p.name().to_string()));
        self.start("t", &attrs);
        self.text(&w.text);
        for s in &w.syllables {
            let mut sa = vec![("ph", syllable_ph(s))];
            if s.stress > 0 {
                sa.push(("stress", s.stress.to_string()));
            }
            if let Some(a) = &s.accent {
                sa.push(("accent", a.clone()));
            }
            self.start("syllable", &sa);
            for p in &s.phones {
                self.t += p.duration_ms;
                let phone =
                    || format!("phone `{}` of `{}`", p.phone, crate::limits::quote(&w.text));
                let d = self.num(p.duration_ms, || format!("the duration of {}", phone()));
                let end = self.num(self.t, || format!("the end time of {}", phone()));
                let mut pa = vec![
                    ("p", sampa(p.phone, s.stress).to_string()),
                    ("d", d),
                    ("end", end),
                ];
                if let Some(bad) =
                    p.f0.iter()
                        .flat_map(|t| [f64::from(t.percent), f64::from(t.hz)])
                        .find(|x| !x.is_finite())
                {
                    self.num(bad, || format!("a pitch target of {}", phone()));
                }
                if !p.f0.is_empty() {
                    pa.push(("f0", fmt_f0(&p.f0)));
                }
                self.empty("ph", &pa);
            }
            self.end("syllable");
        }
        self.end("t");
    }
}

fn common_len(a: &[ProsodyAttrs], b: &[ProsodyAttrs]) -> usize {
    a.iter().zip(b).take_while(|(x, y)| x == y).count()
}

/// The chain of a phrase: the longest prefix common to its words (empty for none).
fn phrase_chain(p: &Phrase) -> Option<ProsodyChain> {
    let mut words = p.words();
    let first = words.next()?;
    let mut n = first.prosody.len();
    for w in words {
        n = n.min(common_len(&first.prosody, &w.prosody));
    }
    Some(Arc::new(first.prosody[..n].to_vec()))
}

/// Writes a document as MaryXML. A value that is not a finite number (a duration, a pitch
/// target, a prosody setting) is refused with [`SpeechError::NotFinite`], so every document
/// written reads back.
pub fn write(doc: &Document) -> Result<String, SpeechError> {
    let mut out = Out {
        w: Writer::new_with_indent(Vec::new(), b' ', 1),
        t: 0.0,
        error: None,
    };
    let _ = out
        .w
        .write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    out.start(
        "maryxml",
        &[
            ("xmlns", MARYXML_NS.to_string()),
            ("version", MARYXML_VERSION.to_string()),
            ("xml:lang", doc.lang.clone()),
        ],
    );
    for p in &doc.paragraphs {
        out.start("p", &[]);
        for s in &p.sentences {
            write_sentence(&mut out, s);
        }
        out.end("p");
    }
    out.end("maryxml");
    if let Some(e) = out.error {
        return Err(e);
    }
    let mut s = String::from_utf8_lossy(&out.w.into_inner()).into_owned();
    s.push('\n');
    Ok(s)
}

fn write_sentence(out: &mut Out, s: &Sentence) {
    out.start("s", &[]);
    let chains: Vec<Option<ProsodyChain>> = s.phrases.iter().map(phrase_chain).collect();
    // Sentence level: what every phrase shares.
    let mut level0: Option<Vec<ProsodyAttrs>> = None;
    for c in chains.iter().flatten() {
        level0 = Some(match level0 {
            None => c.to_vec(),
            Some(l) => {
                let n = common_len(&l, c);
                l[..n].to_vec()
            }
        });
    }
    let level0 = level0.unwrap_or_default();
    for a in &level0 {
        out.open_prosody(a);
    }
    // Phrase level: consecutive phrases with the same extra elements share wrappers.
    let mut open: Vec<ProsodyAttrs> = Vec::new();
    for (phrase, chain) in s.phrases.iter().zip(&chains) {
        let extra: Vec<ProsodyAttrs> = match chain {
            Some(c) => c[level0.len().min(c.len())..].to_vec(),
            None => open.clone(),
        };
        let keep = common_len(&open, &extra);
        for _ in keep..open.len() {
            out.end("prosody");
        }
        open.truncate(keep);
        for a in &extra[keep..] {
            out.open_prosody(a);
            open.push(a.clone());
        }
        let prefix_len = level0.len() + open.len();
        write_phrase(out, phrase, prefix_len);
    }
    for _ in 0..open.len() {
        out.end("prosody");
    }
    for _ in 0..level0.len() {
        out.end("prosody");
    }
    out.end("s");
}

fn write_phrase(out: &mut Out, p: &Phrase, prefix_len: usize) {
    out.start("phrase", &[]);
    // The extra prosody of each item: words their own; punctuation and breaks that of the
    // word before when the word after shares it.
    let extras: Vec<Option<&[ProsodyAttrs]>> = p
        .items
        .iter()
        .map(|i| match i {
            Item::Word(w) => Some(&w.prosody[prefix_len.min(w.prosody.len())..]),
            _ => None,
        })
        .collect();
    let mut open: Vec<ProsodyAttrs> = Vec::new();
    let mut mtu: Option<u32> = None;
    for (k, item) in p.items.iter().enumerate() {
        let want: Vec<ProsodyAttrs> = match extras[k] {
            Some(e) => e.to_vec(),
            None => {
                let next = extras[k + 1..].iter().flatten().next();
                match next {
                    Some(n) => {
                        let keep = common_len(&open, n);
                        open[..keep].to_vec()
                    }
                    None => Vec::new(),
                }
            }
        };
        let item_mtu = match item {
            Item::Word(w) => w.mtu.as_ref(),
            _ => None,
        };
        let keep = common_len(&open, &want);
        if mtu.is_some() && (item_mtu.map(|m| m.id) != mtu || keep < open.len()) {
            out.end("mtu");
            mtu = None;
        }
        for _ in keep..open.len() {
            out.end("prosody");
        }
        open.truncate(keep);
        for a in &want[keep..] {
            out.open_prosody(a);
            open.push(a.clone());
        }
        if let Some(m) = item_mtu {
            if mtu != Some(m.id) {
                out.start("mtu", &[("orig", m.orig.to_string())]);
                mtu = Some(m.id);
            }
        }
        match item {
            Item::Word(w) => out.word(w),
            Item::Punct(pu) => {
                out.start("t", &[("pos", punct_pos(&pu.text).to_string())]);
                out.text(&pu.text);
                out.end("t");
            }
            Item::Break(b) => out.boundary(b),
        }
    }
    if mtu.is_some() {
        out.end("mtu");
    }
    for _ in 0..open.len() {
        out.end("prosody");
    }
    if let Some(b) = &p.boundary {
        out.boundary(b);
    }
    out.end("phrase");
}

fn punct_pos(p: &str) -> &'static str {
    match p {
        "." | "!" | "?" => ".",
        "," => ",",
        ":" | ";" | "..." | "—" => ":",
        "(" | "[" => "(",
        ")" | "]" => ")",
        "\"" | "'" => "''",
        _ => "SYM",
    }
}

// ---------------------------------------------------------------------------------------
// Reading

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
        assert_eq!(super::super::settings::Settings::of(&w.prosody).rate, 120.0);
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
