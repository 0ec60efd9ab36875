//! What is prepared once per head: validated meshes wound outward, baked ambient occlusion
//! and thickness, the painted skin textures, edge lists, eye geometry, the eyelash-to-skin
//! binding and the material blocks.

use super::{v4, PartRaw, VertexStatic, MM};
use crate::render::bake::{bake_vertices, triangle_soup, BakeSettings, Bvh, VertexBake};
use crate::render::folds::SkinStrain;
use crate::render::look::{srgb_to_linear, Look, SurfaceLook, TeethLook};
use crate::render::normals::VertexNormals;
use crate::render::scene::{Attachment, HeadMesh, Material, MeshPart};
use crate::render::skin_texture::{bake_skin_textures, MouthFrame, SkinTextures};
use crate::render::RenderError;
use glam::{Mat4, Vec3};
use rayon::prelude::*;

/// One part, prepared.
#[derive(Debug, Clone)]
pub(crate) struct PreparedPart {
    pub(crate) mesh: MeshPart,
    pub(crate) rest_normals: Vec<Vec3>,
    pub(crate) normals: VertexNormals,
    pub(crate) statics: Vec<VertexStatic>,
    pub(crate) lines: Vec<u32>,
    /// For [`Attachment::FollowSkin`]: the skin vertex carrying each vertex.
    pub(crate) carrier: Vec<u32>,
    /// Eyes: centre and radius at rest.
    pub(crate) eye: Option<(Vec3, f32)>,
    /// Constant part of the uniform block (material).
    pub(crate) material: PartRaw,
    /// Whether the mesh is (nearly) closed, so its back faces are never seen.
    pub(crate) closed: bool,
    /// The skin: its edges, to measure its compression (folds) every frame.
    pub(crate) strain: Option<SkinStrain>,
    /// The skin: how much each vertex may fold (0 on the lids, which slide over the eyeballs
    /// and stay smooth, 1 elsewhere).
    pub(crate) fold_weight: Vec<f32>,
}

/// Everything about a head that is prepared once: validated meshes, baked light, painted skin.
#[derive(Debug, Clone)]
pub struct PreparedHead {
    pub(crate) parts: Vec<PreparedPart>,
    pub(crate) skin: usize,
    pub(crate) textures: SkinTextures,
    pub(crate) mouth: Option<MouthFrame>,
    pub(crate) bounds_center: Vec3,
    pub(crate) bounds_radius: f32,
    /// Landmark-dependent features that were left out, for the user.
    pub warnings: Vec<String>,
}

impl PreparedHead {
    /// Validates the head and prepares it: normals, ambient occlusion and thickness, the skin
    /// textures, line lists, eye centres, material blocks.
    pub fn new(head: &HeadMesh, look: &Look) -> Result<PreparedHead, RenderError> {
        head.validate()?;
        // Wind every part outward, so normals point out and back faces can be culled.
        let mut oriented = head.clone();
        let closed: Vec<bool> = oriented.parts.iter_mut().map(orient_outward).collect();
        let head = &oriented;
        let skin = head.skin_index().ok_or(RenderError::NoHead)?;
        let warnings = missing_landmarks(head);
        let rest_normals: Vec<(VertexNormals, Vec<Vec3>)> = head
            .parts
            .iter()
            .map(|p| {
                let vn = VertexNormals::welded(&p.indices, &p.positions, &p.weld);
                let mut n = vec![Vec3::Z; p.positions.len()];
                vn.compute(&p.positions, &mut n);
                (vn, n)
            })
            .collect();
        let skin_bake = bake_skin(head, skin, &rest_normals[skin].1, look);
        let skin_ambient: Vec<f32> = skin_bake.iter().map(|b| b.ambient).collect();
        let mouth = MouthFrame::from_landmarks(&head.landmarks);
        let eyeballs: Vec<(Vec3, f32)> = head
            .parts
            .iter()
            .filter(|p| p.material == Material::Eye)
            .map(eye_sphere)
            .collect();
        let skin_part = &head.parts[skin];
        let textures = bake_skin_textures(
            skin_part,
            &rest_normals[skin].1,
            &skin_ambient,
            &head.landmarks,
            &eyeballs,
            &look.skin,
        );

        let skin_positions = &skin_part.positions;
        let eye_centres: Vec<Vec3> = eyeballs.iter().map(|e| e.0).collect();
        let mut parts = Vec::with_capacity(head.parts.len());
        for (i, (p, (vn, normals))) in head.parts.iter().zip(rest_normals).enumerate() {
            let skin_bake = (i == skin).then_some((skin_bake.as_slice(), mouth));
            let statics = vertex_statics(p, skin_bake, look);
            let carrier = if p.attachment == Attachment::FollowSkin {
                p.positions
                    .par_iter()
                    .map(|q| nearest(skin_positions, *q))
                    .collect()
            } else {
                Vec::new()
            };
            let eye = part_eye(p, &eye_centres);
            let material = material_block(p, eye, look, &textures);
            parts.push(PreparedPart {
                lines: edges(&p.indices),
                mesh: p.clone(),
                rest_normals: normals,
                normals: vn,
                statics,
                carrier,
                eye: eye.filter(|_| p.material == Material::Eye),
                material,
                closed: closed[i] && p.material != Material::Hair,
                fold_weight: if i == skin {
                    fold_weights(&p.positions, &eyeballs, mouth, look)
                } else {
                    Vec::new()
                },
                strain: (i == skin).then(|| {
                    SkinStrain::smoothed(
                        &p.indices,
                        &p.positions,
                        &p.weld,
                        look.skin.folds.smoothing,
                    )
                }),
            });
        }
        let b = head.bounds();
        Ok(PreparedHead {
            parts,
            skin,
            textures,
            mouth,
            bounds_center: b.center(),
            bounds_radius: (b.size().length() * 0.5).max(0.01),
            warnings,
        })
    }

    /// Number of skin vertices a [`FrameState`](crate::render::FrameState) must give (or none, for the rest pose).
    pub fn skin_vertex_count(&self) -> usize {
        self.parts[self.skin].mesh.positions.len()
    }

    /// The painted skin textures.
    pub fn skin_textures(&self) -> &SkinTextures {
        &self.textures
    }
}

/// A warning for every landmark the skin paint needs that the head lacks.
fn missing_landmarks(head: &HeadMesh) -> Vec<String> {
    let mut warnings = Vec::new();
    for name in [
        "mouth_corner_l",
        "mouth_corner_r",
        "upper_lip_mid",
        "lower_lip_mid",
        "brow_inner_l",
        "brow_inner_r",
        "brow_outer_l",
        "brow_outer_r",
        "cheek_l",
        "cheek_r",
        "nose_tip",
        "eye_center_l",
        "eye_center_r",
    ] {
        if head.landmark(name).is_none() {
            warnings.push(format!(
                "landmark `{name}` is missing; the skin paint that needs it is left out"
            ));
        }
    }
    warnings
}

/// Ambient occlusion of the skin against the head's visible surfaces, and thickness through
/// the skin, per skin vertex.
fn bake_skin(head: &HeadMesh, skin: usize, skin_normals: &[Vec3], look: &Look) -> Vec<VertexBake> {
    let mut occluder_tris = Vec::new();
    for p in &head.parts {
        if matches!(p.material, Material::Skin | Material::Eye) {
            occluder_tris.extend(triangle_soup(&p.positions, &p.indices));
        }
    }
    let occluders = Bvh::from_soup(&occluder_tris);
    let skin_part = &head.parts[skin];
    let solid = Bvh::from_soup(&triangle_soup(&skin_part.positions, &skin_part.indices));
    bake_vertices(
        &skin_part.positions,
        skin_normals,
        &occluders,
        &solid,
        BakeSettings {
            max_thickness_m: look.skin.thickness_mm * MM * 4.0,
            ..BakeSettings::default()
        },
    )
}

/// A part's static vertex data: UV, rest position and baked light (ambient, thickness, inside
/// of the mouth). `skin` gives the skin's bake and mouth frame when the part is the skin.
fn vertex_statics(
    p: &MeshPart,
    skin: Option<(&[VertexBake], Option<MouthFrame>)>,
    look: &Look,
) -> Vec<VertexStatic> {
    (0..p.positions.len())
        .map(|v| {
            let uv = p.uvs.get(v).copied().unwrap_or_default();
            let rest = p.positions[v];
            let bake = if let Some((skin_bake, mouth)) = skin {
                let b = skin_bake[v];
                let inside = mouth
                    .map(|m| m.inside_weight(rest, b.ambient, look.skin.inner_mouth.depth_mm))
                    .unwrap_or(0.0);
                // Inside the mouth, depth darkening takes over from the rest-pose
                // occlusion (the rest mouth is closed).
                [
                    b.ambient + (1.0 - b.ambient) * inside,
                    b.thickness_m,
                    inside,
                ]
            } else {
                let inside = match p.material {
                    Material::Teeth | Material::Tongue => 1.0,
                    _ => 0.0,
                };
                [1.0, 1.0, inside]
            };
            VertexStatic {
                uv: uv.to_array(),
                rest: rest.to_array(),
                bake,
            }
        })
        .collect()
}

/// The eye a part belongs to: an eye's own sphere; for lashes the nearest eye's centre (they
/// need to know which eye they fringe, upper or lower lid), radius 0.
fn part_eye(p: &MeshPart, eye_centres: &[Vec3]) -> Option<(Vec3, f32)> {
    match p.material {
        Material::Eye => Some(eye_sphere(p)),
        Material::Hair => {
            let c = p.bounds().center();
            eye_centres
                .iter()
                .min_by(|a, b| (**a - c).length().total_cmp(&(**b - c).length()))
                .map(|e| (*e, 0.0))
        }
        _ => None,
    }
}

/// Flips the winding of `part` if it encloses negative volume (wound inward), and tells
/// whether it is nearly closed (few edges with only one triangle).
pub(super) fn orient_outward(part: &mut MeshPart) -> bool {
    let b = part.bounds();
    let c = b.center();
    let mut volume = 0.0f64;
    for t in part.indices.chunks_exact(3) {
        let p = [t[0], t[1], t[2]].map(|i| part.positions[i as usize] - c);
        volume += p[0].dot(p[1].cross(p[2])) as f64;
    }
    if volume < 0.0 {
        for t in part.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    // Edges of a closed mesh are shared by two triangles. Vertices split at UV seams are
    // welded by position first.
    let mut weld = std::collections::HashMap::new();
    let id: Vec<u32> = part
        .positions
        .iter()
        .map(|p| {
            let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            let next = weld.len() as u32;
            *weld.entry(key).or_insert(next)
        })
        .collect();
    let mut count = std::collections::HashMap::new();
    for t in part.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (a, b) = (id[a as usize], id[b as usize]);
            if a != b {
                *count.entry((a.min(b), a.max(b))).or_insert(0u32) += 1;
            }
        }
    }
    let open = count.values().filter(|&&n| n == 1).count();
    let volume_m3 = volume.abs() / 6.0;
    volume_m3 > 1e-9 && (open as f64) < 0.03 * count.len().max(1) as f64
}

/// An eye's pivot and radius: the given pivot (or the centre of its bounds) and the median
/// distance of its vertices from it.
fn eye_sphere(p: &MeshPart) -> (Vec3, f32) {
    let c = p.pivot.unwrap_or_else(|| p.bounds().center());
    let mut d: Vec<f32> = p.positions.iter().map(|q| (*q - c).length()).collect();
    d.sort_by(f32::total_cmp);
    let r = d.get(d.len() / 2).copied().unwrap_or(0.012);
    (c, r)
}

pub(super) fn nearest(points: &[Vec3], q: Vec3) -> u32 {
    let mut best = (f32::INFINITY, 0u32);
    for (i, p) in points.iter().enumerate() {
        let d = (*p - q).length_squared();
        if d < best.0 {
            best = (d, i as u32);
        }
    }
    best.1
}

/// How much each skin vertex may fold: nothing within the look's `lid_clearance_mm` of an
/// eyeball's surface (the lids lie on the eyeballs and slide over them: closing, they are
/// stretched, not folded, and a crease there would darken the closed eye), rising smoothly to
/// full over as much again; nothing on the red of the lips and inside the mouth (thin mucosa
/// over the lips' ring muscle, which puckers in fine lines, not in folds, and whose opening
/// the viewer reads speech from).
fn fold_weights(
    positions: &[Vec3],
    eyeballs: &[(Vec3, f32)],
    mouth: Option<MouthFrame>,
    look: &Look,
) -> Vec<f32> {
    let clearance = look.skin.folds.lid_clearance_mm * MM;
    let lip_edge = look.skin.lips.edge_mm * MM;
    positions
        .iter()
        .map(|p| {
            let lids = eyeballs
                .iter()
                .map(|(c, r)| {
                    let gap = (*p - *c).length() - r;
                    crate::curves::smoothstep(clearance, 2.0 * clearance, gap)
                })
                .fold(1.0, f32::min);
            let lips = mouth
                .map(|m| 1.0 - m.red_lip_weight(*p, &look.skin.lips, lip_edge))
                .unwrap_or(1.0);
            lids * lips
        })
        .collect()
}

/// The height of the neck's cut: the highest point of the mesh's open edges in its lowest
/// fifth (a cut is rarely level), or its lowest point when it is closed there.
fn cut_top(p: &MeshPart) -> f32 {
    let b = p.bounds();
    let below = b.min.y + 0.2 * (b.max.y - b.min.y);
    let key = |v: u32| {
        let q = p.positions[v as usize];
        [q.x.to_bits(), q.y.to_bits(), q.z.to_bits()]
    };
    let mut count: std::collections::HashMap<([u32; 3], [u32; 3]), (u32, u32)> =
        std::collections::HashMap::new();
    for t in p.indices.chunks_exact(3) {
        for (a, c) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (ka, kc) = (key(a), key(c));
            let e = count.entry((ka.min(kc), ka.max(kc))).or_insert((0, a));
            e.0 += 1;
        }
    }
    count
        .values()
        .filter(|(n, _)| *n == 1)
        .map(|(_, v)| p.positions[*v as usize].y)
        .filter(|y| *y < below)
        .fold(b.min.y, f32::max)
}

/// Every edge of a triangle list once, as a line list.
pub(super) fn edges(indices: &[u32]) -> Vec<u32> {
    let mut e: Vec<(u32, u32)> = indices
        .chunks_exact(3)
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| if a < b { (a, b) } else { (b, a) })
        .collect();
    e.sort_unstable();
    e.dedup();
    e.into_iter().flat_map(|(a, b)| [a, b]).collect()
}

fn surface_block(s: &SurfaceLook) -> PartRaw {
    PartRaw {
        head_from_part: Mat4::IDENTITY.to_cols_array_2d(),
        normal_head_from_part: Mat4::IDENTITY.to_cols_array_2d(),
        albedo: v4(srgb_to_linear(s.color_srgb), 1.0),
        surface: [s.roughness, s.specular, s.wrap, 0.0],
        scatter: [0.9, 0.5, 0.4, 0.01],
        p: [[0.0; 4]; 5],
    }
}

/// The teeth's block: enamel, and where on this row the gum, the gaps and the biting edge are
/// (the row is the upper one when it rides on the head, the lower one on the jaw).
///
/// p0: x the biting edge's height at rest (m), y +1 upper row (the gum above) or -1 lower,
/// z the crown height (m), w the gap half-width (m); p1: bump depth and cells per metre, z gap
/// shade, w edge height (m); p2, p3: the gaps' distances from the midline (m; unused slots far
/// away); p4: the gum colour (linear), w the number of gaps.
fn teeth_block(p: &MeshPart, t: &TeethLook) -> PartRaw {
    let mut b = surface_block(&t.surface());
    b.scatter = v4(srgb_to_linear(t.edge_srgb), 0.0);
    let upper = p.attachment != Attachment::Jaw;
    // The biting edge: the lowest point of the upper row near the midline, the highest of the
    // lower row.
    let near_mid = p
        .positions
        .iter()
        .filter(|q| q.x.abs() < 4.0 * MM)
        .map(|q| q.y);
    let edge = if upper {
        near_mid.fold(f32::INFINITY, f32::min)
    } else {
        near_mid.fold(f32::NEG_INFINITY, f32::max)
    };
    let edge = if edge.is_finite() { edge } else { 0.0 };
    let (crown, gaps) = if upper {
        (t.crown_mm[0], &t.upper_gaps_mm)
    } else {
        (t.crown_mm[1], &t.lower_gaps_mm)
    };
    b.p[0] = [
        edge,
        if upper { 1.0 } else { -1.0 },
        crown * MM,
        t.gap_mm * MM,
    ];
    b.p[1] = [
        0.08 * 0.8 * MM,
        1.0 / (0.8 * MM),
        t.gap_shade,
        t.edge_mm * MM,
    ];
    let mut slots = [1.0f32; 8];
    for (slot, gap) in slots.iter_mut().zip(gaps) {
        *slot = gap * MM;
    }
    b.p[2] = [slots[0], slots[1], slots[2], slots[3]];
    b.p[3] = [slots[4], slots[5], slots[6], slots[7]];
    b.p[4] = v4(srgb_to_linear(t.gum_srgb), gaps.len().min(8) as f32);
    b
}

fn material_block(
    p: &MeshPart,
    eye: Option<(Vec3, f32)>,
    look: &Look,
    textures: &SkinTextures,
) -> PartRaw {
    match p.material {
        Material::Skin => {
            let s = &look.skin;
            let size = textures.uv_max - textures.uv_min;
            let mut b = PartRaw {
                albedo: v4(srgb_to_linear(s.base_srgb), 1.0),
                surface: [s.roughness, s.specular, s.wrap, s.translucency],
                scatter: v4(srgb_to_linear(s.scatter_srgb), s.thickness_mm * MM),
                ..surface_block(&look.bone)
            };
            b.p[0] = [
                textures.uv_min.x,
                textures.uv_min.y,
                1.0 / size.x,
                1.0 / size.y,
            ];
            // Pore bumps about a millimetre across; the neck fades into the backdrop above the
            // cut.
            let cut = cut_top(p);
            b.p[1] = [
                s.pores * MM,
                1.0 / (1.0 * MM),
                cut,
                cut + s.neck_fade_mm.max(0.1) * MM,
            ];
            b.p[2] = [s.scatter_mm * MM, 0.0, 0.0, 0.0];
            // Folds where the skin is compressed.
            let f = &s.folds;
            b.p[3] = [
                f.depth_mm * MM,
                1.0 / (f.spacing_mm.max(0.1) * MM),
                f.compression_start,
                f.compression_full.max(f.compression_start + 1e-3),
            ];
            b.p[4] = [f.crease_shade, f.steepest_deg.to_radians().tan(), 0.0, 0.0];
            b
        }
        Material::Eye => {
            let e = &look.eyes;
            let (center, radius) = eye.unwrap_or((Vec3::ZERO, 0.012));
            let radius = radius.max(1e-4);
            let angle = |r_mm: f32| (r_mm * MM / radius).clamp(0.0, 0.99).asin();
            let mut b = PartRaw {
                albedo: v4(srgb_to_linear(e.sclera_srgb), 1.0),
                surface: [e.cornea_roughness, 0.025, 0.2, 0.0],
                scatter: v4(srgb_to_linear(e.vein_srgb), 0.0),
                ..surface_block(&look.bone)
            };
            b.p[0] = v4(center, radius);
            b.p[1] = [
                angle(e.iris_radius_mm).cos(),
                angle(e.pupil_radius_mm).cos(),
                e.sclera_roughness,
                0.0,
            ];
            b.p[2] = v4(srgb_to_linear(e.iris_inner_srgb), 1.0);
            b.p[3] = v4(srgb_to_linear(e.iris_outer_srgb), 1.0);
            b.p[4] = v4(srgb_to_linear(e.limbus_srgb), 1.0);
            b
        }
        Material::Teeth => teeth_block(p, &look.teeth),
        Material::Tongue => {
            let mut b = surface_block(&look.tongue);
            b.scatter = [0.9, 0.3, 0.25, 0.0];
            b.p[1] = [0.3 * 0.6 * MM, 1.0 / (0.6 * MM), 0.0, 0.0];
            b
        }
        Material::Hair => {
            // Lash cards: u runs along the lid, v from root to tip.
            let mut b = surface_block(&look.hair.surface());
            b.p[0] = [look.hair.strands, look.hair.tip_taper, 0.0, 0.0];
            b.p[1] = v4(
                eye.map(|e| e.0).unwrap_or(Vec3::ZERO),
                if eye.is_some() { 1.0 } else { 0.0 },
            );
            b
        }
        Material::Bone => surface_block(&look.bone),
    }
}
