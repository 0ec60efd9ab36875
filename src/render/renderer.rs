//! The long-lived renderer: device-side pipelines, buffers and textures for one head, and the
//! two halves of drawing a frame.
//!
//! - [`Renderer::prepare`] runs the CPU side ([`DrawData::update`]), uploads what changed and
//!   records the frame into the caller's command encoder: the key light's shadow pass and the
//!   scene, drawn into the renderer's own face image at the quality tier's internal resolution
//!   and sample count.
//! - [`Renderer::paint`] records, into a render pass the caller owns (the app's egui paint
//!   callback), one triangle that brings the face image to the pass's viewport: an exact copy
//!   at full resolution, otherwise the tier's upscale filter. Painting again without a new
//!   `prepare` shows the same face without drawing it again (the app does so when only its
//!   panels changed).
//! - [`Renderer::render_image`] draws a frame into an [`OffscreenTarget`] and reads it back;
//!   [`Renderer::submit_image`] only submits it, so that the caller can read frame n while
//!   frame n + 1 renders (video recording). At full resolution the scene resolves straight
//!   into the target, with no extra pass.
//!
//! The [`QualityTier`] ([`Renderer::set_quality`]) sets the sample count, the internal
//! resolution, the shadow technique and the shaders' switches; each tier's pipelines are built
//! the first time it is used and kept. [`TargetFormat`] (colour format, depth format if any,
//! sample count) is that of the pass `paint` records into; a non-sRGB colour format reads the
//! face image's encoded bytes as they are (a second view of it), so no pass converts colour in
//! a shader.
//!
//! In the app, the renderer lives in egui-wgpu's callback resources (it is `Send + Sync`): the
//! paint callback's `prepare` calls [`Renderer::prepare`] with egui's encoder and the callback
//! rectangle's size in pixels, its `paint` calls [`Renderer::paint`]. The target format is
//! eframe's: the surface format, no depth (its `depth_buffer` is 0) and its `multisampling`.
//!
//! The app draws between 40 Hz simulation steps: it keeps the last two simulated frames and
//! hands `prepare` [`FrameState::interpolate`] of them (or [`FrameState::interpolate_into`] a
//! frame it keeps, so nothing is allocated per frame), with the fraction of a step that has
//! passed since the newer one.
//!
//! ```no_run
//! use talking_head::render::*;
//! let gpu = Gpu::new(&GpuOptions::from_env())?;
//! let look = Look::builtin()?;
//! let head = procedural_head();
//! let mut r = Renderer::new(&gpu.device, &gpu.queue, TargetFormat::offscreen(), look.clone())?;
//! r.set_head(&gpu.device, &gpu.queue, &head)?;
//! let fast = look.quality.tier("fast").expect("a fast tier").clone();
//! r.set_quality(&gpu.device, &fast)?;
//! let view = View::new(Camera::framing(&head, CameraPreset::ThreeQuarter, &look.cameras));
//! let mut target = OffscreenTarget::new(&gpu.device, 640, 480)?;
//! let image = r.render_image(&gpu, &mut target, &FrameState::rest(), &view)?;
//! assert_eq!(image.width(), 640);
//! # Ok::<(), RenderError>(())
//! ```

use super::draw::{DrawData, MuscleVertex, PreparedHead, View};
use super::gpu::Gpu;
use super::look::Look;
use super::offscreen::OffscreenTarget;
use super::pipelines::{
    shadow_pipeline, upscale_pipeline, Attachments, Layouts, Modules, ScenePipelines, UpscaleMode,
    UpscaleRaw, SCENE_COLOR, SCENE_DEPTH, SHADOW_FORMAT,
};
use super::quality::{QualityTier, ShadowTechnique, Upscale};
use super::scene::{FrameState, HeadMesh, Material, ViewMode};
use super::RenderError;
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// The formats of the pass [`Renderer::paint`] draws into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TargetFormat {
    /// Colour attachment format.
    pub color: wgpu::TextureFormat,
    /// Depth attachment format, if the pass has one (the face image is shown without
    /// depth; a pass that has one gets pipelines that leave it alone).
    pub depth: Option<wgpu::TextureFormat>,
    /// MSAA sample count (1 or 4).
    pub samples: u32,
}

impl TargetFormat {
    /// A pass like [`OffscreenTarget`]'s: RGBA8 sRGB, 32-bit float depth, one sample (the
    /// renderer antialiases in its own attachments).
    pub fn offscreen() -> TargetFormat {
        TargetFormat {
            color: wgpu::TextureFormat::Rgba8UnormSrgb,
            depth: Some(wgpu::TextureFormat::Depth32Float),
            samples: 1,
        }
    }
}

struct PartGpu {
    material: Material,
    closed: bool,
    dynamic: wgpu::Buffer,
    statics: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    lines: wgpu::Buffer,
    line_count: u32,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

struct HeadGpu {
    prepared: PreparedHead,
    draw: DrawData,
    parts: Vec<PartGpu>,
    textures: SkinTextures,
}

/// The skin's painted textures and their bind groups, one per anisotropy a tier asked for.
struct SkinTextures {
    color: wgpu::TextureView,
    regions: wgpu::TextureView,
    binds: HashMap<u16, wgpu::BindGroup>,
}

impl SkinTextures {
    /// Makes the bind group whose sampler has `anisotropy`, if not made yet.
    fn ensure(&mut self, device: &wgpu::Device, layout: &wgpu::BindGroupLayout, anisotropy: u16) {
        if self.binds.contains_key(&anisotropy) {
            return;
        }
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("skin"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            anisotropy_clamp: anisotropy.max(1),
            ..Default::default()
        });
        let bind = bind_group(
            device,
            "skin textures",
            layout,
            [
                wgpu::BindingResource::TextureView(&self.color),
                wgpu::BindingResource::TextureView(&self.regions),
                wgpu::BindingResource::Sampler(&sampler),
            ],
        );
        self.binds.insert(anisotropy, bind);
    }
}

struct MuscleGpu {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    vertex_capacity: usize,
    index_capacity: usize,
}

/// The key light's shadow map and the bind group that reads it.
struct ShadowMap {
    size: u32,
    view: wgpu::TextureView,
}

/// The attachments the scene is drawn into: an MSAA colour attachment (with more than one
/// sample), a depth attachment, and the single-sample face image the upscale pass reads
/// (when the face is not resolved straight into someone else's texture).
struct FaceTarget {
    size: [u32; 2],
    samples: u32,
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    image: Option<FaceImage>,
}

struct FaceImage {
    view: wgpu::TextureView,
    /// The image for the upscale pass into an sRGB destination: read decoded (linear), filtered
    /// in linear light, encoded again as the destination is written.
    bind_srgb: wgpu::BindGroup,
    /// The same texels for a destination that is not sRGB (a window's surface, often): read as
    /// the bytes they are (already encoded) and written so, with no conversion either way, which
    /// a software rasteriser would pay for at every pixel; filtered between encoded values.
    bind_raw: wgpu::BindGroup,
}

impl FaceImage {
    /// The bind group for an upscale into `destination`.
    fn bind_for(&self, destination: wgpu::TextureFormat) -> &wgpu::BindGroup {
        if destination.is_srgb() {
            &self.bind_srgb
        } else {
            &self.bind_raw
        }
    }
}

/// Where a frame's scene pass resolves to.
enum Destination<'a> {
    /// The face image, for the upscale pass.
    FaceImage,
    /// Someone else's single-sample texture of the same size (an offscreen target).
    Texture(&'a wgpu::TextureView),
}

/// Draws heads. Holds the pipelines of the quality tiers used so far, the face's own
/// attachments, and the GPU data of one head.
pub struct Renderer {
    target: TargetFormat,
    look: Look,
    tier: QualityTier,
    layouts: Layouts,
    modules: Modules,
    globals: wgpu::Buffer,
    globals_bind: wgpu::BindGroup,
    shadow_globals_bind: wgpu::BindGroup,
    shadow_sampler: wgpu::Sampler,
    shadow: ShadowMap,
    shadow_pipeline: wgpu::RenderPipeline,
    /// Scene pipelines by tier name.
    scenes: HashMap<String, ScenePipelines>,
    /// Upscale pipelines by destination.
    /// The upscale pipelines made so far, by destination and filter.
    upscales: HashMap<(Attachments, UpscaleMode), wgpu::RenderPipeline>,
    /// The filter the face image prepared last is shown with.
    upscale_mode: UpscaleMode,
    upscale_params: wgpu::Buffer,
    image_sampler: wgpu::Sampler,
    face: Option<FaceTarget>,
    /// The viewport the face image was last drawn for, by [`Renderer::prepare`].
    prepared_for: Option<[u32; 2]>,
    /// What it was drawn from.
    drawn: Option<(FrameState, View)>,
    head: Option<HeadGpu>,
    muscles: Option<MuscleGpu>,
    muscle_index_count: u32,
    mode: ViewMode,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("target", &self.target)
            .field("tier", &self.tier.name)
            .field("has_head", &self.head.is_some())
            .finish()
    }
}

fn gpu_error(what: &str) -> impl Fn(wgpu::Error) -> RenderError + '_ {
    move |e| RenderError::Gpu {
        what: what.into(),
        message: e.to_string(),
    }
}

impl Renderer {
    /// Builds the pipelines of the look's best tier (the first of `[quality]`) for drawing the
    /// face into passes of `target`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: TargetFormat,
        look: Look,
    ) -> Result<Renderer, RenderError> {
        let _ = queue;
        if !matches!(target.samples, 1 | 4) {
            return Err(RenderError::BadArgument(format!(
                "MSAA sample count {} is not supported (1 or 4)",
                target.samples
            )));
        }
        let tier = look
            .quality
            .tiers
            .first()
            .cloned()
            .ok_or_else(|| RenderError::BadArgument("the look has no quality tiers".into()))?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let layouts = Layouts::new(device);
        let modules = Modules::new(device);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<super::draw::GlobalsRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow = shadow_map(device, shadow_size(device, &look, &tier));
        let globals_bind = globals_bind_group(device, &layouts, &globals, &shadow, &shadow_sampler);
        let shadow_globals_bind = bind_group(
            device,
            "shadow globals",
            &layouts.shadow_globals,
            [globals.as_entire_binding()],
        );
        let shadow_pipeline = shadow_pipeline(device, &modules, &layouts);
        let mut scenes = HashMap::new();
        scenes.insert(
            tier.name.clone(),
            ScenePipelines::build(device, &modules, &layouts, &tier, &[]),
        );
        let window = Attachments {
            color: target.color,
            depth: target.depth,
            samples: target.samples,
        };
        let mut upscales = HashMap::new();
        upscales.insert(
            (window, UpscaleMode::CatmullRom),
            upscale_pipeline(device, &modules, &layouts, window, UpscaleMode::CatmullRom),
        );
        let upscale_params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("upscale"),
            size: std::mem::size_of::<UpscaleRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let image_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("face image"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_error("the render pipelines")(e));
        }
        Ok(Renderer {
            target,
            look,
            tier,
            layouts,
            modules,
            globals,
            globals_bind,
            shadow_globals_bind,
            shadow_sampler,
            shadow,
            shadow_pipeline,
            scenes,
            upscales,
            upscale_mode: UpscaleMode::CatmullRom,
            upscale_params,
            image_sampler,
            face: None,
            prepared_for: None,
            drawn: None,
            head: None,
            muscles: None,
            muscle_index_count: 0,
            mode: ViewMode::Shaded,
        })
    }

    /// A renderer for [`OffscreenTarget`]s with `head` set: what the command line, the tests
    /// and video recording need. Returns the warnings about missing landmarks too.
    pub fn offscreen(
        gpu: &Gpu,
        look: Look,
        head: &HeadMesh,
    ) -> Result<(Renderer, Vec<String>), RenderError> {
        let mut r = Renderer::new(&gpu.device, &gpu.queue, TargetFormat::offscreen(), look)?;
        let warnings = r.set_head(&gpu.device, &gpu.queue, head)?;
        Ok((r, warnings))
    }

    /// The format of the passes [`Renderer::paint`] records into.
    pub fn target(&self) -> TargetFormat {
        self.target
    }

    /// The look in use.
    pub fn look(&self) -> &Look {
        &self.look
    }

    /// The quality tier frames are drawn with.
    pub fn quality(&self) -> &QualityTier {
        &self.tier
    }

    /// Draws the next frames with `tier`: builds its pipelines the first time (a software
    /// renderer compiles shaders for a noticeable moment), resizes the shadow map if the tier
    /// wants another size.
    pub fn set_quality(
        &mut self,
        device: &wgpu::Device,
        tier: &QualityTier,
    ) -> Result<(), RenderError> {
        if *tier == self.tier {
            return Ok(());
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        if !self.scenes.contains_key(&tier.name) || self.tier.name == tier.name {
            let open = self.open_materials();
            let built = ScenePipelines::build(device, &self.modules, &self.layouts, tier, &open);
            self.scenes.insert(tier.name.clone(), built);
        }
        let size = shadow_size(device, &self.look, tier);
        if size != self.shadow.size {
            self.shadow = shadow_map(device, size);
            self.globals_bind = globals_bind_group(
                device,
                &self.layouts,
                &self.globals,
                &self.shadow,
                &self.shadow_sampler,
            );
        }
        if let Some(head) = &mut self.head {
            head.textures
                .ensure(device, &self.layouts.textures, tier.anisotropy);
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            self.scenes.remove(&tier.name);
            return Err(gpu_error("the quality tier's pipelines")(e));
        }
        self.tier = tier.clone();
        self.prepared_for = None;
        Ok(())
    }

    /// Materials of the head's open (double-sided) parts.
    fn open_materials(&self) -> Vec<Material> {
        let mut open: Vec<Material> = self
            .head
            .iter()
            .flat_map(|h| h.parts.iter())
            .filter(|p| !p.closed)
            .map(|p| p.material)
            .collect();
        open.sort_by_key(|m| *m as u8);
        open.dedup();
        open
    }

    /// Prepares `head` (bakes light, paints the skin) and uploads it, replacing any previous
    /// head. Returns the warnings about landmarks that were missing.
    pub fn set_head(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        head: &HeadMesh,
    ) -> Result<Vec<String>, RenderError> {
        let prepared = PreparedHead::new(head, &self.look)?;
        self.set_prepared_head(device, queue, prepared)
    }

    /// Uploads an already prepared head.
    pub fn set_prepared_head(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: PreparedHead,
    ) -> Result<Vec<String>, RenderError> {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut draw = DrawData::new(&prepared);
        draw.set_shadow_map_size(Some(self.shadow.size));
        let mut parts = Vec::with_capacity(prepared.parts.len());
        for (i, p) in prepared.parts.iter().enumerate() {
            let init = |label: &str, contents: &[u8], usage| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
            };
            let dynamic = init(
                &p.mesh.name,
                bytemuck::cast_slice(&draw.dynamic[i]),
                wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            );
            let statics = init(
                &p.mesh.name,
                bytemuck::cast_slice(&p.statics),
                wgpu::BufferUsages::VERTEX,
            );
            let indices = init(
                &p.mesh.name,
                bytemuck::cast_slice(&p.mesh.indices),
                wgpu::BufferUsages::INDEX,
            );
            let lines = init(
                &p.mesh.name,
                bytemuck::cast_slice(&p.lines),
                wgpu::BufferUsages::INDEX,
            );
            let mut block = p.material;
            if self.mode == ViewMode::Wireframe {
                block.albedo = wire_color(&self.look, p.mesh.material);
            }
            let uniform = init(
                &p.mesh.name,
                bytemuck::bytes_of(&block),
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            );
            let bind_group = bind_group(
                device,
                &p.mesh.name,
                &self.layouts.part,
                [uniform.as_entire_binding()],
            );
            parts.push(PartGpu {
                material: p.mesh.material,
                closed: p.closed,
                dynamic,
                statics,
                indices,
                index_count: p.mesh.indices.len() as u32,
                lines,
                line_count: p.lines.len() as u32,
                uniform,
                bind_group,
            });
        }
        let mut textures = upload_skin_textures(device, queue, &prepared);
        textures.ensure(device, &self.layouts.textures, self.tier.anisotropy);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_error("the head's buffers")(e));
        }
        let warnings = prepared.warnings.clone();
        let before = self.open_materials();
        self.head = Some(HeadGpu {
            prepared,
            draw,
            parts,
            textures,
        });
        // Open parts need double-sided pipelines: the tiers built so far are built again.
        let open = self.open_materials();
        if open.iter().any(|m| !before.contains(m)) {
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            self.scenes.clear();
            let built =
                ScenePipelines::build(device, &self.modules, &self.layouts, &self.tier, &open);
            self.scenes.insert(self.tier.name.clone(), built);
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(gpu_error("the double-sided pipelines")(e));
            }
        }
        self.prepared_for = None;
        Ok(warnings)
    }

    /// The prepared head, if one is set.
    pub fn prepared_head(&self) -> Option<&PreparedHead> {
        self.head.as_ref().map(|h| &h.prepared)
    }

    /// Prepares one frame for a viewport of `viewport_px` pixels: CPU work, uploads, and the
    /// shadow and scene passes (into the face image, at the tier's internal resolution)
    /// recorded into `encoder`. Call before [`Renderer::paint`]. When `frame`, `view`, the
    /// viewport and the tier are those of the face image already drawn, nothing is done and
    /// `paint` shows that image again: returns whether the face was drawn anew.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameState,
        view: &View,
        viewport_px: [u32; 2],
    ) -> Result<bool, RenderError> {
        if self.prepared_for == Some(viewport_px)
            && self
                .drawn
                .as_ref()
                .is_some_and(|(f, v)| v == view && f == frame)
        {
            return Ok(false);
        }
        self.prepared_for = None;
        let size = self.tier.internal_size(viewport_px);
        self.ensure_face_target(device, size, true);
        self.record_frame(
            device,
            queue,
            encoder,
            (frame, view),
            size,
            Destination::FaceImage,
        )?;
        let mode = self.write_upscale_params(queue, size, viewport_px);
        let window = Attachments {
            color: self.target.color,
            depth: self.target.depth,
            samples: self.target.samples,
        };
        self.ensure_upscale(device, window, mode);
        self.upscale_mode = mode;
        self.prepared_for = Some(viewport_px);
        match &mut self.drawn {
            Some((f, v)) => {
                f.clone_from(frame);
                *v = *view;
            }
            None => self.drawn = Some((frame.clone(), *view)),
        }
        Ok(true)
    }

    /// Whether the face image holds a frame drawn by [`Renderer::prepare`] for `viewport_px`
    /// with the current tier, so that [`Renderer::paint`] can show it again without a new
    /// `prepare`.
    pub fn has_face_for(&self, viewport_px: [u32; 2]) -> bool {
        self.prepared_for == Some(viewport_px)
    }

    /// Records the face image, brought to the pass's viewport, into `pass` (whose attachments
    /// must match the renderer's [`TargetFormat`]). Draws nothing before the first
    /// [`Renderer::prepare`].
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let at = Attachments {
            color: self.target.color,
            depth: self.target.depth,
            samples: self.target.samples,
        };
        let (Some(pipeline), Some(image)) = (
            self.upscales.get(&(at, self.upscale_mode)),
            self.face.as_ref().and_then(|f| f.image.as_ref()),
        ) else {
            return;
        };
        if self.prepared_for.is_none() {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_bind_group(3, image.bind_for(self.target.color), &[]);
        pass.draw(0..3, 0..1);
    }

    /// Renders one frame into `target` and reads it back as an RGBA8 (sRGB) image.
    pub fn render_image(
        &mut self,
        gpu: &Gpu,
        target: &mut OffscreenTarget,
        frame: &FrameState,
        view: &View,
    ) -> Result<image::RgbaImage, RenderError> {
        self.submit_image(gpu, target, frame, view)?;
        target.read(&gpu.device)
    }

    /// Renders one frame into `target` and submits it with the copy into its readback buffer,
    /// without waiting: [`OffscreenTarget::read`] waits for this frame alone, so the next one
    /// can be submitted into another target first.
    pub fn submit_image(
        &mut self,
        gpu: &Gpu,
        target: &mut OffscreenTarget,
        frame: &FrameState,
        view: &View,
    ) -> Result<(), RenderError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        let size = [target.width(), target.height()];
        let internal = self.tier.internal_size(size);
        if internal == size {
            self.ensure_face_target(device, size, false);
            self.record_frame(
                device,
                &gpu.queue,
                &mut encoder,
                (frame, view),
                size,
                Destination::Texture(target.view()),
            )?;
        } else {
            self.ensure_face_target(device, internal, true);
            self.record_frame(
                device,
                &gpu.queue,
                &mut encoder,
                (frame, view),
                internal,
                Destination::FaceImage,
            )?;
            let mode = self.write_upscale_params(&gpu.queue, internal, size);
            let at = Attachments {
                color: target.format(),
                depth: None,
                samples: 1,
            };
            self.ensure_upscale(device, at, mode);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("upscale"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target.view(),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let (Some(p), Some(image)) = (
                self.upscales.get(&(at, mode)),
                self.face.as_ref().and_then(|f| f.image.as_ref()),
            ) {
                pass.set_pipeline(p);
                pass.set_bind_group(3, image.bind_for(at.color), &[]);
                pass.draw(0..3, 0..1);
            }
        }
        // The offscreen path leaves the face image for another frame; the window's `paint`
        // must not show it.
        self.prepared_for = None;
        target.copy_to_readback(&mut encoder);
        let index = gpu.queue.submit([encoder.finish()]);
        target.submitted(index);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_error("the frame")(e));
        }
        Ok(())
    }

    /// Writes the face image's size for the upscale pass and returns the filter that brings
    /// an image of `source` pixels to `dest`.
    fn write_upscale_params(
        &self,
        queue: &wgpu::Queue,
        source: [u32; 2],
        dest: [u32; 2],
    ) -> UpscaleMode {
        let mode = if source == dest {
            UpscaleMode::Copy
        } else {
            match self.tier.upscale {
                Upscale::Bilinear => UpscaleMode::Bilinear,
                Upscale::CatmullRom => UpscaleMode::CatmullRom,
            }
        };
        let raw = UpscaleRaw {
            source_size: [source[0] as f32, source[1] as f32],
            _pad: [0.0; 2],
        };
        queue.write_buffer(&self.upscale_params, 0, bytemuck::bytes_of(&raw));
        mode
    }

    /// Makes the upscale pipeline into `at` by `mode`, unless there is one.
    fn ensure_upscale(&mut self, device: &wgpu::Device, at: Attachments, mode: UpscaleMode) {
        if !self.upscales.contains_key(&(at, mode)) {
            let p = upscale_pipeline(device, &self.modules, &self.layouts, at, mode);
            self.upscales.insert((at, mode), p);
        }
    }

    /// Makes sure the face's attachments have `size`, the tier's sample count, and a face
    /// image when `with_image`.
    fn ensure_face_target(&mut self, device: &wgpu::Device, size: [u32; 2], with_image: bool) {
        let samples = self.tier.msaa;
        if let Some(f) = &self.face {
            if f.size == size && f.samples == samples && (f.image.is_some() || !with_image) {
                return;
            }
        }
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let texture = |label, samples, format, usage, view_formats: &[wgpu::TextureFormat]| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats,
            })
        };
        let msaa = (samples > 1).then(|| {
            texture(
                "face msaa",
                samples,
                SCENE_COLOR,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                &[],
            )
            .create_view(&Default::default())
        });
        let depth = texture(
            "face depth",
            samples,
            SCENE_DEPTH,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
            &[],
        )
        .create_view(&Default::default());
        let raw_format = SCENE_COLOR.remove_srgb_suffix();
        let image = with_image.then(|| {
            let t = texture(
                "face image",
                1,
                SCENE_COLOR,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                &[raw_format],
            );
            let view = t.create_view(&Default::default());
            let raw = t.create_view(&wgpu::TextureViewDescriptor {
                format: Some(raw_format),
                ..Default::default()
            });
            let bind = |v: &wgpu::TextureView| {
                bind_group(
                    device,
                    "face image",
                    &self.layouts.upscale,
                    [
                        wgpu::BindingResource::TextureView(v),
                        wgpu::BindingResource::Sampler(&self.image_sampler),
                        self.upscale_params.as_entire_binding(),
                    ],
                )
            };
            FaceImage {
                bind_srgb: bind(&view),
                bind_raw: bind(&raw),
                view,
            }
        });
        self.face = Some(FaceTarget {
            size,
            samples,
            msaa,
            depth,
            image,
        });
    }

    /// The CPU side, the uploads, and the shadow and scene passes of one frame (`scene`: what
    /// is drawn and from where) drawn at `size`.
    fn record_frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        (frame, view): (&FrameState, &View),
        size: [u32; 2],
        dest: Destination<'_>,
    ) -> Result<(), RenderError> {
        let head = self.head.as_mut().ok_or(RenderError::NoHead)?;
        head.draw.set_shadow_map_size(Some(self.shadow.size));
        // The scene's attachments are sRGB: the hardware encodes.
        head.draw
            .update(&head.prepared, &self.look, frame, view, size, false)?;
        self.mode = view.mode;
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&head.draw.globals));
        for (i, part) in head.parts.iter().enumerate() {
            let mut block = head.draw.part_blocks[i];
            if view.mode == ViewMode::Wireframe {
                block.albedo = wire_color(&self.look, part.material);
            }
            queue.write_buffer(&part.uniform, 0, bytemuck::bytes_of(&block));
            if head.draw.dirty[i] {
                queue.write_buffer(
                    &part.dynamic,
                    0,
                    bytemuck::cast_slice(&head.draw.dynamic[i]),
                );
                head.draw.dirty[i] = false;
            }
        }
        self.upload_muscles(device, queue);

        if self.tier.shadow != ShadowTechnique::Baked {
            self.record_shadow(encoder, view.mode);
        }
        let face = self.face.as_ref().ok_or(RenderError::NoHead)?;
        let single = match &dest {
            Destination::FaceImage => face.image.as_ref().map(|i| &i.view),
            Destination::Texture(v) => Some(*v),
        }
        .ok_or_else(|| RenderError::BadArgument("the face image is missing".into()))?;
        let (view_att, resolve) = match &face.msaa {
            Some(m) => (m, Some(single)),
            None => (single, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("face"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: view_att,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: if resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &face.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.draw_scene(&mut pass);
        Ok(())
    }

    fn upload_muscles(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        self.muscle_index_count = 0;
        let Some(head) = &self.head else {
            return;
        };
        if head.draw.muscle_indices.is_empty() {
            return;
        }
        let nv = head.draw.muscle_vertices.len();
        let ni = head.draw.muscle_indices.len();
        let fits = self
            .muscles
            .as_ref()
            .is_some_and(|m| m.vertex_capacity >= nv && m.index_capacity >= ni);
        if !fits {
            let cap_v = nv.next_power_of_two();
            let cap_i = ni.next_power_of_two();
            self.muscles = Some(MuscleGpu {
                vertices: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("muscles"),
                    size: (cap_v * std::mem::size_of::<MuscleVertex>()) as u64,
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                indices: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("muscles"),
                    size: (cap_i * 4) as u64,
                    usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                vertex_capacity: cap_v,
                index_capacity: cap_i,
            });
        }
        if let Some(m) = &self.muscles {
            queue.write_buffer(
                &m.vertices,
                0,
                bytemuck::cast_slice(&head.draw.muscle_vertices),
            );
            queue.write_buffer(
                &m.indices,
                0,
                bytemuck::cast_slice(&head.draw.muscle_indices),
            );
            self.muscle_index_count = ni as u32;
        }
    }

    /// The key light's shadow map.
    fn record_shadow(&self, encoder: &mut wgpu::CommandEncoder, mode: ViewMode) {
        let Some(head) = &self.head else {
            return;
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.shadow.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.shadow_pipeline);
        pass.set_bind_group(0, &self.shadow_globals_bind, &[]);
        for part in &head.parts {
            if !casts_shadow(mode, part.material) {
                continue;
            }
            pass.set_bind_group(1, &part.bind_group, &[]);
            pass.set_vertex_buffer(0, part.dynamic.slice(..));
            pass.set_index_buffer(part.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..part.index_count, 0, 0..1);
        }
    }

    /// Records the scene's draws (backdrop, head, or a debug view) into the face's pass.
    fn draw_scene(&self, pass: &mut wgpu::RenderPass<'_>) {
        let Some(p) = self.scenes.get(&self.tier.name) else {
            return;
        };
        pass.set_bind_group(0, &self.globals_bind, &[]);
        pass.set_pipeline(&p.background);
        pass.draw(0..3, 0..1);
        let Some(head) = &self.head else {
            return;
        };
        let Some(textures) = head.textures.binds.get(&self.tier.anisotropy) else {
            return;
        };
        pass.set_bind_group(2, textures, &[]);
        let draw_part = |pass: &mut wgpu::RenderPass<'_>, part: &PartGpu| {
            let Some(pipeline) = p.surface(part.material, part.closed) else {
                return;
            };
            pass.set_pipeline(pipeline);
            pass.set_bind_group(1, &part.bind_group, &[]);
            pass.set_vertex_buffer(0, part.dynamic.slice(..));
            pass.set_vertex_buffer(1, part.statics.slice(..));
            pass.set_index_buffer(part.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..part.index_count, 0, 0..1);
        };
        match self.mode {
            ViewMode::Shaded => {
                // Opaque surfaces first, hair strands last (when the tier draws them).
                for part in head
                    .parts
                    .iter()
                    .filter(|q| !matches!(q.material, Material::Bone | Material::Hair))
                {
                    draw_part(pass, part);
                }
                if self.tier.lashes {
                    for part in head.parts.iter().filter(|q| q.material == Material::Hair) {
                        draw_part(pass, part);
                    }
                }
            }
            ViewMode::Wireframe => {
                let visible = || head.parts.iter().filter(|q| q.material != Material::Bone);
                pass.set_pipeline(&p.depth);
                for part in visible() {
                    pass.set_bind_group(1, &part.bind_group, &[]);
                    pass.set_vertex_buffer(0, part.dynamic.slice(..));
                    pass.set_index_buffer(part.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..part.index_count, 0, 0..1);
                }
                pass.set_pipeline(&p.line);
                for part in visible() {
                    pass.set_bind_group(1, &part.bind_group, &[]);
                    pass.set_vertex_buffer(0, part.dynamic.slice(..));
                    pass.set_index_buffer(part.lines.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..part.line_count, 0, 0..1);
                }
            }
            ViewMode::Skull | ViewMode::Muscles => {
                for part in head.parts.iter().filter(|q| {
                    matches!(q.material, Material::Bone | Material::Eye | Material::Teeth)
                }) {
                    draw_part(pass, part);
                }
                if self.mode == ViewMode::Muscles && self.muscle_index_count > 0 {
                    if let Some(m) = &self.muscles {
                        pass.set_pipeline(&p.muscle);
                        // The muscle pipeline's layout has a part slot; any part's group fits.
                        if let Some(first) = head.parts.first() {
                            pass.set_bind_group(1, &first.bind_group, &[]);
                        }
                        pass.set_vertex_buffer(0, m.vertices.slice(..));
                        pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                        pass.draw_indexed(0..self.muscle_index_count, 0, 0..1);
                    }
                }
            }
        }
    }
}

/// The shadow map's edge for `tier`: its own size, or the look's, within the device's limit.
fn shadow_size(device: &wgpu::Device, look: &Look, tier: &QualityTier) -> u32 {
    tier.shadow_map_size
        .unwrap_or(look.rig.shadow_map_size)
        .min(device.limits().max_texture_dimension_2d)
}

fn shadow_map(device: &wgpu::Device, size: u32) -> ShadowMap {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shadow map"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: SHADOW_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    ShadowMap {
        size,
        view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
    }
}

fn globals_bind_group(
    device: &wgpu::Device,
    layouts: &Layouts,
    globals: &wgpu::Buffer,
    shadow: &ShadowMap,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    bind_group(
        device,
        "globals",
        &layouts.globals,
        [
            globals.as_entire_binding(),
            wgpu::BindingResource::TextureView(&shadow.view),
            wgpu::BindingResource::Sampler(sampler),
        ],
    )
}

fn casts_shadow(mode: ViewMode, m: Material) -> bool {
    match mode {
        ViewMode::Shaded | ViewMode::Wireframe => m != Material::Bone,
        ViewMode::Skull | ViewMode::Muscles => {
            matches!(m, Material::Bone | Material::Eye | Material::Teeth)
        }
    }
}

fn wire_color(look: &Look, m: Material) -> [f32; 4] {
    let c = super::look::srgb_to_linear(look.debug.wire_srgb);
    let k = match m {
        Material::Skin => 1.0,
        Material::Eye => 0.7,
        _ => 0.5,
    };
    [c.x * k, c.y * k, c.z * k, 1.0]
}

/// Uploads the painted skin textures with their mip chains.
fn upload_skin_textures(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    prepared: &PreparedHead,
) -> SkinTextures {
    let t = prepared.skin_textures();
    SkinTextures {
        color: texture_with_mips(device, queue, "skin colour", t.size, &t.color_srgb, true),
        regions: texture_with_mips(device, queue, "skin regions", t.size, &t.regions, false),
        binds: HashMap::new(),
    }
}

/// A bind group whose bindings are numbered in the order given.
fn bind_group<const N: usize>(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: [wgpu::BindingResource<'_>; N],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .into_iter()
        .enumerate()
        .map(|(i, resource)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource,
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

fn texture_with_mips(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    size: u32,
    texels: &[[u8; 4]],
    srgb: bool,
) -> wgpu::TextureView {
    let levels = mip_chain(size, texels, srgb);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: if srgb {
            wgpu::TextureFormat::Rgba8UnormSrgb
        } else {
            wgpu::TextureFormat::Rgba8Unorm
        },
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (level, (edge, data)) in levels.iter().enumerate() {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: level as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(data),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * edge),
                rows_per_image: Some(*edge),
            },
            wgpu::Extent3d {
                width: *edge,
                height: *edge,
                depth_or_array_layers: 1,
            },
        );
    }
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

/// Box-filtered mip levels, averaged in linear light for sRGB data.
fn mip_chain(size: u32, texels: &[[u8; 4]], srgb: bool) -> Vec<(u32, Vec<[u8; 4]>)> {
    use super::look::{linear_channel_to_srgb, srgb_channel_to_linear};
    let decode = |v: u8| {
        if srgb {
            srgb_channel_to_linear(v as f32 / 255.0)
        } else {
            v as f32 / 255.0
        }
    };
    let encode = |v: f32| {
        let v = if srgb { linear_channel_to_srgb(v) } else { v };
        (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
    };
    let mut levels = vec![(size, texels.to_vec())];
    while levels.last().is_some_and(|(e, _)| *e > 1) {
        let (edge, prev) = levels.last().map(|(e, d)| (*e, d)).expect("a level");
        let half = (edge / 2).max(1);
        let mut next = vec![[0u8; 4]; (half * half) as usize];
        for y in 0..half {
            for x in 0..half {
                let mut acc = [0.0f32; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let sx = (2 * x + dx).min(edge - 1);
                    let sy = (2 * y + dy).min(edge - 1);
                    let t = prev[(sy * edge + sx) as usize];
                    for c in 0..3 {
                        acc[c] += decode(t[c]);
                    }
                    acc[3] += t[3] as f32 / 255.0;
                }
                let t = &mut next[(y * half + x) as usize];
                for c in 0..3 {
                    t[c] = encode(acc[c] / 4.0);
                }
                t[3] = ((acc[3] / 4.0).clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
            }
        }
        levels.push((half, next));
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_renderer_can_live_in_egui_callback_resources() {
        // egui-wgpu keeps paint-callback resources in a map that needs Send + Sync.
        fn send_sync<T: Send + Sync + 'static>() {}
        send_sync::<Renderer>();
        send_sync::<super::super::OffscreenTarget>();
    }

    #[test]
    fn mips_halve_down_to_one_texel_and_keep_the_mean() {
        let size = 8;
        let texels: Vec<[u8; 4]> = (0..64)
            .map(|i| {
                if i % 2 == 0 {
                    [255, 0, 0, 255]
                } else {
                    [0, 0, 0, 255]
                }
            })
            .collect();
        let levels = mip_chain(size, &texels, false);
        assert_eq!(levels.len(), 4);
        assert_eq!(levels[3].0, 1);
        let last = levels[3].1[0];
        assert!((last[0] as i32 - 128).abs() <= 1, "{last:?}");
    }
}
