//! A small element tree over quick-xml, shared by the SSML, EmotionML and MaryXML readers:
//! namespaces resolved, entities and character references expanded, and every problem
//! reported with its line and column.
//!
//! Main types: [`Element`], [`Node`]; entry point [`parse`].
//!
//! ```
//! use talking_head::speech::xml::{parse, Node};
//! let root = parse("<a xmlns='urn:x'><b k='v'>hi &amp; bye</b></a>", "test").unwrap();
//! assert_eq!(root.name, "a");
//! assert_eq!(root.ns.as_deref(), Some("urn:x"));
//! let b = root.elements().next().unwrap();
//! assert_eq!(b.attr("k"), Some("v"));
//! assert_eq!(b.text(), "hi & bye");
//! let err = parse("<a>\n <b></a>", "test").unwrap_err().to_string();
//! assert!(err.contains("line 2"), "{err}");
//! ```

use super::error::{PositionCursor, SpeechError, XmlPosition};
use crate::limits::MAX_NESTING_DEPTH;
use quick_xml::events::Event;
use quick_xml::reader::Reader;

/// The XML namespace (for `xml:lang`).
pub const XML_NS: &str = "http://www.w3.org/XML/1998/namespace";

/// A node of the tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// An element.
    Element(Element),
    /// Text (entities expanded), with the byte offset where it starts.
    Text(String, usize),
}

/// An element with its resolved namespace, attributes and children.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Local name (without prefix).
    pub name: String,
    /// The namespace the name is in, if any.
    pub ns: Option<String>,
    /// Attributes as written (qualified names such as `xml:lang`), values unescaped.
    pub attrs: Vec<(String, String)>,
    /// Children in document order.
    pub children: Vec<Node>,
    /// Byte offset of the start tag.
    pub offset: usize,
    /// Line and column of the start tag.
    pub position: XmlPosition,
}

impl Element {
    /// An attribute's value by qualified name (`ph`, `xml:lang`).
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The child elements.
    pub fn elements(&self) -> impl Iterator<Item = &Element> {
        self.children.iter().filter_map(|n| match n {
            Node::Element(e) => Some(e),
            Node::Text(..) => None,
        })
    }

    /// All text inside the element, concatenated (descendants included).
    pub fn text(&self) -> String {
        let mut s = String::new();
        fn walk(e: &Element, s: &mut String) {
            for c in &e.children {
                match c {
                    Node::Text(t, _) => s.push_str(t),
                    Node::Element(e) => walk(e, s),
                }
            }
        }
        walk(self, &mut s);
        s
    }

    /// The text directly inside the element (child elements skipped).
    pub fn own_text(&self) -> String {
        self.children
            .iter()
            .filter_map(|n| match n {
                Node::Text(t, _) => Some(t.as_str()),
                Node::Element(_) => None,
            })
            .collect()
    }
}

struct Scope {
    /// `(prefix, uri)` declared on this element; empty prefix is the default namespace.
    decls: Vec<(String, String)>,
}

fn resolve<'a>(scopes: &'a [Scope], prefix: &str) -> Option<&'a str> {
    if prefix == "xml" {
        return Some(XML_NS);
    }
    scopes
        .iter()
        .rev()
        .flat_map(|s| s.decls.iter().rev())
        .find(|(p, _)| p == prefix)
        .map(|(_, u)| u.as_str())
        .filter(|u| !u.is_empty())
}

fn predefined(name: &str) -> Option<&'static str> {
    Some(match name {
        "amp" => "&",
        "lt" => "<",
        "gt" => ">",
        "quot" => "\"",
        "apos" => "'",
        _ => return None,
    })
}

/// Expands entity and character references inside an attribute value.
fn unescape_attr(raw: &str) -> Result<String, String> {
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let end = after.find(';').ok_or_else(|| {
            "an `&` in an attribute value must start a reference such as `&amp;`".to_string()
        })?;
        let name = &after[..end];
        if let Some(num) = name.strip_prefix('#') {
            let code = match num.strip_prefix('x').or_else(|| num.strip_prefix('X')) {
                Some(h) => u32::from_str_radix(h, 16),
                None => num.parse::<u32>(),
            }
            .map_err(|_| format!("bad character reference `&{name};`"))?;
            let c = char::from_u32(code)
                .filter(|&c| c != '\0')
                .ok_or_else(|| format!("bad character reference `&{name};`"))?;
            out.push(c);
        } else if let Some(s) = predefined(name) {
            out.push_str(s);
        } else {
            return Err(format!("unknown entity `&{name};`"));
        }
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    // Attribute-value normalisation: tabs and newlines become spaces.
    Ok(out.replace(['\t', '\n', '\r'], " "))
}

/// Parses a whole document into its root element. Elements nested deeper than
/// [`MAX_NESTING_DEPTH`] are refused (so no walk over the tree can exhaust the stack).
pub fn parse(text: &str, format: &'static str) -> Result<Element, SpeechError> {
    let err_at = |offset: usize, message: String| SpeechError::Xml {
        format,
        position: XmlPosition::of(text, offset),
        message,
    };
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    reader.config_mut().trim_text(false);

    let mut stack: Vec<Element> = Vec::new();
    let mut scopes: Vec<Scope> = Vec::new();
    let mut root: Option<Element> = None;
    let mut positions = PositionCursor::new(text);

    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => {
                let at = reader.error_position() as usize;
                let msg = e.to_string();
                return Err(err_at(at, msg));
            }
        };
        // The event's text starts after any whitespace the reader skipped; point at the `<`.
        let start = text[before..]
            .find(|c: char| !c.is_whitespace())
            .map_or(before, |i| before + i);
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(event, Event::Empty(_));
                if root.is_some() && stack.is_empty() {
                    return Err(err_at(
                        start,
                        "a document has one root element; found another after it".into(),
                    ));
                }
                if stack.len() >= MAX_NESTING_DEPTH {
                    return Err(err_at(
                        start,
                        format!(
                            "elements are nested more than {MAX_NESTING_DEPTH} deep, the limit of markup"
                        ),
                    ));
                }
                let qname = e.name().0.to_string();
                let mut attrs: Vec<(String, String)> = Vec::new();
                let mut decls = Vec::new();
                for a in e.attributes() {
                    let a = a.map_err(|ae| err_at(start, format!("in <{qname}>: {ae}")))?;
                    let key = a.key.0.to_string();
                    let value = unescape_attr(&a.value).map_err(|m| {
                        err_at(start, format!("in <{qname}> attribute `{key}`: {m}"))
                    })?;
                    if key == "xmlns" {
                        decls.push((String::new(), value.clone()));
                    } else if let Some(p) = key.strip_prefix("xmlns:") {
                        decls.push((p.to_string(), value.clone()));
                    }
                    attrs.push((key, value));
                }
                scopes.push(Scope { decls });
                let (prefix, local) = match qname.split_once(':') {
                    Some((p, l)) => (p, l),
                    None => ("", qname.as_str()),
                };
                let ns = resolve(&scopes, prefix).map(str::to_string);
                if !prefix.is_empty() && ns.is_none() {
                    return Err(err_at(
                        start,
                        format!("prefix `{prefix}` of <{qname}> is not declared"),
                    ));
                }
                let el = Element {
                    name: local.to_string(),
                    ns,
                    attrs,
                    children: Vec::new(),
                    offset: start,
                    position: positions.at(start),
                };
                if is_empty {
                    scopes.pop();
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(Node::Element(el)),
                        None => root = Some(el),
                    }
                } else {
                    stack.push(el);
                }
            }
            Event::End(_) => {
                scopes.pop();
                let Some(el) = stack.pop() else {
                    return Err(err_at(start, "closing tag without an opening tag".into()));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(Node::Element(el)),
                    None => root = Some(el),
                }
            }
            Event::Text(t) => {
                let content = t.xml10_content();
                match stack.last_mut() {
                    Some(parent) => push_text(parent, &content, before),
                    None => {
                        if !content.trim().is_empty() {
                            return Err(err_at(start, "text outside the root element".into()));
                        }
                    }
                }
            }
            Event::CData(c) => {
                let content = c.into_inner().into_owned();
                match stack.last_mut() {
                    Some(parent) => push_text(parent, &content, before),
                    None => return Err(err_at(start, "CDATA outside the root element".into())),
                }
            }
            Event::GeneralRef(r) => {
                let s: String = match r.resolve_char_ref() {
                    Ok(Some(c)) => c.to_string(),
                    Ok(None) => match predefined(&r) {
                        Some(s) => s.to_string(),
                        None => {
                            return Err(err_at(
                                start,
                                format!("unknown entity `&{};` (only the five XML entities and character references are supported)", &*r),
                            ))
                        }
                    },
                    Err(e) => return Err(err_at(start, e.to_string())),
                };
                match stack.last_mut() {
                    Some(parent) => push_text(parent, &s, before),
                    None => return Err(err_at(start, "reference outside the root element".into())),
                }
            }
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(err_at(
            text.len(),
            format!(
                "the document ends inside <{}> opened at {}",
                open.name, open.position
            ),
        ));
    }
    root.ok_or_else(|| err_at(0, "the document is empty (no root element)".into()))
}

fn push_text(parent: &mut Element, s: &str, offset: usize) {
    if let Some(Node::Text(prev, _)) = parent.children.last_mut() {
        prev.push_str(s);
    } else {
        parent.children.push(Node::Text(s.to_string(), offset));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(s: &str) -> String {
        parse(s, "XML").expect_err(s).to_string()
    }

    #[test]
    fn namespaces_and_entities() {
        let root = parse(
            r#"<?xml version="1.0"?><!-- c --><speak xmlns="urn:ssml" xmlns:emo="urn:emo" xml:lang="en-US">a &lt; b &#x2C8;x<emo:emotion/><![CDATA[<raw>]]></speak>"#,
            "SSML",
        )
        .expect("parses");
        assert_eq!(root.ns.as_deref(), Some("urn:ssml"));
        assert_eq!(root.attr("xml:lang"), Some("en-US"));
        let emo = root.elements().next().expect("child");
        assert_eq!(
            (emo.name.as_str(), emo.ns.as_deref()),
            ("emotion", Some("urn:emo"))
        );
        assert_eq!(root.text(), "a < b ˈx<raw>");
    }

    #[test]
    fn malformed_documents_say_where() {
        assert!(
            err("<a><b></a>").contains("line 1"),
            "{}",
            err("<a><b></a>")
        );
        let e = err("<speak>\n  <s>Hello\n</speak>");
        assert!(e.contains("line 3"), "{e}");
        let e = err("<speak>\n  <s>Hello</s>\n");
        assert!(
            e.contains("ends inside <speak>") && e.contains("line 1, column 1"),
            "{e}"
        );
        assert!(err("").contains("empty"));
        assert!(err("<a/><b/>").contains("one root"));
        assert!(err("<a>&nbsp;</a>").contains("unknown entity"));
        assert!(err("<a x='1' x='2'/>").contains("line 1"));
        assert!(err("<p:a/>").contains("not declared"));
        assert!(err("hello").contains("text outside") || err("hello").contains("empty"));
        assert!(err("<a b='&bogus;'/>").contains("unknown entity"));
    }

    #[test]
    fn nesting_is_limited_and_positions_stay_right() {
        let deep = |n: usize| format!("{}x{}", "<a>".repeat(n), "</a>".repeat(n));
        assert!(parse(&deep(MAX_NESTING_DEPTH), "XML").is_ok());
        let e = err(&deep(MAX_NESTING_DEPTH + 1));
        assert!(e.contains("nested more than 256 deep"), "{e}");
        assert!(
            e.contains(&format!("column {}", 3 * MAX_NESTING_DEPTH + 1)),
            "{e}"
        );
        let e = err(&deep(100_000));
        assert!(e.contains("nested more than"), "{e}");
        // Many elements on many lines: every position found by the cursor is right.
        let wide: String = (0..2000).map(|i| format!("<b n='{i}'/>\n")).collect();
        let root = parse(&format!("<a>\n{wide}</a>"), "XML").expect("wide");
        for (i, b) in root.elements().enumerate() {
            assert_eq!((b.position.line, b.position.column), (i + 2, 1));
        }
    }
}
