//! The seam between the thread and whatever moves the skin: [`FaceStepper`], and
//! [`RestPose`], the head held at rest.

use crate::controls::FaceControls;
use glam::Vec3;

/// One step of the face: the seam between the thread and whatever moves the skin.
pub trait FaceStepper: Send {
    /// Advances the face by one fixed step under `controls`.
    fn step(&mut self, controls: &FaceControls);
    /// Skin node positions after the last step (head frame, metres).
    fn skin_nodes(&self) -> &[Vec3];
    /// The fixed step it was built for, seconds, if it has one (the thread refuses to run it
    /// at another rate).
    fn step_s(&self) -> Option<f64> {
        None
    }
}

/// The head at rest: the skin never moves (jaw, eyes and head still follow their controls,
/// which the renderer applies rigidly). Used where no simulation is available.
#[derive(Debug, Clone)]
pub struct RestPose {
    nodes: Vec<Vec3>,
}

impl RestPose {
    /// The skin held at these node positions.
    pub fn new(nodes: Vec<Vec3>) -> Self {
        RestPose { nodes }
    }
}

impl FaceStepper for RestPose {
    fn step(&mut self, _controls: &FaceControls) {}

    fn skin_nodes(&self) -> &[Vec3] {
        &self.nodes
    }
}
