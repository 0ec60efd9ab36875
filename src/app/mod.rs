//! The desktop app: one window with the face in 3-D between the emotion panel (the disc, power,
//! word search, neutral, the blend's basics and weights) and the expert panel (every control as
//! a slider, jaw, eyes and head, debug views).
//!
//! Threads (see ARCHITECTURE.md):
//! - the main thread runs eframe: egui at display rate, the face drawn through an egui-wgpu
//!   paint callback ([`face_view`]) from an interpolation of the last two simulation states;
//! - "sim" ([`sim_thread`]) steps the face ([`PhysicsStepper`]: `face::sim`) at a fixed 40 Hz on a drift-free schedule; the UI
//!   sends it target controls over a bounded channel and reads its states from a triple buffer
//!   (the `triple_buffer` crate), so neither waits for the other;
//! - "head-load" builds the head and bakes its light once at start-up, so the window opens at
//!   once;
//! - "tts" ([`speech`]) turns the text box into speech and a face time-line sentence by
//!   sentence when Speak is pressed; rodio's thread plays it, and its sample clock drives the
//!   face; with no audio device a silent output paced by the wall clock stands in (said once).
//!
//! Main entry: [`run`] with [`AppOptions`]; [`window::App`] is the eframe application.
//!
//! ```no_run
//! talking_head::app::run(talking_head::app::AppOptions::default()).unwrap();
//! ```

pub mod face_view;
#[cfg(feature = "test-support")]
pub mod headless;
pub mod nested;
pub mod quality;
pub mod record;
pub mod settings;
pub mod sim_thread;
pub mod speech;
pub mod ui_painter;
pub mod window;

pub use settings::Settings;
pub use window::App;

use crate::controls::FaceControls;
use crate::face::sim::{FaceState, Simulator};
use crate::face::HeadModel;
use crate::render::{Look, Renderer, TargetFormat};
use sim_thread::{FaceStepper, RealClock, RestPose};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// What can stop the app.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// No window system to open a window on.
    #[error(
        "no display: the desktop app needs a window system (DISPLAY or WAYLAND_DISPLAY is not \
         set; on a headless machine run it under `xvfb-run -a`). The command-line tools work \
         without one: talking-head expression, emotions, head, maryxml, say, render \
         (talking-head --help)"
    )]
    NoDisplay,
    /// No graphics adapter at all, not even a software one.
    #[error(
        "no graphics adapter found ({0}); install a GPU driver or Mesa's software renderer \
         (Debian: mesa-vulkan-drivers for Vulkan, libgl1-mesa-dri for OpenGL)"
    )]
    NoGpu(String),
    /// The window or its renderer could not be made.
    #[error("cannot open the window: {0}")]
    Window(String),
    /// A bad option.
    #[error("{0}")]
    BadArgument(String),
    /// The screenshot was not written.
    #[error("screenshot: {0}")]
    Screenshot(String),
    /// Data the app needs did not load.
    #[error("{0}")]
    Data(String),
    /// The head did not build.
    #[error(transparent)]
    Head(#[from] crate::face::FaceError),
    /// The renderer could not do its part (preparing the head, choosing a quality tier).
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// The simulation thread did not start.
    #[error(transparent)]
    Simulation(#[from] sim_thread::SimThreadError),
    /// The operating system would not start a worker thread.
    #[error("cannot start the {name} thread: {source}")]
    ThreadStart {
        /// The thread's name.
        name: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// A worker thread stopped before it gave its result.
    #[error("the {0} thread stopped")]
    ThreadStopped(&'static str),
}

/// How to start the app.
#[derive(Debug, Clone, Default)]
pub struct AppOptions {
    /// Inner window size in points (default: `assets/app.toml`).
    pub size: Option<[f32; 2]>,
    /// The emotion to start with (a word or coordinates), taken at once.
    pub emotion: Option<String>,
    /// Write a PNG of the whole window once the face has settled, then quit.
    pub screenshot: Option<PathBuf>,
    /// The quality (auto or a tier); `None` takes `[render] quality` of the user's
    /// configuration file, else of `assets/app.toml`.
    pub quality: Option<crate::render::QualityChoice>,
}

/// Whether egui dithers its colours. Its panels are flat colours that do not band, and a
/// software renderer pays for the noise at every pixel of the window; the face's gradients are
/// the renderer's own.
pub(crate) const DITHERING: bool = false;

/// The mass-spring simulation of [`crate::face::sim`] behind the thread's [`FaceStepper`] seam:
/// one [`Simulator`] and the [`FaceState`] it steps.
pub struct PhysicsStepper {
    sim: Simulator,
    state: FaceState,
}

impl PhysicsStepper {
    /// The simulation of `head`, starting at rest.
    pub fn new(head: &Arc<HeadModel>) -> Result<PhysicsStepper, crate::face::FaceError> {
        let sim = Simulator::new(Arc::clone(head))?;
        let state = sim.rest_state();
        Ok(PhysicsStepper { sim, state })
    }

    /// The simulated state.
    pub fn state(&self) -> &FaceState {
        &self.state
    }
}

impl FaceStepper for PhysicsStepper {
    fn step(&mut self, controls: &FaceControls) {
        // The simulator never leaves a non-finite state: bad attempts are rolled back inside.
        let _report = self.sim.step(&mut self.state, controls);
    }

    fn skin_nodes(&self) -> &[glam::Vec3] {
        &self.state.skin
    }

    fn step_s(&self) -> Option<f64> {
        Some(self.sim.dt())
    }
}

/// What moves the skin on the simulation thread for a head: the mass-spring simulation; if its
/// constants do not load, the head at rest (jaw, eyes and head still follow their controls)
/// and the reason, which the app shows.
pub fn face_stepper(head: &Arc<HeadModel>) -> Result<Box<dyn FaceStepper>, crate::face::FaceError> {
    PhysicsStepper::new(head).map(|s| Box::new(s) as Box<dyn FaceStepper>)
}

/// The head at rest, for when the simulation cannot start.
pub fn rest_stepper(head: &Arc<HeadModel>) -> Box<dyn FaceStepper> {
    Box::new(RestPose::new(head.skin.rest_positions.clone()))
}

/// Rank of an adapter kind: real GPUs first, software last.
fn adapter_rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// Whether there is any adapter on the backends in use.
fn probe_adapter(backends: wgpu::Backends) -> Result<(), AppError> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    if adapters.is_empty() {
        return Err(AppError::NoGpu(format!("backends tried: {backends:?}")));
    }
    Ok(())
}

/// The settings with the user's `[render] quality`, and a note when the user's configuration
/// file could not be used.
fn settings_with_user_config() -> Result<(Settings, Option<String>), AppError> {
    let mut settings = Settings::builtin().map_err(|e| AppError::Data(e.to_string()))?;
    let Some(path) = crate::speech::synth::diphone::config::user_config_path() else {
        return Ok((settings, None));
    };
    if !path.is_file() {
        return Ok((settings, None));
    }
    let text = match crate::limits::read_text_file(&path) {
        Ok(t) => t,
        Err(e) => {
            return Ok((
                settings,
                Some(format!("{e}; the built-in settings are used")),
            ))
        }
    };
    match settings.apply_user_config(&text, &path) {
        Ok(_) => Ok((settings, None)),
        Err(e) => Ok((
            settings,
            Some(format!("{e}; the built-in settings are used")),
        )),
    }
}

/// Opens the window and runs until it is closed.
pub fn run(options: AppOptions) -> Result<(), AppError> {
    let (mut settings, config_note) = settings_with_user_config()?;
    if let Some(q) = &options.quality {
        settings.render.quality = q.to_string();
    }
    let model =
        crate::emotion::EmotionModel::builtin().map_err(|e| AppError::Data(e.to_string()))?;
    let start_point = start_point(&model, &options)?;
    let look = Look::builtin().map_err(|e| AppError::Data(e.to_string()))?;
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err(AppError::NoDisplay);
    }
    let backends =
        wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY | wgpu::Backends::GL);
    probe_adapter(backends)?;
    let size = options
        .size
        .unwrap_or([settings.window.width, settings.window.height]);
    let native = native_options(backends, size);

    let screenshot = options
        .screenshot
        .clone()
        .map(|path| window::ScreenshotJob {
            path,
            result: Arc::new(Mutex::new(None)),
        });
    let start = StartUp {
        model,
        settings,
        look,
        config_note,
        start_point,
        screenshot: screenshot.clone(),
    };
    let result = eframe::run_native(
        "talking-head",
        native,
        Box::new(move |cc| create_app(cc, start)),
    );
    if let Err(e) = result {
        let text = e.to_string();
        if text.to_lowercase().contains("adapter") {
            return Err(AppError::NoGpu(text));
        }
        return Err(AppError::Window(text));
    }
    screenshot_outcome(screenshot)
}

/// One sample a pixel for egui (it antialiases its own shapes); the face is antialiased in the
/// renderer's own attachments, as its quality tier says.
const EGUI_SAMPLES: u32 = 1;

/// The emotion to start with, when the options name one.
fn start_point(
    model: &crate::emotion::EmotionModel,
    options: &AppOptions,
) -> Result<Option<crate::emotion::EmotionPoint>, AppError> {
    match &options.emotion {
        Some(text) => Ok(Some(
            model
                .parse_point(text)
                .map_err(|e| AppError::BadArgument(e.to_string()))?,
        )),
        None => Ok(None),
    }
}

/// The window's options: its title and size, and wgpu on `backends` with the best adapter
/// that can draw into the window (real GPUs first).
fn native_options(backends: wgpu::Backends, size: [f32; 2]) -> eframe::NativeOptions {
    let mut wgpu_setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    wgpu_setup.instance_descriptor.backends = backends;
    wgpu_setup.native_adapter_selector = Some(Arc::new(|adapters, surface| {
        adapters
            .iter()
            .filter(|a| surface.is_none_or(|s| a.is_surface_supported(s)))
            .min_by_key(|a| adapter_rank(a.get_info().device_type))
            .cloned()
            .ok_or_else(|| "no graphics adapter can draw into the window".to_string())
    }));
    eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("talking-head")
            .with_inner_size(size)
            .with_min_inner_size([800.0, 500.0]),
        renderer: eframe::Renderer::Wgpu,
        // The face is drawn into its own attachments and shown as an image: the window's pass
        // needs no depth (clearing one would cost a software renderer every frame).
        depth_buffer: 0,
        multisampling: EGUI_SAMPLES as u16,
        dithering: DITHERING,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(wgpu_setup),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// What the window's first frame needs to make the app.
struct StartUp {
    model: crate::emotion::EmotionModel,
    settings: Settings,
    look: Look,
    config_note: Option<String>,
    start_point: Option<crate::emotion::EmotionPoint>,
    screenshot: Option<window::ScreenshotJob>,
}

/// Makes the app once eframe has its wgpu device: the face's renderer installed in egui-wgpu's
/// callback resources, the app told about the adapter and a lost device, the notes shown, the
/// audio device tried once, and the head loading in the background.
fn create_app(
    cc: &eframe::CreationContext<'_>,
    start: StartUp,
) -> Result<Box<dyn eframe::App>, Box<dyn std::error::Error + Send + Sync>> {
    let rs = cc
        .wgpu_render_state
        .as_ref()
        .ok_or("eframe gave no wgpu render state")?;
    let target = TargetFormat {
        color: rs.target_format,
        depth: None,
        samples: EGUI_SAMPLES,
    };
    let renderer = Renderer::new(&rs.device, &rs.queue, target, start.look.clone())
        .map_err(|e| e.to_string())?;
    {
        let mut egui_renderer = rs.renderer.write();
        let resources = &mut egui_renderer.callback_resources;
        face_view::install_renderer(resources, renderer);
        nested::install_painter(
            resources,
            &rs.device,
            ui_painter::UiTarget {
                color: target.color,
                depth: target.depth,
                samples: target.samples,
            },
        );
    }
    let info = rs.adapter.get_info();
    let mut app = App::new(
        start.model,
        start.settings,
        Arc::new(RealClock::new()),
        Box::new(face_stepper),
    );
    app.set_adapter(format!("{} ({:?})", info.name, info.device_type));
    let lost = app.gpu_lost_signal();
    rs.device.set_device_lost_callback(move |reason, message| {
        if let Ok(mut l) = lost.lock() {
            *l = Some(format!("{reason:?}: {}", crate::limits::quote(&message)));
        }
    });
    app.set_software_renderer(crate::render::is_software_adapter(&info));
    if let Some(n) = &start.config_note {
        eprintln!("note: {n}");
        app.notice(n.clone());
    }
    if let Some(p) = start.start_point {
        app.start_at(p);
    }
    // Each utterance opens the device anew; this only finds out once whether there is one.
    if let Err(e) = crate::audio::Output::open_default(16_000, 1_600) {
        let msg =
            format!("no audio device ({e}): the face speaks silently, clocked by the wall clock");
        eprintln!("note: {msg}");
        app.notice(msg);
        app.set_audio_opener(speech::silent_audio());
    }
    app.load_head_in_background(start.look)?;
    if let Some(job) = start.screenshot {
        app.set_screenshot(job);
    }
    Ok(Box::new(window::WindowApp::new(app)))
}

/// Whether the screenshot asked for was written.
fn screenshot_outcome(screenshot: Option<window::ScreenshotJob>) -> Result<(), AppError> {
    if let Some(job) = screenshot {
        let outcome = job.result.lock().ok().and_then(|r| r.clone());
        match outcome {
            Some(Ok(())) => {}
            Some(Err(e)) => return Err(AppError::Screenshot(e)),
            None => {
                return Err(AppError::Screenshot(
                    "the window closed before the screenshot was taken".into(),
                ))
            }
        }
    }
    Ok(())
}
