//! From the face model to the renderer's input: [`head_mesh`] turns a
//! [`HeadModel`] into a [`HeadMesh`] (skin, eyes with their pivots,
//! teeth, tongue, eyelashes, skull and mandible, landmarks), and [`frame`] turns controls and
//! simulated skin node positions into a [`FrameState`] (skin vertices, jaw, gaze, head pose,
//! muscles for the debug view). With the simulation, [`settle`] runs the face from rest under
//! an expression's controls until it has settled and [`simulated_frame`] turns a simulated
//! [`FaceState`] (skin nodes, the controls it applied) into the frame to draw.
//!
//! ```
//! use talking_head::controls::{Control, FaceControls};
//! use talking_head::face::HeadModel;
//! use talking_head::render::face_adapter;
//! let model = HeadModel::builtin().unwrap();
//! let head = face_adapter::head_mesh(&model);
//! assert!(head.validate().is_ok());
//! let controls = FaceControls::neutral().with(Control::EyeYaw, 0.5);
//! let frame = face_adapter::frame(&model, &controls, None).unwrap();
//! assert!((frame.eye_left * glam::Vec3::Z).x > 0.1);
//! ```

use super::scene::{Attachment, FrameState, HeadMesh, Material, MeshPart, MuscleStrand};
use super::RenderError;
use crate::controls::{FaceControls, Side};
use crate::face::{FaceState, HeadModel, Simulator, TriMesh};
use glam::{Mat4, Vec3};

fn part(name: &str, mesh: &TriMesh, material: Material, attachment: Attachment) -> MeshPart {
    MeshPart {
        name: name.to_string(),
        material,
        attachment,
        positions: mesh.positions.clone(),
        uvs: mesh.uvs.clone(),
        indices: mesh.triangles.iter().flatten().copied().collect(),
        pivot: None,
        weld: Vec::new(),
    }
}

/// The renderer's view of the head model, at rest.
pub fn head_mesh(model: &HeadModel) -> HeadMesh {
    let mut skin = part("skin", &model.skin.mesh, Material::Skin, Attachment::Skin);
    // The skin's simulation nodes weld its UV seams but not the closed lips.
    skin.weld = model.skin.vertex_node.clone();
    let mut parts = vec![skin];
    for eye in &model.eyes {
        let (name, attachment) = match eye.side {
            Side::Right => ("eye_r", Attachment::EyeRight),
            Side::Left | Side::Centre => ("eye_l", Attachment::EyeLeft),
        };
        let mut p = part(name, &eye.mesh, Material::Eye, attachment);
        p.pivot = Some(eye.centre);
        parts.push(p);
    }
    for (teeth, attachment) in [
        (&model.teeth_upper, Attachment::Head),
        (&model.teeth_lower, Attachment::Jaw),
    ] {
        let mut p = part(&teeth.name, &teeth.mesh, Material::Teeth, attachment);
        // The asset's ids keep the biting edge a crease.
        if teeth.weld.len() == p.positions.len() {
            p.weld = teeth.weld.clone();
        }
        parts.push(p);
    }
    parts.push(part(
        "tongue",
        &model.tongue.mesh,
        Material::Tongue,
        Attachment::Tongue,
    ));
    for lashes in &model.eyelashes {
        parts.push(part(
            &lashes.name,
            &lashes.mesh,
            Material::Hair,
            Attachment::FollowSkin,
        ));
    }
    for (name, bone, attachment) in [
        ("skull", &model.bones.skull, Attachment::Head),
        ("mandible", &model.bones.mandible, Attachment::Jaw),
    ] {
        if !bone.mesh.triangles.is_empty() {
            parts.push(part(name, &bone.mesh, Material::Bone, attachment));
        }
    }
    HeadMesh {
        parts,
        landmarks: model
            .landmarks
            .iter()
            .map(|(name, l)| (name.clone(), l.position))
            .collect(),
    }
}

/// Skin vertex positions (render mesh, split at UV seams) from simulation node positions.
pub fn skin_vertex_positions(
    model: &HeadModel,
    node_positions: &[Vec3],
) -> Result<Vec<Vec3>, RenderError> {
    let nodes = model.skin.rest_positions.len();
    if node_positions.len() != nodes {
        return Err(RenderError::BadFrame(format!(
            "{} node positions for a skin of {nodes} nodes",
            node_positions.len()
        )));
    }
    Ok(model
        .skin
        .vertex_node
        .iter()
        .map(|&n| node_positions[n as usize])
        .collect())
}

/// The frame for `controls`: the rigid motions of jaw, eyes and head, the muscles at their
/// contraction, and the skin at `node_positions` (simulated; `None` leaves it at rest).
pub fn frame(
    model: &HeadModel,
    controls: &FaceControls,
    node_positions: Option<&[Vec3]>,
) -> Result<FrameState, RenderError> {
    let mut f = FrameState::rest();
    if let Some(nodes) = node_positions {
        f.skin_positions = skin_vertex_positions(model, nodes)?;
    }
    f.world_from_head = Mat4::from(model.head_transform(controls));
    f.head_from_jaw = Mat4::from(model.jaw_transform(controls));
    // The tongue lies on the mandible.
    f.head_from_tongue = f.head_from_jaw;
    let gaze = model.eye_rotation(controls);
    f.eye_left = gaze;
    f.eye_right = gaze;
    f.muscles = model
        .muscles
        .iter()
        .flat_map(|m| {
            let contraction = controls.get(m.control);
            m.fibres.iter().map(move |fibre| {
                let mut points = fibre.points.clone();
                if fibre.closed {
                    if let Some(first) = points.first().copied() {
                        points.push(first);
                    }
                }
                MuscleStrand {
                    points,
                    radius_m: m.radius_m,
                    contraction,
                }
            })
        })
        .collect();
    Ok(f)
}

/// Simulated seconds a still of an expression is run from rest before it is drawn: the skin
/// has settled by then (what moves after it is far below a pixel; see the tests).
pub const SETTLE_S: f64 = 2.5;

/// The face simulated from rest under `controls` for `seconds` (whole 25 ms steps, rounded
/// up): what a still of that expression shows.
///
/// ```
/// use std::sync::Arc;
/// use talking_head::controls::{Control, FaceControls};
/// use talking_head::face::{HeadModel, Simulator};
/// use talking_head::render::face_adapter;
/// let model = Arc::new(HeadModel::builtin().unwrap());
/// let mut sim = Simulator::new(model.clone()).unwrap();
/// let smile = FaceControls::neutral().with(Control::ZygomaticusMajorL, 1.0);
/// let state = face_adapter::settle(&mut sim, &smile, 0.5);
/// assert!((state.time_s - 0.5).abs() < 1e-9);
/// let frame = face_adapter::simulated_frame(&sim, &state).unwrap();
/// assert_eq!(frame.skin_positions.len(), model.skin.mesh.positions.len());
/// ```
pub fn settle(sim: &mut Simulator, controls: &FaceControls, seconds: f64) -> FaceState {
    let mut state = sim.rest_state();
    let seconds = if seconds.is_finite() {
        seconds.max(0.0)
    } else {
        0.0
    };
    // A hair under a whole number of steps still counts as that number.
    let steps = (seconds / sim.dt() - 1e-6).ceil().max(0.0) as usize;
    for _ in 0..steps {
        sim.step(&mut state, controls);
    }
    state
}

/// The frame of a simulated state: its skin, the tongue as the simulation shapes it, and the
/// jaw, eyes, head and muscles from the controls the state applied.
pub fn simulated_frame(sim: &Simulator, state: &FaceState) -> Result<FrameState, RenderError> {
    let mut f = frame(sim.head(), &state.controls, Some(&state.skin))?;
    sim.tongue_positions(&state.controls, &mut f.tongue_positions);
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controls::Control;
    use std::sync::OnceLock;

    fn model() -> &'static HeadModel {
        static M: OnceLock<HeadModel> = OnceLock::new();
        M.get_or_init(|| HeadModel::builtin().expect("built-in head"))
    }

    #[test]
    fn the_built_in_head_becomes_a_valid_render_head() {
        let head = head_mesh(model());
        head.validate().expect("valid");
        for name in [
            "skin",
            "eye_l",
            "eye_r",
            "teeth_upper",
            "teeth_lower",
            "tongue",
            "skull",
            "mandible",
        ] {
            assert!(head.parts.iter().any(|p| p.name == name), "no {name}");
        }
        let eye = head.parts.iter().find(|p| p.name == "eye_l").expect("eye");
        assert_eq!(eye.pivot, model().landmark("eye_center_l"));
        assert!(head.landmark("mouth_corner_l").is_some());
        // Every skin vertex carries its node, and the closed lips stay two surfaces.
        let skin = head.skin().expect("skin");
        assert_eq!(skin.weld.len(), skin.positions.len());
    }

    #[test]
    fn node_positions_reach_every_copy_of_a_vertex() {
        let m = model();
        let moved: Vec<Vec3> = m
            .skin
            .rest_positions
            .iter()
            .map(|p| *p + Vec3::X * 0.001)
            .collect();
        let v = skin_vertex_positions(m, &moved).expect("positions");
        assert_eq!(v.len(), m.skin.mesh.positions.len());
        for (i, p) in v.iter().enumerate() {
            assert!((*p - (m.skin.mesh.positions[i] + Vec3::X * 0.001)).length() < 1e-5);
        }
        let err = skin_vertex_positions(m, &moved[..10]).expect_err("too few");
        assert!(err.to_string().contains("10 node positions"), "{err}");
    }

    #[test]
    fn controls_move_the_rigid_parts_and_colour_the_muscles() {
        let m = model();
        let controls = FaceControls::neutral()
            .with(Control::JawOpen, 1.0)
            .with(Control::EyeYaw, 1.0)
            .with(Control::ZygomaticusMajorL, 0.8);
        let f = frame(m, &controls, None).expect("frame");
        let chin = m.landmark("chin").expect("chin");
        assert!(f.head_from_jaw.transform_point3(chin).y < chin.y - 0.01);
        assert!(
            (f.eye_left * Vec3::Z).x > 0.1,
            "gaze toward the head's left"
        );
        let zyg = m
            .muscle(Control::ZygomaticusMajorL)
            .expect("muscle")
            .fibres
            .len();
        let contracted = f.muscles.iter().filter(|s| s.contraction == 0.8).count();
        assert_eq!(contracted, zyg);
        assert!(f.skin_positions.is_empty());
    }

    #[test]
    fn a_settled_expression_has_stopped_moving() {
        let model = std::sync::Arc::new(model().clone());
        let mut sim = Simulator::new(model.clone()).expect("simulator");
        let smile = FaceControls::neutral()
            .with(Control::ZygomaticusMajorL, 1.0)
            .with(Control::ZygomaticusMajorR, 1.0)
            .with(Control::JawOpen, 0.3);
        let mut state = settle(&mut sim, &smile, SETTLE_S);
        assert!((state.time_s - SETTLE_S).abs() < 1e-6, "{}", state.time_s);
        let corner = state.landmark(&model, "mouth_corner_l").expect("corner");
        let rest = model.landmark("mouth_corner_l").expect("corner");
        assert!(
            corner.distance(rest) > 0.0005,
            "the mouth corner moved by {:.2} mm",
            corner.distance(rest) * 1e3
        );
        // Another half second moves no skin node by a fifth of a millimetre (half a pixel of a
        // 512×512 front view, where a pixel spans about 0.4 mm of face).
        let settled = state.skin.clone();
        for _ in 0..20 {
            sim.step(&mut state, &smile);
        }
        let moved = settled
            .iter()
            .zip(&state.skin)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        assert!(moved < 2e-4, "still moving by {:.3} mm", moved * 1e3);
        let f = simulated_frame(&sim, &state).expect("frame");
        assert_eq!(f.tongue_positions.len(), model.tongue.mesh.positions.len());
        assert!(f.head_from_jaw.transform_point3(rest).y < rest.y);
    }
}
