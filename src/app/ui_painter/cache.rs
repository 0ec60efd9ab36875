//! The panels kept drawn between frames. Most of the window's egui triangles (the panels'
//! fills, their text and widgets) are the same from one frame to the next while the face moves;
//! a software rasteriser pays for each of them every frame all the same (some 20,000 small
//! triangles and most of the window's pixels). So the meshes drawn before the paint callbacks
//! (the face), or after them but elsewhere, are drawn into a texture of the window's size,
//! again only where they changed, and each frame shows that texture with one triangle; the
//! callbacks and what is drawn over them are drawn live, in their order.
//!
//! Exactness: the cache is drawn first, so a mesh is cached only when nothing drawn live
//! precedes it where it lands; and premultiplied "over" is associative, so the cached panels
//! blended over the target give what their triangles blended one by one would (up to 8-bit
//! rounding where they are translucent).

use super::{pixel_rect, texture_bind, ui_pipeline, Draw, UiTarget};
use egui::epaint::{ClippedPrimitive, Mesh, Primitive};
use std::collections::HashSet;
use std::hash::{Hash, Hasher};

/// Pixels x0, y0, x1, y1 (the last two past the end).
pub(super) type PxRect = [u32; 4];

/// More dirty rectangles than this (or more than half the window) draw the whole cache again.
const MAX_DIRTY: usize = 8;

/// One cached mesh as drawn: its contents, where it lands, its place in the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) struct Key {
    hash: u64,
    extent: PxRect,
    ordinal: u32,
}

/// The cache's texture and the pipelines that draw into it.
pub(super) struct PanelCache {
    pub(super) size: [u32; 2],
    pub(super) view: wgpu::TextureView,
    /// The cache as the blit reads it.
    pub(super) bind: wgpu::BindGroup,
    /// egui's meshes into the cache.
    pub(super) draw: wgpu::RenderPipeline,
    /// Emptying a rectangle of it.
    pub(super) clear: wgpu::RenderPipeline,
    keys: Vec<Key>,
    valid: bool,
}

/// What the cache needs of the painter to be made.
pub(super) struct CacheParts<'a> {
    pub(super) module: &'a wgpu::ShaderModule,
    pub(super) layout: &'a wgpu::PipelineLayout,
    pub(super) clear_layout: &'a wgpu::PipelineLayout,
    pub(super) texture_layout: &'a wgpu::BindGroupLayout,
    pub(super) sampler: &'a wgpu::Sampler,
}

impl PanelCache {
    /// An empty cache of `size` pixels in the target's colour format (so that blending in it
    /// happens in the same space as in the target).
    pub(super) fn new(
        device: &wgpu::Device,
        parts: &CacheParts<'_>,
        color: wgpu::TextureFormat,
        size: [u32; 2],
    ) -> PanelCache {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("ui cache"),
            size: wgpu::Extent3d {
                width: size[0].max(1),
                height: size[1].max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: color,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind = texture_bind(device, parts.texture_layout, &view, parts.sampler);
        let target = UiTarget {
            color,
            depth: None,
            samples: 1,
        };
        PanelCache {
            size,
            view,
            bind,
            draw: ui_pipeline(device, parts.module, parts.layout, target, Draw::Meshes),
            clear: ui_pipeline(
                device,
                parts.module,
                parts.clear_layout,
                target,
                Draw::Clear,
            ),
            keys: Vec::new(),
            valid: false,
        }
    }

    /// Everything to draw again (a texture the meshes read changed).
    pub(super) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Where the cache must be drawn again for this frame's cached meshes `keys` (the whole of
    /// it the first time, after `invalidate`, or when much changed), and remembers `keys`.
    pub(super) fn dirty(&mut self, keys: Vec<Key>) -> Vec<PxRect> {
        let whole = [0, 0, self.size[0], self.size[1]];
        if !self.valid {
            self.valid = true;
            self.keys = keys;
            return vec![whole];
        }
        let rects = changed_rects(&self.keys, &keys, self.size);
        self.keys = keys;
        rects
    }
}

/// Where the meshes of `new` differ from those of `old` (drawn, gone, changed, moved): the
/// rectangles to draw again, overlapping ones joined, or the whole of `size` when they are
/// many or large.
fn changed_rects(old: &[Key], new: &[Key], size: [u32; 2]) -> Vec<PxRect> {
    let whole = [0, 0, size[0], size[1]];
    let old: HashSet<Key> = old.iter().copied().collect();
    let new: HashSet<Key> = new.iter().copied().collect();
    let changed: Vec<PxRect> = old.symmetric_difference(&new).map(|k| k.extent).collect();
    let rects = merge(changed);
    let area: u64 = rects.iter().map(|r| rect_area(*r)).sum();
    if rects.len() > MAX_DIRTY || 2 * area > rect_area(whole) {
        vec![whole]
    } else {
        rects
    }
}

/// Which primitives the cache draws this frame (`true`), with each primitive's extent in
/// pixels, or `None` when nothing is left to cache.
pub(super) fn plan(
    prims: &[ClippedPrimitive],
    ppp: f32,
    size: [u32; 2],
) -> Option<(Vec<Option<PxRect>>, Vec<bool>)> {
    let extents: Vec<Option<PxRect>> = prims
        .iter()
        .map(|p| match &p.primitive {
            Primitive::Mesh(m) => mesh_extent(m, p.clip_rect, ppp, size),
            Primitive::Callback(cb) => {
                corners(pixel_rect(cb.rect.intersect(p.clip_rect), ppp, size))
            }
        })
        .collect();
    // The cache is drawn first, under everything drawn live: the callbacks, and every mesh
    // drawn over one of them, or over such a mesh, and so on. What precedes a callback is
    // drawn under it either way.
    let mut cached: Vec<bool> = prims
        .iter()
        .map(|p| matches!(p.primitive, Primitive::Mesh(_)))
        .collect();
    for i in 0..prims.len() {
        let Some(live) = extents[i].filter(|_| !cached[i]) else {
            continue;
        };
        for j in i + 1..prims.len() {
            if cached[j] && extents[j].is_some_and(|e| overlaps(live, e)) {
                cached[j] = false;
            }
        }
    }
    if !cached.iter().any(|c| *c) {
        return None;
    }
    Some((extents, cached))
}

/// The keys of this frame's cached meshes.
pub(super) fn keys(
    prims: &[ClippedPrimitive],
    extents: &[Option<PxRect>],
    cached: &[bool],
    ppp: f32,
    size: [u32; 2],
) -> Vec<Key> {
    let mut keys = Vec::new();
    for (i, p) in prims.iter().enumerate() {
        let (Primitive::Mesh(m), Some(extent), true) = (&p.primitive, extents[i], cached[i]) else {
            continue;
        };
        let mut h = FastHasher::default();
        m.texture_id.hash(&mut h);
        pixel_rect(p.clip_rect, ppp, size).hash(&mut h);
        h.write(bytemuck::cast_slice(&m.vertices));
        h.write(bytemuck::cast_slice(&m.indices));
        keys.push(Key {
            hash: h.finish(),
            extent,
            ordinal: keys.len() as u32,
        });
    }
    keys
}

/// Where a mesh's triangles can land, within its clip rectangle: the pixels its vertices'
/// bounds touch (egui's anti-aliased edges are triangles of the mesh too).
fn mesh_extent(m: &Mesh, clip: egui::Rect, ppp: f32, size: [u32; 2]) -> Option<PxRect> {
    if m.indices.is_empty() || m.vertices.is_empty() {
        return None;
    }
    let mut min = egui::pos2(f32::INFINITY, f32::INFINITY);
    let mut max = egui::pos2(f32::NEG_INFINITY, f32::NEG_INFINITY);
    for v in &m.vertices {
        min = min.min(v.pos);
        max = max.max(v.pos);
    }
    let r = egui::Rect::from_min_max(min, max).intersect(clip);
    let px = |v: f32, max: u32, round: fn(f32) -> f32| round(v * ppp).clamp(0.0, max as f32) as u32;
    let e = [
        px(r.min.x, size[0], f32::floor),
        px(r.min.y, size[1], f32::floor),
        px(r.max.x, size[0], f32::ceil),
        px(r.max.y, size[1], f32::ceil),
    ];
    (e[2] > e[0] && e[3] > e[1]).then_some(e)
}

/// x, y, width, height as x0, y0, x1, y1.
fn corners(r: Option<[u32; 4]>) -> Option<PxRect> {
    r.map(|[x, y, w, h]| [x, y, x + w, y + h])
}

pub(super) fn overlaps(a: PxRect, b: PxRect) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// `a` cut to `b`, as x, y, width, height; `None` when they do not overlap.
pub(super) fn cut(a: PxRect, b: PxRect) -> Option<[u32; 4]> {
    let x0 = a[0].max(b[0]);
    let y0 = a[1].max(b[1]);
    let x1 = a[2].min(b[2]);
    let y1 = a[3].min(b[3]);
    (x1 > x0 && y1 > y0).then(|| [x0, y0, x1 - x0, y1 - y0])
}

fn rect_area(r: PxRect) -> u64 {
    u64::from(r[2].saturating_sub(r[0])) * u64::from(r[3].saturating_sub(r[1]))
}

/// Overlapping rectangles joined into their bounds, until none overlap.
fn merge(mut rects: Vec<PxRect>) -> Vec<PxRect> {
    let mut i = 0;
    while i < rects.len() {
        let mut joined = false;
        let mut j = i + 1;
        while j < rects.len() {
            if overlaps(rects[i], rects[j]) {
                let b = rects.swap_remove(j);
                let a = &mut rects[i];
                *a = [
                    a[0].min(b[0]),
                    a[1].min(b[1]),
                    a[2].max(b[2]),
                    a[3].max(b[3]),
                ];
                joined = true;
            } else {
                j += 1;
            }
        }
        if !joined {
            i += 1;
        }
    }
    rects
}

/// A quick 64-bit hash of the meshes' bytes (hundreds of kilobytes a frame), eight bytes at a
/// time; not for untrusted input.
#[derive(Default)]
struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^ (h >> 33)
    }

    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            let mut w = [0u8; 8];
            w.copy_from_slice(c);
            self.mix(u64::from_le_bytes(w));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut w = [0u8; 8];
            w[..rest.len()].copy_from_slice(rest);
            self.mix(u64::from_le_bytes(w) ^ ((rest.len() as u64) << 59));
        }
        self.mix(bytes.len() as u64);
    }
}

impl FastHasher {
    fn mix(&mut self, w: u64) {
        self.0 = (self.0 ^ w)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(29);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> egui::Rect {
        egui::Rect::from_min_max(egui::pos2(x0, y0), egui::pos2(x1, y1))
    }

    fn mesh(r: egui::Rect) -> ClippedPrimitive {
        let mut m = Mesh::default();
        m.add_colored_rect(r, egui::Color32::WHITE);
        ClippedPrimitive {
            clip_rect: rect(0.0, 0.0, 400.0, 300.0),
            primitive: Primitive::Mesh(m),
        }
    }

    #[test]
    fn what_lies_over_a_callback_is_drawn_live_and_the_rest_comes_from_the_cache() {
        let prims = vec![
            // A panel under the face's rectangle, drawn before it.
            mesh(rect(0.0, 0.0, 100.0, 100.0)),
            ClippedPrimitive {
                clip_rect: rect(0.0, 0.0, 400.0, 300.0),
                primitive: Primitive::Callback(egui::PaintCallback {
                    rect: rect(50.0, 0.0, 150.0, 100.0),
                    callback: std::sync::Arc::new(()),
                }),
            },
            // A button over the face.
            mesh(rect(60.0, 10.0, 70.0, 20.0)),
            // A panel elsewhere.
            mesh(rect(200.0, 0.0, 250.0, 50.0)),
            // Over the button, so over what is drawn live.
            mesh(rect(65.0, 15.0, 300.0, 30.0)),
        ];
        let Some((extents, cached)) = plan(&prims, 1.0, [400, 300]) else {
            panic!("nothing cached");
        };
        assert_eq!(cached, vec![true, false, false, true, false]);
        assert_eq!(extents[0], Some([0, 0, 100, 100]));
        assert_eq!(extents[1], Some([50, 0, 150, 100]));
        // At 1.5 pixels a point the extents cover every pixel the triangles touch.
        let Some((extents, _)) = plan(&prims, 1.5, [600, 450]) else {
            panic!("nothing cached");
        };
        assert_eq!(extents[2], Some([90, 15, 105, 30]));
        // Only the callback and what lies over it: nothing to cache.
        assert!(plan(&prims[1..3], 1.0, [400, 300]).is_none());
    }

    #[test]
    fn the_cache_is_drawn_again_where_a_mesh_changed_or_moved() {
        let device_free_keys = |prims: &[ClippedPrimitive]| {
            let (extents, cached) = plan(prims, 1.0, [400, 300]).expect("cached");
            keys(prims, &extents, &cached, 1.0, [400, 300])
        };
        let a = vec![
            mesh(rect(0.0, 0.0, 10.0, 10.0)),
            mesh(rect(100.0, 100.0, 120.0, 110.0)),
        ];
        let moved = vec![
            mesh(rect(0.0, 0.0, 10.0, 10.0)),
            mesh(rect(100.0, 150.0, 120.0, 160.0)),
        ];
        let ka = device_free_keys(&a);
        let kb = device_free_keys(&moved);
        assert_eq!(ka[0], kb[0]);
        assert_ne!(ka[1], kb[1]);
        assert!(changed_rects(&ka, &ka, [400, 300]).is_empty());
        let mut dirty = changed_rects(&ka, &kb, [400, 300]);
        dirty.sort_unstable();
        assert_eq!(dirty, vec![[100, 100, 120, 110], [100, 150, 120, 160]]);
        // A new mesh is drawn; one gone leaves its place to draw again.
        assert_eq!(
            changed_rects(&ka[..1], &ka, [400, 300]),
            vec![[100, 100, 120, 110]]
        );
        assert_eq!(
            changed_rects(&ka, &ka[..1], [400, 300]),
            vec![[100, 100, 120, 110]]
        );
        // Most of the window changed: all of it.
        let big = vec![mesh(rect(0.0, 0.0, 390.0, 290.0))];
        let kbig = device_free_keys(&big);
        assert_eq!(
            changed_rects(&ka, &kbig, [400, 300]),
            vec![[0, 0, 400, 300]]
        );
    }

    #[test]
    fn overlapping_dirty_rectangles_join_and_apart_ones_stay() {
        let m = merge(vec![[0, 0, 10, 10], [5, 5, 20, 20], [30, 30, 40, 40]]);
        assert_eq!(m.len(), 2);
        assert!(m.contains(&[0, 0, 20, 20]));
        assert!(m.contains(&[30, 30, 40, 40]));
        // Joining can make a rectangle overlap one it did not before.
        let m = merge(vec![[0, 0, 10, 10], [12, 0, 20, 10], [8, 0, 14, 10]]);
        assert_eq!(m, vec![[0, 0, 20, 10]]);
        assert_eq!(cut([0, 0, 10, 10], [5, 5, 20, 20]), Some([5, 5, 5, 5]));
        assert_eq!(cut([0, 0, 10, 10], [10, 0, 20, 10]), None);
    }

    #[test]
    fn the_hash_sees_every_byte() {
        let hash = |b: &[u8]| {
            let mut h = FastHasher::default();
            h.write(b);
            h.finish()
        };
        let a: Vec<u8> = (0..100).collect();
        for i in 0..a.len() {
            let mut b = a.clone();
            b[i] ^= 1;
            assert_ne!(hash(&a), hash(&b), "byte {i}");
        }
        assert_ne!(hash(&a[..99]), hash(&a));
    }
}
