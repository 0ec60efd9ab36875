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
//!
//! The writer is in `writer.rs`, the reader in `reader.rs`.

mod reader;
mod writer;

pub use reader::{parse_f0, read, transcription};
pub use writer::{sampa, write};

/// The MaryXML namespace.
pub const MARYXML_NS: &str = "http://mary.dfki.de/2002/MaryXML";
/// The version written.
pub const MARYXML_VERSION: &str = "0.4";
