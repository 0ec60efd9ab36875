//! The face simulation: skin nodes as mass points on a mass-spring network over skull,
//! mandible and muscles, stepped at a fixed 25 ms (40 Hz).
//!
//! Controls in, positions out: [`Simulator::step`] takes a [`FaceState`] (skin positions and
//! velocities, plain data that can be saved and restored) and the [`FaceControls`] of the step,
//! and advances the state by one 25 ms step. The simulator holds the head, the constants
//! (`assets/head/physics.toml`, [`params::Physics`]) and scratch buffers only, so a step is a
//! function of state and controls.
//!
//! # The model
//!
//! - **Skin**: every node of [`crate::face::Skin`] is a mass point (tissue density × area ×
//!   depth). Springs along the mesh edges and across faces (between the corners opposite each
//!   edge) keep the surface; their stiffness comes from 2-D moduli and the area they span. They
//!   are *biphasic* (REFERENCE §9): past a strain threshold they stiffen (collagen straightens),
//!   under compression they are softer (skin folds).
//! - **Tissue column**: each node hangs on what carries it by a column to its rest attachment,
//!   stiff against thickness change and soft against sliding (region factors let lips and cheeks
//!   slide and bind chin and nose). The column's rest thickness grows where the skin's area
//!   shrinks (volume kept: the cheek bunches up in a smile). Over bone the skin never comes
//!   nearer the bone than a fraction of its depth, and the lips stay in front of the teeth (a
//!   dental arch per jaw) and the lids off the eyeballs; the lips' contact rows never pass
//!   through each other, where they touch they hold together instead of sliding past each
//!   other front to back, and with the jaw closed they are pressed together (the seal of a
//!   /p b m/; `[mouth]` in the constants).
//! - **Muscles**: every muscle of the inventory holds its skin by couplings whose targets are
//!   where the muscle's points go when it contracts: a linear or sheet muscle slides its points
//!   along its fibres toward the origin (each point's arc length shrinks by the shortening times
//!   the contraction), a sphincter pulls its skin toward its centre in the loop's plane and
//!   pushes it out along the loop's axis (pursing). Segments bulge: a shortened segment thickens
//!   to keep its volume and lifts the skin over it.
//! - **Bones, eyes, lids, head**: the mandible is rigid and turns about its hinge (opening,
//!   protrusion, lateral shift, [`HeadModel::jaw_transform`]); each node's column is carried by
//!   the skull and the mandible in the proportion of its mandible weight. The eyelids turn
//!   about the eye's centre as the lid control, the levator, the palpebral orbicularis and the
//!   gaze's pitch say; the lids' skin follows by its follow weight. Eyes, head and tongue are
//!   rigid motions derived from [`FaceState::controls`] ([`FaceState::jaw_transform`],
//!   [`FaceState::eye_rotation`], [`FaceState::head_transform`]); the skin is in the head frame
//!   before the head's rotation.
//!
//! # The integrator, and why
//!
//! The springs are stiff for the nodes' small masses: ω = √(k/m) is a few thousand per second,
//! so an explicit integrator would need sub-millisecond steps. Each substep here is an implicit
//! (backward-Euler) step solved in the projective-dynamics form: every node's new position is
//! the stiffness-weighted mean of its inertial prediction and of where each spring, column and
//! muscle coupling would put it, computed for all nodes at once from the previous iterate
//! (Jacobi). A weighted mean never overshoots, so the step is stable at any stiffness and any
//! step length; substeps only buy accuracy (how fast a disturbance travels across the mesh).
//! Their number is chosen by the solver from the nodes' natural frequencies
//! (`solver.substep_accuracy`, clamped to `min_substeps..=max_substeps`) and doubled on a
//! retry. Velocities come from the positions (position-based), damped viscously. Contacts are
//! projections after each substep. Jacobi needs no colouring and reads only the previous
//! iterate, so nodes are solved in parallel with rayon and every thread count gives
//! bit-identical results. Nodes farther than `active_margin_mm` along the skin from anything
//! that moves them (the scalp, the back of the head) are left at rest.
//!
//! # Speed
//!
//! Almost all of a step is the springs' part of the Jacobi sweeps (about 50 000 spring ends
//! per substep). Each node's springs are packed four at a time (`setup`'s spring quads) and
//! evaluated as the lanes of one SIMD vector, without branches (the biphasic law is a lane
//! select); the predictions are kept padded to four floats so that the other ends are
//! gathered with aligned loads. Everything else a node's solve reads this step sits in one
//! record. Lanes are summed in a fixed order, so the results are the same on any target, SIMD
//! or not, and on any number of threads.
//!
//! # Safety net
//!
//! A step that leaves any value non-finite or any node farther than
//! `guard.max_displacement_mm` from rest is rolled back to the state it started from; the
//! controls that jumped most are relaxed halfway toward their previous values and the step is
//! retried with twice the substeps; after `guard.retries` attempts the step holds the last good
//! state. [`StepReport`] says what happened. A state that comes in non-finite or of the wrong
//! size is replaced by the rest state.
//!
//! ```
//! use std::sync::Arc;
//! use talking_head::controls::{Control, FaceControls};
//! use talking_head::face::{HeadModel, Simulator};
//! let head = Arc::new(HeadModel::builtin().unwrap());
//! let mut sim = Simulator::new(head.clone()).unwrap();
//! let mut state = sim.rest_state();
//! let smile = FaceControls::neutral().with(Control::ZygomaticusMajorL, 1.0);
//! for _ in 0..8 {
//!     sim.step(&mut state, &smile);
//! }
//! let rest = head.landmark("mouth_corner_l").unwrap();
//! let now = state.landmark(&head, "mouth_corner_l").unwrap();
//! assert!(now.y > rest.y + 0.002, "the corner rises");
//! ```

pub mod params;
mod setup;
mod solve;

use crate::controls::{Control, FaceControls, CONTROL_COUNT};
use crate::face::{FaceError, HeadModel};
use glam::{Affine3A, Quat, Vec3};
use params::Physics;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The simulated face at one instant: plain data, saved and restored with serde.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaceState {
    /// One position per skin node, metres, head frame (before the head's rotation).
    pub skin: Vec<Vec3>,
    /// One velocity per skin node, metres per second.
    pub velocity: Vec<Vec3>,
    /// The controls as applied in the last step (after any relaxation); the jaw, eye, lid, head
    /// and tongue transforms derive from them.
    pub controls: FaceControls,
    /// Simulated time, seconds.
    pub time_s: f64,
}

impl FaceState {
    /// A landmark's current position: its skin node's (rest position for landmarks off the
    /// skin nodes' list).
    pub fn landmark(&self, head: &HeadModel, name: &str) -> Option<Vec3> {
        let node = *head.landmark_nodes.get(name)?;
        self.skin.get(node as usize).copied()
    }

    /// The mandible's rigid motion (head frame).
    pub fn jaw_transform(&self, head: &HeadModel) -> Affine3A {
        head.jaw_transform(&self.controls)
    }

    /// Both eyes' gaze rotation about their centres.
    pub fn eye_rotation(&self, head: &HeadModel) -> Quat {
        head.eye_rotation(&self.controls)
    }

    /// The whole head's rigid motion (apply after the skin positions).
    pub fn head_transform(&self, head: &HeadModel) -> Affine3A {
        head.head_transform(&self.controls)
    }

    /// The largest distance of a skin node from its rest position, metres.
    pub fn max_displacement(&self, head: &HeadModel) -> f32 {
        self.skin
            .iter()
            .zip(&head.skin.rest_positions)
            .map(|(p, r)| p.distance(*r))
            .fold(0.0, f32::max)
    }
}

/// What one step did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Substeps of the accepted attempt (0 when the step held the last good state).
    pub substeps: u32,
    /// Whether an attempt was rolled back (non-finite values or a runaway node).
    pub rolled_back: bool,
    /// Whether the incoming state was unusable (non-finite or the wrong size) and was
    /// replaced by the rest state.
    pub reset: bool,
    /// The controls that were relaxed toward their previous values.
    pub relaxed: Vec<Control>,
}

/// Steps a head's face. Holds the head, the constants and scratch buffers; no state between
/// steps.
#[derive(Debug, Clone)]
pub struct Simulator {
    head: Arc<HeadModel>,
    physics: Physics,
    model: setup::Model,
    scratch: solve::Scratch,
}

impl Simulator {
    /// A simulator for `head` with the built-in physical constants
    /// (`assets/head/physics.toml`).
    pub fn new(head: Arc<HeadModel>) -> Result<Simulator, FaceError> {
        Simulator::with_physics(head, Physics::builtin()?)
    }

    /// A simulator with other constants.
    pub fn with_physics(head: Arc<HeadModel>, physics: Physics) -> Result<Simulator, FaceError> {
        let model = setup::Model::new(&head, &physics)?;
        let scratch = solve::Scratch::new(&model);
        Ok(Simulator {
            head,
            physics,
            model,
            scratch,
        })
    }

    /// The head.
    pub fn head(&self) -> &HeadModel {
        &self.head
    }

    /// The head, shared.
    pub fn head_arc(&self) -> &Arc<HeadModel> {
        &self.head
    }

    /// The constants.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The fixed step, seconds.
    pub fn dt(&self) -> f64 {
        self.physics.solver.step_ms as f64 * 1e-3
    }

    /// Substeps the solver takes per step (before any retry).
    pub fn substeps(&self) -> u32 {
        self.model.substeps
    }

    /// Number of nodes that move (the others stay at rest).
    pub fn active_nodes(&self) -> usize {
        self.model.active.len()
    }

    /// The face at rest: rest positions, no motion, neutral controls.
    pub fn rest_state(&self) -> FaceState {
        FaceState {
            skin: self.model.rest.clone(),
            velocity: vec![Vec3::ZERO; self.model.n],
            controls: FaceControls::neutral(),
            time_s: 0.0,
        }
    }

    fn usable(&self, s: &FaceState) -> bool {
        s.skin.len() == self.model.n
            && s.velocity.len() == self.model.n
            && s.time_s.is_finite()
            && s.skin.iter().chain(&s.velocity).all(|p| p.is_finite())
            && s.controls.as_slice().iter().all(|c| c.is_finite())
    }

    /// Whether the scratch positions are acceptable.
    fn good(&self) -> bool {
        let limit = self.physics.guard.max_displacement_mm * 1e-3 * self.head.scale;
        let s = &self.scratch;
        self.model.active.iter().all(|&v| {
            let v = v as usize;
            s.x[v].is_finite() && s.v[v].is_finite() && s.x[v].distance(self.model.rest[v]) <= limit
        })
    }

    /// One fixed 25 ms step (substeps chosen inside). Never leaves a non-finite value in
    /// `state`.
    pub fn step(&mut self, state: &mut FaceState, controls: &FaceControls) -> StepReport {
        let mut report = StepReport::default();
        if !self.usable(state) {
            *state = self.rest_state();
            report.reset = true;
        }
        let previous = state.controls;
        let mut applied = FaceControls::from_values(*controls.as_slice());
        let mut substeps = self.model.substeps;
        let retries = self.physics.guard.retries;
        for attempt in 0..=retries {
            self.scratch.x.copy_from_slice(&self.model.rest);
            self.scratch.v.fill(Vec3::ZERO);
            for &v in &self.model.active {
                let v = v as usize;
                self.scratch.x[v] = state.skin[v];
                self.scratch.v[v] = state.velocity[v];
            }
            self.scratch.y.copy_from_slice(&self.scratch.x);
            solve::advance(
                &self.head,
                &self.model,
                &self.physics,
                &applied,
                substeps,
                &mut self.scratch,
            );
            if self.good() {
                state.skin.copy_from_slice(&self.scratch.x);
                state.velocity.copy_from_slice(&self.scratch.v);
                state.controls = applied;
                state.time_s += self.dt();
                report.substeps = substeps;
                return report;
            }
            report.rolled_back = true;
            if attempt == retries {
                break;
            }
            self.relax(&previous, &mut applied, &mut report.relaxed);
            substeps = (substeps * 2).min(self.physics.solver.max_substeps * 8);
        }
        // Every attempt failed: hold the last good state, at rest.
        state.velocity.fill(Vec3::ZERO);
        state.time_s += self.dt();
        report.substeps = 0;
        report
    }

    /// Halves the jumps of the controls that jumped most since the last step.
    fn relax(
        &self,
        previous: &FaceControls,
        applied: &mut FaceControls,
        relaxed: &mut Vec<Control>,
    ) {
        let jump = self.physics.guard.jump;
        let any_big = (0..CONTROL_COUNT)
            .any(|i| (applied.as_slice()[i] - previous.as_slice()[i]).abs() > jump);
        for &c in Control::ALL {
            let (a, p) = (applied.get(c), previous.get(c));
            let d = (a - p).abs();
            if d > 0.0 && (d > jump || !any_big) {
                applied.set(c, p + 0.5 * (a - p));
                if !relaxed.contains(&c) {
                    relaxed.push(c);
                }
            }
        }
    }
}

/// The tongue's vertices for the controls (head frame, before the head's rotation): carried by
/// the mandible; `tongue_tip` lifts the front toward the alveolar ridge, `tongue_body` the
/// dorsum toward the palate, `tongue_protrude` pushes it forward along its axis. `out` is
/// cleared and refilled (no allocation once it has grown to the tongue's size).
pub fn tongue_positions(
    head: &HeadModel,
    physics: &Physics,
    controls: &FaceControls,
    out: &mut Vec<Vec3>,
) {
    let t = &head.tongue;
    let mm = |x: f32| x * 1e-3 * head.scale;
    let gap = mm(physics.tongue.contact_gap_mm);
    let axis = (t.tip - t.root).normalize_or(Vec3::Z);
    let forward = Vec3::new(0.0, 0.0, axis.z.abs().max(0.3)).normalize();
    let (tip_c, body_c, pro_c) = (
        controls.get(Control::TongueTip),
        controls.get(Control::TongueBody),
        controls.get(Control::TongueProtrude),
    );
    // How high the tip and the dorsum may go: just short of the ridge and the palate, which
    // stay with the skull while the tongue rides on the mandible (so the lift is measured
    // with the jaw where it is).
    let jaw = head.jaw_transform(controls);
    let inv = jaw.inverse();
    let ridge = head
        .landmark("alveolar_ridge")
        .map(|p| inv.transform_point3(p))
        .unwrap_or(t.tip);
    let palate = head
        .landmark("palate")
        .map(|p| inv.transform_point3(p))
        .unwrap_or(t.tip);
    let (mut top_tip, mut top_body) = (f32::NEG_INFINITY, f32::NEG_INFINITY);
    for (p, &a) in t.mesh.positions.iter().zip(&t.along) {
        if a > 0.8 {
            top_tip = top_tip.max(p.y);
        }
        if (0.3..0.7).contains(&a) {
            top_body = top_body.max(p.y);
        }
    }
    let tip_lift = if top_tip.is_finite() {
        (ridge.y - gap - top_tip).max(0.0)
    } else {
        0.0
    };
    let body_lift = if top_body.is_finite() {
        (palate.y - gap - top_body).max(0.0)
    } else {
        0.0
    };
    let push = mm(physics.tongue.protrude_mm) * pro_c;
    out.clear();
    out.extend(t.mesh.positions.iter().zip(&t.along).map(|(&p, &a)| {
        let tip_w = crate::face::geometry::smoothstep(0.5, 1.0, a);
        let body_w = (std::f32::consts::PI * a).sin().max(0.0);
        let lifted = p
            + Vec3::Y * (tip_lift * tip_c * tip_w + body_lift * body_c * body_w * (1.0 - tip_w))
            + forward * (push * a);
        jaw.transform_point3(lifted)
    }));
}

impl Simulator {
    /// The tongue's vertices for `controls` (see [`tongue_positions`]).
    pub fn tongue_positions(&self, controls: &FaceControls, out: &mut Vec<Vec3>) {
        tongue_positions(&self.head, &self.physics, controls, out);
    }
}
