//! The wgpu renderer: draws the head (skin, eyes, teeth, tongue, lashes and brows) lit by a
//! three-point studio rig, with sRGB output, into an offscreen image or into a render pass
//! someone else owns (the app's egui paint callback), at one of the look's quality tiers
//! (`high`: 4× MSAA, soft shadows, every shading term; cheaper tiers for software renderers
//! draw fewer pixels and simpler shading, then upscale).
//!
//! Main types:
//! - [`HeadMesh`] and [`FrameState`]: the renderer's input as plain data (meshes at rest, and
//!   what moves each frame: skin positions, eye rotations, jaw and tongue transforms, tints,
//!   muscles for the debug view). The face module converts its own types into these.
//! - [`Renderer`]: the long-lived part (pipelines, buffers, textures for one head). Its
//!   [`Renderer::prepare`] uploads one frame and records the shadow pass into a command encoder;
//!   [`Renderer::paint`] records the draws into a given render pass. Neither knows who owns
//!   the pass.
//! - [`OffscreenTarget`] and [`Renderer::render_image`]: an owned target with readback to
//!   RGBA8 (sRGB) for images, videos and tests.
//! - [`QualityTier`] and [`QualityLook`] (`[quality]` in the look file), [`QualityChoice`]
//!   (auto or a tier) and [`is_software_adapter`], which the automatic choice rests on.
//! - [`DrawData`]: the CPU side of a frame (per-vertex normals recomputed in parallel from the
//!   simulated positions, eyelashes carried by the skin, muscle tubes, uniforms), usable without
//!   a GPU.
//! - [`Camera`] (presets front, three-quarter, profile, plus orbit), [`Look`] (lights,
//!   materials, background and skin paint from `assets/render/look.toml`), [`ViewMode`]
//!   (shaded, wireframe, skull, muscles).
//!
//! This module knows nothing of egui. Its input types are its own; [`face_adapter`] converts
//! the face model ([`crate::face::HeadModel`]) and its controls into them.
//!
//! ```no_run
//! use talking_head::render::*;
//! let gpu = Gpu::new(&GpuOptions::from_env())?;
//! let look = Look::builtin()?;
//! let head = procedural_head();
//! let mut renderer = Renderer::new(&gpu.device, &gpu.queue, TargetFormat::offscreen(), look.clone())?;
//! renderer.set_head(&gpu.device, &gpu.queue, &head)?;
//! let mut target = OffscreenTarget::new(&gpu.device, 512, 512)?;
//! let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
//! let image = renderer.render_image(&gpu, &mut target, &FrameState::rest(), &view)?;
//! image.save("face.png").map_err(|e| RenderError::Image(e.to_string()))?;
//! # Ok::<(), RenderError>(())
//! ```

pub mod bake;
mod camera;
mod draw;
pub mod face_adapter;
mod folds;
mod gpu;
mod look;
mod normals;
mod offscreen;
mod pipelines;
/// For the app's egui painter, whose texture bindings are laid out as the renderer's.
#[cfg(feature = "app")]
pub(crate) use pipelines::{sampler_entry, texture_entry};
#[cfg(any(test, feature = "test-support"))]
mod procedural;
pub mod quality;
mod renderer;
mod scene;
pub mod shaders;
pub mod skin_texture;

pub use camera::{Camera, CameraPreset};
pub use draw::{DrawData, PreparedHead, View};
pub use folds::SkinStrain;
pub use gpu::{Gpu, GpuOptions};
pub use look::{
    linear_channel_to_srgb, srgb_channel_to_linear, srgb_to_linear, Look, BUILTIN_LOOK,
};
pub use normals::VertexNormals;
pub use offscreen::{image_difference, ImageDifference, OffscreenTarget};
#[cfg(any(test, feature = "test-support"))]
pub use procedural::{procedural_head, procedural_muscles, ProceduralPose};
pub use quality::{
    is_software_adapter, QualityChoice, QualityLook, QualityTier, ShadowTechnique, Upscale,
};
pub use renderer::{Renderer, TargetFormat};
pub use scene::{
    gaze_rotation, Aabb, Attachment, FrameState, HeadMesh, Material, MeshPart, MuscleStrand,
    RegionTint, SkinRegion, ViewMode,
};

/// What can go wrong while rendering.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// No graphics adapter on the requested backends.
    #[error(
        "no graphics adapter found (backends: {backends}): {reason}; install a GPU driver or a \
         software renderer (Debian: mesa-vulkan-drivers for Vulkan, libgl1-mesa-dri for OpenGL)"
    )]
    NoAdapter {
        /// The backends that were tried.
        backends: String,
        /// What wgpu said.
        reason: String,
    },
    /// The adapter would not give a device.
    #[error("cannot open the graphics device: {0}")]
    Device(String),
    /// A shader does not compile.
    #[error("shader {file}: {message}")]
    Shader {
        /// The file under `shaders/`.
        file: String,
        /// The compiler's message.
        message: String,
    },
    /// wgpu rejected a pipeline or resource.
    #[error("the graphics device rejected {what}: {message}")]
    Gpu {
        /// What was being created or done.
        what: String,
        /// wgpu's message.
        message: String,
    },
    /// The head's meshes cannot be drawn.
    #[error("mesh part `{part}`: {problem}")]
    BadMesh {
        /// The part (or landmark).
        part: String,
        /// What is wrong.
        problem: String,
    },
    /// A frame does not fit the head it is drawn on.
    #[error("frame: {0}")]
    BadFrame(String),
    /// A look file is malformed.
    #[error("{file}: {message}")]
    BadLook {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A bad size, camera or view name.
    #[error("{0}")]
    BadArgument(String),
    /// Nothing to draw yet.
    #[error("no head has been given to the renderer")]
    NoHead,
    /// Reading the image back from the GPU failed.
    #[error("cannot read the image back from the GPU: {0}")]
    Readback(String),
    /// Writing or reading an image file failed.
    #[error("image: {0}")]
    Image(String),
}
