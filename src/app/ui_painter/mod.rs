//! Draws egui's output (its tessellated meshes and the app's paint callbacks) with wgpu, in
//! place of egui-wgpu's renderer, whose fragment shader costs a software rasteriser about ten
//! times what a plain textured triangle does: its texture read sits behind a branch (egui's
//! optional filtering in software), and llvmpipe pays for that at every pixel, some 70 ms for
//! one layer over a 1280×720 window against 6 ms for `shaders/ui.wgsl` (BENCHMARKS.md). The
//! window's panels cover most of its pixels, so that shader set the app's frame rate without
//! a GPU.
//!
//! Main items: [`UiPainter`] (textures, buffers, the pipeline; [`UiPainter::prepare`] before
//! the render pass, [`UiPainter::paint`] in it) and [`UiCallback`], the paint callback it
//! runs (the face view's): the [`egui_wgpu::CallbackTrait`] of egui-wgpu, whose own wrapper
//! keeps the callback private.
//!
//! The painter draws into any pass: the app's window runs its egui frame in a context of its
//! own and paints it from inside eframe's pass (see `window::nested`); the headless window
//! (benchmarks, tests) does the same into an offscreen target.

mod cache;

use crate::render::{sampler_entry, texture_entry};
use cache::{CacheParts, PanelCache, PxRect};
use egui::epaint::{ClippedPrimitive, Primitive, TextureId};
use egui_wgpu::{CallbackResources, CallbackTrait, ScreenDescriptor};
use std::collections::HashMap;
use std::sync::Arc;

const SHADER: &str = include_str!("../../../shaders/ui.wgsl");

/// The shader's file under `shaders/` (validated with the renderer's, see `render::shaders`).
const SHADER_FILE: &str = "ui.wgsl";

/// A paint callback [`UiPainter`] runs: `prepare` before the pass, `paint` in it with the
/// viewport set to the callback's rectangle and the scissor to its clip rectangle, as
/// egui-wgpu runs its own.
pub struct UiCallback(Box<dyn CallbackTrait>);

impl UiCallback {
    /// The paint callback over `rect` (points) for egui's painter.
    pub fn new_paint_callback(
        rect: egui::Rect,
        callback: impl CallbackTrait + 'static,
    ) -> egui::PaintCallback {
        egui::PaintCallback {
            rect,
            callback: Arc::new(UiCallback(Box::new(callback))),
        }
    }
}

/// The formats of the pass the painter draws into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UiTarget {
    /// Colour attachment format.
    pub color: wgpu::TextureFormat,
    /// Depth attachment format, if the pass has one (the painter neither tests nor writes it).
    pub depth: Option<wgpu::TextureFormat>,
    /// Samples per pixel.
    pub samples: u32,
}

struct UiTexture {
    texture: wgpu::Texture,
    bind: wgpu::BindGroup,
    options: egui::TextureOptions,
}

/// One frame's draw list: where each mesh's vertices and indices start in the buffers.
#[derive(Debug, Clone, Copy)]
struct MeshRange {
    base_vertex: i32,
    first_index: u32,
    index_count: u32,
}

/// egui's renderer for the app: see the module's documentation.
pub struct UiPainter {
    target: UiTarget,
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    /// The layout of the cache's clearing pipeline (no texture).
    clear_layout: wgpu::PipelineLayout,
    pipeline: wgpu::RenderPipeline,
    /// The panel cache over the target.
    blit: wgpu::RenderPipeline,
    texture_layout: wgpu::BindGroupLayout,
    screen_buffer: wgpu::Buffer,
    screen_bind: wgpu::BindGroup,
    samplers: HashMap<egui::TextureOptions, wgpu::Sampler>,
    textures: HashMap<TextureId, UiTexture>,
    /// Textures egui freed, dropped at the next frame's `prepare` (after their last paint).
    to_free: Vec<TextureId>,
    vertices: Option<wgpu::Buffer>,
    indices: Option<wgpu::Buffer>,
    ranges: Vec<Option<MeshRange>>,
    /// The panels drawn between frames (see `cache`), made at the first frame that can use it.
    cache: Option<PanelCache>,
    /// Per primitive of this frame: shown from the cache (empty: the frame does not use it).
    cached: Vec<bool>,
    /// A texture changed since the cache was drawn.
    textures_changed: bool,
    /// How many frames drew some of the cache again, and how many pixels in all.
    cache_draws: (u64, u64),
}

/// Bytes of one [`egui::epaint::Vertex`]: position, texture coordinate (two floats each) and an
/// RGBA8 colour.
const VERTEX_BYTES: u64 = 20;

impl UiPainter {
    /// The painter for passes of `target`.
    pub fn new(device: &wgpu::Device, target: UiTarget) -> UiPainter {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(SHADER_FILE),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let screen_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ui screen"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ui texture"),
            entries: &[texture_entry(0), sampler_entry(1)],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ui"),
            bind_group_layouts: &[Some(&screen_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        let clear_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ui clear"),
            bind_group_layouts: &[Some(&screen_layout)],
            immediate_size: 0,
        });
        let pipeline = ui_pipeline(device, &module, &layout, target, Draw::Meshes);
        let blit = ui_pipeline(device, &module, &layout, target, Draw::Blit);
        let screen_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ui screen"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let screen_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ui screen"),
            layout: &screen_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: screen_buffer.as_entire_binding(),
            }],
        });
        UiPainter {
            target,
            module,
            layout,
            clear_layout,
            pipeline,
            blit,
            texture_layout,
            screen_buffer,
            screen_bind,
            samplers: HashMap::new(),
            textures: HashMap::new(),
            to_free: Vec::new(),
            vertices: None,
            indices: None,
            ranges: Vec::new(),
            cache: None,
            cached: Vec::new(),
            textures_changed: true,
            cache_draws: (0, 0),
        }
    }

    /// How many frames drew some of the panel cache again, and how many pixels they drew in
    /// all (the rest of the frames showed it as it was).
    pub fn cache_draws(&self) -> (u64, u64) {
        self.cache_draws
    }

    /// Takes egui's texture changes of a frame: new and changed textures now, freed ones at
    /// the next frame (after this frame has painted with them).
    pub fn update_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        delta: &egui::TexturesDelta,
    ) {
        for id in self.to_free.drain(..) {
            self.textures.remove(&id);
        }
        if !delta.set.is_empty() {
            self.textures_changed = true;
        }
        for (id, deltas) in &delta.set {
            for d in deltas {
                self.set_texture(device, queue, *id, d);
            }
        }
        self.to_free.extend(delta.free.iter().copied());
    }

    fn set_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TextureId,
        delta: &egui::epaint::ImageDelta,
    ) {
        let egui::ImageData::Color(image) = &delta.image;
        let [w, h] = image.size;
        if w == 0 || h == 0 {
            return;
        }
        let origin = match delta.pos {
            // A patch of a texture that is not there (or outgrown) cannot be drawn: wait for
            // egui's next whole image rather than write outside one.
            Some([x, y]) => match self.textures.get(&id) {
                Some(t)
                    if (x + w) as u32 <= t.texture.width()
                        && (y + h) as u32 <= t.texture.height() =>
                {
                    wgpu::Origin3d {
                        x: x as u32,
                        y: y as u32,
                        z: 0,
                    }
                }
                _ => return,
            },
            None => {
                let texture = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("ui texture"),
                    size: wgpu::Extent3d {
                        width: w as u32,
                        height: h as u32,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    // egui's colours are gamma-encoded and blended as such: no decoding on read.
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                });
                let bind = self.bind_texture(device, &texture, delta.options);
                self.textures.insert(
                    id,
                    UiTexture {
                        texture,
                        bind,
                        options: delta.options,
                    },
                );
                wgpu::Origin3d::ZERO
            }
        };
        let Some(t) = self.textures.get_mut(&id) else {
            return;
        };
        if t.options != delta.options {
            t.bind = Self::bind_with(
                device,
                &self.texture_layout,
                &mut self.samplers,
                &t.texture,
                delta.options,
            );
            t.options = delta.options;
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &t.texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&image.pixels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w as u32),
                rows_per_image: Some(h as u32),
            },
            wgpu::Extent3d {
                width: w as u32,
                height: h as u32,
                depth_or_array_layers: 1,
            },
        );
    }

    fn bind_texture(
        &mut self,
        device: &wgpu::Device,
        texture: &wgpu::Texture,
        options: egui::TextureOptions,
    ) -> wgpu::BindGroup {
        Self::bind_with(
            device,
            &self.texture_layout,
            &mut self.samplers,
            texture,
            options,
        )
    }

    fn bind_with(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        samplers: &mut HashMap<egui::TextureOptions, wgpu::Sampler>,
        texture: &wgpu::Texture,
        options: egui::TextureOptions,
    ) -> wgpu::BindGroup {
        let sampler = samplers
            .entry(options)
            .or_insert_with(|| make_sampler(device, options));
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        texture_bind(device, layout, &view, sampler)
    }

    /// Before the render pass: uploads the frame's vertices, indices and screen size, and runs
    /// the `prepare` of every [`UiCallback`] among `prims` (which may record passes of their
    /// own into `encoder`). Returns the command buffers the callbacks made, to submit before
    /// `encoder`'s.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        prims: &[ClippedPrimitive],
        screen: &ScreenDescriptor,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let size = screen_points(screen);
        let raw: [f32; 4] = [size[0], size[1], 0.0, 0.0];
        queue.write_buffer(&self.screen_buffer, 0, bytemuck::cast_slice(&raw));
        let (mut vertex_count, mut index_count) = (0usize, 0usize);
        for p in prims {
            if let Primitive::Mesh(m) = &p.primitive {
                vertex_count += m.vertices.len();
                index_count += m.indices.len();
            }
        }
        ensure_buffer(
            device,
            &mut self.vertices,
            "ui vertices",
            vertex_count as u64 * VERTEX_BYTES,
            wgpu::BufferUsages::VERTEX,
        );
        ensure_buffer(
            device,
            &mut self.indices,
            "ui indices",
            index_count as u64 * 4,
            wgpu::BufferUsages::INDEX,
        );
        // Each mesh straight into the buffers at its place (no copy of the whole frame first).
        let (mut first_vertex, mut first_index) = (0u64, 0u64);
        let mut callbacks = Vec::new();
        self.ranges.clear();
        for p in prims {
            match &p.primitive {
                Primitive::Mesh(m) => {
                    let range = i32::try_from(first_vertex)
                        .ok()
                        .map(|base_vertex| MeshRange {
                            base_vertex,
                            first_index: first_index as u32,
                            index_count: m.indices.len() as u32,
                        });
                    if let (Some(v), false) = (&self.vertices, m.vertices.is_empty()) {
                        let bytes: &[u8] = bytemuck::cast_slice(&m.vertices);
                        queue.write_buffer(v, first_vertex * VERTEX_BYTES, bytes);
                    }
                    if let (Some(i), false) = (&self.indices, m.indices.is_empty()) {
                        queue.write_buffer(i, first_index * 4, bytemuck::cast_slice(&m.indices));
                    }
                    first_vertex += m.vertices.len() as u64;
                    first_index += m.indices.len() as u64;
                    self.ranges.push(range);
                }
                Primitive::Callback(cb) => {
                    self.ranges.push(None);
                    if let Some(c) = cb.callback.downcast_ref::<UiCallback>() {
                        callbacks.extend(c.0.prepare(device, queue, screen, encoder, resources));
                    }
                }
            }
        }
        for p in prims {
            if let Primitive::Callback(cb) = &p.primitive {
                if let Some(c) = cb.callback.downcast_ref::<UiCallback>() {
                    callbacks.extend(c.0.finish_prepare(device, queue, encoder, resources));
                }
            }
        }
        self.draw_cache(device, encoder, prims, screen);
        callbacks
    }

    /// Decides which meshes this frame shows from the panel cache and draws the cache again
    /// where they changed.
    fn draw_cache(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        prims: &[ClippedPrimitive],
        screen: &ScreenDescriptor,
    ) {
        self.cached.clear();
        let size = screen.size_in_pixels;
        let ppp = screen.pixels_per_point;
        let Some((extents, cached)) = cache::plan(prims, ppp, size) else {
            return;
        };
        if self.cache.as_ref().is_none_or(|c| c.size != size) {
            let sampler = self
                .samplers
                .entry(egui::TextureOptions::NEAREST)
                .or_insert_with(|| make_sampler(device, egui::TextureOptions::NEAREST));
            let parts = CacheParts {
                module: &self.module,
                layout: &self.layout,
                clear_layout: &self.clear_layout,
                texture_layout: &self.texture_layout,
                sampler,
            };
            self.cache = Some(PanelCache::new(device, &parts, self.target.color, size));
        }
        let keys = cache::keys(prims, &extents, &cached, ppp, size);
        let changed = std::mem::take(&mut self.textures_changed);
        let rects = match self.cache.as_mut() {
            Some(c) => {
                if changed {
                    c.invalidate();
                }
                c.dirty(keys)
            }
            None => return,
        };
        if let (false, Some(c)) = (rects.is_empty(), self.cache.as_ref()) {
            self.cache_draws.0 += 1;
            self.cache_draws.1 += rects
                .iter()
                .map(|r| u64::from(r[2] - r[0]) * u64::from(r[3] - r[1]))
                .sum::<u64>();
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ui cache"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &c.view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            for r in &rects {
                self.draw_cached_in(&mut pass, c, *r, prims, &extents, &cached, ppp, size);
            }
        }
        self.cached = cached;
    }

    /// Empties `rect` of the cache and draws the cached meshes that reach into it, cut to it.
    #[allow(clippy::too_many_arguments)]
    fn draw_cached_in(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        c: &PanelCache,
        rect: PxRect,
        prims: &[ClippedPrimitive],
        extents: &[Option<PxRect>],
        cached: &[bool],
        ppp: f32,
        size: [u32; 2],
    ) {
        let Some(whole) = cache::cut(rect, [0, 0, size[0], size[1]]) else {
            return;
        };
        pass.set_scissor_rect(whole[0], whole[1], whole[2], whole[3]);
        pass.set_pipeline(&c.clear);
        pass.set_bind_group(0, &self.screen_bind, &[]);
        pass.draw(0..3, 0..1);
        let (Some(v), Some(i)) = (&self.vertices, &self.indices) else {
            return;
        };
        pass.set_pipeline(&c.draw);
        pass.set_vertex_buffer(0, v.slice(..));
        pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
        for (k, p) in prims.iter().enumerate() {
            let (Primitive::Mesh(m), Some(extent), true, Some(Some(range))) =
                (&p.primitive, extents[k], cached[k], self.ranges.get(k))
            else {
                continue;
            };
            let (Some(clip), Some(t)) = (
                pixel_rect(p.clip_rect, ppp, size),
                self.textures.get(&m.texture_id),
            ) else {
                continue;
            };
            let clip = [clip[0], clip[1], clip[0] + clip[2], clip[1] + clip[3]];
            let Some(s) = cache::cut(clip, rect).filter(|_| cache::overlaps(extent, rect)) else {
                continue;
            };
            draw_mesh(pass, s, &t.bind, range);
        }
    }

    /// In the render pass: draws `prims` (the same as given to [`UiPainter::prepare`]), the
    /// callbacks' `paint` among them, over the whole of the pass's target.
    pub fn paint(
        &self,
        pass: &mut wgpu::RenderPass<'static>,
        prims: &[ClippedPrimitive],
        screen: &ScreenDescriptor,
        resources: &CallbackResources,
    ) {
        let [w, h] = screen.size_in_pixels;
        let ppp = screen.pixels_per_point;
        let mut bound = false;
        let from_cache = match &self.cache {
            Some(c) if self.cached.len() == prims.len() && c.size == [w, h] => {
                pass.set_viewport(0.0, 0.0, w as f32, h as f32, 0.0, 1.0);
                pass.set_scissor_rect(0, 0, w, h);
                pass.set_pipeline(&self.blit);
                pass.set_bind_group(0, &self.screen_bind, &[]);
                pass.set_bind_group(1, &c.bind, &[]);
                pass.draw(0..3, 0..1);
                true
            }
            _ => false,
        };
        for (k, (p, range)) in prims.iter().zip(&self.ranges).enumerate() {
            if from_cache && self.cached[k] {
                continue;
            }
            let Some(clip) = pixel_rect(p.clip_rect, ppp, [w, h]) else {
                continue;
            };
            match &p.primitive {
                Primitive::Mesh(m) => {
                    let (Some(range), Some(t), Some(v), Some(i)) = (
                        range,
                        self.textures.get(&m.texture_id),
                        &self.vertices,
                        &self.indices,
                    ) else {
                        continue;
                    };
                    if range.index_count == 0 {
                        continue;
                    }
                    if !bound {
                        pass.set_viewport(0.0, 0.0, w as f32, h as f32, 0.0, 1.0);
                        pass.set_pipeline(&self.pipeline);
                        pass.set_bind_group(0, &self.screen_bind, &[]);
                        pass.set_vertex_buffer(0, v.slice(..));
                        pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
                        bound = true;
                    }
                    draw_mesh(pass, clip, &t.bind, range);
                }
                Primitive::Callback(cb) => {
                    let Some(c) = cb.callback.downcast_ref::<UiCallback>() else {
                        continue;
                    };
                    let Some(view) = viewport_rect(cb.rect, ppp, [w, h]) else {
                        continue;
                    };
                    pass.set_viewport(view[0], view[1], view[2], view[3], 0.0, 1.0);
                    pass.set_scissor_rect(clip[0], clip[1], clip[2], clip[3]);
                    let info = egui::PaintCallbackInfo {
                        viewport: cb.rect,
                        clip_rect: p.clip_rect,
                        pixels_per_point: ppp,
                        screen_size_px: [w, h],
                    };
                    c.0.paint(info, pass, resources);
                    // The callback set its own pipeline and bindings.
                    bound = false;
                }
            }
        }
    }
}

/// What a pipeline of the painter draws: egui's meshes, or a triangle over the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Draw {
    /// egui's meshes (`vs_ui`, `fs_ui`), blended.
    Meshes,
    /// Emptying the cache (`fs_clear`), replacing what is there.
    Clear,
    /// The cache over the target (`fs_blit`), blended.
    Blit,
}

/// Premultiplied alpha "over", as egui's colours are.
const OVER: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

/// A pipeline of the painter into passes of `target`.
fn ui_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    target: UiTarget,
    draw: Draw,
) -> wgpu::RenderPipeline {
    let constants = [(
        "LINEAR_TARGET",
        if target.color.is_srgb() { 1.0 } else { 0.0 },
    )];
    let options = wgpu::PipelineCompilationOptions {
        constants: &constants,
        ..Default::default()
    };
    let meshes = [Some(wgpu::VertexBufferLayout {
        array_stride: VERTEX_BYTES,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Uint32
        ],
    })];
    let (vs, fs, buffers, blend): (_, _, &[_], _) = match draw {
        Draw::Meshes => ("vs_ui", "fs_ui", &meshes, Some(OVER)),
        Draw::Clear => ("vs_full", "fs_clear", &[], None),
        Draw::Blit => ("vs_full", "fs_blit", &[], Some(OVER)),
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("ui"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: options.clone(),
            buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: target.depth.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: target.samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: options,
            targets: &[Some(wgpu::ColorTargetState {
                format: target.color,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A texture and its sampler as the painter's shader reads them.
fn texture_bind(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ui texture"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
}

/// One mesh of the frame's buffers, cut to `scissor` (x, y, width, height), with its texture.
fn draw_mesh(
    pass: &mut wgpu::RenderPass<'_>,
    scissor: [u32; 4],
    texture: &wgpu::BindGroup,
    range: &MeshRange,
) {
    pass.set_scissor_rect(scissor[0], scissor[1], scissor[2], scissor[3]);
    pass.set_bind_group(1, texture, &[]);
    pass.draw_indexed(
        range.first_index..range.first_index + range.index_count,
        range.base_vertex,
        0..1,
    );
}

/// The target's size in points.
fn screen_points(screen: &ScreenDescriptor) -> [f32; 2] {
    let ppp = screen.pixels_per_point.max(1e-3);
    [
        screen.size_in_pixels[0] as f32 / ppp,
        screen.size_in_pixels[1] as f32 / ppp,
    ]
}

/// `rect` (points) in whole pixels inside a target of `size` pixels: x, y, width, height;
/// `None` when nothing of it is inside.
fn pixel_rect(rect: egui::Rect, ppp: f32, size: [u32; 2]) -> Option<[u32; 4]> {
    let clamp = |v: f32, max: u32| (v * ppp).round().clamp(0.0, max as f32) as u32;
    let x0 = clamp(rect.min.x, size[0]);
    let y0 = clamp(rect.min.y, size[1]);
    let x1 = clamp(rect.max.x, size[0]);
    let y1 = clamp(rect.max.y, size[1]);
    (x1 > x0 && y1 > y0).then(|| [x0, y0, x1 - x0, y1 - y0])
}

/// A callback's rectangle (points) as a viewport in pixels inside a target of `size` pixels
/// (cut to it, as egui-wgpu does): x, y, width, height.
fn viewport_rect(rect: egui::Rect, ppp: f32, size: [u32; 2]) -> Option<[f32; 4]> {
    pixel_rect(rect, ppp, size).map(|r| r.map(|v| v as f32))
}

/// The sampler for egui's texture options. Textures have no mip levels (egui's mipmap option is
/// not honoured; nothing in the app asks for it), so minification is the filter it names.
fn make_sampler(device: &wgpu::Device, options: egui::TextureOptions) -> wgpu::Sampler {
    let filter = |f: egui::TextureFilter| match f {
        egui::TextureFilter::Nearest => wgpu::FilterMode::Nearest,
        egui::TextureFilter::Linear => wgpu::FilterMode::Linear,
    };
    let address = match options.wrap_mode {
        egui::TextureWrapMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
        egui::TextureWrapMode::Repeat => wgpu::AddressMode::Repeat,
        egui::TextureWrapMode::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
    };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("ui sampler"),
        address_mode_u: address,
        address_mode_v: address,
        mag_filter: filter(options.magnification),
        min_filter: filter(options.minification),
        ..Default::default()
    })
}

/// Makes `buffer` hold at least `bytes` (grown to the next power of two, so that a growing
/// UI does not make a buffer every frame).
fn ensure_buffer(
    device: &wgpu::Device,
    buffer: &mut Option<wgpu::Buffer>,
    label: &str,
    bytes: u64,
    usage: wgpu::BufferUsages,
) {
    if bytes == 0 || buffer.as_ref().is_some_and(|b| b.size() >= bytes) {
        return;
    }
    let size = bytes.next_power_of_two().max(4096);
    *buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_rectangles_become_whole_pixels_inside_the_target() {
        let r = egui::Rect::from_min_max(egui::pos2(-5.0, 10.2), egui::pos2(700.0, 20.0));
        assert_eq!(pixel_rect(r, 2.0, [1280, 720]), Some([0, 20, 1280, 20]));
        let outside = egui::Rect::from_min_max(egui::pos2(900.0, 0.0), egui::pos2(950.0, 5.0));
        assert_eq!(pixel_rect(outside, 1.0, [800, 600]), None);
        let nan = egui::Rect::from_min_max(egui::pos2(f32::NAN, 0.0), egui::pos2(5.0, 5.0));
        assert_eq!(pixel_rect(nan, 1.0, [800, 600]), Some([0, 0, 5, 5]));
        let face = egui::Rect::from_min_max(egui::pos2(300.0, 20.5), egui::pos2(900.0, 700.0));
        assert_eq!(
            viewport_rect(face, 1.0, [1280, 720]),
            Some([300.0, 21.0, 600.0, 679.0])
        );
        assert_eq!(viewport_rect(outside, 1.0, [800, 600]), None);
        assert_eq!(viewport_rect(egui::Rect::NOTHING, 1.0, [800, 600]), None);
    }
}
