//! The skin colour texture, painted by our own code in the skin's UV space.
//!
//! Every texel is traced back to the point of the rest skin it covers (by rasterising the
//! triangles in UV space); the colour is then a function of that 3-D point and the head's
//! landmarks: base tone with soft blotches and speckle, redder lips, cheeks and nose, darker
//! lids, eyebrows painted along `brow_inner` → `brow_outer` with hair strands, short hair on
//! the scalp, and mucosa inside the mouth. Because the paint follows the landmarks, it fits any
//! head that carries them, whatever its UV layout; because it sits in UV space, it moves with
//! the skin (raised brows carry their hair along).
//!
//! A second texture holds the tint regions ([`SkinRegion`](super::SkinRegion): cheeks, nose,
//! forehead, ears and neck) as four channels, for blushing.
//!
//! Main items: [`SkinTextures`] and [`bake_skin_textures`].
//!
//! ```
//! use talking_head::render::{procedural_head, Look, VertexNormals};
//! use talking_head::render::skin_texture::bake_skin_textures;
//! let head = procedural_head();
//! let skin = head.skin().unwrap();
//! let mut normals = vec![glam::Vec3::Z; skin.positions.len()];
//! VertexNormals::new(&skin.indices, &skin.positions).compute(&skin.positions, &mut normals);
//! let mut look = Look::builtin().unwrap().skin;
//! look.texture_size = 64;
//! let ambient = vec![1.0; skin.positions.len()];
//! let tex = bake_skin_textures(skin, &normals, &ambient, &head.landmarks, &[], &look);
//! assert_eq!(tex.color_srgb.len(), 64 * 64);
//! ```

use super::look::{linear_channel_to_srgb, srgb_to_linear, LipsLook, SkinLook};
use super::scene::MeshPart;
use crate::curves::smoothstep;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The painted skin: an sRGB colour texture (alpha: gloss, the specular multiplier halved, so
/// 128 is plain skin) and a linear region mask, both `size`×`size`, covering the UV rectangle
/// `uv_min`..`uv_max` of the skin.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinTextures {
    /// Edge length in texels.
    pub size: u32,
    /// Colour, sRGB; alpha is half the gloss.
    pub color_srgb: Vec<[u8; 4]>,
    /// Region weights: cheeks, nose, forehead, ears and neck.
    pub regions: Vec<[u8; 4]>,
    /// UV of the texture's first texel corner.
    pub uv_min: Vec2,
    /// UV of the texture's far corner.
    pub uv_max: Vec2,
}

/// Paints the skin textures for `skin` (rest positions, unit `normals`, baked `ambient`
/// occlusion per vertex) placed by `landmarks`; `eyeballs` (centre, radius) place the dark
/// line of the lashes' roots along the lid margins.
pub fn bake_skin_textures(
    skin: &MeshPart,
    normals: &[Vec3],
    ambient: &[f32],
    landmarks: &BTreeMap<String, Vec3>,
    eyeballs: &[(Vec3, f32)],
    look: &SkinLook,
) -> SkinTextures {
    let size = look.texture_size.max(1) as usize;
    let (uv_min, uv_max) = uv_rect(&skin.uvs);
    let scale = Vec2::splat(size as f32) / (uv_max - uv_min);
    let to_texel = |uv: Vec2| (uv - uv_min) * scale;
    let mut cover = coverage(skin, size, &to_texel);
    grow_charts(&mut cover, size);

    let painter = Painter::new(skin, landmarks, eyeballs, look);
    let base = srgb_to_linear(look.base_srgb);
    let mut color_srgb = vec![[0u8; 4]; size * size];
    let mut regions = vec![[0u8; 4]; size * size];
    color_srgb
        .par_chunks_mut(size)
        .zip(regions.par_chunks_mut(size))
        .enumerate()
        .for_each(|(y, (row, row_regions))| {
            for x in 0..size {
                let id = cover[y * size + x];
                let paint = if id == 0 {
                    Paint {
                        color: base,
                        gloss: 1.0,
                        regions: [0.0; 4],
                    }
                } else {
                    let texel = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let at = SkinPoint::of_texel(skin, normals, ambient, id - 1, texel, &to_texel);
                    painter.paint(at.position, at.normal, at.ambient)
                };
                let color = paint.color;
                row[x] = [
                    to_u8(linear_channel_to_srgb(color.x)),
                    to_u8(linear_channel_to_srgb(color.y)),
                    to_u8(linear_channel_to_srgb(color.z)),
                    to_u8(paint.gloss * 0.5),
                ];
                row_regions[x] = paint.regions.map(to_u8);
            }
        });
    SkinTextures {
        size: size as u32,
        color_srgb,
        regions,
        uv_min,
        uv_max,
    }
}

/// Which triangle covers each texel of a `size`×`size` texture (0 none, else index + 1).
fn coverage(skin: &MeshPart, size: usize, to_texel: &impl Fn(Vec2) -> Vec2) -> Vec<u32> {
    let mut cover = vec![0u32; size * size];
    for (t, tri) in skin.indices.chunks_exact(3).enumerate() {
        let uv = [0, 1, 2].map(|k| to_texel(skin.uvs[tri[k] as usize]));
        let lo = uv[0].min(uv[1]).min(uv[2]).floor().max(Vec2::ZERO);
        let hi = uv[0]
            .max(uv[1])
            .max(uv[2])
            .ceil()
            .min(Vec2::splat(size as f32));
        let area = edge(uv[0], uv[1], uv[2]);
        if area.abs() < 1e-12 {
            continue;
        }
        for y in lo.y as usize..hi.y as usize {
            for x in lo.x as usize..hi.x as usize {
                let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w0 = edge(uv[1], uv[2], c) / area;
                let w1 = edge(uv[2], uv[0], c) / area;
                let w2 = 1.0 - w0 - w1;
                let tol = -1e-4;
                if w0 >= tol && w1 >= tol && w2 >= tol {
                    cover[y * size + x] = t as u32 + 1;
                }
            }
        }
    }
    cover
}

/// Grows the charts a few texels so filtering never reads the empty space between them.
fn grow_charts(cover: &mut [u32], size: usize) {
    for _ in 0..6 {
        let before = cover.to_vec();
        for y in 0..size {
            for x in 0..size {
                if before[y * size + x] != 0 {
                    continue;
                }
                let mut found = 0;
                for (dx, dy) in [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)] {
                    let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                    if nx >= 0 && ny >= 0 && (nx as usize) < size && (ny as usize) < size {
                        let v = before[ny as usize * size + nx as usize];
                        if v != 0 {
                            found = v;
                            break;
                        }
                    }
                }
                cover[y * size + x] = found;
            }
        }
    }
}

/// The point of the rest skin a texel covers, with its normal and baked ambient light.
struct SkinPoint {
    position: Vec3,
    normal: Vec3,
    ambient: f32,
}

impl SkinPoint {
    /// The point of triangle `triangle` under the texel centre `texel`; texels grown past
    /// the triangle take its nearest point.
    fn of_texel(
        skin: &MeshPart,
        normals: &[Vec3],
        ambient: &[f32],
        triangle: u32,
        texel: Vec2,
        to_texel: &impl Fn(Vec2) -> Vec2,
    ) -> SkinPoint {
        let t = triangle as usize * 3;
        let tri = [
            skin.indices[t] as usize,
            skin.indices[t + 1] as usize,
            skin.indices[t + 2] as usize,
        ];
        let uv = tri.map(|i| to_texel(skin.uvs[i]));
        let c = texel;
        let area = edge(uv[0], uv[1], uv[2]);
        let mut w = [
            edge(uv[1], uv[2], c) / area,
            edge(uv[2], uv[0], c) / area,
            0.0,
        ];
        w[2] = 1.0 - w[0] - w[1];
        let mut w = w.map(|v| v.max(0.0));
        let sum = (w[0] + w[1] + w[2]).max(1e-9);
        w = w.map(|v| v / sum);
        let position = skin.positions[tri[0]] * w[0]
            + skin.positions[tri[1]] * w[1]
            + skin.positions[tri[2]] * w[2];
        let normal = (normals.get(tri[0]).copied().unwrap_or(Vec3::Z) * w[0]
            + normals.get(tri[1]).copied().unwrap_or(Vec3::Z) * w[1]
            + normals.get(tri[2]).copied().unwrap_or(Vec3::Z) * w[2])
            .normalize_or(Vec3::Z);
        let ambient = ambient.get(tri[0]).copied().unwrap_or(1.0) * w[0]
            + ambient.get(tri[1]).copied().unwrap_or(1.0) * w[1]
            + ambient.get(tri[2]).copied().unwrap_or(1.0) * w[2];
        SkinPoint {
            position,
            normal,
            ambient,
        }
    }
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn edge(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// The UV rectangle the skin uses (slightly padded), so the texture spends its texels on the
/// head only, wherever the asset put it in its atlas.
fn uv_rect(uvs: &[Vec2]) -> (Vec2, Vec2) {
    let mut lo = Vec2::splat(f32::INFINITY);
    let mut hi = Vec2::splat(f32::NEG_INFINITY);
    for uv in uvs {
        lo = lo.min(*uv);
        hi = hi.max(*uv);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (Vec2::ZERO, Vec2::ONE);
    }
    let pad = (hi - lo).max(Vec2::splat(1e-4)) * 0.01;
    (lo - pad, hi + pad)
}

fn gauss(d: f32, radius: f32) -> f32 {
    let r = radius.max(1e-6);
    (-(d / r) * (d / r) * 2.0).exp()
}

fn hash3(x: i32, y: i32, z: i32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ (z as u32).wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 16_777_216.0
}

/// Value noise in [0, 1] with smooth interpolation.
pub(crate) fn value_noise(p: Vec3) -> f32 {
    let f = p.floor();
    let t = p - f;
    let t = t * t * (Vec3::splat(3.0) - 2.0 * t);
    let (x, y, z) = (f.x as i32, f.y as i32, f.z as i32);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let c = |dx, dy, dz| hash3(x + dx, y + dy, z + dz);
    let x00 = lerp(c(0, 0, 0), c(1, 0, 0), t.x);
    let x10 = lerp(c(0, 1, 0), c(1, 1, 0), t.x);
    let x01 = lerp(c(0, 0, 1), c(1, 0, 1), t.x);
    let x11 = lerp(c(0, 1, 1), c(1, 1, 1), t.x);
    lerp(lerp(x00, x10, t.y), lerp(x01, x11, t.y), t.z)
}

fn fbm(p: Vec3, octaves: usize) -> f32 {
    let (mut sum, mut amp, mut norm, mut q) = (0.0, 1.0, 0.0, p);
    for _ in 0..octaves {
        sum += amp * value_noise(q);
        norm += amp;
        amp *= 0.5;
        q = q * 2.03 + Vec3::splat(17.1);
    }
    sum / norm
}

/// The mouth's frame: origin where the lips meet, x toward the head's left corner, y up, z out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouthFrame {
    /// Midpoint of `upper_lip_mid` and `lower_lip_mid`.
    pub origin: Vec3,
    /// Toward `mouth_corner_l`.
    pub x: Vec3,
    /// Up.
    pub y: Vec3,
    /// Out of the mouth.
    pub z: Vec3,
    /// Half the distance between the corners.
    pub half_width: f32,
    /// Height of the upper lip's red above the origin at the midline, when the landmark
    /// `upper_lip_margin` gives it.
    pub upper_height: Option<f32>,
    /// Height of the lower lip's red below the origin, from `lower_lip_margin`.
    pub lower_height: Option<f32>,
}

impl MouthFrame {
    /// The frame from the landmarks `mouth_corner_l/_r`, `upper_lip_mid`, `lower_lip_mid`.
    pub fn from_landmarks(lm: &BTreeMap<String, Vec3>) -> Option<MouthFrame> {
        let get = |n: &str| lm.get(n).copied();
        let (l, r, u, d) = (
            get("mouth_corner_l")?,
            get("mouth_corner_r")?,
            get("upper_lip_mid")?,
            get("lower_lip_mid")?,
        );
        let x = (l - r).normalize_or(Vec3::X);
        let y = (Vec3::Y - x * x.dot(Vec3::Y)).normalize_or(Vec3::Y);
        let origin = (u + d) * 0.5;
        let up = get("upper_lip_margin")
            .map(|m| (m - origin).dot(y))
            .filter(|h| *h > 0.0);
        let down = get("lower_lip_margin")
            .map(|m| (origin - m).dot(y))
            .filter(|h| *h > 0.0);
        Some(MouthFrame {
            origin,
            x,
            y,
            z: x.cross(y),
            half_width: (l - r).length() * 0.5,
            upper_height: up,
            lower_height: down,
        })
    }

    /// A point in the frame's coordinates.
    pub fn local(&self, p: Vec3) -> Vec3 {
        let d = p - self.origin;
        Vec3::new(d.dot(self.x), d.dot(self.y), d.dot(self.z))
    }

    /// How much a skin point (rest position) belongs to the red of the lips, outside and in,
    /// margins included: the band between the lips' heights above and below the line where
    /// they meet (the landmarks' or `lips`'), narrowing toward the corners, `edge` wider.
    pub fn red_lip_weight(&self, p: Vec3, lips: &LipsLook, edge: f32) -> f32 {
        let loc = self.local(p);
        let reach = self.half_width + lips.corner_extra_mm * MM + edge;
        let u = loc.x / reach;
        if u.abs() >= 1.0 {
            return 0.0;
        }
        let taper = (1.0 - u * u).sqrt();
        let up = self.upper_height.unwrap_or(lips.upper_height_mm * MM) * taper + edge;
        let down = self.lower_height.unwrap_or(lips.lower_height_mm * MM) * taper + edge;
        smoothstep(-down - edge, -down, loc.y) * (1.0 - smoothstep(up, up + edge, loc.y))
    }

    /// How much a skin point (rest position, baked ambient light) belongs to the inside of
    /// the mouth: behind the lip line, hidden from the sky, and near the mouth.
    pub fn inside_weight(&self, p: Vec3, ambient: f32, depth_mm: f32) -> f32 {
        let loc = self.local(p);
        let deep = smoothstep(-depth_mm * MM, -(depth_mm + 3.0) * MM, loc.z);
        let hidden = 1.0 - smoothstep(0.1, 0.45, ambient);
        let near = 1.0 - smoothstep(0.04, 0.06, loc.length());
        (deep * hidden * near).clamp(0.0, 1.0)
    }
}

#[derive(Debug, Clone, Copy)]
struct Brow {
    inner: Vec3,
    outer: Vec3,
}

struct Painter<'a> {
    look: &'a SkinLook,
    base: Vec3,
    mouth: Option<MouthFrame>,
    brows: Vec<Brow>,
    cheeks: Vec<Vec3>,
    nose: Option<Vec3>,
    eyes: Vec<Vec3>,
    eyeballs: Vec<(Vec3, f32)>,
    brow_y: Option<f32>,
    eye_y: Option<f32>,
    center: Vec3,
}

const MM: f32 = 0.001;

impl<'a> Painter<'a> {
    fn new(
        skin: &MeshPart,
        lm: &BTreeMap<String, Vec3>,
        eyeballs: &[(Vec3, f32)],
        look: &'a SkinLook,
    ) -> Self {
        let get = |n: &str| lm.get(n).copied();
        let mouth = MouthFrame::from_landmarks(lm);
        let mut brows = Vec::new();
        for s in ["l", "r"] {
            if let (Some(inner), Some(outer)) = (
                get(&format!("brow_inner_{s}")),
                get(&format!("brow_outer_{s}")),
            ) {
                let ext = (inner - outer).normalize_or_zero() * look.brows.inner_extra_mm * MM;
                brows.push(Brow {
                    inner: inner + ext,
                    outer,
                });
            }
        }
        let cheeks = ["cheek_l", "cheek_r"]
            .iter()
            .filter_map(|n| get(n))
            .collect();
        let eyes: Vec<Vec3> = ["eye_center_l", "eye_center_r"]
            .iter()
            .filter_map(|n| get(n))
            .collect();
        let brow_y = (!brows.is_empty()).then(|| {
            brows.iter().map(|b| b.inner.y.max(b.outer.y)).sum::<f32>() / brows.len() as f32
        });
        let eye_y =
            (!eyes.is_empty()).then(|| eyes.iter().map(|e| e.y).sum::<f32>() / eyes.len() as f32);
        let bounds = skin.bounds();
        let center = match eyes.as_slice() {
            [a, b] => Vec3::new((a.x + b.x) * 0.5, (a.y + b.y) * 0.5, bounds.center().z),
            _ => bounds.center(),
        };
        Painter {
            look,
            base: srgb_to_linear(look.base_srgb),
            mouth,
            brows,
            cheeks,
            nose: get("nose_tip"),
            eyes,
            eyeballs: eyeballs.to_vec(),
            brow_y,
            eye_y,
            center,
        }
    }

    /// Linear colour, gloss (specular multiplier) and region weights at rest point `p` with
    /// normal `n` and ambient `ao`.
    fn paint(&self, p: Vec3, n: Vec3, ao: f32) -> Paint {
        let q = p / MM; // millimetres, for the noise scales
        let mut out = self.base_tone(q);
        let front = n.z.max(0.0);
        let d = p - self.center;
        let azimuth = d.x.atan2(d.z).abs();
        if let (Some(brow_y), Some(eye_y)) = (self.brow_y, self.eye_y) {
            let hair = self.scalp(&mut out, p, q, (brow_y, eye_y), azimuth);
            self.forehead_and_ears(&mut out, p, (brow_y, eye_y), front, azimuth, hair);
        }
        self.lids(&mut out, p);
        self.cheeks_and_nose(&mut out, p);
        if let Some(m) = &self.mouth {
            self.lips(&mut out, m, p, q);
            // Mucosa inside the mouth: behind the lip line and hidden from the sky.
            let l = self.look;
            let inside = m.inside_weight(p, ao, l.inner_mouth.depth_mm);
            out.color = out
                .color
                .lerp(srgb_to_linear(l.inner_mouth.color_srgb), inside);
            out.gloss *= 1.0 + 0.8 * inside;
        }
        for b in &self.brows {
            let l = self.look;
            let w = (l.brows.strength * self.brow_weight(b, p, q) * smoothstep(0.0, 0.3, front))
                .clamp(0.0, 1.0);
            let hair = srgb_to_linear(l.brows.color_srgb);
            out.color = out.color.lerp(hair, w);
            out.gloss *= 1.0 - 0.5 * w;
        }
        out.color = out.color.max(Vec3::ZERO);
        out
    }

    /// The base tone with soft blotches and speckle at `q` (mm); plain gloss, no regions.
    fn base_tone(&self, q: Vec3) -> Paint {
        let l = self.look;
        let blotch = fbm(q * (1.0 / 18.0), 3) - 0.5;
        let speck = value_noise(q * 1.3) - 0.5;
        let mut c = self.base * (1.0 + 2.0 * l.blotches * blotch) * (1.0 + 2.0 * l.speckle * speck);
        // Slightly redder where blood shows, slightly more yellow where bone is near.
        c *= Vec3::new(
            1.0 + 0.6 * l.blotches * blotch,
            1.0,
            1.0 - 0.4 * l.blotches * blotch,
        );
        Paint {
            color: c,
            gloss: 1.0,
            regions: [0.0; 4],
        }
    }

    /// Short hair on the scalp, above a hairline that runs down from the forehead over the
    /// temples to the nape. Returns how much hair covers `p`.
    fn scalp(
        &self,
        out: &mut Paint,
        p: Vec3,
        q: Vec3,
        (brow_y, eye_y): (f32, f32),
        azimuth: f32,
    ) -> f32 {
        let s = &self.look.scalp;
        let front_h = brow_y + s.front_above_brow_mm * MM;
        let temple_h = eye_y + s.temple_above_eye_mm * MM;
        let nape_h = eye_y - s.nape_below_eye_mm * MM;
        let a = azimuth.to_degrees();
        let wobble = (value_noise(q * 0.07) - 0.5) * s.edge_mm * MM;
        let line = wobble
            + if a < 75.0 {
                front_h + (temple_h - front_h) * smoothstep(20.0, 75.0, a)
            } else {
                temple_h + (nape_h - temple_h) * smoothstep(100.0, 160.0, a)
            };
        let hair = smoothstep(line - s.edge_mm * MM, line + s.edge_mm * MM, p.y);
        if hair > 0.0 {
            let stubble = 0.8 + 0.2 * value_noise(q * 2.5);
            let tone = srgb_to_linear(s.color_srgb) * (0.85 + 0.3 * value_noise(q * 0.3));
            let cover = (s.strength * hair * stubble).clamp(0.0, 1.0);
            out.color = out.color.lerp(tone, cover);
            out.gloss *= 1.0 - 0.85 * cover;
        }
        hair
    }

    /// Tint regions: forehead between the brows and the hairline; ears.
    fn forehead_and_ears(
        &self,
        out: &mut Paint,
        p: Vec3,
        (brow_y, eye_y): (f32, f32),
        front: f32,
        azimuth: f32,
        hair: f32,
    ) {
        let forehead_h = self.look.regions.forehead_height_mm * MM;
        let forehead = smoothstep(brow_y, brow_y + 8.0 * MM, p.y)
            * (1.0 - smoothstep(brow_y + forehead_h * 0.7, brow_y + forehead_h, p.y))
            * smoothstep(0.2, 0.5, front)
            * (1.0 - hair);
        out.regions[2] = forehead;
        let ear_band = smoothstep(eye_y + 15.0 * MM, eye_y + 5.0 * MM, p.y)
            * smoothstep(eye_y - 55.0 * MM, eye_y - 40.0 * MM, p.y);
        out.regions[3] = smoothstep(60.0, 80.0, azimuth.to_degrees())
            * (1.0 - smoothstep(110.0, 130.0, azimuth.to_degrees()))
            * ear_band;
    }

    /// Darker lids around the eyes, and the lid margins, where the lashes grow, darker still:
    /// the upper one more.
    fn lids(&self, out: &mut Paint, p: Vec3) {
        let l = self.look;
        for e in &self.eyes {
            let w = gauss((p - *e).length(), l.lids.radius_mm * MM);
            out.color = out
                .color
                .lerp(srgb_to_linear(l.lids.color_srgb), l.lids.strength * w);
        }
        for (centre, r) in &self.eyeballs {
            let rel = p - *centre;
            if rel.z > 0.0 {
                let gap = rel.length() - r;
                let ll = &l.lash_line;
                let w = 1.0 - smoothstep(ll.width_mm * MM * 0.4, ll.width_mm * MM, gap);
                let strength = if rel.y > 0.0 {
                    ll.upper_strength
                } else {
                    ll.lower_strength
                };
                out.color = out.color.lerp(
                    srgb_to_linear(ll.color_srgb),
                    (strength * w).clamp(0.0, 1.0),
                );
            }
        }
    }

    /// Redder cheeks and nose, and their tint regions.
    fn cheeks_and_nose(&self, out: &mut Paint, p: Vec3) {
        let l = self.look;
        let mut cheek = 0.0f32;
        let mut cheek_region = 0.0f32;
        for k in &self.cheeks {
            let dist = (p - *k).length();
            cheek = cheek.max(gauss(dist, l.cheeks.radius_mm * MM));
            cheek_region = cheek_region.max(gauss(dist, l.regions.cheeks_radius_mm * MM));
        }
        out.color = out.color.lerp(
            srgb_to_linear(l.cheeks.color_srgb),
            l.cheeks.strength * cheek,
        );
        out.regions[0] = cheek_region;
        if let Some(tip) = self.nose {
            let dist = (p - tip).length();
            out.color = out.color.lerp(
                srgb_to_linear(l.nose.color_srgb),
                l.nose.strength * gauss(dist, l.nose.radius_mm * MM),
            );
            out.regions[1] = gauss(dist, l.regions.nose_radius_mm * MM);
        }
    }

    /// Red of the lips: a band around the lip line, tapering to the corners, with a Cupid's
    /// bow on the upper lip.
    fn lips(&self, out: &mut Paint, m: &MouthFrame, p: Vec3, q: Vec3) {
        let l = self.look;
        let loc = m.local(p);
        let reach = m.half_width + l.lips.corner_extra_mm * MM;
        let u = loc.x / reach;
        if u.abs() < 1.0 && loc.z > -l.inner_mouth.depth_mm * MM {
            let taper = (1.0 - u * u).max(0.0).sqrt();
            // Cupid's bow: the upper border peaks either side of the philtrum.
            let bow = 1.0 + 0.14 * (-((u.abs() - 0.22) / 0.14).powi(2)).exp()
                - 0.12 * (-(u / 0.08).powi(2)).exp();
            let up0 = m.upper_height.unwrap_or(l.lips.upper_height_mm * MM);
            let down0 = m.lower_height.unwrap_or(l.lips.lower_height_mm * MM);
            let up = up0 * taper.powf(0.7) * bow;
            let down = down0 * taper;
            let e = l.lips.edge_mm * MM;
            // The upper border is a crisp line, the lower one fades.
            let band = smoothstep(-down - 1.6 * e, -down + e, loc.y)
                * (1.0 - smoothstep(up - 0.4 * e, up + 0.6 * e, loc.y));
            // Fine vertical lines of the lips.
            let lines = 0.9 + 0.1 * value_noise(Vec3::new(q.x * 1.8, q.y * 0.15, q.z * 1.8));
            let w = l.lips.strength * band;
            out.color = out.color.lerp(srgb_to_linear(l.lips.color_srgb) * lines, w);
            out.gloss *= 1.0 + 0.7 * band;
            // The line where the lips meet is darker.
            let seam = (1.0 - smoothstep(0.3 * MM, 1.2 * MM, loc.y.abs())) * taper.sqrt();
            out.color *= 1.0 - 0.45 * seam;
        }
    }

    fn brow_weight(&self, b: &Brow, p: Vec3, q: Vec3) -> f32 {
        let l = &self.look.brows;
        let arch = l.arch_mm * MM;
        let at = |t: f32| b.inner.lerp(b.outer, t) + Vec3::Y * arch * 4.0 * t * (1.0 - t);
        // Nearest point of the curve seen from the front (the chord between the landmarks runs
        // under the curved skin, so depth is left out): coarse search, then a refinement.
        let flat = |v: Vec3| Vec3::new(v.x, v.y, 0.0);
        if (p.z - b.inner.z.min(b.outer.z)) < -0.02 {
            return 0.0;
        }
        let mut best = (f32::INFINITY, 0.0f32);
        for k in 0..=24 {
            let t = k as f32 / 24.0;
            let d = flat(p - at(t)).length_squared();
            if d < best.0 {
                best = (d, t);
            }
        }
        for k in -4..=4 {
            let t = (best.1 + k as f32 / 96.0).clamp(0.0, 1.0);
            let d = flat(p - at(t)).length_squared();
            if d < best.0 {
                best = (d, t);
            }
        }
        let (d2, t) = best;
        // The brow is fuller at its head and thins to a point at its tail.
        let half = (l.inner_half_mm + (l.outer_half_mm - l.inner_half_mm) * t.powf(0.8)) * MM;
        if d2 > (2.0 * half) * (2.0 * half) {
            return 0.0;
        }
        let dist = d2.sqrt();
        // Above or below the brow's line: the lower edge is sharper than the upper one.
        let above = flat(p - at(t)).y > 0.0;
        let soft = if above { 1.1 } else { 0.8 };
        let body = 1.0 - smoothstep(half * 0.45, half * soft, dist);
        let tail = 1.0 - smoothstep(0.8, 1.0, t) * 0.5;
        // Hair strokes: thin stripes running along the hairs' direction (standing up at the
        // brow's head, lying along it toward the tail), broken by noise.
        let along = (b.outer - b.inner).normalize_or(Vec3::X);
        let tilt = along
            .lerp(Vec3::Y, 0.8 * (1.0 - t).powi(2))
            .normalize_or(along);
        let perp = Vec3::new(-tilt.y, tilt.x, 0.0);
        let warp = (value_noise(q * 0.5) - 0.5) * 1.2;
        let stripe_coord = q.dot(perp) / 1.1 + warp;
        let stripe = 1.0 - smoothstep(0.15, 0.5, (stripe_coord.fract() - 0.5).abs());
        let breaks = smoothstep(
            0.25,
            0.55,
            value_noise(Vec3::new(
                stripe_coord.floor() * 7.3,
                q.dot(tilt) / 3.0,
                0.0,
            )),
        );
        let strands = stripe * breaks;
        body * tail * (0.7 + 0.3 * strands)
    }
}

/// What the painter puts in one texel.
struct Paint {
    color: Vec3,
    gloss: f32,
    regions: [f32; 4],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{procedural_head, Look, VertexNormals};

    fn texel_at(tex: &SkinTextures, skin: &MeshPart, vertex: usize) -> [u8; 4] {
        let uv = (skin.uvs[vertex] - tex.uv_min) / (tex.uv_max - tex.uv_min);
        let x = ((uv.x * tex.size as f32) as usize).min(tex.size as usize - 1);
        let y = ((uv.y * tex.size as f32) as usize).min(tex.size as usize - 1);
        tex.color_srgb[y * tex.size as usize + x]
    }

    fn nearest_vertex(skin: &MeshPart, p: Vec3) -> usize {
        (0..skin.positions.len())
            .min_by(|&a, &b| {
                (skin.positions[a] - p)
                    .length_squared()
                    .total_cmp(&(skin.positions[b] - p).length_squared())
            })
            .unwrap_or(0)
    }

    #[test]
    fn lips_are_redder_and_brows_darker_than_the_cheek_skin() {
        let head = procedural_head();
        let skin = head.skin().expect("skin");
        let mut normals = vec![Vec3::Z; skin.positions.len()];
        VertexNormals::new(&skin.indices, &skin.positions).compute(&skin.positions, &mut normals);
        let mut look = Look::builtin().expect("look").skin;
        look.texture_size = 256;
        let ambient = vec![1.0; skin.positions.len()];
        let tex = bake_skin_textures(skin, &normals, &ambient, &head.landmarks, &[], &look);
        let lm = |n: &str| head.landmark(n).expect(n);
        let forehead = texel_at(
            &tex,
            skin,
            nearest_vertex(skin, lm("brow_inner_l") + Vec3::new(0.0, 0.02, 0.0)),
        );
        let lip = texel_at(
            &tex,
            skin,
            nearest_vertex(skin, lm("upper_lip_mid") + Vec3::new(0.0, 0.003, 0.0)),
        );
        // The darkest texel among the vertices around the brow's inner third.
        let brow_mid = lm("brow_inner_l").lerp(lm("brow_outer_l"), 0.3);
        let brow = (0..skin.positions.len())
            .filter(|&v| (skin.positions[v] - brow_mid).length() < 0.004)
            .map(|v| texel_at(&tex, skin, v))
            .min_by_key(|c| c[0] as u32 + c[1] as u32 + c[2] as u32)
            .expect("vertices near the brow");
        let redness = |c: [u8; 4]| c[0] as f32 / (c[1] as f32 + 1.0);
        let lightness = |c: [u8; 4]| c[0] as f32 + c[1] as f32 + c[2] as f32;
        assert!(
            redness(lip) > redness(forehead) * 1.15,
            "lip {lip:?} forehead {forehead:?}"
        );
        assert!(
            lightness(brow) < lightness(forehead) * 0.6,
            "brow {brow:?} forehead {forehead:?}"
        );
    }

    #[test]
    fn the_cheek_region_is_set_on_the_cheeks_only() {
        let head = procedural_head();
        let skin = head.skin().expect("skin");
        let normals = vec![Vec3::Z; skin.positions.len()];
        let mut look = Look::builtin().expect("look").skin;
        look.texture_size = 128;
        let tex = bake_skin_textures(
            skin,
            &normals,
            &vec![1.0; skin.positions.len()],
            &head.landmarks,
            &[],
            &look,
        );
        let at = |p: Vec3| {
            let v = nearest_vertex(skin, p);
            let uv = (skin.uvs[v] - tex.uv_min) / (tex.uv_max - tex.uv_min);
            let x = ((uv.x * 128.0) as usize).min(127);
            let y = ((uv.y * 128.0) as usize).min(127);
            tex.regions[y * 128 + x]
        };
        let cheek = at(head.landmark("cheek_l").expect("cheek"));
        let chin = at(head.landmark("chin").expect("chin"));
        assert!(cheek[0] > 200, "{cheek:?}");
        assert!(chin[0] < 40, "{chin:?}");
    }
}
