//! The whole front end in one call, or sentence by sentence for streaming: input →
//! normalisation → pronunciation and symbolic prosody → durations and pauses → F0 targets.
//!
//! Main type: [`Frontend`] (the loaded data); [`process`] uses a shared one.
//! [`Frontend::stream`] yields one [`Document`] per sentence, each timed from its own start,
//! so the audio of the first sentence can start before the rest is processed.
//!
//! ```
//! use talking_head::emotion::EmotionPoint;
//! use talking_head::speech::frontend::process;
//! use talking_head::speech::input::InputFormat;
//! use talking_head::speech::voice::VoiceProsody;
//! let voice = VoiceProsody::builtin("kal").unwrap();
//! let doc = process("Hello world.", InputFormat::Text, &EmotionPoint::NEUTRAL, &voice).unwrap();
//! let segments = doc.segments();
//! assert_eq!(segments.first().unwrap().phone, talking_head::speech::Phone::Hh);
//! assert_eq!(segments.last().unwrap().phone, talking_head::speech::Phone::Pau);
//! assert!(segments.iter().any(|s| !s.f0.is_empty()));
//! ```

use super::document::{Document, Paragraph, Sentence};
use super::duration::DurationModel;
use super::error::SpeechError;
use super::input::{self, InputFormat};
use super::intonation::Intonation;
use super::maryxml;
use super::normalize::{normalize, NormSentence};
use super::pronounce::Pronouncer;
use super::prosody::build_sentence;
use super::voice::VoiceProsody;
use crate::emotion::{EmotionPoint, Lexicon};
use std::sync::OnceLock;

/// The front end's data, loaded once.
#[derive(Debug, Clone)]
pub struct Frontend {
    /// Emotion words, for markup that names emotions.
    pub lexicon: Lexicon,
    /// Dictionary, letter-to-sound rules and English data.
    pub pronouncer: Pronouncer,
    /// Klatt rules and the pause table.
    pub durations: &'static DurationModel,
    /// ToBI realisation rules.
    pub intonation: &'static Intonation,
}

/// A stream of sentences, each a small document of its own.
#[derive(Debug)]
pub struct SentenceStream<'a> {
    frontend: &'a Frontend,
    voice: VoiceProsody,
    sentences: std::vec::IntoIter<NormSentence>,
    warnings: Vec<String>,
}

impl Iterator for SentenceStream<'_> {
    type Item = Document;

    fn next(&mut self) -> Option<Document> {
        let ns = self.sentences.next()?;
        let sentence = self.frontend.realize(&ns, &self.voice);
        Some(Document {
            paragraphs: vec![Paragraph {
                sentences: vec![sentence],
            }],
            warnings: std::mem::take(&mut self.warnings),
            ..Document::default()
        })
    }
}

impl Frontend {
    /// The front end over the built-in data.
    pub fn builtin() -> Result<Frontend, SpeechError> {
        let lexicon = Lexicon::builtin().map_err(|source| SpeechError::Emotion {
            context: "the built-in emotion lexicon".into(),
            source,
        })?;
        Ok(Frontend {
            lexicon,
            pronouncer: Pronouncer::builtin()?,
            durations: DurationModel::builtin()?,
            intonation: Intonation::builtin()?,
        })
    }

    /// A shared front end, loaded on first use.
    pub fn shared() -> Result<&'static Frontend, SpeechError> {
        static F: OnceLock<Result<Frontend, SpeechError>> = OnceLock::new();
        F.get_or_init(Frontend::builtin)
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The normalised sentences of an input (the cheap first stages), with warnings.
    pub fn sentences(
        &self,
        text: &str,
        format: InputFormat,
        emotion: &EmotionPoint,
    ) -> Result<(Vec<NormSentence>, Vec<String>), SpeechError> {
        if !emotion.is_finite() {
            return Err(SpeechError::BadValue(format!(
                "the emotion {emotion} has a coordinate that is not a finite number"
            )));
        }
        let markup = input::parse(text, format, &self.lexicon, emotion)?;
        let mut warnings = markup.warnings.clone();
        let sentences = normalize(&markup, self.pronouncer.english, &mut warnings);
        Ok((sentences, warnings))
    }

    /// Pronunciation, prosody, durations and intonation of one sentence.
    pub fn realize(&self, ns: &NormSentence, voice: &VoiceProsody) -> Sentence {
        let mut s = build_sentence(ns, &self.pronouncer);
        self.durations.assign(&mut s, false);
        self.intonation.assign(&mut s, voice, false);
        s
    }

    /// The whole document of an input. MaryXML input is read and completed (phones without
    /// durations and phrases without F0 targets get them); its emotion is its own.
    pub fn process(
        &self,
        text: &str,
        format: InputFormat,
        emotion: &EmotionPoint,
        voice: &VoiceProsody,
    ) -> Result<Document, SpeechError> {
        if format == InputFormat::MaryXml {
            let mut doc = maryxml::read(text)?;
            self.complete(&mut doc, voice);
            return Ok(doc);
        }
        let (sentences, mut warnings) = self.sentences(text, format, emotion)?;
        if sentences.is_empty() {
            warnings.push("there is nothing to say: the input has no words".into());
        }
        let mut doc = Document {
            warnings,
            ..Document::default()
        };
        let mut paragraph = Paragraph::default();
        for ns in &sentences {
            paragraph.sentences.push(self.realize(ns, voice));
            if ns.paragraph_end {
                doc.paragraphs.push(std::mem::take(&mut paragraph));
            }
        }
        if !paragraph.sentences.is_empty() {
            doc.paragraphs.push(paragraph);
        }
        Ok(doc)
    }

    /// Sentence by sentence: the input is parsed and normalised now, each sentence realised
    /// when the stream is advanced.
    pub fn stream(
        &self,
        text: &str,
        format: InputFormat,
        emotion: &EmotionPoint,
        voice: &VoiceProsody,
    ) -> Result<SentenceStream<'_>, SpeechError> {
        if format == InputFormat::MaryXml {
            return Err(SpeechError::BadValue(
                "a MaryXML document is already processed; read it with speech::maryxml::read"
                    .into(),
            ));
        }
        let (sentences, warnings) = self.sentences(text, format, emotion)?;
        Ok(SentenceStream {
            frontend: self,
            voice: voice.clone(),
            sentences: sentences.into_iter(),
            warnings,
        })
    }

    /// Fills in what a read document lacks: durations of phones that have none, F0 targets
    /// of phrases that have none.
    pub fn complete(&self, doc: &mut Document, voice: &VoiceProsody) {
        for p in &mut doc.paragraphs {
            for s in &mut p.sentences {
                for phrase in &mut s.phrases {
                    for w in phrase.words_mut() {
                        if w.syllables.is_empty() && w.text.chars().any(|c| c.is_ascii_alphabetic())
                        {
                            let pron = self
                                .pronouncer
                                .pronounce(&w.text.to_ascii_lowercase(), &w.pos);
                            w.syllables = pron
                                .syllables
                                .iter()
                                .map(|sy| super::document::Syl {
                                    stress: sy.stress,
                                    accent: None,
                                    phones: sy
                                        .phones
                                        .iter()
                                        .map(|&ph| super::document::Ph::new(ph))
                                        .collect(),
                                })
                                .collect();
                            w.g2p = pron.method;
                        }
                        if let (Some(a), Some(si)) = (w.accent.clone(), w.stressed_syllable()) {
                            if w.syllables.iter().all(|sy| sy.accent.is_none()) {
                                w.syllables[si].accent = Some(a);
                            }
                        }
                    }
                }
                self.durations.assign(s, true);
                self.intonation.assign(s, voice, true);
            }
        }
    }
}

/// The sentences of an input, one [`Document`] each, produced lazily: what `say`, `animate`,
/// `record` and the app speak. Text, SSML and EmotionML are parsed and normalised at once and
/// each sentence realised when the iterator reaches it ([`Frontend::stream`]); a MaryXML
/// document is read and completed whole ([`Frontend::process`]) and split into its sentences.
/// The front end's warnings come with the first document.
pub fn sentence_documents(
    text: &str,
    format: InputFormat,
    emotion: &EmotionPoint,
    voice: &VoiceProsody,
) -> Result<SentenceDocuments, SpeechError> {
    let frontend = Frontend::shared()?;
    let inner = if format == InputFormat::MaryXml {
        let doc = frontend.process(text, format, emotion, voice)?;
        Inner::Read(split_sentences(doc).into_iter())
    } else {
        Inner::Stream(frontend.stream(text, format, emotion, voice)?)
    };
    Ok(SentenceDocuments { inner })
}

/// A document cut into one document per sentence; its warnings go with the first.
fn split_sentences(doc: Document) -> Vec<Document> {
    let mut warnings = doc.warnings.clone();
    doc.sentences()
        .map(|s| Document {
            paragraphs: vec![Paragraph {
                sentences: vec![s.clone()],
            }],
            warnings: std::mem::take(&mut warnings),
            ..Document::default()
        })
        .collect()
}

/// The sentences of an input, one document each (see [`sentence_documents`]).
#[derive(Debug)]
pub struct SentenceDocuments {
    inner: Inner,
}

#[derive(Debug)]
enum Inner {
    Stream(SentenceStream<'static>),
    Read(std::vec::IntoIter<Document>),
}

impl Iterator for SentenceDocuments {
    type Item = Document;

    fn next(&mut self) -> Option<Document> {
        match &mut self.inner {
            Inner::Stream(s) => s.next(),
            Inner::Read(r) => r.next(),
        }
    }
}

/// One call: text, SSML, EmotionML or MaryXML in, a complete document out.
pub fn process(
    text: &str,
    format: InputFormat,
    emotion: &EmotionPoint,
    voice: &VoiceProsody,
) -> Result<Document, SpeechError> {
    Frontend::shared()?.process(text, format, emotion, voice)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speech::Phone;

    fn voice() -> VoiceProsody {
        VoiceProsody::builtin("kal").expect("voice")
    }

    #[test]
    fn streaming_gives_the_same_sentences() {
        let f = Frontend::shared().expect("data");
        let text = "First sentence. Second one? Third!";
        let whole = f
            .process(text, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice())
            .expect("doc");
        let parts: Vec<Document> = f
            .stream(text, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice())
            .expect("stream")
            .collect();
        assert_eq!(parts.len(), 3);
        let joined: Vec<Sentence> = parts.iter().flat_map(|d| d.sentences().cloned()).collect();
        let direct: Vec<Sentence> = whole.sentences().cloned().collect();
        assert_eq!(joined, direct);
    }

    #[test]
    fn every_input_form_gives_one_document_per_sentence() {
        let text = "One here. Two there? Three!";
        let docs: Vec<Document> =
            sentence_documents(text, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice())
                .expect("text")
                .collect();
        assert_eq!(docs.len(), 3);
        assert!(docs.iter().all(|d| d.sentences().count() == 1));
        // The same sentences as MaryXML come back one by one too.
        let whole =
            process(text, InputFormat::Text, &EmotionPoint::NEUTRAL, &voice()).expect("doc");
        let xml = crate::speech::maryxml::write(&whole).expect("finite");
        let read: Vec<Document> =
            sentence_documents(&xml, InputFormat::MaryXml, &EmotionPoint::NEUTRAL, &voice())
                .expect("maryxml")
                .collect();
        assert_eq!(read.len(), 3);
        assert!(read.iter().all(|d| d.sentences().count() == 1));
        // Bad markup is a typed error, not a panic.
        assert!(sentence_documents(
            "<speak><p>open",
            InputFormat::Ssml,
            &EmotionPoint::NEUTRAL,
            &voice()
        )
        .is_err());
    }

    #[test]
    fn empty_input_is_a_clear_result() {
        let doc = process("", InputFormat::Text, &EmotionPoint::NEUTRAL, &voice()).expect("empty");
        assert!(doc.is_empty());
        assert!(doc.warnings.iter().any(|w| w.contains("nothing to say")));
        let doc = process(
            " ?!.,;",
            InputFormat::Text,
            &EmotionPoint::NEUTRAL,
            &voice(),
        )
        .expect("punctuation");
        assert!(doc.is_empty());
    }

    #[test]
    fn every_phone_has_a_duration() {
        let doc = process(
            "The quick brown fox jumps over the lazy dog.",
            InputFormat::Text,
            &EmotionPoint::NEUTRAL,
            &voice(),
        )
        .expect("doc");
        let segs = doc.segments();
        assert!(segs.iter().all(|s| s.duration_ms >= 1.0));
        assert!(segs
            .iter()
            .filter(|s| s.phone.is_vowel())
            .all(|s| !s.f0.is_empty()));
        assert_eq!(segs.iter().filter(|s| s.phone == Phone::Pau).count(), 1);
        for w in segs.windows(2) {
            assert_eq!(w[0].end_ms(), w[1].start_ms);
        }
    }
}
