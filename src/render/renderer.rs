//! The long-lived renderer: device-side pipelines, buffers and textures for one head, and the
//! two halves of drawing a frame.
//!
//! - [`Renderer::prepare`] runs the CPU side ([`DrawData::update`]), uploads what changed and
//!   records the key light's shadow pass into the caller's command encoder.
//! - [`Renderer::paint`] records the frame's draws into a render pass the caller owns: our own
//!   [`OffscreenTarget`](super::OffscreenTarget) through [`Renderer::render_image`], or the
//!   app's egui paint callback (whose `prepare` and `paint` map one to one onto these).
//!
//! Pipelines are built for one [`TargetFormat`] (colour format, depth format, sample count),
//! which must match the pass `paint` records into. A non-sRGB colour format gets sRGB encoding
//! in the shaders.
//!
//! In the app, the renderer lives in egui-wgpu's callback resources (it is `Send + Sync`): the
//! paint callback's `prepare` calls [`Renderer::prepare`] with egui's encoder and the callback
//! rectangle's size in pixels, its `paint` calls [`Renderer::paint`]. The target format is
//! eframe's: the surface format, the depth format of its `depth_buffer` bits (24 gives
//! `Depth24Plus`; a depth buffer is required) and its `multisampling` (1 or 4).
//!
//! The app draws at display rate between 40 Hz simulation steps: it keeps the last two
//! simulated frames and hands `prepare` [`FrameState::interpolate`] of them (or
//! [`FrameState::interpolate_into`] a frame it keeps, so nothing is allocated per frame),
//! with the fraction of a step that has passed since the newer one.
//!
//! ```no_run
//! use talking_head::render::*;
//! let gpu = Gpu::new(&GpuOptions::from_env())?;
//! let look = Look::builtin()?;
//! let head = procedural_head();
//! let mut r = Renderer::new(&gpu.device, &gpu.queue, TargetFormat::offscreen(), look.clone())?;
//! r.set_head(&gpu.device, &gpu.queue, &head)?;
//! let view = View::new(Camera::framing(&head, CameraPreset::ThreeQuarter, &look.cameras));
//! let mut target = OffscreenTarget::new(&gpu.device, 640, 480)?;
//! let image = r.render_image(&gpu, &mut target, &FrameState::rest(), &view)?;
//! assert_eq!(image.width(), 640);
//! # Ok::<(), RenderError>(())
//! ```

use super::draw::{
    DrawData, GlobalsRaw, MuscleVertex, PartRaw, PreparedHead, VertexDyn, VertexStatic, View,
};
use super::gpu::Gpu;
use super::look::Look;
use super::offscreen::OffscreenTarget;
use super::scene::{FrameState, HeadMesh, Material, ViewMode};
use super::shaders::Shader;
use super::RenderError;
use wgpu::util::DeviceExt;

/// The formats of the pass the renderer draws into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TargetFormat {
    /// Colour attachment format.
    pub color: wgpu::TextureFormat,
    /// Depth attachment format.
    pub depth: wgpu::TextureFormat,
    /// MSAA sample count (1 or 4).
    pub samples: u32,
}

impl TargetFormat {
    /// What [`OffscreenTarget`] uses: RGBA8 sRGB, 32-bit float depth, 4× MSAA.
    pub fn offscreen() -> TargetFormat {
        TargetFormat {
            color: wgpu::TextureFormat::Rgba8UnormSrgb,
            depth: wgpu::TextureFormat::Depth32Float,
            samples: 4,
        }
    }
}

const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

struct Pipelines {
    background: wgpu::RenderPipeline,
    skin: wgpu::RenderPipeline,
    eye: wgpu::RenderPipeline,
    teeth: wgpu::RenderPipeline,
    tongue: wgpu::RenderPipeline,
    hair: wgpu::RenderPipeline,
    bone: wgpu::RenderPipeline,
    line: wgpu::RenderPipeline,
    depth: wgpu::RenderPipeline,
    muscle: wgpu::RenderPipeline,
    shadow: wgpu::RenderPipeline,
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
    textures: wgpu::BindGroup,
}

struct MuscleGpu {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    vertex_capacity: usize,
    index_capacity: usize,
}

/// Draws heads. Holds the pipelines for one [`TargetFormat`] and the GPU data of one head.
pub struct Renderer {
    target: TargetFormat,
    look: Look,
    globals: wgpu::Buffer,
    globals_bind: wgpu::BindGroup,
    shadow_globals_bind: wgpu::BindGroup,
    part_layout: wgpu::BindGroupLayout,
    texture_layout: wgpu::BindGroupLayout,
    shadow_view: wgpu::TextureView,
    pipelines: Pipelines,
    /// Double-sided variants of the surface pipelines, for open meshes, made when needed.
    open_pipelines: std::collections::HashMap<Material, wgpu::RenderPipeline>,
    main_layout: wgpu::PipelineLayout,
    modules: std::collections::HashMap<Shader, wgpu::ShaderModule>,
    head: Option<HeadGpu>,
    muscles: Option<MuscleGpu>,
    muscle_index_count: u32,
    mode: ViewMode,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("target", &self.target)
            .field("has_head", &self.head.is_some())
            .finish()
    }
}

fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

const DYN_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
const STATIC_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![2 => Float32x2, 3 => Float32x3, 4 => Float32x3];
const POSITION_ATTRS: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
const MUSCLE_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];

/// One vertex buffer of `stride` bytes a vertex.
fn layout(
    stride: usize,
    attributes: &'static [wgpu::VertexAttribute],
) -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: stride as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes,
    }
}

fn dyn_layout() -> wgpu::VertexBufferLayout<'static> {
    layout(std::mem::size_of::<VertexDyn>(), &DYN_ATTRS)
}

fn static_layout() -> wgpu::VertexBufferLayout<'static> {
    layout(std::mem::size_of::<VertexStatic>(), &STATIC_ATTRS)
}

/// The moving buffer, read for positions only (shadow, depth pre-pass, lines).
fn position_layout() -> wgpu::VertexBufferLayout<'static> {
    layout(std::mem::size_of::<VertexDyn>(), &POSITION_ATTRS)
}

fn muscle_layout() -> wgpu::VertexBufferLayout<'static> {
    layout(std::mem::size_of::<MuscleVertex>(), &MUSCLE_ATTRS)
}

struct PipelineSpec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    vs: &'a str,
    fs: Option<&'a str>,
    layout: &'a wgpu::PipelineLayout,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    topology: wgpu::PrimitiveTopology,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    blend: Option<wgpu::BlendState>,
    write_mask: wgpu::ColorWrites,
    alpha_to_coverage: bool,
    cull: Option<wgpu::Face>,
}

impl<'a> PipelineSpec<'a> {
    /// An opaque, depth-tested, back-face-culled triangle pipeline.
    fn opaque(
        label: &'a str,
        module: &'a wgpu::ShaderModule,
        vs: &'a str,
        fs: &'a str,
        layout: &'a wgpu::PipelineLayout,
        buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    ) -> Self {
        PipelineSpec {
            label,
            module,
            vs,
            fs: Some(fs),
            layout,
            buffers,
            topology: wgpu::PrimitiveTopology::TriangleList,
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
            alpha_to_coverage: false,
            cull: Some(wgpu::Face::Back),
        }
    }
}

impl Renderer {
    /// Builds the pipelines for `target` with `look`'s lights and materials.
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
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);

        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[
                uniform_entry(0, std::mem::size_of::<GlobalsRaw>()),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let shadow_globals_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("shadow globals"),
                entries: &[uniform_entry(0, std::mem::size_of::<GlobalsRaw>())],
            });
        let part_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("part"),
            entries: &[uniform_entry(0, std::mem::size_of::<PartRaw>())],
        });
        let texture_entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("skin textures"),
            entries: &[
                texture_entry(0),
                texture_entry(1),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });

        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<GlobalsRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shadow_size = look
            .rig
            .shadow_map_size
            .min(device.limits().max_texture_dimension_2d);
        let shadow_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: shadow_size,
                height: shadow_size,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_view = shadow_texture.create_view(&wgpu::TextureViewDescriptor::default());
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
        let globals_bind = bind_group(
            device,
            "globals",
            &globals_layout,
            [
                globals.as_entire_binding(),
                wgpu::BindingResource::TextureView(&shadow_view),
                wgpu::BindingResource::Sampler(&shadow_sampler),
            ],
        );
        let shadow_globals_bind = bind_group(
            device,
            "shadow globals",
            &shadow_globals_layout,
            [globals.as_entire_binding()],
        );

        let main_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("surfaces"),
            bind_group_layouts: &[
                Some(&globals_layout),
                Some(&part_layout),
                Some(&texture_layout),
            ],
            immediate_size: 0,
        });
        let globals_only_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("background"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let shadow_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&shadow_globals_layout), Some(&part_layout)],
            immediate_size: 0,
        });

        let module = |s: Shader| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(s.file()),
                source: wgpu::ShaderSource::Wgsl(s.source().into()),
            })
        };
        let background_m = module(Shader::Background);
        let skin_m = module(Shader::Skin);
        let eye_m = module(Shader::Eye);
        let mouth_m = module(Shader::Mouth);
        let hair_m = module(Shader::Hair);
        let debug_m = module(Shader::Debug);
        let shadow_m = module(Shader::Shadow);

        let surface_buffers = [Some(dyn_layout()), Some(static_layout())];
        let position_buffers = [Some(position_layout())];
        let muscle_buffers = [Some(muscle_layout())];
        let surface = |label, module, fs| {
            PipelineSpec::opaque(
                label,
                module,
                "vs_surface",
                fs,
                &main_layout,
                &surface_buffers,
            )
        };
        let make = |spec: PipelineSpec| pipeline(device, &target, spec);
        let pipelines = Pipelines {
            background: make(PipelineSpec {
                depth_write: false,
                depth_compare: wgpu::CompareFunction::Always,
                cull: None,
                ..PipelineSpec::opaque(
                    "background",
                    &background_m,
                    "vs_background",
                    "fs_background",
                    &globals_only_layout,
                    &[],
                )
            }),
            skin: make(surface("skin", &skin_m, "fs_skin")),
            eye: make(surface("eye", &eye_m, "fs_eye")),
            teeth: make(surface("teeth", &mouth_m, "fs_teeth")),
            tongue: make(surface("tongue", &mouth_m, "fs_tongue")),
            bone: make(surface("bone", &mouth_m, "fs_bone")),
            hair: make(PipelineSpec {
                alpha_to_coverage: target.samples > 1,
                // Coverage comes from alpha; the picture itself stays opaque.
                write_mask: wgpu::ColorWrites::COLOR,
                blend: (target.samples == 1).then_some(wgpu::BlendState::ALPHA_BLENDING),
                depth_write: target.samples > 1,
                cull: None,
                ..surface("hair", &hair_m, "fs_hair")
            }),
            line: make(PipelineSpec {
                topology: wgpu::PrimitiveTopology::LineList,
                depth_write: false,
                depth_compare: wgpu::CompareFunction::LessEqual,
                cull: None,
                ..PipelineSpec::opaque(
                    "wireframe",
                    &debug_m,
                    "vs_line",
                    "fs_line",
                    &main_layout,
                    &position_buffers,
                )
            }),
            depth: make(PipelineSpec {
                write_mask: wgpu::ColorWrites::empty(),
                ..PipelineSpec::opaque(
                    "depth pre-pass",
                    &debug_m,
                    "vs_depth",
                    "fs_depth",
                    &main_layout,
                    &position_buffers,
                )
            }),
            muscle: make(PipelineSpec {
                cull: None,
                ..PipelineSpec::opaque(
                    "muscles",
                    &debug_m,
                    "vs_muscle",
                    "fs_muscle",
                    &main_layout,
                    &muscle_buffers,
                )
            }),
            shadow: device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("shadow"),
                layout: Some(&shadow_layout),
                vertex: wgpu::VertexState {
                    module: &shadow_m,
                    entry_point: Some("vs_shadow"),
                    compilation_options: Default::default(),
                    buffers: &position_buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    // Closed meshes are wound outward (see `PreparedHead`); their front faces
                    // are enough to cast the shadow.
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: SHADOW_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState {
                        constant: 2,
                        slope_scale: 2.0,
                        clamp: 0.0,
                    },
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: None,
                multiview_mask: None,
                cache: None,
            }),
        };
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu {
                what: "the render pipelines".into(),
                message: e.to_string(),
            });
        }
        Ok(Renderer {
            target,
            look,
            globals,
            globals_bind,
            shadow_globals_bind,
            part_layout,
            texture_layout,
            shadow_view,
            pipelines,
            open_pipelines: std::collections::HashMap::new(),
            main_layout,
            modules: [
                (Shader::Skin, skin_m),
                (Shader::Eye, eye_m),
                (Shader::Mouth, mouth_m),
            ]
            .into_iter()
            .collect(),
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

    /// The target format the pipelines were built for.
    pub fn target(&self) -> TargetFormat {
        self.target
    }

    /// The look in use.
    pub fn look(&self) -> &Look {
        &self.look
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
        let draw = DrawData::new(&prepared);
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
                &self.part_layout,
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
        for p in prepared.parts.iter().filter(|p| !p.closed) {
            let m = p.mesh.material;
            if self.open_pipelines.contains_key(&m) {
                continue;
            }
            let (shader, fs) = match m {
                Material::Skin => (Shader::Skin, "fs_skin"),
                Material::Eye => (Shader::Eye, "fs_eye"),
                Material::Teeth => (Shader::Mouth, "fs_teeth"),
                Material::Tongue => (Shader::Mouth, "fs_tongue"),
                Material::Bone => (Shader::Mouth, "fs_bone"),
                Material::Hair => continue,
            };
            if let Some(module) = self.modules.get(&shader) {
                let buffers = [Some(dyn_layout()), Some(static_layout())];
                let pl = pipeline(
                    device,
                    &self.target,
                    PipelineSpec {
                        cull: None,
                        ..PipelineSpec::opaque(
                            "double-sided surface",
                            module,
                            "vs_surface",
                            fs,
                            &self.main_layout,
                            &buffers,
                        )
                    },
                );
                self.open_pipelines.insert(m, pl);
            }
        }
        let textures = upload_skin_textures(device, queue, &self.texture_layout, &prepared);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu {
                what: "the head's buffers".into(),
                message: e.to_string(),
            });
        }
        let warnings = prepared.warnings.clone();
        self.head = Some(HeadGpu {
            prepared,
            draw,
            parts,
            textures,
        });
        Ok(warnings)
    }

    /// The prepared head, if one is set.
    pub fn prepared_head(&self) -> Option<&PreparedHead> {
        self.head.as_ref().map(|h| &h.prepared)
    }

    /// Prepares one frame for a viewport of `viewport_px` pixels: CPU work, uploads, and the
    /// shadow pass recorded into `encoder`. Call before [`Renderer::paint`].
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameState,
        view: &View,
        viewport_px: [u32; 2],
    ) -> Result<(), RenderError> {
        let head = self.head.as_mut().ok_or(RenderError::NoHead)?;
        let encode_srgb = !self.target.color.is_srgb();
        head.draw.update(
            &head.prepared,
            &self.look,
            frame,
            view,
            viewport_px,
            encode_srgb,
        )?;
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
        // Muscle tubes.
        self.muscle_index_count = 0;
        if !head.draw.muscle_indices.is_empty() {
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

        // The key light's shadow map.
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.shadow_view,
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
        pass.set_pipeline(&self.pipelines.shadow);
        pass.set_bind_group(0, &self.shadow_globals_bind, &[]);
        for part in &head.parts {
            if !casts_shadow(view.mode, part.material) {
                continue;
            }
            pass.set_bind_group(1, &part.bind_group, &[]);
            pass.set_vertex_buffer(0, part.dynamic.slice(..));
            pass.set_index_buffer(part.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..part.index_count, 0, 0..1);
        }
        let _ = device;
        Ok(())
    }

    /// Records the prepared frame's draws into `pass` (whose attachments must match the
    /// renderer's [`TargetFormat`]). Draws only the backdrop when no head is set.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let p = &self.pipelines;
        pass.set_bind_group(0, &self.globals_bind, &[]);
        pass.set_pipeline(&p.background);
        pass.draw(0..3, 0..1);
        let Some(head) = &self.head else {
            return;
        };
        pass.set_bind_group(2, &head.textures, &[]);
        let draw_part =
            |pass: &mut wgpu::RenderPass<'_>, part: &PartGpu, pipeline: &wgpu::RenderPipeline| {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(1, &part.bind_group, &[]);
                pass.set_vertex_buffer(0, part.dynamic.slice(..));
                pass.set_vertex_buffer(1, part.statics.slice(..));
                pass.set_index_buffer(part.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..part.index_count, 0, 0..1);
            };
        let pipeline_of = |part: &PartGpu| {
            if !part.closed {
                if let Some(pl) = self.open_pipelines.get(&part.material) {
                    return pl;
                }
            }
            match part.material {
                Material::Skin => &p.skin,
                Material::Eye => &p.eye,
                Material::Teeth => &p.teeth,
                Material::Tongue => &p.tongue,
                Material::Hair => &p.hair,
                Material::Bone => &p.bone,
            }
        };
        match self.mode {
            ViewMode::Shaded => {
                // Opaque surfaces first, hair strands last.
                for part in head
                    .parts
                    .iter()
                    .filter(|q| !matches!(q.material, Material::Bone | Material::Hair))
                {
                    draw_part(pass, part, pipeline_of(part));
                }
                for part in head.parts.iter().filter(|q| q.material == Material::Hair) {
                    draw_part(pass, part, &p.hair);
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
                    draw_part(pass, part, pipeline_of(part));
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

    /// Renders one frame into `target` and reads it back as an RGBA8 (sRGB) image.
    pub fn render_image(
        &mut self,
        gpu: &Gpu,
        target: &mut OffscreenTarget,
        frame: &FrameState,
        view: &View,
    ) -> Result<image::RgbaImage, RenderError> {
        if self.target != TargetFormat::offscreen() {
            return Err(RenderError::BadArgument(
                "this renderer was built for another target format than the offscreen one".into(),
            ));
        }
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.prepare(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            frame,
            view,
            [target.width(), target.height()],
        )?;
        {
            let mut pass = target.begin_pass(&mut encoder);
            self.paint(&mut pass);
        }
        target.copy_to_readback(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu {
                what: "the frame".into(),
                message: e.to_string(),
            });
        }
        target.read(&gpu.device)
    }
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

fn pipeline(device: &wgpu::Device, target: &TargetFormat, s: PipelineSpec) -> wgpu::RenderPipeline {
    let targets = [Some(wgpu::ColorTargetState {
        format: target.color,
        blend: s.blend,
        write_mask: s.write_mask,
    })];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(s.label),
        layout: Some(s.layout),
        vertex: wgpu::VertexState {
            module: s.module,
            entry_point: Some(s.vs),
            compilation_options: Default::default(),
            buffers: s.buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: s.topology,
            // Closed meshes are wound outward (see `PreparedHead`) and drop their back faces;
            // open ones (hair) draw both sides, and the shaders flip the normal of back faces.
            cull_mode: s.cull,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: target.depth,
            depth_write_enabled: Some(s.depth_write),
            depth_compare: Some(s.depth_compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: target.samples,
            mask: !0,
            alpha_to_coverage_enabled: s.alpha_to_coverage,
        },
        fragment: s.fs.map(|fs| wgpu::FragmentState {
            module: s.module,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Uploads the painted skin textures with their mip chains.
fn upload_skin_textures(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    layout: &wgpu::BindGroupLayout,
    prepared: &PreparedHead,
) -> wgpu::BindGroup {
    let t = prepared.skin_textures();
    let color = texture_with_mips(device, queue, "skin colour", t.size, &t.color_srgb, true);
    let regions = texture_with_mips(device, queue, "skin regions", t.size, &t.regions, false);
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("skin"),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        address_mode_w: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        anisotropy_clamp: 4,
        ..Default::default()
    });
    bind_group(
        device,
        "skin textures",
        layout,
        [
            wgpu::BindingResource::TextureView(&color),
            wgpu::BindingResource::TextureView(&regions),
            wgpu::BindingResource::Sampler(&sampler),
        ],
    )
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
