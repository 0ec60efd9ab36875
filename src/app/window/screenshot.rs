//! The screenshot of the whole window (`talking-head app --screenshot FILE`): taken once the
//! face has settled, written as a PNG, then the window closes.

use super::App;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A screenshot the app takes of its whole window once the face has settled, then closes.
#[derive(Debug, Clone)]
pub struct ScreenshotJob {
    /// The PNG to write.
    pub path: PathBuf,
    /// What happened: `Ok` once written, `Err` with the reason.
    pub result: Arc<Mutex<Option<Result<(), String>>>>,
}

#[derive(Debug, Default)]
pub(super) struct ScreenshotState {
    settled_frames: u32,
    requested: bool,
}

impl App {
    /// Takes a screenshot once the face has settled, then closes the window.
    pub fn set_screenshot(&mut self, job: ScreenshotJob) {
        self.screenshot = Some((job, ScreenshotState::default()));
    }

    /// Takes the screenshot once the face has settled (a few frames at rest, after 3 s of
    /// simulation, or at 6 s whatever it does), then closes the window once it is written.
    pub(super) fn screenshot_step(&mut self, ctx: &egui::Context, moving: bool) {
        let ready = self.renderer_ready && self.sim.is_some();
        // The face has had time to settle after its start (the simulation from rest takes
        // about a second); past 6 s it is taken even if the skin still trembles.
        let sim_time = self.shown.current.time;
        let old_enough = sim_time >= Duration::from_secs(3);
        let overdue = sim_time >= Duration::from_secs(6);
        let Some((job, state)) = &mut self.screenshot else {
            return;
        };
        if let Ok(r) = job.result.lock() {
            if r.is_some() {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                return;
            }
        }
        if !ready || state.requested {
            return;
        }
        if !old_enough {
            ctx.request_repaint();
            return;
        }
        // A few frames with the face at rest, so what is shown is the settled face.
        if moving {
            state.settled_frames = 0;
        } else {
            state.settled_frames += 1;
        }
        if state.settled_frames < 3 && !overdue {
            ctx.request_repaint();
            return;
        }
        state.requested = true;
        let path = job.path.clone();
        let result = Arc::clone(&job.result);
        let ctx2 = ctx.clone();
        ctx.request_screenshot(move |image| {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let outcome = match image::RgbaImage::from_raw(w as u32, h as u32, bytes) {
                Some(img) => img
                    .save(&path)
                    .map_err(|e| format!("cannot write {}: {e}", path.display())),
                None => Err("the screenshot has the wrong size".to_string()),
            };
            if let Ok(mut r) = result.lock() {
                *r = Some(outcome);
            }
            ctx2.request_repaint();
        });
    }
}
