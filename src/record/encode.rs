//! Where the frames and the audio go: an MP4 through an `ffmpeg` subprocess fed raw RGBA frames
//! through a pipe, or a folder of PNG frames with the WAV beside them.
//!
//! Nothing half-made is left behind as if complete: every output is written under a temporary
//! name in the destination's folder (`.NAME.partial…`) and renamed only by [`Sink::finish`];
//! dropping a sink that was not finished (an error, a cancelled render) deletes what it wrote.

use super::RecordError;
use crate::audio::wav::write_wav;
use crate::speech::synth::Pcm;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// The environment variable that names the ffmpeg program (default: `ffmpeg` on the `PATH`).
pub const FFMPEG_ENV: &str = "TALKING_HEAD_FFMPEG";

/// What a file name asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// An MP4 (H.264 video, AAC audio) made by ffmpeg.
    Mp4,
    /// A folder of numbered PNG frames plus `audio.wav` and the ffmpeg command that joins them.
    PngFolder,
    /// The audio alone.
    Wav,
}

impl OutputKind {
    /// The kind for an output path: `.mp4`/`.m4v`/`.mov`/`.mkv` → video, `.wav` → audio, a
    /// path ending in `/` or with no extension → a PNG folder.
    pub fn for_path(path: &Path) -> Result<OutputKind, RecordError> {
        let text = path.to_string_lossy();
        if text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) {
            return Ok(OutputKind::PngFolder);
        }
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
        {
            None => Ok(OutputKind::PngFolder),
            Some(e) if matches!(e.as_str(), "mp4" | "m4v" | "mov" | "mkv") => Ok(OutputKind::Mp4),
            Some(e) if e == "wav" => Ok(OutputKind::Wav),
            Some(e) if e == "png" => Err(RecordError::Output {
                path: path.display().to_string(),
                reason: "a video has many frames: give a folder (no extension) for PNG frames"
                    .into(),
            }),
            Some(e) => Err(RecordError::Output {
                path: path.display().to_string(),
                reason: format!(
                    "unknown extension .{e}; use .mp4 (video with sound), .wav (sound) or a folder name (PNG frames and WAV)"
                ),
            }),
        }
    }
}

/// The ffmpeg program to run.
pub fn ffmpeg_program() -> PathBuf {
    std::env::var_os(FFMPEG_ENV)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("ffmpeg"))
}

/// Whether ffmpeg can be started (it answers `-version`).
pub fn ffmpeg_available() -> bool {
    Command::new(ffmpeg_program())
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// The destination's folder must exist and be writable; checked before any rendering starts.
pub fn check_destination(path: &Path) -> Result<(), RecordError> {
    let bad = |reason: String| RecordError::Output {
        path: path.display().to_string(),
        reason,
    };
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        return Err(bad(format!(
            "the folder {} does not exist",
            parent.display()
        )));
    }
    if path.is_dir() {
        if OutputKind::for_path(path)? != OutputKind::PngFolder {
            return Err(bad("it is a folder".into()));
        }
        // Only an earlier recording (frames and its audio) may be replaced.
        let entries =
            std::fs::read_dir(path).map_err(|e| bad(format!("cannot read the folder: {e}")))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let ours = name == "audio.wav"
                || name.starts_with("audio.")
                || (name.starts_with("frame_") && name.ends_with(".png"));
            if !ours {
                return Err(bad(format!(
                    "the folder exists and holds other files ({name}); give a new folder name"
                )));
            }
        }
    } else if path.exists() && OutputKind::for_path(path)? == OutputKind::PngFolder {
        return Err(bad(
            "a file of that name exists; PNG frames need a folder".into()
        ));
    }
    // Probe: create and remove a file in the folder.
    let probe = parent.join(format!(".talking-head-probe-{}", std::process::id()));
    std::fs::File::create(&probe)
        .map_err(|e| bad(format!("cannot write in {}: {e}", parent.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

fn partial_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "recording".into());
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    parent.join(format!(".{name}.partial-{}", std::process::id()))
}

/// The ffmpeg command line that joins a PNG folder and its WAV into an MP4.
pub fn join_command(folder: &Path, fps: u32, out: &Path) -> String {
    join_command_with(folder, "audio.wav", fps, out)
}

/// The ffmpeg command line that joins a PNG folder and its sound file `audio` (a name inside
/// the folder) into an MP4.
fn join_command_with(folder: &Path, audio: &str, fps: u32, out: &Path) -> String {
    format!(
        "ffmpeg -y -framerate {fps} -i '{}/frame_%06d.png' -i '{}/{audio}' -c:v libx264 -pix_fmt yuv420p -crf 18 -c:a aac -b:a 160k -shortest '{}'",
        folder.display(),
        folder.display(),
        out.display()
    )
}

/// The name a sound track file takes in a PNG folder: `audio.` and its own extension.
fn soundtrack_name(soundtrack: &Path) -> String {
    let ext = soundtrack
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_else(|| "wav".into());
    format!("audio.{ext}")
}

/// Puts the sound at `to`: a copy of the soundtrack file when there is one (and it is a WAV
/// where a WAV is wanted), else `audio` written as a WAV.
fn write_sound(
    to: &Path,
    audio: &Pcm,
    soundtrack: Option<&Path>,
    must_be_wav: bool,
) -> Result<(), RecordError> {
    let io = |reason: String| RecordError::Io {
        path: to.display().to_string(),
        reason,
    };
    match soundtrack {
        Some(src)
            if !must_be_wav
                || src
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("wav")) =>
        {
            std::fs::copy(src, to)
                .map(|_| ())
                .map_err(|e| io(format!("cannot copy {}: {e}", src.display())))
        }
        _ => write_wav(to, audio, None).map_err(|e| io(e.to_string())),
    }
}

enum Kind {
    Ffmpeg {
        child: Option<Child>,
        stdin: Option<ChildStdin>,
        /// The temporary WAV ffmpeg reads (none when it reads the soundtrack file itself).
        audio: Option<PathBuf>,
    },
    Png {
        folder: PathBuf,
        audio_name: String,
    },
    Wav,
}

/// An output being written.
pub struct Sink {
    path: PathBuf,
    partial: PathBuf,
    kind: Kind,
    width: u32,
    height: u32,
    fps: u32,
    frames: u64,
    finished: bool,
}

impl Sink {
    /// Opens the output for frames of `width`×`height` at `fps`, with the whole `audio`
    /// already known (offline rendering synthesizes it first).
    pub fn open(
        path: &Path,
        width: u32,
        height: u32,
        fps: u32,
        audio: &Pcm,
    ) -> Result<Sink, RecordError> {
        Self::open_with_soundtrack(path, width, height, fps, audio, None)
    }

    /// Like [`Sink::open`], but the output's sound is the file `soundtrack` as it is (copied
    /// into a PNG folder or a WAV output, read by ffmpeg for a video) when one is given;
    /// `audio` is its mono mix, written only where a WAV is needed and the file is not one.
    pub fn open_with_soundtrack(
        path: &Path,
        width: u32,
        height: u32,
        fps: u32,
        audio: &Pcm,
        soundtrack: Option<&Path>,
    ) -> Result<Sink, RecordError> {
        check_destination(path)?;
        let kind = OutputKind::for_path(path)?;
        let partial = partial_name(path);
        let io = |e: std::io::Error| RecordError::Io {
            path: partial.display().to_string(),
            reason: e.to_string(),
        };
        let kind = match kind {
            OutputKind::Wav => {
                write_sound(&partial, audio, soundtrack, true)?;
                Kind::Wav
            }
            OutputKind::PngFolder => {
                std::fs::create_dir_all(&partial).map_err(io)?;
                let audio_name = soundtrack.map_or_else(|| "audio.wav".into(), soundtrack_name);
                write_sound(&partial.join(&audio_name), audio, soundtrack, false)?;
                Kind::Png {
                    folder: partial.clone(),
                    audio_name,
                }
            }
            OutputKind::Mp4 => {
                if !ffmpeg_available() {
                    return Err(RecordError::NoFfmpeg {
                        program: ffmpeg_program().display().to_string(),
                    });
                }
                // The audio goes in as a WAV file next to the partial video, or straight
                // from the soundtrack file.
                let (audio_path, temporary) = match soundtrack {
                    Some(src) => (src.to_path_buf(), None),
                    None => {
                        let wav = partial.with_extension("wav");
                        write_wav(&wav, audio, None).map_err(|e| RecordError::Io {
                            path: wav.display().to_string(),
                            reason: e.to_string(),
                        })?;
                        (wav.clone(), Some(wav))
                    }
                };
                let ext = path
                    .extension()
                    .map(|e| e.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "mp4".into());
                let video_partial = partial.with_extension(ext);
                let mut child = Command::new(ffmpeg_program())
                    .args(["-hide_banner", "-loglevel", "error", "-y"])
                    .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
                    .args(["-s", &format!("{width}x{height}")])
                    .args(["-framerate", &fps.to_string()])
                    .args(["-i", "-"])
                    .arg("-i")
                    .arg(&audio_path)
                    .args(["-map", "0:v", "-map", "1:a"])
                    .args(["-c:v", "libx264", "-preset", "medium", "-crf", "18"])
                    .args(["-pix_fmt", "yuv420p", "-movflags", "+faststart"])
                    .args(["-c:a", "aac", "-b:a", "160k"])
                    .arg(&video_partial)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| RecordError::NoFfmpeg {
                        program: format!("{} ({e})", ffmpeg_program().display()),
                    })?;
                let stdin = child.stdin.take();
                let sink = Sink {
                    path: path.to_path_buf(),
                    partial: video_partial,
                    kind: Kind::Ffmpeg {
                        child: Some(child),
                        stdin,
                        audio: temporary,
                    },
                    width,
                    height,
                    fps,
                    frames: 0,
                    finished: false,
                };
                return Ok(sink);
            }
        };
        Ok(Sink {
            path: path.to_path_buf(),
            partial,
            kind,
            width,
            height,
            fps,
            frames: 0,
            finished: false,
        })
    }

    /// Whether this output takes frames at all (a WAV does not).
    pub fn wants_frames(&self) -> bool {
        !matches!(self.kind, Kind::Wav)
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Appends one frame: tightly packed RGBA8 rows, top row first.
    pub fn push_frame(&mut self, rgba: &[u8]) -> Result<(), RecordError> {
        let expected = self.width as usize * self.height as usize * 4;
        if rgba.len() != expected {
            return Err(RecordError::Internal(format!(
                "a frame has {} bytes, expected {expected}",
                rgba.len()
            )));
        }
        match &mut self.kind {
            Kind::Wav => {}
            Kind::Ffmpeg { stdin, child, .. } => {
                let Some(pipe) = stdin.as_mut() else {
                    return Err(RecordError::Internal("ffmpeg's input is closed".into()));
                };
                if let Err(e) = pipe.write_all(rgba) {
                    // ffmpeg has died: its own message says why.
                    let why = child
                        .take()
                        .map(ffmpeg_failure)
                        .unwrap_or_else(|| e.to_string());
                    return Err(RecordError::Encoder(why));
                }
            }
            Kind::Png { folder, .. } => {
                let file = folder.join(format!("frame_{:06}.png", self.frames + 1));
                let img = image::RgbaImage::from_raw(self.width, self.height, rgba.to_vec())
                    .ok_or_else(|| RecordError::Internal("frame size mismatch".into()))?;
                img.save(&file).map_err(|e| RecordError::Io {
                    path: file.display().to_string(),
                    reason: e.to_string(),
                })?;
            }
        }
        self.frames += 1;
        Ok(())
    }

    /// Completes the output and moves it to its name; returns a note for the user (for a PNG
    /// folder: the ffmpeg command that joins it).
    pub fn finish(mut self) -> Result<Option<String>, RecordError> {
        let note = match &mut self.kind {
            Kind::Wav => None,
            Kind::Ffmpeg {
                stdin,
                child,
                audio,
            } => {
                drop(stdin.take());
                let Some(child) = child.take() else {
                    return Err(RecordError::Encoder("ffmpeg already ended".into()));
                };
                let out = child
                    .wait_with_output()
                    .map_err(|e| RecordError::Encoder(format!("waiting for ffmpeg failed: {e}")))?;
                if let Some(a) = audio.take() {
                    let _ = std::fs::remove_file(a);
                }
                if !out.status.success() {
                    return Err(RecordError::Encoder(stderr_tail(&out.stderr)));
                }
                None
            }
            Kind::Png { audio_name, .. } => Some(format!(
                "to make a video of it: {}",
                join_command_with(
                    &self.path,
                    audio_name,
                    self.fps,
                    &self.path.with_extension("mp4")
                )
            )),
        };
        if self.path.is_dir() {
            std::fs::remove_dir_all(&self.path).map_err(|e| RecordError::Io {
                path: self.path.display().to_string(),
                reason: format!("cannot replace the old folder: {e}"),
            })?;
        }
        std::fs::rename(&self.partial, &self.path).map_err(|e| RecordError::Io {
            path: self.path.display().to_string(),
            reason: e.to_string(),
        })?;
        self.finished = true;
        Ok(note)
    }
}

fn stderr_tail(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let tail = lines[lines.len().saturating_sub(3)..].join("; ");
    if tail.is_empty() {
        "ffmpeg failed without saying why".into()
    } else {
        format!("ffmpeg: {tail}")
    }
}

fn ffmpeg_failure(child: Child) -> String {
    match child.wait_with_output() {
        Ok(out) => stderr_tail(&out.stderr),
        Err(e) => e.to_string(),
    }
}

impl Drop for Sink {
    fn drop(&mut self) {
        if self.finished {
            return;
        }
        if let Kind::Ffmpeg {
            stdin,
            child,
            audio,
        } = &mut self.kind
        {
            drop(stdin.take());
            if let Some(mut c) = child.take() {
                let _ = c.kill();
                let _ = c.wait();
            }
            if let Some(a) = audio.take() {
                let _ = std::fs::remove_file(a);
            }
        }
        if self.partial.is_dir() {
            let _ = std::fs::remove_dir_all(&self.partial);
        } else {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}
