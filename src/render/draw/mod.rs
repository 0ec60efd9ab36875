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
//!
//! The seam: `prepared.rs` holds what is made once per head, `frame.rs` what is made every
//! frame; the plain data both hand to the renderer (vertex and uniform layouts, the view) is
//! here.

mod frame;
mod prepared;

pub use frame::DrawData;
pub use prepared::PreparedHead;
pub(crate) use prepared::PreparedPart;

use crate::render::camera::Camera;
use crate::render::scene::ViewMode;
use bytemuck::{Pod, Zeroable};
use glam::Vec3;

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
    /// Skin folds: the direction along which the skin is compressed (unit, rest frame) and
    /// how much (see [`crate::render::SkinStrain`]); zero where nothing folds.
    pub fold: [f32; 4],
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

const MM: f32 = 0.001;

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

#[cfg(test)]
mod tests {
    use super::prepared::{edges, nearest, orient_outward};
    use super::*;
    use crate::render::look::Look;
    use crate::render::scene::{FrameState, HeadMesh, Material, MeshPart};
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
