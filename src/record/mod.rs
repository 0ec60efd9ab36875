//! Offline, deterministic video recording: text and emotions in, an MP4 with sound out.
//!
//! Parts:
//! - [`encode`]: the outputs (MP4 through an ffmpeg subprocess fed raw frames, a folder of PNG
//!   frames with a WAV, a WAV alone), written under temporary names and renamed only when
//!   complete;
//! - [`script`]: demo scripts (TOML) of utterances, emotions and pauses;
//! - [`schedule`]: where each video frame falls on the 40 Hz simulation time-line;
//! - [`progress`]: the terminal progress line;
//! - [`pipeline`]: the plan (speech, face time-line, breathing, blush) and the frame loop.

pub mod encode;
pub mod pipeline;
pub mod progress;
pub mod schedule;
pub mod script;

/// What can go wrong while recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The output path cannot be used.
    #[error("cannot record to {path}: {reason}")]
    Output {
        /// The path given.
        path: String,
        /// Why not.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        reason: String,
    },
    /// An MP4 was asked for but ffmpeg cannot be started.
    #[error(
        "cannot start ffmpeg ({program}) to write a video; install it (Debian: sudo apt-get install ffmpeg), \
         or record into a folder of PNG frames and a WAV by giving an output name without an extension"
    )]
    NoFfmpeg {
        /// The program that was tried.
        program: String,
    },
    /// ffmpeg failed while encoding.
    #[error("encoding failed: {0}")]
    Encoder(String),
    /// A demo script is malformed.
    #[error("script {name}: {reason}")]
    Script {
        /// The script file.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A bad option value.
    #[error("{0}")]
    BadOption(String),
    /// The speech could not be made.
    #[error(transparent)]
    Speech(#[from] crate::speech::SpeechError),
    /// The voice failed.
    #[error(transparent)]
    Synth(#[from] crate::speech::synth::SynthError),
    /// Rendering failed (no graphics adapter, a shader, a device error).
    #[error("rendering failed: {0}")]
    Render(String),
    /// The simulation could not be built.
    #[error("the face simulation failed: {0}")]
    Face(String),
    /// The face simulation's step (`[solver] step_ms` of the physics) is not the one the
    /// animation is made for, so the face would not keep time with the sound.
    #[error(
        "the face simulation steps {simulation_ms} ms at a time (the physics' [solver] step_ms), \
         but the animation is made for {animation_ms} ms steps; a recording would not keep time"
    )]
    StepMismatch {
        /// The simulator's step, ms.
        simulation_ms: f64,
        /// The animation's step ([`crate::animation::STEP_MS`]), ms.
        animation_ms: f64,
    },
    /// The user stopped the recording.
    #[error("the recording was cancelled; nothing was written")]
    Cancelled,
    /// A bug: should not happen.
    #[error("internal error: {0}")]
    Internal(String),
}
