//! Recording from the app: the Record button renders the text box's text, with the emotion and
//! voice chosen now, into a video through the same offline path as `talking-head record`
//! ([`Plan`], [`FrameRenderer`], [`render_plan`]), on a "record" worker thread with its own
//! offscreen renderer and simulation, so the window stays live. The UI reads the progress
//! (frames done of the total) from an atomic counter, can cancel (the partial output is
//! removed by the sink), and shows the file's path when it is done.
//!
//! Where the file goes: [`default_output_folder`] (the user's `Videos` folder when there is
//! one, else the current folder), named by the date and time ([`output_name`]): an `.mp4`
//! when ffmpeg can be started, else a folder of PNG frames with `audio.wav` and the ffmpeg
//! command that joins them.

use crate::emotion::{EmotionModel, EmotionPoint};
use crate::face::{HeadModel, Simulator};
use crate::record::encode::{check_destination, ffmpeg_available, OutputKind, Sink};
use crate::record::pipeline::{render_plan, FrameRenderer, Plan, RecordSettings};
use crate::record::progress::Progress;
use crate::record::script::Script;
use crate::record::RecordError;
use crate::speech::input::InputFormat;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{SystemTime, UNIX_EPOCH};

/// Where a recording is.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordStatus {
    /// Synthesizing the speech and planning the face.
    Planning,
    /// Rendering frames.
    Rendering,
    /// Written to this path; with a note (e.g. the ffmpeg command for a PNG folder).
    Done {
        /// The file or folder written.
        path: PathBuf,
        /// A note for the user.
        note: Option<String>,
    },
    /// Cancelled; nothing was left behind.
    Cancelled,
    /// It failed; the reason, for the user.
    Failed(String),
}

/// What to record.
#[derive(Debug, Clone)]
pub struct RecordRequest {
    /// The text (plain, SSML or EmotionML when it starts with the tag).
    pub text: String,
    /// The emotion in force.
    pub emotion: EmotionPoint,
    /// The voice.
    pub voice: String,
    /// The output file or folder.
    pub out: PathBuf,
    /// Size, frame rate, camera, seed.
    pub settings: RecordSettings,
}

/// A recording under way (or finished), held by the UI.
pub struct RecordJob {
    out: PathBuf,
    cancel: Arc<AtomicBool>,
    done: Arc<AtomicU64>,
    total: Arc<AtomicU64>,
    status: Arc<Mutex<RecordStatus>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for RecordJob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordJob")
            .field("out", &self.out)
            .field("status", &self.status())
            .finish()
    }
}

impl RecordJob {
    /// Starts the "record" worker.
    pub fn start(
        request: RecordRequest,
        model: Arc<EmotionModel>,
        head: Arc<HeadModel>,
    ) -> Result<RecordJob, String> {
        let cancel = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicU64::new(0));
        let total = Arc::new(AtomicU64::new(0));
        let status = Arc::new(Mutex::new(RecordStatus::Planning));
        let out = request.out.clone();
        let (c, d, t, s) = (
            Arc::clone(&cancel),
            Arc::clone(&done),
            Arc::clone(&total),
            Arc::clone(&status),
        );
        let thread = std::thread::Builder::new()
            .name("record".into())
            .spawn(move || {
                let result = record(&request, &model, head, &c, &d, &t, &s);
                let end = match result {
                    Ok((path, note)) => RecordStatus::Done { path, note },
                    Err(RecordError::Cancelled) => RecordStatus::Cancelled,
                    Err(e) => RecordStatus::Failed(e.to_string()),
                };
                if let Ok(mut st) = s.lock() {
                    *st = end;
                }
            })
            .map_err(|e| format!("cannot start the recording thread: {e}"))?;
        Ok(RecordJob {
            out,
            cancel,
            done,
            total,
            status,
            thread: Some(thread),
        })
    }

    /// Where it is.
    pub fn status(&self) -> RecordStatus {
        self.status
            .lock()
            .map(|s| s.clone())
            .unwrap_or_else(|_| RecordStatus::Failed("the recording thread failed".into()))
    }

    /// Frames done and the total (0 while planning).
    pub fn progress(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Acquire),
            self.total.load(Ordering::Acquire),
        )
    }

    /// The output it writes.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Whether it is still planning or rendering.
    pub fn is_active(&self) -> bool {
        matches!(
            self.status(),
            RecordStatus::Planning | RecordStatus::Rendering
        )
    }

    /// Asks the worker to stop after the frame it is on; the partial output is removed.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Release);
    }
}

impl Drop for RecordJob {
    fn drop(&mut self) {
        // Closing the app cancels a recording; the worker removes its partial output.
        self.cancel.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The input form the recording pipeline takes for a text.
fn input_of(text: &str) -> Result<&'static str, RecordError> {
    match InputFormat::detect(text) {
        InputFormat::Text => Ok("text"),
        InputFormat::Ssml => Ok("ssml"),
        InputFormat::EmotionMl => Ok("emotionml"),
        InputFormat::MaryXml => Err(RecordError::BadOption(
            "recording takes text, SSML or EmotionML; a MaryXML document can only be spoken".into(),
        )),
    }
}

fn record(
    request: &RecordRequest,
    model: &EmotionModel,
    head: Arc<HeadModel>,
    cancel: &AtomicBool,
    done: &Arc<AtomicU64>,
    total: &AtomicU64,
    status: &Mutex<RecordStatus>,
) -> Result<(PathBuf, Option<String>), RecordError> {
    let text = request.text.trim();
    if text.is_empty() {
        return Err(RecordError::BadOption(
            "there is nothing to record: type some text first".into(),
        ));
    }
    let mut settings = request.settings.clone();
    settings.voice = Some(request.voice.clone());
    settings.validate()?;
    let kind = OutputKind::for_path(&request.out)?;
    check_destination(&request.out)?;
    let e = request.emotion;
    let emotion = format!(
        "a={:.3},e={:.3},p={:.3}",
        e.activation, e.evaluation, e.power
    );
    let script = Script::single(text, input_of(text)?, Some(&emotion));
    let plan = Plan::new(&script, &settings, model)?;
    if cancel.load(Ordering::Acquire) {
        return Err(RecordError::Cancelled);
    }
    let sink = Sink::open(
        &request.out,
        settings.width,
        settings.height,
        settings.fps,
        &plan.audio,
    )?;
    let mut note = (!plan.notes.is_empty()).then(|| plan.notes.join("; "));
    if kind == OutputKind::Wav || !sink.wants_frames() {
        sink.finish()?;
        return Ok((request.out.clone(), note));
    }
    let mut sim =
        Simulator::new(Arc::clone(&head)).map_err(|e| RecordError::Face(e.to_string()))?;
    let mut frames = FrameRenderer::new(head, &settings)?;
    let n = plan.frame_count(settings.fps);
    total.store(n, Ordering::Release);
    if let Ok(mut s) = status.lock() {
        *s = RecordStatus::Rendering;
    }
    let mut progress = Progress::observed(n, Arc::clone(done));
    let (_report, sink_note) = render_plan(
        &plan,
        &settings,
        &mut sim,
        &mut frames,
        sink,
        &mut progress,
        &|| cancel.load(Ordering::Acquire),
    )?;
    if let Some(s) = sink_note {
        note = Some(match note {
            Some(n) => format!("{n}; {s}"),
            None => s,
        });
    }
    Ok((request.out.clone(), note))
}

/// The folder recordings go to: `$HOME/Videos` when it exists, else the current folder.
pub fn default_output_folder() -> PathBuf {
    if let Some(home) = std::env::var_os("HOME").filter(|h| !h.is_empty()) {
        let videos = PathBuf::from(home).join("Videos");
        if videos.is_dir() {
            return videos;
        }
    }
    std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."))
}

/// `talking-head-YYYYMMDD-HHMMSS` (UTC) for a time, with `.mp4` when `video`, else without an
/// extension (a folder of PNG frames and a WAV).
pub fn output_name(time: SystemTime, video: bool) -> String {
    let secs = time
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    let stem = format!(
        "talking-head-{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    );
    if video {
        format!("{stem}.mp4")
    } else {
        stem
    }
}

/// The next output path in `folder` for now: a video if ffmpeg is there, else a PNG folder.
pub fn next_output(folder: &Path) -> PathBuf {
    let video = ffmpeg_available();
    let mut path = folder.join(output_name(SystemTime::now(), video));
    // Two recordings in the same second get a suffix.
    let mut k = 2;
    while path.exists() {
        let name = output_name(SystemTime::now(), false);
        let name = if video {
            format!("{name}-{k}.mp4")
        } else {
            format!("{name}-{k}")
        };
        path = folder.join(name);
        k += 1;
    }
    path
}

/// Year, month, day of a count of days since 1970-01-01 (the proleptic Gregorian calendar).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn output_names_carry_the_date_and_time() {
        let t = UNIX_EPOCH + Duration::from_secs(1_781_352_000 + 3661);
        assert_eq!(output_name(t, true), "talking-head-20260613-130101.mp4");
        assert_eq!(
            output_name(UNIX_EPOCH, false),
            "talking-head-19700101-000000"
        );
        // A leap day.
        let t = UNIX_EPOCH + Duration::from_secs(951_782_400);
        assert_eq!(output_name(t, false), "talking-head-20000229-000000");
    }

    #[test]
    fn maryxml_cannot_be_recorded() {
        assert_eq!(input_of("Hello.").expect("text"), "text");
        assert_eq!(input_of("<speak>Hi</speak>").expect("ssml"), "ssml");
        assert!(input_of("<maryxml/>")
            .expect_err("maryxml")
            .to_string()
            .contains("MaryXML"));
    }
}
