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
//! - `app`: the desktop app: the window, the simulation thread, the face's paint callback
//!   (with the default feature `app`).
//! - [`audio`]: playback through rodio (or a mock device), WAV files, the playback clock.
//! - [`controls`]: the face's control vocabulary (muscle inventory, jaw, eyes, lids, head,
//!   tongue), shared by everything that moves the face.
//! - [`curves`]: the shared smooth ramps (the cubic smoothstep and the raised cosine).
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
//! - `ui`: egui widgets: the emotion disc and the emotion and expert panels (feature `app`).
//!
//! The window and everything only it needs (eframe, egui, the file dialog, playback on the
//! audio device through rodio) are behind the default Cargo feature `app`. Library users who
//! want the speech front end, the simulation, the renderer or offline recording alone depend
//! on the crate with `default-features = false`; [`audio::Output::open_default`] then says
//! that the build has no audio device, and WAV output and the mock device still work.
//!
//! ```
//! use talking_head::emotion::{BlendRule, EmotionModel};
//! let model = EmotionModel::builtin().unwrap();
//! let point = model.parse_point("upset").unwrap();
//! let face = model.blend(&point, BlendRule::default());
//! assert_eq!(face.basics.len(), 2);
//! ```

// No function over the length `clippy.toml` sets (`too-many-lines-threshold`).
#![warn(clippy::too_many_lines)]

pub mod align;
pub mod animation;
#[cfg(feature = "app")]
pub mod app;
pub mod audio;
pub mod controls;
pub mod curves;
pub mod emotion;
pub mod face;
pub mod limits;
pub mod record;
pub mod render;
pub mod speech;
pub mod text;
#[cfg(feature = "app")]
pub mod ui;
