//! The renderer's bind group layouts and render pipelines: one set of scene pipelines per
//! quality tier (its sample count and shader constants), the shadow pipeline, and the upscale
//! pipelines that bring the face image into its destination (the app's egui pass, or an
//! offscreen image).
//!
//! The scene is always drawn into attachments of [`SCENE_COLOR`] and [`SCENE_DEPTH`] with the
//! tier's sample count; the tier's switches reach the shaders as pipeline-overridable
//! constants ([`QualityTier::shader_constants`]), so each tier's shaders are compiled with only
//! the work they do.

use super::draw::{GlobalsRaw, MuscleVertex, PartRaw, VertexDyn, VertexStatic};
use super::quality::QualityTier;
use super::scene::Material;
use super::shaders::Shader;
use std::collections::HashMap;

/// Colour format of the attachments the scene is drawn into.
pub(crate) const SCENE_COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth format of the scene's attachments.
pub(crate) const SCENE_DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The shadow map's format.
pub(crate) const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The upscale pass's uniform block.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct UpscaleRaw {
    /// The face image's size in texels.
    pub(crate) source_size: [f32; 2],
    pub(crate) _pad: [f32; 2],
}

/// How the upscale pass reads the face image (the shader's `UPSCALE_MODE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum UpscaleMode {
    /// The same size: each pixel its texel.
    Copy = 0,
    /// One bilinear read.
    Bilinear = 1,
    /// Catmull-Rom from five bilinear reads.
    CatmullRom = 2,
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

/// A filterable 2-D texture read by the fragment stage.
pub(crate) fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A filtering sampler for the fragment stage.
pub(crate) fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// Every bind group layout and pipeline layout the renderer uses.
pub(crate) struct Layouts {
    pub(crate) globals: wgpu::BindGroupLayout,
    pub(crate) shadow_globals: wgpu::BindGroupLayout,
    pub(crate) part: wgpu::BindGroupLayout,
    pub(crate) textures: wgpu::BindGroupLayout,
    pub(crate) upscale: wgpu::BindGroupLayout,
    pub(crate) main: wgpu::PipelineLayout,
    pub(crate) globals_only: wgpu::PipelineLayout,
    pub(crate) shadow: wgpu::PipelineLayout,
    pub(crate) upscale_pipeline: wgpu::PipelineLayout,
}

impl Layouts {
    pub(crate) fn new(device: &wgpu::Device) -> Layouts {
        let globals = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        let shadow_globals = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow globals"),
            entries: &[uniform_entry(0, std::mem::size_of::<GlobalsRaw>())],
        });
        let part = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("part"),
            entries: &[uniform_entry(0, std::mem::size_of::<PartRaw>())],
        });
        let textures = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("skin textures"),
            entries: &[texture_entry(0), texture_entry(1), sampler_entry(2)],
        });
        let upscale = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("upscale"),
            entries: &[
                texture_entry(0),
                sampler_entry(1),
                uniform_entry(2, std::mem::size_of::<UpscaleRaw>()),
            ],
        });
        let main = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("surfaces"),
            bind_group_layouts: &[Some(&globals), Some(&part), Some(&textures)],
            immediate_size: 0,
        });
        let globals_only = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("background"),
            bind_group_layouts: &[Some(&globals)],
            immediate_size: 0,
        });
        let shadow = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&shadow_globals), Some(&part)],
            immediate_size: 0,
        });
        // The upscale pass records into passes whose groups 0-2 belong to someone else (egui);
        // its own group is the fourth.
        let upscale_pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("upscale"),
            bind_group_layouts: &[None, None, None, Some(&upscale)],
            immediate_size: 0,
        });
        Layouts {
            globals,
            shadow_globals,
            part,
            textures,
            upscale,
            main,
            globals_only,
            shadow,
            upscale_pipeline,
        }
    }
}

/// The compiled shader modules, one per file.
pub(crate) struct Modules(HashMap<Shader, wgpu::ShaderModule>);

impl Modules {
    pub(crate) fn new(device: &wgpu::Device) -> Modules {
        Modules(
            Shader::ALL
                .iter()
                .map(|&s| {
                    let m = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some(s.file()),
                        source: wgpu::ShaderSource::Wgsl(s.source().into()),
                    });
                    (s, m)
                })
                .collect(),
        )
    }

    fn get(&self, s: Shader) -> &wgpu::ShaderModule {
        // `new` compiled every shader of `Shader::ALL`.
        &self.0[&s]
    }
}

const DYN_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 5 => Float32x4];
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

/// The attachments a pipeline draws into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct Attachments {
    pub(crate) color: wgpu::TextureFormat,
    pub(crate) depth: Option<wgpu::TextureFormat>,
    pub(crate) samples: u32,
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
    constants: &'a [(&'a str, f64)],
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
        constants: &'a [(&'a str, f64)],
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
            constants,
        }
    }
}

fn pipeline(device: &wgpu::Device, at: Attachments, s: PipelineSpec) -> wgpu::RenderPipeline {
    let targets = [Some(wgpu::ColorTargetState {
        format: at.color,
        blend: s.blend,
        write_mask: s.write_mask,
    })];
    let options = wgpu::PipelineCompilationOptions {
        constants: s.constants,
        ..Default::default()
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(s.label),
        layout: Some(s.layout),
        vertex: wgpu::VertexState {
            module: s.module,
            entry_point: Some(s.vs),
            compilation_options: options.clone(),
            buffers: s.buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: s.topology,
            // Closed meshes are wound outward (see `PreparedHead`) and drop their back faces;
            // open ones (hair) draw both sides, and the shaders flip the normal of back faces.
            cull_mode: s.cull,
            ..Default::default()
        },
        depth_stencil: at.depth.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(s.depth_write),
            depth_compare: Some(s.depth_compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: at.samples,
            mask: !0,
            alpha_to_coverage_enabled: s.alpha_to_coverage,
        },
        fragment: s.fs.map(|fs| wgpu::FragmentState {
            module: s.module,
            entry_point: Some(fs),
            compilation_options: options,
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The surface shader and fragment entry point of a material.
fn surface_shader(m: Material) -> (Shader, &'static str) {
    match m {
        Material::Skin => (Shader::Skin, "fs_skin"),
        Material::Eye => (Shader::Eye, "fs_eye"),
        Material::Teeth => (Shader::Mouth, "fs_teeth"),
        Material::Tongue => (Shader::Mouth, "fs_tongue"),
        Material::Bone => (Shader::Mouth, "fs_bone"),
        Material::Hair => (Shader::Hair, "fs_hair"),
    }
}

/// What every scene pipeline of one quality tier shares: device, shaders, layouts, the
/// scene's attachments at the tier's samples, the tier's override constants.
struct SceneTier<'a> {
    device: &'a wgpu::Device,
    modules: &'a Modules,
    layouts: &'a Layouts,
    at: Attachments,
    constants: [(&'static str, f64); 5],
}

impl SceneTier<'_> {
    fn make(&self, spec: PipelineSpec) -> wgpu::RenderPipeline {
        pipeline(self.device, self.at, spec)
    }

    /// A material's surface pipeline; lashes blend (or take coverage from alpha), open
    /// meshes are drawn double-sided.
    fn surface(&self, m: Material, double_sided: bool) -> wgpu::RenderPipeline {
        let surface_buffers = [Some(dyn_layout()), Some(static_layout())];
        let (shader, fs) = surface_shader(m);
        let at = self.at;
        let base = PipelineSpec::opaque(
            if double_sided {
                "double-sided surface"
            } else {
                fs
            },
            self.modules.get(shader),
            "vs_surface",
            fs,
            &self.layouts.main,
            &surface_buffers,
            &self.constants,
        );
        let spec = if m == Material::Hair {
            PipelineSpec {
                alpha_to_coverage: at.samples > 1,
                // Coverage comes from alpha; the picture itself stays opaque.
                write_mask: wgpu::ColorWrites::COLOR,
                blend: (at.samples == 1).then_some(wgpu::BlendState::ALPHA_BLENDING),
                depth_write: at.samples > 1,
                cull: None,
                ..base
            }
        } else if double_sided {
            PipelineSpec { cull: None, ..base }
        } else {
            base
        };
        self.make(spec)
    }

    /// The backdrop, behind everything.
    fn background(&self) -> wgpu::RenderPipeline {
        self.make(PipelineSpec {
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Always,
            cull: None,
            ..PipelineSpec::opaque(
                "background",
                self.modules.get(Shader::Background),
                "vs_background",
                "fs_background",
                &self.layouts.globals_only,
                &[],
                &self.constants,
            )
        })
    }

    /// The wireframe view's lines.
    fn line(&self) -> wgpu::RenderPipeline {
        let position_buffers = [Some(position_layout())];
        self.make(PipelineSpec {
            topology: wgpu::PrimitiveTopology::LineList,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::LessEqual,
            cull: None,
            ..PipelineSpec::opaque(
                "wireframe",
                self.modules.get(Shader::Debug),
                "vs_line",
                "fs_line",
                &self.layouts.main,
                &position_buffers,
                &self.constants,
            )
        })
    }

    /// The depth pre-pass.
    fn depth(&self) -> wgpu::RenderPipeline {
        let position_buffers = [Some(position_layout())];
        self.make(PipelineSpec {
            write_mask: wgpu::ColorWrites::empty(),
            ..PipelineSpec::opaque(
                "depth pre-pass",
                self.modules.get(Shader::Debug),
                "vs_depth",
                "fs_depth",
                &self.layouts.main,
                &position_buffers,
                &self.constants,
            )
        })
    }

    /// The muscle view's tubes.
    fn muscle(&self) -> wgpu::RenderPipeline {
        let muscle_buffers = [Some(muscle_layout())];
        self.make(PipelineSpec {
            cull: None,
            ..PipelineSpec::opaque(
                "muscles",
                self.modules.get(Shader::Debug),
                "vs_muscle",
                "fs_muscle",
                &self.layouts.main,
                &muscle_buffers,
                &self.constants,
            )
        })
    }
}

/// The scene's pipelines for one quality tier.
pub(crate) struct ScenePipelines {
    pub(crate) background: wgpu::RenderPipeline,
    pub(crate) surfaces: HashMap<Material, wgpu::RenderPipeline>,
    /// Double-sided variants of the surface pipelines, for open meshes.
    pub(crate) open: HashMap<Material, wgpu::RenderPipeline>,
    pub(crate) line: wgpu::RenderPipeline,
    pub(crate) depth: wgpu::RenderPipeline,
    pub(crate) muscle: wgpu::RenderPipeline,
}

impl ScenePipelines {
    /// Builds the pipelines of `tier`, with double-sided variants for `open` materials.
    pub(crate) fn build(
        device: &wgpu::Device,
        modules: &Modules,
        layouts: &Layouts,
        tier: &QualityTier,
        open: &[Material],
    ) -> ScenePipelines {
        let scene = SceneTier {
            device,
            modules,
            layouts,
            at: Attachments {
                color: SCENE_COLOR,
                depth: Some(SCENE_DEPTH),
                samples: tier.msaa,
            },
            constants: tier.shader_constants(),
        };
        let materials = [
            Material::Skin,
            Material::Eye,
            Material::Teeth,
            Material::Tongue,
            Material::Hair,
            Material::Bone,
        ];
        let surfaces = materials
            .iter()
            .map(|&m| (m, scene.surface(m, false)))
            .collect();
        let open = open
            .iter()
            .filter(|&&m| m != Material::Hair)
            .map(|&m| (m, scene.surface(m, true)))
            .collect();
        ScenePipelines {
            background: scene.background(),
            surfaces,
            open,
            line: scene.line(),
            depth: scene.depth(),
            muscle: scene.muscle(),
        }
    }

    /// The pipeline a part is drawn with.
    pub(crate) fn surface(&self, m: Material, closed: bool) -> Option<&wgpu::RenderPipeline> {
        if !closed {
            if let Some(p) = self.open.get(&m) {
                return Some(p);
            }
        }
        self.surfaces.get(&m)
    }
}

/// The key light's depth-only shadow pipeline (the same for every tier).
pub(crate) fn shadow_pipeline(
    device: &wgpu::Device,
    modules: &Modules,
    layouts: &Layouts,
) -> wgpu::RenderPipeline {
    let position_buffers = [Some(position_layout())];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("shadow"),
        layout: Some(&layouts.shadow),
        vertex: wgpu::VertexState {
            module: modules.get(Shader::Shadow),
            entry_point: Some("vs_shadow"),
            compilation_options: Default::default(),
            buffers: &position_buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            // Closed meshes are wound outward (see `PreparedHead`); their front faces are
            // enough to cast the shadow.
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
    })
}

/// The pipeline that draws the face image into a destination with `at`'s attachments by
/// `mode`: a triangle over the viewport (the renderer binds the image decoded for an sRGB
/// destination, as stored for another, so the shader never converts).
pub(crate) fn upscale_pipeline(
    device: &wgpu::Device,
    modules: &Modules,
    layouts: &Layouts,
    at: Attachments,
    mode: UpscaleMode,
) -> wgpu::RenderPipeline {
    let encode = [("UPSCALE_MODE", f64::from(mode as u32))];
    pipeline(
        device,
        at,
        PipelineSpec {
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Always,
            cull: None,
            ..PipelineSpec::opaque(
                "upscale",
                modules.get(Shader::Upscale),
                "vs_upscale",
                "fs_upscale",
                &layouts.upscale_pipeline,
                &[],
                &encode,
            )
        },
    )
}
