//! What is prepared every frame: skin positions with normals recomputed in parallel, lashes
//! carried by the skin, part transforms, muscle tubes, and the uniform blocks for the lights,
//! camera and every part.

use super::{
    v4, GlobalsRaw, MuscleVertex, PartRaw, PreparedHead, PreparedPart, VertexDyn, View, MM,
};
use crate::render::look::{srgb_to_linear, Look};
use crate::render::scene::{Attachment, FrameState, MuscleStrand, ViewMode};
use crate::render::RenderError;
use bytemuck::Zeroable;
use glam::{Mat3, Mat4, Quat, Vec3};

/// The caster distance whose penumbra the fixed shadow filter imitates, metres.
const PCF_CASTER_M: f32 = 0.02;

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
    scratch_folds: Vec<[f32; 4]>,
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
            scratch_folds: Vec::new(),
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
        check_skin(head, frame)?;
        for (i, part) in head.parts.iter().enumerate() {
            let mut block = part.material;
            let head_from_part = part_transform(part, frame)?;
            block.head_from_part = head_from_part.to_cols_array_2d();
            block.normal_head_from_part = normal_matrix(head_from_part).to_cols_array_2d();
            self.part_blocks[i] = block;
            self.move_vertices(head, i, frame)?;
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

    /// Moving vertices of part `i`: the skin as simulated, what follows the skin carried by
    /// it, the tongue as given, with normals recomputed; a part back at rest gets its rest
    /// vertices again (uploaded once).
    fn move_vertices(
        &mut self,
        head: &PreparedHead,
        i: usize,
        frame: &FrameState,
    ) -> Result<(), RenderError> {
        let part = &head.parts[i];
        let skin_part = &head.parts[head.skin];
        let skin_positions: &[Vec3] = if frame.skin_positions.is_empty() {
            &skin_part.mesh.positions
        } else {
            &frame.skin_positions
        };
        let deformed = !frame.skin_positions.is_empty();
        let moved: Option<&[Vec3]> = match part.mesh.attachment {
            Attachment::Skin if deformed => Some(skin_positions),
            Attachment::FollowSkin if deformed => {
                self.scratch_positions.clear();
                self.scratch_positions
                    .extend(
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
                return Ok(());
            }
        };
        let positions: &[Vec3] = moved.unwrap_or(&self.scratch_positions);
        self.scratch_normals.clear();
        self.scratch_normals.extend_from_slice(&part.rest_normals);
        part.normals.compute(positions, &mut self.scratch_normals);
        // The skin's compression, for its folds.
        self.scratch_folds.clear();
        if let Some(strain) = &part.strain {
            strain.compute(positions, &mut self.scratch_folds);
            for (f, w) in self.scratch_folds.iter_mut().zip(&part.fold_weight) {
                f[3] *= w;
            }
        }
        self.scratch_folds.resize(positions.len(), [0.0; 4]);
        self.dirty[i] = true;
        self.moved_last[i] = true;
        let out = &mut self.dynamic[i];
        out.clear();
        out.extend(
            positions
                .iter()
                .zip(&self.scratch_normals)
                .zip(&self.scratch_folds)
                .map(|((p, n), f)| VertexDyn {
                    position: p.to_array(),
                    normal: n.to_array(),
                    fold: *f,
                }),
        );
        Ok(())
    }
}

/// A frame's skin: the skin's vertex count (or none, for the rest pose), every position finite.
fn check_skin(head: &PreparedHead, frame: &FrameState) -> Result<(), RenderError> {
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
    Ok(())
}

/// Where a part sits on the head this frame: rigid with the head, on the jaw, turned about
/// its eye's centre, or with the tongue's transform (when the tongue has no positions of its
/// own). Refused when not finite.
fn part_transform(part: &PreparedPart, frame: &FrameState) -> Result<Mat4, RenderError> {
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
            Mat4::from_translation(c) * Mat4::from_quat(unit_quat(q)) * Mat4::from_translation(-c)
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
    Ok(head_from_part)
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
            fold: [0.0; 4],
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
fn tube(m: &MuscleStrand, look: &Look, vertices: &mut Vec<MuscleVertex>, indices: &mut Vec<u32>) {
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
