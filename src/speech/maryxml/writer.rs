//! Writing MaryXML: a [`Document`] as the text MARY writes.

use super::{MARYXML_NS, MARYXML_VERSION};
use crate::speech::document::{
    Boundary, Document, Item, Phrase, ProsodyChain, Sentence, Syl, Word,
};
use crate::speech::error::SpeechError;
use crate::speech::phone::Phone;
use crate::speech::segment::F0Target;
use crate::speech::settings::{fmt_num, ProsodyAttrs};
use quick_xml::events::attributes::Attribute;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::name::QName;
use quick_xml::Writer;
use std::borrow::Cow;
use std::sync::Arc;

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
