//! Speech: text, SSML or EmotionML in, MaryXML with emotional prosody, and audio out.
//!
//! The shared vocabulary: the [`Phone`] set (ARPAbet plus a pause), the [`Segment`] run
//! that the front end produces and the synthesizers and lip sync consume, and the
//! [`synth::Synthesizer`] interface every voice implements, and the signal [`analysis`]
//! (pitch tracking, voicing, energy) that tests, tools and synthesizers share;
//! [`analysis_formant`] adds LPC formants and band energies, which judge a voice's spectrum
//! without a listener.
//!
//! The front end ([`frontend`]), stage by stage, each a typed function with its own tests:
//!
//! 1. [`input`]: plain text (with inline `{emotion}` switches), SSML 1.1, EmotionML 1.0 →
//!    [`input::Markup`], text pieces with the emotion and prosody in force ([`xml`] is the
//!    element tree under the markup readers).
//! 2. [`normalize`]: sentences of words in spoken form ([`numbers`], [`english`] data).
//! 3. [`pronounce`]: the CMU dictionary ([`lexicon`]), morphology, letter-to-sound rules
//!    ([`lts`]), syllables and stress ([`syllable`]), heteronyms by part of speech ([`pos`]);
//!    [`alphabet`] reads IPA, SAMPA and ARPAbet transcriptions.
//! 4. [`prosody`]: phrase breaks with break indices, ToBI accents and boundary tones.
//! 5. [`emotion_prosody`]: Schröder's rules (the paper's Table 2) as MARY implements them,
//!    giving [`settings::ProsodyAttrs`]; [`settings`] applies them as MARY does.
//! 6. [`duration`]: Klatt's rules with the emotional tempo and class factors; pauses.
//! 7. [`intonation`]: ToBI labels → F0 targets between each phrase's topline and baseline
//!    ([`voice`] gives the voice's lines).
//! 8. [`maryxml`]: the [`document::Document`] written as MaryXML and read back.
//!
//! ```
//! use talking_head::emotion::EmotionPoint;
//! use talking_head::speech::{frontend::process, input::InputFormat, voice::VoiceProsody};
//! let voice = VoiceProsody::builtin("kal").unwrap();
//! let doc = process("I won! {sadness} But I lost.", InputFormat::Text, &EmotionPoint::NEUTRAL, &voice).unwrap();
//! let segments = doc.segments();
//! assert!(segments.iter().any(|s| s.emotion.evaluation < -20.0));
//! assert_eq!(doc.emotion_spans().len(), 2);
//! ```

pub mod alphabet;
pub mod analysis;
pub mod analysis_formant;
pub mod document;
pub mod duration;
pub mod emotion_prosody;
pub mod english;
mod error;
pub mod frontend;
pub mod input;
pub mod intonation;
pub mod lexicon;
pub mod lts;
pub mod maryxml;
pub mod normalize;
pub mod numbers;
mod phone;
pub mod pos;
pub mod pronounce;
pub mod prosody;
mod segment;
pub mod settings;
pub mod syllable;
pub mod synth;
pub mod voice;
pub mod xml;

pub use error::{SpeechError, XmlPosition};
pub use phone::{Phone, PhoneClass, Place, UnknownPhone};
pub use segment::{total_ms, F0Target, Segment, SpeechBudget};
