//! The head: built on the "head-load" thread while the window is already open
//! ([`App::load_head_in_background`]), then attached: uploaded to the renderer, the camera
//! framed on it and the simulation thread started ([`App::attach_head`]).

use super::App;
use crate::app::face_view::{CameraControl, FaceResources};
use crate::app::sim_thread::{SimCommand, SimThread};
use crate::app::AppError;
use crate::face::HeadModel;
use crate::render::{face_adapter, CameraPreset, HeadMesh, Look, PreparedHead};
use std::sync::mpsc::TryRecvError;
use std::sync::Arc;

/// The head, ready for the simulation and the renderer (made on the "head-load" thread).
pub struct LoadedHead {
    /// The anatomical head the simulation moves.
    pub model: Arc<HeadModel>,
    /// Its meshes for the renderer.
    pub mesh: HeadMesh,
    /// Baked light and painted skin, ready to upload.
    pub prepared: PreparedHead,
    /// Landmarks the renderer missed.
    pub warnings: Vec<String>,
}

impl LoadedHead {
    /// Builds the built-in head and prepares it for the renderer with `look` (the slow part:
    /// light is baked by ray casting).
    pub fn builtin(look: &Look) -> Result<LoadedHead, AppError> {
        let model = Arc::new(HeadModel::builtin()?);
        let mesh = face_adapter::head_mesh(&model);
        let prepared = PreparedHead::new(&mesh, look)?;
        Ok(LoadedHead {
            model,
            mesh,
            prepared,
            warnings: Vec::new(),
        })
    }
}

impl App {
    /// Starts the simulation thread for `head` (the face is drawn once a renderer has it).
    pub fn start_simulation(&mut self, head: Arc<HeadModel>) -> Result<(), AppError> {
        let stepper = match (self.make_stepper)(&head) {
            Ok(s) => s,
            Err(e) => {
                self.notice(format!("no simulation ({e}): the skin stays at rest"));
                crate::app::rest_stepper(&head)
            }
        };
        let mut sim = SimThread::spawn(stepper, Arc::clone(&self.clock), self.sim_config)?;
        // The face breathes by the rules of `emotions/bodily.toml`, as in recordings.
        if let Some(signs) = &self.bodily {
            sim.send(SimCommand::Breathing(Some(Arc::new(
                signs.breathing.clone(),
            ))));
        }
        sim.set_activation(self.emotion.point.activation);
        self.sim = Some(sim);
        self.head = Some(head);
        self.sent = None;
        self.refresh_target(true);
        Ok(())
    }

    /// Builds the head on a "head-load" thread, so the window opens at once.
    pub fn load_head_in_background(&mut self, look: Look) -> Result<(), AppError> {
        self.look = Some(look.clone());
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        std::thread::Builder::new()
            .name("head-load".into())
            .spawn(move || {
                let _ = tx.send(LoadedHead::builtin(&look));
            })
            .map_err(|source| AppError::ThreadStart {
                name: "head-load",
                source,
            })?;
        self.loading = Some(rx);
        Ok(())
    }

    /// Takes the head from the "head-load" thread once it is there, and attaches it.
    pub(super) fn poll_loading(&mut self, render_state: Option<&egui_wgpu::RenderState>) {
        let Some(rx) = &self.loading else {
            return;
        };
        let loaded = match rx.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => Err(AppError::ThreadStopped("head-load")),
        };
        self.loading = None;
        match loaded {
            Ok(l) => match render_state {
                Some(rs) => {
                    let mut renderer = rs.renderer.write();
                    self.attach_head(
                        l,
                        Some((&rs.device, &rs.queue, &mut renderer.callback_resources)),
                    );
                }
                None => self.attach_head(l, None),
            },
            Err(e) => self.error(format!("cannot build the head: {e}")),
        }
    }

    /// Gives the app its head: uploads it to the renderer in `gpu`'s callback resources (when
    /// given), frames the camera and starts the simulation thread.
    pub fn attach_head(
        &mut self,
        loaded: LoadedHead,
        gpu: Option<(
            &wgpu::Device,
            &wgpu::Queue,
            &mut egui_wgpu::CallbackResources,
        )>,
    ) {
        for w in &loaded.warnings {
            self.notice(format!("head: {w}"));
        }
        if let Some((device, queue, resources)) = gpu {
            if let Some(face) = resources.get_mut::<FaceResources>() {
                match face
                    .renderer
                    .set_prepared_head(device, queue, loaded.prepared)
                {
                    Ok(warnings) => {
                        for w in warnings {
                            self.notice(format!("render: {w}"));
                        }
                        self.renderer_ready = true;
                    }
                    Err(e) => self.error(format!("cannot upload the head: {e}")),
                }
            }
        }
        self.camera = self
            .look
            .as_ref()
            .map(|look| CameraControl::new(&loaded.mesh, look, CameraPreset::Front));
        self.head_mesh = Some(loaded.mesh);
        if let Err(e) = self.start_simulation(loaded.model) {
            self.error(e.to_string());
        }
    }
}
