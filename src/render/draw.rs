//! The CPU side of drawing, with no GPU in sight: what is prepared once per head
//! ([`PreparedHead`]: validated meshes, baked ambient occlusion and thickness, the painted skin
//! textures, edge lists, eye geometry, the eyelash-to-skin binding) and what is prepared every
//! frame ([`DrawData`]: skin positions with normals recomputed in parallel, lashes carried by the
//! skin, muscle tubes, and the uniform blocks for the lights, camera and every part).
//!
//! [`crate::render::Renderer`] uploads what these produce; the benchmark measures
//! [`DrawData::update`] alone.
//!
//! ```
//! use talking_head::render::*;
//! let look = Look::builtin().unwrap();
//! let head = procedural_head();
//! let prepared = PreparedHead::new(&head, &look).unwrap();
//! let mut draw = DrawData::new(&prepared);
//! let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
//! let frame = ProceduralPose { smile: 1.0, ..Default::default() }.frame();
//! draw.update(&prepared, &look, &frame, &view, [640, 480], false).unwrap();
//! ```

use super::bake::{bake_vertices, triangle_soup, BakeSettings, Bvh};
use super::camera::Camera;
use super::look::{srgb_to_linear, Look, SurfaceLook};
use super::normals::VertexNormals;
use super::scene::{Attachment, FrameState, HeadMesh, Material, MeshPart, ViewMode};
use super::skin_texture::{bake_skin_textures, MouthFrame, SkinTextures};
use super::RenderError;
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Quat, Vec3};
use rayon::prelude::*;

/// What to draw and from where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Shaded or one of the debug views.
    pub mode: ViewMode,
}

impl View {
    /// The shaded view from `camera`.
    pub fn new(camera: Camera) -> View {
        View {
            camera,
            mode: ViewMode::Shaded,
        }
    }

    /// The same view in another mode.
    pub fn with_mode(mut self, mode: ViewMode) -> View {
        self.mode = mode;
        self
    }
}

/// Position and normal: the vertex data that moves.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VertexDyn {
    /// Position in the part's frame.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

/// UV, rest position and baked light: the vertex data that never moves.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VertexStatic {
    /// Texture coordinate.
    pub uv: [f32; 2],
    /// Rest position (noise and iris patterns are laid out on it).
    pub rest: [f32; 3],
    /// Ambient occlusion, thickness in metres, inside-the-mouth weight.
    pub bake: [f32; 3],
}

/// A vertex of a muscle tube.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MuscleVertex {
    /// Head frame.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Linear colour.
    pub color: [f32; 3],
}

/// The per-frame uniform block (the GPU twin of the camera, lights, mouth and tints).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GlobalsRaw {
    pub(crate) view_proj: [[f32; 4]; 4],
    pub(crate) world_from_head: [[f32; 4]; 4],
    pub(crate) normal_world_from_head: [[f32; 4]; 4],
    pub(crate) shadow_view_proj: [[f32; 4]; 4],
    pub(crate) camera_pos: [f32; 4],
    pub(crate) light_dir: [[f32; 4]; 3],
    pub(crate) light_color: [[f32; 4]; 3],
    pub(crate) sky: [f32; 4],
    pub(crate) ground: [f32; 4],
    pub(crate) mouth_origin: [f32; 4],
    pub(crate) mouth_forward: [f32; 4],
    pub(crate) mouth_params: [f32; 4],
    pub(crate) tint: [[f32; 4]; 4],
    pub(crate) bg_top: [f32; 4],
    pub(crate) bg_bottom: [f32; 4],
    pub(crate) params: [f32; 4],
    pub(crate) viewport: [f32; 4],
    pub(crate) shadow_params: [f32; 4],
}

/// The per-part uniform block.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct PartRaw {
    pub(crate) head_from_part: [[f32; 4]; 4],
    pub(crate) normal_head_from_part: [[f32; 4]; 4],
    pub(crate) albedo: [f32; 4],
    pub(crate) surface: [f32; 4],
    pub(crate) scatter: [f32; 4],
    pub(crate) p: [[f32; 4]; 5],
}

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

const MM: f32 = 0.001;

/// The caster distance whose penumbra the fixed shadow filter imitates, metres.
const PCF_CASTER_M: f32 = 0.02;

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

        // Ambient occlusion against the head's visible surfaces, thickness through the skin.
        let mut occluder_tris = Vec::new();
        for p in &head.parts {
            if matches!(p.material, Material::Skin | Material::Eye) {
                occluder_tris.extend(triangle_soup(&p.positions, &p.indices));
            }
        }
        let occluders = Bvh::new(&occluder_tris);
        let skin_part = &head.parts[skin];
        let solid = Bvh::new(&triangle_soup(&skin_part.positions, &skin_part.indices));
        let skin_bake = bake_vertices(
            &skin_part.positions,
            &rest_normals[skin].1,
            &occluders,
            &solid,
            BakeSettings {
                max_thickness_m: look.skin.thickness_mm * MM * 4.0,
                ..BakeSettings::default()
            },
        );
        let skin_ambient: Vec<f32> = skin_bake.iter().map(|b| b.ambient).collect();
        let mouth = MouthFrame::from_landmarks(&head.landmarks);
        let eyeballs: Vec<(Vec3, f32)> = head
            .parts
            .iter()
            .filter(|p| p.material == Material::Eye)
            .map(eye_sphere)
            .collect();
        let textures = bake_skin_textures(
            skin_part,
            &rest_normals[skin].1,
            &skin_ambient,
            &head.landmarks,
            &eyeballs,
            &look.skin,
        );

        let skin_positions = &skin_part.positions;
        let eye_centres: Vec<Vec3> = head
            .parts
            .iter()
            .filter(|p| p.material == Material::Eye)
            .map(|p| eye_sphere(p).0)
            .collect();
        let mut parts = Vec::with_capacity(head.parts.len());
        for (i, (p, (vn, normals))) in head.parts.iter().zip(rest_normals).enumerate() {
            let statics: Vec<VertexStatic> = (0..p.positions.len())
                .map(|v| {
                    let uv = p.uvs.get(v).copied().unwrap_or_default();
                    let rest = p.positions[v];
                    let bake = if i == skin {
                        let b = skin_bake[v];
                        let inside = mouth
                            .map(|m| {
                                m.inside_weight(rest, b.ambient, look.skin.inner_mouth.depth_mm)
                            })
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
                .collect();
            let carrier = if p.attachment == Attachment::FollowSkin {
                p.positions
                    .par_iter()
                    .map(|q| nearest(skin_positions, *q))
                    .collect()
            } else {
                Vec::new()
            };
            let eye = match p.material {
                Material::Eye => Some(eye_sphere(p)),
                // Lashes need to know which eye they fringe (upper or lower lid).
                Material::Hair => {
                    let c = p.bounds().center();
                    eye_centres
                        .iter()
                        .min_by(|a, b| (**a - c).length().total_cmp(&(**b - c).length()))
                        .map(|e| (*e, 0.0))
                }
                _ => None,
            };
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

    /// Number of skin vertices a [`FrameState`] must give (or none, for the rest pose).
    pub fn skin_vertex_count(&self) -> usize {
        self.parts[self.skin].mesh.positions.len()
    }

    /// The painted skin textures.
    pub fn skin_textures(&self) -> &SkinTextures {
        &self.textures
    }
}

/// Flips the winding of `part` if it encloses negative volume (wound inward), and tells
/// whether it is nearly closed (few edges with only one triangle).
fn orient_outward(part: &mut MeshPart) -> bool {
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

fn nearest(points: &[Vec3], q: Vec3) -> u32 {
    let mut best = (f32::INFINITY, 0u32);
    for (i, p) in points.iter().enumerate() {
        let d = (*p - q).length_squared();
        if d < best.0 {
            best = (d, i as u32);
        }
    }
    best.1
}

/// Every edge of a triangle list once, as a line list.
fn edges(indices: &[u32]) -> Vec<u32> {
    let mut e: Vec<(u32, u32)> = indices
        .chunks_exact(3)
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| if a < b { (a, b) } else { (b, a) })
        .collect();
    e.sort_unstable();
    e.dedup();
    e.into_iter().flat_map(|(a, b)| [a, b]).collect()
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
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
            // Pore bumps about a millimetre across; the neck fades out above the cut.
            let bottom = p.bounds().min.y;
            b.p[1] = [
                s.pores * MM,
                1.0 / (1.0 * MM),
                bottom + s.neck_fade_mm * MM * 0.15,
                bottom + s.neck_fade_mm * MM,
            ];
            b.p[2] = [s.scatter_mm * MM, 0.0, 0.0, 0.0];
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
        Material::Teeth => {
            let mut b = surface_block(&look.teeth);
            b.scatter = [0.9, 0.75, 0.55, 0.0];
            b.p[1] = [0.08 * 0.8 * MM, 1.0 / (0.8 * MM), 0.0, 0.0];
            b
        }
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

/// The CPU side of one frame, ready to upload.
#[derive(Debug, Clone)]
pub struct DrawData {
    /// Per part: the moving vertex data.
    pub(crate) dynamic: Vec<Vec<VertexDyn>>,
    /// Per part: whether `dynamic` changed since the renderer last uploaded it.
    pub(crate) dirty: Vec<bool>,
    moved_last: Vec<bool>,
    /// Per part: the uniform block.
    pub(crate) part_blocks: Vec<PartRaw>,
    /// The frame's uniform block.
    pub(crate) globals: GlobalsRaw,
    /// Muscle tubes (muscle view only).
    pub(crate) muscle_vertices: Vec<MuscleVertex>,
    pub(crate) muscle_indices: Vec<u32>,
    scratch_positions: Vec<Vec3>,
    scratch_normals: Vec<Vec3>,
    /// Edge of the shadow map in use (the quality tier's), or `None` for the look's.
    shadow_map_size: Option<u32>,
}

impl DrawData {
    /// Empty draw data for a prepared head: every part at rest.
    pub fn new(head: &PreparedHead) -> DrawData {
        DrawData {
            dynamic: head
                .parts
                .iter()
                .map(|p| interleave(&p.mesh.positions, &p.rest_normals))
                .collect(),
            dirty: vec![true; head.parts.len()],
            moved_last: vec![false; head.parts.len()],
            part_blocks: head.parts.iter().map(|p| p.material).collect(),
            globals: GlobalsRaw::zeroed(),
            muscle_vertices: Vec::new(),
            muscle_indices: Vec::new(),
            scratch_positions: Vec::new(),
            scratch_normals: Vec::new(),
            shadow_map_size: None,
        }
    }

    /// Sets the edge of the shadow map the frames are drawn with (a quality tier's), in
    /// texels; `None` goes back to the look's `rig.shadow_map_size`.
    pub fn set_shadow_map_size(&mut self, size: Option<u32>) {
        self.shadow_map_size = size.map(|s| s.max(1));
    }

    /// Prepares one frame: moving vertices (skin normals recomputed from `frame`'s positions),
    /// transforms, lights, camera and, in the muscle view, the muscle tubes. `encode_srgb` is
    /// true when the target is not an sRGB format (the shaders then encode themselves).
    pub fn update(
        &mut self,
        head: &PreparedHead,
        look: &Look,
        frame: &FrameState,
        view: &View,
        viewport_px: [u32; 2],
        encode_srgb: bool,
    ) -> Result<(), RenderError> {
        let skin_n = head.skin_vertex_count();
        if !frame.skin_positions.is_empty() && frame.skin_positions.len() != skin_n {
            return Err(RenderError::BadFrame(format!(
                "{} skin positions for a skin of {skin_n} vertices",
                frame.skin_positions.len()
            )));
        }
        if frame.skin_positions.iter().any(|p| !p.is_finite()) {
            return Err(RenderError::BadFrame(
                "a skin position is not finite".into(),
            ));
        }
        let skin_part = &head.parts[head.skin];
        let skin_positions: &[Vec3] = if frame.skin_positions.is_empty() {
            &skin_part.mesh.positions
        } else {
            &frame.skin_positions
        };
        let deformed = !frame.skin_positions.is_empty();

        for (i, part) in head.parts.iter().enumerate() {
            let mut block = part.material;
            let head_from_part = match part.mesh.attachment {
                Attachment::Skin | Attachment::Head | Attachment::FollowSkin => Mat4::IDENTITY,
                Attachment::Jaw => frame.head_from_jaw,
                Attachment::EyeLeft | Attachment::EyeRight => {
                    let q = if part.mesh.attachment == Attachment::EyeLeft {
                        frame.eye_left
                    } else {
                        frame.eye_right
                    };
                    let c = part.eye.map(|e| e.0).unwrap_or(Vec3::ZERO);
                    Mat4::from_translation(c)
                        * Mat4::from_quat(unit_quat(q))
                        * Mat4::from_translation(-c)
                }
                Attachment::Tongue => {
                    if frame.tongue_positions.is_empty() {
                        frame.head_from_tongue
                    } else {
                        Mat4::IDENTITY
                    }
                }
            };
            if !head_from_part.is_finite() {
                return Err(RenderError::BadFrame(format!(
                    "the transform of `{}` is not finite",
                    part.mesh.name
                )));
            }
            block.head_from_part = head_from_part.to_cols_array_2d();
            block.normal_head_from_part = normal_matrix(head_from_part).to_cols_array_2d();
            self.part_blocks[i] = block;

            // Moving vertices.
            let moved: Option<&[Vec3]> = match part.mesh.attachment {
                Attachment::Skin if deformed => Some(skin_positions),
                Attachment::FollowSkin if deformed => {
                    self.scratch_positions.clear();
                    self.scratch_positions.extend(
                        part.mesh
                            .positions
                            .iter()
                            .zip(&part.carrier)
                            .map(|(p, &c)| {
                                let c = c as usize;
                                *p + (skin_positions[c] - skin_part.mesh.positions[c])
                            }),
                    );
                    None
                }
                Attachment::Tongue if !frame.tongue_positions.is_empty() => {
                    if frame.tongue_positions.len() != part.mesh.positions.len() {
                        return Err(RenderError::BadFrame(format!(
                            "{} tongue positions for a tongue of {} vertices",
                            frame.tongue_positions.len(),
                            part.mesh.positions.len()
                        )));
                    }
                    Some(&frame.tongue_positions)
                }
                _ => {
                    // Back at rest: upload the rest vertices once, when it was moved before.
                    if self.moved_last[i] {
                        self.dynamic[i] = interleave(&part.mesh.positions, &part.rest_normals);
                        self.dirty[i] = true;
                        self.moved_last[i] = false;
                    }
                    continue;
                }
            };
            let positions: &[Vec3] = moved.unwrap_or(&self.scratch_positions);
            self.scratch_normals.clear();
            self.scratch_normals.extend_from_slice(&part.rest_normals);
            part.normals.compute(positions, &mut self.scratch_normals);
            self.dirty[i] = true;
            self.moved_last[i] = true;
            let out = &mut self.dynamic[i];
            out.clear();
            out.extend(
                positions
                    .iter()
                    .zip(&self.scratch_normals)
                    .map(|(p, n)| VertexDyn {
                        position: p.to_array(),
                        normal: n.to_array(),
                    }),
            );
        }

        let shadow_map_size = self.shadow_map_size.unwrap_or(look.rig.shadow_map_size);
        self.globals = globals(
            head,
            look,
            frame,
            view,
            viewport_px,
            encode_srgb,
            shadow_map_size,
        )?;
        self.muscle_vertices.clear();
        self.muscle_indices.clear();
        if view.mode == ViewMode::Muscles {
            for m in &frame.muscles {
                tube(m, look, &mut self.muscle_vertices, &mut self.muscle_indices);
            }
        }
        Ok(())
    }
}

fn unit_quat(q: Quat) -> Quat {
    if q.is_finite() && q.length_squared() > 1e-12 {
        q.normalize()
    } else {
        Quat::IDENTITY
    }
}

fn interleave(positions: &[Vec3], normals: &[Vec3]) -> Vec<VertexDyn> {
    positions
        .iter()
        .zip(normals)
        .map(|(p, n)| VertexDyn {
            position: p.to_array(),
            normal: n.to_array(),
        })
        .collect()
}

fn normal_matrix(m: Mat4) -> Mat4 {
    let m3 = Mat3::from_mat4(m);
    if m3.determinant().abs() < 1e-12 {
        return Mat4::IDENTITY;
    }
    Mat4::from_mat3(m3.inverse().transpose())
}

fn globals(
    head: &PreparedHead,
    look: &Look,
    frame: &FrameState,
    view: &View,
    viewport_px: [u32; 2],
    encode_srgb: bool,
    shadow_map_size: u32,
) -> Result<GlobalsRaw, RenderError> {
    if !frame.world_from_head.is_finite() {
        return Err(RenderError::BadFrame(
            "world_from_head is not finite".into(),
        ));
    }
    let cam = &view.camera;
    let aspect = viewport_px[0].max(1) as f32 / viewport_px[1].max(1) as f32;
    let world_from_head = frame.world_from_head;
    let follow = if look.rig.lights_follow_camera {
        Quat::from_rotation_y(cam.yaw_rad)
    } else {
        Quat::IDENTITY
    };
    let mut light_dir = [[0.0f32; 4]; 3];
    let mut light_color = [[0.0f32; 4]; 3];
    let mut shadow_dir = None;
    for (k, l) in look.rig.lights.iter().take(3).enumerate() {
        let d = (follow * l.direction()).normalize_or(Vec3::Y);
        let casts = l.shadow && shadow_dir.is_none();
        if casts {
            shadow_dir = Some(d);
        }
        light_dir[k] = v4(d, if casts { 1.0 } else { 0.0 });
        light_color[k] = v4(srgb_to_linear(l.color_srgb) * l.intensity, 0.0);
    }
    // The shadow map covers the head's bounding sphere, seen from the key light.
    let center = world_from_head.transform_point3(head.bounds_center);
    let r = head.bounds_radius;
    let shadow_view_proj = match shadow_dir {
        Some(d) => {
            let up = if d.y.abs() > 0.95 { Vec3::Z } else { Vec3::Y };
            let v = glam::camera::rh::view::look_at_mat4(center + d * r * 2.0, center, up);
            let p = glam::camera::rh::proj::directx::orthographic(-r, r, -r, r, 0.0, r * 4.0);
            p * v
        }
        None => Mat4::IDENTITY,
    };
    let texel_m = 2.0 * r / shadow_map_size as f32;
    let sky = srgb_to_linear(look.ambient.sky_srgb) * look.ambient.intensity;
    let ground = srgb_to_linear(look.ambient.ground_srgb) * look.ambient.intensity;
    let (mouth_origin, mouth_forward) = match head.mouth {
        Some(m) => (v4(m.origin, 1.0), v4(m.z, m.half_width)),
        None => ([0.0; 4], [0.0, 0.0, 1.0, 0.0]),
    };
    let mut tint = [[0.0f32; 4]; 4];
    for (k, t) in frame.tint.iter().enumerate() {
        tint[k] = v4(t.color, t.strength.clamp(0.0, 1.0));
    }
    let mode = match view.mode {
        ViewMode::Shaded => 0.0,
        ViewMode::Wireframe => 1.0,
        ViewMode::Skull => 2.0,
        ViewMode::Muscles => 3.0,
    };
    let view_proj = cam.view_projection(aspect);
    if !view_proj.is_finite() {
        return Err(RenderError::BadArgument(
            "the camera is not a finite view".into(),
        ));
    }
    Ok(GlobalsRaw {
        view_proj: view_proj.to_cols_array_2d(),
        world_from_head: world_from_head.to_cols_array_2d(),
        normal_world_from_head: normal_matrix(world_from_head).to_cols_array_2d(),
        shadow_view_proj: shadow_view_proj.to_cols_array_2d(),
        camera_pos: v4(cam.eye(), 1.0),
        light_dir,
        light_color,
        sky: v4(sky, 0.0),
        ground: v4(ground, 0.0),
        mouth_origin,
        mouth_forward,
        mouth_params: [
            look.mouth.falloff_mm * MM,
            look.mouth.darkest,
            2.0 * MM,
            0.0,
        ],
        tint,
        bg_top: v4(srgb_to_linear(look.background.top_srgb), 1.0),
        bg_bottom: v4(srgb_to_linear(look.background.bottom_srgb), 1.0),
        params: [
            look.exposure,
            if encode_srgb { 1.0 } else { 0.0 },
            look.background.vignette,
            1.0 / shadow_map_size as f32,
        ],
        viewport: [viewport_px[0] as f32, viewport_px[1] as f32, mode, 0.0],
        // The shadow map's depth range and texel in metres, how soft the shadows are, and the
        // spacing of the fixed filter's taps: its penumbra is about that of a caster 2 cm away
        // (a lid over the eye, the nose's wing over the cheek).
        shadow_params: [
            r * 4.0,
            look.rig.shadow_softness,
            texel_m,
            (PCF_CASTER_M * look.rig.shadow_softness / texel_m / 3.0).clamp(0.5, 4.0),
        ],
    })
}

/// Appends a tube around a muscle's polyline, coloured by its contraction.
fn tube(
    m: &super::scene::MuscleStrand,
    look: &Look,
    vertices: &mut Vec<MuscleVertex>,
    indices: &mut Vec<u32>,
) {
    const SIDES: usize = 8;
    if m.points.len() < 2 || m.points.iter().any(|p| !p.is_finite()) {
        return;
    }
    let t = if m.contraction.is_finite() {
        m.contraction.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let relaxed = srgb_to_linear(look.debug.relaxed_srgb);
    let contracted = srgb_to_linear(look.debug.contracted_srgb);
    let color = relaxed.lerp(contracted, t).to_array();
    let radius = if m.radius_m.is_finite() && m.radius_m > 0.0 {
        m.radius_m
    } else {
        0.002
    };
    let base = vertices.len() as u32;
    let n = m.points.len();
    let mut side = Vec3::ZERO;
    for k in 0..n {
        let a = m.points[k.saturating_sub(1)];
        let b = m.points[(k + 1).min(n - 1)];
        let dir = (b - a).normalize_or(Vec3::X);
        // Keep the ring's orientation stable along the tube.
        if side == Vec3::ZERO || side.cross(dir).length_squared() < 1e-6 {
            side = dir.any_orthonormal_vector();
        }
        side = (side - dir * side.dot(dir)).normalize_or(dir.any_orthonormal_vector());
        let up = dir.cross(side);
        // Ends taper like a muscle's tendons.
        let s = k as f32 / (n - 1) as f32;
        let r = radius * (0.35 + 0.65 * (std::f32::consts::PI * s).sin());
        for j in 0..SIDES {
            let a = std::f32::consts::TAU * j as f32 / SIDES as f32;
            let normal = side * a.cos() + up * a.sin();
            vertices.push(MuscleVertex {
                position: (m.points[k] + normal * r).to_array(),
                normal: normal.to_array(),
                color,
            });
        }
    }
    for k in 0..n as u32 - 1 {
        for j in 0..SIDES as u32 {
            let a = base + k * SIDES as u32 + j;
            let b = base + k * SIDES as u32 + (j + 1) % SIDES as u32;
            indices.extend_from_slice(&[
                a,
                b,
                a + SIDES as u32,
                b,
                b + SIDES as u32,
                a + SIDES as u32,
            ]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{procedural_head, procedural_muscles, CameraPreset, ProceduralPose};

    fn setup() -> (Look, HeadMesh, PreparedHead) {
        let mut look = Look::builtin().expect("look");
        look.skin.texture_size = 128;
        let head = procedural_head();
        let prepared = PreparedHead::new(&head, &look).expect("prepared");
        (look, head, prepared)
    }

    #[test]
    fn inward_meshes_are_turned_outward() {
        let mut head = procedural_head();
        for t in head.parts[0].indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
        let mut part = head.parts[0].clone();
        assert!(orient_outward(&mut part), "the stand-in skin is closed");
        assert_eq!(part.indices, procedural_head().parts[0].indices);
        let mut strip = MeshPart {
            pivot: None,
            weld: Vec::new(),
            indices: vec![0, 1, 2],
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            ..part
        };
        assert!(!orient_outward(&mut strip), "one triangle is open");
    }

    #[test]
    fn edges_are_listed_once() {
        let e = edges(&[0, 1, 2, 2, 1, 3]);
        assert_eq!(e.len() / 2, 5);
    }

    #[test]
    fn a_frame_with_the_wrong_vertex_count_is_refused() {
        let (look, head, prepared) = setup();
        let mut draw = DrawData::new(&prepared);
        let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
        let mut frame = FrameState::rest();
        frame.skin_positions = vec![Vec3::ZERO; 3];
        let err = draw
            .update(&prepared, &look, &frame, &view, [64, 64], false)
            .expect_err("wrong count");
        assert!(err.to_string().contains("3 skin positions"), "{err}");
        frame.skin_positions = vec![Vec3::NAN; prepared.skin_vertex_count()];
        assert!(draw
            .update(&prepared, &look, &frame, &view, [64, 64], false)
            .is_err());
    }

    #[test]
    fn deformed_skin_gets_new_normals() {
        let (look, head, prepared) = setup();
        let mut draw = DrawData::new(&prepared);
        let view = View::new(Camera::framing(&head, CameraPreset::Front, &look.cameras));
        let frame = ProceduralPose {
            smile: 1.0,
            ..Default::default()
        }
        .frame();
        draw.update(&prepared, &look, &frame, &view, [64, 64], false)
            .expect("update");
        let rest = &prepared.parts[prepared.skin].rest_normals;
        assert!(draw.dirty[prepared.skin]);
        let now = &draw.dynamic[prepared.skin];
        let changed = now
            .iter()
            .zip(rest)
            .filter(|(v, r)| (Vec3::from(v.normal) - **r).length() > 0.01)
            .count();
        assert!(changed > 10, "{changed} normals changed");
        assert!(now.iter().all(|v| Vec3::from(v.normal).is_normalized()));
    }

    #[test]
    fn the_inside_of_the_mouth_is_marked_and_the_cheeks_are_not() {
        let (_, head, prepared) = setup();
        let skin = &prepared.parts[prepared.skin];
        let cheek = head.landmark("cheek_l").expect("cheek");
        let nearest_cheek = nearest(&skin.mesh.positions, cheek) as usize;
        assert!(skin.statics[nearest_cheek].bake[2] < 0.01);
        // Teeth are inside the mouth.
        let teeth = prepared
            .parts
            .iter()
            .find(|p| p.mesh.material == Material::Teeth)
            .expect("teeth");
        assert!(teeth.statics.iter().all(|s| s.bake[2] == 1.0));
    }

    #[test]
    fn muscles_become_tubes_in_the_muscle_view() {
        let (look, head, prepared) = setup();
        let mut draw = DrawData::new(&prepared);
        let cam = Camera::framing(&head, CameraPreset::Front, &look.cameras);
        let mut frame = FrameState::rest();
        frame.muscles = procedural_muscles(&head, [1.0, 0.0, 0.0, 0.0]);
        draw.update(&prepared, &look, &frame, &View::new(cam), [64, 64], false)
            .expect("shaded");
        assert!(draw.muscle_vertices.is_empty());
        draw.update(
            &prepared,
            &look,
            &frame,
            &View::new(cam).with_mode(ViewMode::Muscles),
            [64, 64],
            false,
        )
        .expect("muscles");
        assert!(!draw.muscle_indices.is_empty());
        let max = draw.muscle_vertices.len() as u32;
        assert!(draw.muscle_indices.iter().all(|&i| i < max));
    }
}
