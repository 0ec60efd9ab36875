//! # talking-head
//!
//! A physics-based talking head that speaks typed text and shows pure and mixed emotions of any
//! intensity, after Albrecht, Schröder, Haber and Seidel, "Mixed feelings: Expression of
//! non-basic emotions in a muscle-based talking head".
//!
//! The crate is one library with a binary on top. Its modules are layers; `ARCHITECTURE.md`
//! states what each may use:
//!
//! - [`align`]: a recording and its transcript → phone and word times, found by aligning the
//!   recording to our own voice speaking the transcript; the face then speaks the recording.
//! - [`animation`]: MaryXML → time-line of face controls: Cohen-Massaro lip sync, nonverbal
//!   behaviour, the emotion track, audio-clocked playback.
//! - [`app`]: the desktop app: the window, the simulation thread, the face's paint callback.
//! - [`audio`]: playback through rodio (or a mock device), WAV files, the playback clock.
//! - [`controls`]: the face's control vocabulary (muscle inventory, jaw, eyes, lids, head,
//!   tongue), shared by everything that moves the face.
//! - [`emotion`]: the activation-evaluation-power space, emotion words, basic expressions and
//!   the paper's blending (equations 10-14).
//! - [`face`]: the anatomical head: skin, skull and mandible, eyes, teeth, tongue and muscles.
//! - [`limits`]: the limits on input (size, nesting, speech duration) and bounded reads.
//! - [`record`]: offline, deterministic video recording (MP4 through ffmpeg, or PNG frames and WAV).
//! - [`render`]: the wgpu renderer (skin, eyes, teeth, lighting, cameras), on screen and offscreen.
//! - [`speech`]: the speech pipeline: the emotional text-to-speech front end (text, SSML,
//!   EmotionML → MaryXML with Schröder's prosody rules), its phone set and segment plan, and the voices
//!   (diphone over the Festvox databases, and our own formant synthesizer).
//! - [`text`]: small string helpers (lookup keys, edit distance).
//! - [`ui`]: egui widgets: the emotion disc and the emotion and expert panels.
//!
//! ```
//! use talking_head::emotion::{BlendRule, EmotionModel};
//! let model = EmotionModel::builtin().unwrap();
//! let point = model.parse_point("upset").unwrap();
//! let face = model.blend(&point, BlendRule::default());
//! assert_eq!(face.basics.len(), 2);
//! ```

pub mod align;
pub mod animation;
pub mod app;
pub mod audio;
pub mod controls;
pub mod emotion;
pub mod face;
pub mod limits;
pub mod record;
pub mod render;
pub mod speech;
pub mod text;
pub mod ui;
