//! One step of the solver: targets from the controls, then substeps of projective (implicit,
//! position-based) Jacobi updates, then the contact constraints.
//!
//! `advance` is a row of named stages: the muscles' targets, the nodes' current areas, each
//! active node's share of the step (`NodeStep`), then for every substep the prediction, one
//! Jacobi iteration (`solve_node` for each node), the contacts and the new positions.

use super::params::Physics;
use super::setup::{Carrier, Model, SpringQuad};
use crate::controls::{Control, FaceControls};
use crate::face::{HeadModel, MuscleKind};
use glam::{Affine3A, Mat4, Quat, Vec3, Vec3A, Vec4};
use rayon::prelude::*;

/// Buffers reused from step to step (sized once).
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    /// Positions being stepped.
    pub x: Vec<Vec3>,
    /// Velocities being stepped.
    pub v: Vec<Vec3>,
    /// Predicted, then new positions.
    pub y: Vec<Vec3>,
    /// The predictions again, padded to four lanes for the springs' SIMD gathers.
    pub y4: Vec<Vec4>,
    /// New positions of the active nodes (Jacobi output).
    pub xn: Vec<Vec3A>,
    /// Per active node: what its Jacobi solve needs this step, side by side.
    pub nodes: Vec<NodeStep>,
    /// Per node: sum of k·target of the muscle couplings (rest frame, before the carrier).
    pub muscle_sum: Vec<Vec3>,
    /// Per node: sum of the muscle coupling stiffnesses.
    pub muscle_k: Vec<f32>,
    /// Per node: the current area (volume preservation).
    pub area: Vec<f32>,
}

impl Scratch {
    pub(crate) fn new(m: &Model) -> Scratch {
        let a = m.active.len();
        Scratch {
            x: vec![Vec3::ZERO; m.n],
            v: vec![Vec3::ZERO; m.n],
            y: vec![Vec3::ZERO; m.n],
            y4: vec![Vec4::ZERO; m.n],
            xn: vec![Vec3A::ZERO; a],
            nodes: vec![NodeStep::default(); a],
            muscle_sum: vec![Vec3::ZERO; m.n],
            muscle_k: vec![0.0; m.n],
            area: vec![0.0; m.n],
        }
    }
}

/// One active node's share of a step, packed so that its Jacobi solve reads one record.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NodeStep {
    /// The column's target (where the carrier puts the node, thickened for volume).
    target: Vec3A,
    /// The carrier's normal.
    normal: Vec3A,
    /// The bone point beneath (carried).
    bone: Vec3A,
    /// Sum of k·target of the muscle couplings.
    muscle: Vec3A,
    /// Sum of the muscle couplings' stiffnesses.
    muscle_k: f32,
    /// The node's mass.
    mass: f32,
    /// The column's stiffnesses against sliding and against thickness change.
    k_shear: f32,
    k_normal: f32,
    /// The least height above the bone (minus infinity where the node is not over bone).
    least: f32,
    /// The node, and its spring quads `quads.0..quads.1`.
    node: u32,
    quads: (u32, u32),
}

/// The rigid motions a step's controls give.
pub(crate) struct Carriers {
    jaw: Affine3A,
    /// Lid rotations: eye, then upper (0) / lower (1).
    lid: [[Quat; 2]; 2],
}

impl Carriers {
    pub(crate) fn new(head: &HeadModel, m: &Model, ph: &Physics, c: &FaceControls) -> Carriers {
        let lp = &ph.lids;
        let pitch_c = c.get(Control::EyePitch);
        let pitch = if pitch_c >= 0.0 {
            pitch_c * head.limits.eye_pitch_up_max_deg
        } else {
            pitch_c * head.limits.eye_pitch_down_max_deg
        }
        .to_radians();
        let mut lid = [[Quat::IDENTITY; 2]; 2];
        let sides = [
            (
                Control::LidCloseL,
                Control::LevatorPalpebraeL,
                Control::OrbicularisOculiPalpebralL,
                Control::OrbicularisOculiOrbitalL,
            ),
            (
                Control::LidCloseR,
                Control::LevatorPalpebraeR,
                Control::OrbicularisOculiPalpebralR,
                Control::OrbicularisOculiOrbitalR,
            ),
        ];
        for (e, (close, lev, palp, orb)) in sides.into_iter().enumerate() {
            let g = m.lid_eyes[e].gap;
            let (close, lev, palp, orb) = (c.get(close), c.get(lev), c.get(palp), c.get(orb));
            let share = lp.close_upper_share.clamp(0.0, 1.0);
            let mut up = -share * g * close + lp.levator_raise * g * lev
                - lp.palpebral_upper * g * palp
                - lp.orbital_upper * g * orb
                + lp.pitch_follow_upper * pitch;
            let mut low = (1.0 - share) * g * close
                + lp.palpebral_lower * g * palp
                + lp.orbital_lower * g * orb
                + lp.pitch_follow_lower * pitch;
            // The margins meet at most; they never cross.
            let open = g + up - low;
            if open < 0.0 {
                up -= open * share;
                low += open * (1.0 - share);
            }
            lid[e] = [Quat::from_rotation_x(-up), Quat::from_rotation_x(-low)];
        }
        Carriers {
            jaw: head.jaw_transform(c),
            lid,
        }
    }

    /// Where node `v`'s carrier takes the rest point `p`, and its normal `n`.
    #[inline]
    fn carry(&self, m: &Model, v: usize, p: Vec3, n: Vec3) -> (Vec3, Vec3) {
        let col = &m.column[v];
        match col.carrier {
            Carrier::Bones => {
                if col.jaw <= 0.0 {
                    (p, n)
                } else {
                    let w = col.jaw;
                    let pj = self.jaw.transform_point3(p);
                    let nj = self.jaw.transform_vector3(n);
                    (p.lerp(pj, w), n.lerp(nj, w).normalize_or(n))
                }
            }
            Carrier::Lid { eye, upper } => {
                let centre = m.lid_eyes[eye as usize].centre;
                let q = self.lid[eye as usize][if upper { 0 } else { 1 }];
                let q = Quat::IDENTITY.slerp(q, col.follow);
                (centre + q * (p - centre), q * n)
            }
        }
    }
}

/// Position of arc length `s` along a polyline with cumulative arc lengths `arc`.
#[inline]
fn along(points: &[Vec3], arc: &[f32], s: f32) -> Vec3 {
    if points.is_empty() {
        return Vec3::ZERO;
    }
    let i = arc
        .partition_point(|&a| a <= s)
        .clamp(1, points.len().max(2) - 1);
    if points.len() < 2 {
        return points[0];
    }
    let (a0, a1) = (arc[i - 1], arc[i]);
    let t = if a1 > a0 {
        ((s - a0) / (a1 - a0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    points[i - 1].lerp(points[i], t)
}

/// The muscles' pull: for every node, the sum of k·target and of k over its couplings, the
/// targets already carried by the node's bones or lid.
fn muscle_targets(m: &Model, ph: &Physics, c: &FaceControls, carriers: &Carriers, s: &mut Scratch) {
    for v in 0..m.n {
        s.muscle_sum[v] = Vec3::ZERO;
        s.muscle_k[v] = 0.0;
    }
    let bulge = ph.muscles.bulge;
    let relaxed = ph.muscles.relaxed_coupling;
    for mu in &m.muscles {
        let act = c.get(mu.control);
        // A relaxed muscle holds its skin loosely; contracting, it stiffens.
        let hold = relaxed + (1.0 - relaxed) * act;
        let ratio = (1.0 - mu.shortening * act).max(0.05);
        // Keeping a segment's volume: radius grows as 1/sqrt(length ratio).
        let thicken = mu.radius * (1.0 / ratio.sqrt() - 1.0) * bulge;
        // A sphincter closes on the middle of its opening: its centre rides half on the
        // mandible (the lips' loop spans both jaws).
        let centre = mu
            .centre
            .lerp(carriers.jaw.transform_point3(mu.centre), 0.5);
        for cp in &mu.couplings {
            let v = cp.node as usize;
            let p = m.rest[v];
            let n = m.normal[v];
            let target = match mu.kind {
                MuscleKind::Linear | MuscleKind::Sheet => {
                    let slide = if act > 0.0 {
                        match mu.fibres.get(cp.fibre as usize) {
                            Some((pts, arc)) => {
                                along(pts, arc, cp.arc * ratio) - along(pts, arc, cp.arc)
                            }
                            None => Vec3::ZERO,
                        }
                    } else {
                        Vec3::ZERO
                    };
                    carriers
                        .carry(m, v, p + slide + n * (thicken * cp.weight), n)
                        .0
                }
                MuscleKind::Sphincter => {
                    let (pc, nc) = carriers.carry(m, v, p, n);
                    if act > 0.0 {
                        let rel = pc - centre;
                        let plane = rel - mu.axis * rel.dot(mu.axis);
                        pc - plane * (mu.shortening * act)
                            + mu.axis * (mu.protrude * act)
                            + nc * (thicken * cp.weight)
                    } else {
                        pc
                    }
                }
            };
            let k = cp.k * hold;
            s.muscle_sum[v] += target * k;
            s.muscle_k[v] += k;
        }
    }
}

/// The biphasic stiffness law: factor 1 up to the strain threshold, rising smoothly to the
/// stiffening factor at twice the threshold; the compression factor under compression.
#[derive(Clone, Copy)]
struct Biphasic {
    threshold: f32,
    inv_threshold: f32,
    stiffening: f32,
    compression: f32,
}

/// The springs' part of one node's Jacobi solve: the sum of k·(where each spring would put the
/// node) and the sum of k, over the node's spring quads.
///
/// Each quad's four springs are the lanes of a `Vec4` (one SIMD register where the target has
/// them); only the gathers of the other ends are scalar. There are no branches: the biphasic
/// law and the coincident-ends case are lane selects. Every lane does the same IEEE operations
/// in the same order, and the lanes are summed in a fixed order, so the result is the same
/// with or without SIMD.
#[inline]
fn springs(quads: &[SpringQuad], y: &[Vec4], yi: Vec3A, bi: &Biphasic) -> (Vec3A, f32) {
    let (px, py, pz) = (Vec4::splat(yi.x), Vec4::splat(yi.y), Vec4::splat(yi.z));
    let one = Vec4::ONE;
    let tiny = Vec4::splat(1e-18);
    let threshold = Vec4::splat(bi.threshold);
    let inv_threshold = Vec4::splat(bi.inv_threshold);
    let rise = Vec4::splat(bi.stiffening - 1.0);
    let compression = Vec4::splat(bi.compression);
    let (mut nx, mut ny, mut nz, mut nd) = (Vec4::ZERO, Vec4::ZERO, Vec4::ZERO, Vec4::ZERO);
    for q in quads {
        // `other` is a valid node index by construction (setup). Four aligned loads and a
        // transpose give the lanes' x, y and z.
        let [a, b, c, d] = q.other.map(|o| y[o as usize]);
        let lanes = Mat4::from_cols(a, b, c, d).transpose();
        let (ox, oy, oz) = (lanes.x_axis, lanes.y_axis, lanes.z_axis);
        let (dx, dy, dz) = (px - ox, py - oy, pz - oz);
        let len2 = dx * dx + dy * dy + dz * dz;
        let len = len2.max(tiny).sqrt();
        let strain = len * q.inv_rest - one;
        let t = ((strain - threshold) * inv_threshold).clamp(Vec4::ZERO, one);
        let stretched = one + rise * (t * t * (Vec4::splat(3.0) - t * 2.0));
        let factor = Vec4::select(strain.cmplt(Vec4::ZERO), compression, stretched);
        // Coincident ends give no direction: such a spring does nothing this iteration.
        let kk = Vec4::select(len2.cmplt(tiny), Vec4::ZERO, q.k * factor);
        let push = q.rest / len * kk;
        nx += ox * kk + dx * push;
        ny += oy * kk + dy * push;
        nz += oz * kk + dz * push;
        nd += kk;
    }
    let sum = |v: Vec4| {
        let [a, b, c, d] = v.to_array();
        (a + b) + (c + d)
    };
    (Vec3A::new(sum(nx), sum(ny), sum(nz)), sum(nd))
}

/// Advances `s.x`, `s.v` by one step of `dt` with `substeps` substeps under controls `c`.
pub(crate) fn advance(
    head: &HeadModel,
    m: &Model,
    ph: &Physics,
    c: &FaceControls,
    substeps: u32,
    s: &mut Scratch,
) {
    let dt = ph.solver.step_ms * 1e-3;
    let h = dt / substeps as f32;
    let carriers = Carriers::new(head, m, ph, c);
    muscle_targets(m, ph, c, &carriers, s);
    current_areas(m, s);
    node_steps(m, ph, &carriers, s);

    let sub = Substep::new(ph, h);
    let lip_press = lip_press(m, c);
    for (p, q) in s.y4.iter_mut().zip(&s.y) {
        *p = q.extend(0.0);
    }
    for _ in 0..substeps {
        predict(m, &sub, s);
        jacobi(m, &sub, s);
        for (k, &v) in m.active.iter().enumerate() {
            s.y[v as usize] = s.xn[k].into();
        }
        contacts(m, &carriers, lip_press, s);
        take_positions(m, &sub, s);
    }
}

/// Volume: the current area of every node, from the triangles around it.
fn current_areas(m: &Model, s: &mut Scratch) {
    for &v in &m.active {
        s.area[v as usize] = 0.0;
    }
    for &[a, b, cc] in &m.triangles {
        let (pa, pb, pc) = (s.x[a as usize], s.x[b as usize], s.x[cc as usize]);
        let third = (pb - pa).cross(pc - pa).length() / 6.0;
        for v in [a, b, cc] {
            s.area[v as usize] += third;
        }
    }
}

/// Every active node's share of the step: its column's target (carried, and thickened as its
/// area shrank), normal and bone point, its muscles' pull, its mass and stiffnesses.
fn node_steps(m: &Model, ph: &Physics, carriers: &Carriers, s: &mut Scratch) {
    let t = &ph.tissue;
    let [vlo, vhi] = t.volume_range;
    let min_thick = t.min_thickness;
    for (k, &v) in m.active.iter().enumerate() {
        let vi = v as usize;
        let col = &m.column[vi];
        let ratio = (m.area[vi] / s.area[vi].max(1e-12)).powf(t.volume_exponent);
        let thick = if ratio.is_finite() {
            ratio.clamp(vlo, vhi)
        } else {
            1.0
        };
        let (p, n) = carriers.carry(m, vi, m.rest[vi], m.normal[vi]);
        s.nodes[k] = NodeStep {
            target: (p + n * (col.depth * (thick - 1.0))).into(),
            normal: n.into(),
            bone: (p - n * col.depth).into(),
            muscle: s.muscle_sum[vi].into(),
            muscle_k: s.muscle_k[vi],
            mass: m.mass[vi],
            k_shear: col.k_shear,
            k_normal: col.k_normal,
            least: if col.on_bone {
                min_thick * col.depth
            } else {
                f32::NEG_INFINITY
            },
            node: v,
            quads: (m.quad_start[k], m.quad_start[k + 1]),
        };
    }
}

/// What every substep of a step shares: its length, damping, the springs' biphasic law and
/// the Jacobi relaxation.
struct Substep {
    /// The substep's length, seconds.
    h: f32,
    /// The velocity kept per substep.
    damp: f32,
    /// One over `h`.
    inv_h: f32,
    /// One over `h²`.
    inv_h2: f32,
    /// The springs' law.
    bi: Biphasic,
    /// How far from the prediction to the node's solve each iteration goes.
    relax: f32,
}

impl Substep {
    fn new(ph: &Physics, h: f32) -> Substep {
        let t = &ph.tissue;
        let damp = 1.0 / (1.0 + ph.solver.damping_per_s * h);
        let inv_h = 1.0 / h;
        let inv_h2 = inv_h * inv_h;
        let (thr, stiff, comp) = (
            t.stretch_threshold,
            t.stretch_stiffening,
            t.compression_factor,
        );
        let bi = Biphasic {
            threshold: thr,
            inv_threshold: 1.0 / thr.max(1e-6),
            stiffening: stiff,
            compression: comp,
        };
        Substep {
            h,
            damp,
            inv_h,
            inv_h2,
            bi,
            relax: ph.solver.jacobi_relaxation,
        }
    }
}

/// The prediction: every active node carried on by its damped velocity.
fn predict(m: &Model, sub: &Substep, s: &mut Scratch) {
    for &v in &m.active {
        let vi = v as usize;
        let p = s.x[vi] + s.v[vi] * (sub.h * sub.damp);
        s.y[vi] = p;
        s.y4[vi] = p.extend(0.0);
    }
}

/// One Jacobi iteration over the active nodes into `s.xn` (in parallel chunks when there are
/// many; each node's solve reads only the predictions, so the result is the same).
fn jacobi(m: &Model, sub: &Substep, s: &mut Scratch) {
    let (y4, nodes) = (&s.y4, &s.nodes);
    let solve = |k: usize| solve_node(m, &nodes[k], y4, sub);
    if m.active.len() >= 2048 {
        s.xn.par_chunks_mut(512)
            .enumerate()
            .for_each(|(ci, chunk)| {
                for (j, out) in chunk.iter_mut().enumerate() {
                    *out = solve(ci * 512 + j);
                }
            });
    } else {
        for (k, out) in s.xn.iter_mut().enumerate() {
            *out = solve(k);
        }
    }
}

/// One node's solve: the weighted mean of its inertia, column, muscles and springs, relaxed
/// from the prediction and kept above the bone.
#[inline]
fn solve_node(m: &Model, nd: &NodeStep, y4: &[Vec4], sub: &Substep) -> Vec3A {
    let yi = Vec3A::from_vec4(y4[nd.node as usize]);
    let mi = nd.mass * sub.inv_h2;
    let (a, n) = (nd.target, nd.normal);
    let on_plane = yi - n * (yi - a).dot(n);
    let (sn, sd) = springs(
        &m.quads[nd.quads.0 as usize..nd.quads.1 as usize],
        y4,
        yi,
        &sub.bi,
    );
    let num = yi * mi + a * nd.k_shear + on_plane * nd.k_normal + nd.muscle + sn;
    let den = mi + nd.k_shear + nd.k_normal + nd.muscle_k + sd;
    // Under-relaxed Jacobi: halfway from the prediction to the node's solve, so that no mode
    // of the iteration flips sign (with momentum it would grow).
    let mut xn = yi.lerp(num / den, sub.relax);
    let above = (xn - nd.bone).dot(n);
    if above < nd.least {
        xn += n * (nd.least - above);
    }
    xn
}

/// The substep's end: velocities from the motion, and the new positions taken.
fn take_positions(m: &Model, sub: &Substep, s: &mut Scratch) {
    for &v in &m.active {
        let vi = v as usize;
        s.v[vi] = (s.y[vi] - s.x[vi]) * sub.inv_h;
        s.x[vi] = s.y[vi];
    }
}

/// How firmly touching lips are pressed together this step (0 to 1): the closed jaw presses
/// them, opening it lets them part; the orbicularis oris adds to the seal and the lip raisers
/// and depressors (`lip_parting`) pull the lips apart against it, so a raised upper lip (AU10)
/// parts the lips over the teeth with the jaw closed, while a /p b m/ (the raisers held off,
/// the sphincter on) stays sealed.
fn lip_press(m: &Model, c: &FaceControls) -> f32 {
    if m.lip_press_below_jaw <= 0.0 {
        return 0.0;
    }
    let closed = (1.0 - c.get(Control::JawOpen) / m.lip_press_below_jaw).clamp(0.0, 1.0);
    let seal = 1.0 + m.lip_press_sphincter * c.get(Control::OrbicularisOris);
    let parting: f32 = m.lip_parting.iter().map(|&(mu, g)| g * c.get(mu)).sum();
    closed * (seal - parting).clamp(0.0, 1.0)
}

/// Lips in front of the teeth, lids off the eyeballs, the lips not through each other.
fn contacts(m: &Model, carriers: &Carriers, press: f32, s: &mut Scratch) {
    let jaw_inv = carriers.jaw.inverse();
    for g in &m.teeth_guard {
        let v = g.node as usize;
        let arch = &m.arches[g.arch as usize];
        let on_jaw = arch.bone == crate::face::Bone::Mandible;
        let local = if on_jaw {
            jaw_inv.transform_point3(s.y[v])
        } else {
            s.y[v]
        };
        if let Some((out, dir)) = arch.outside(local) {
            if out < g.clearance {
                let push = dir * (g.clearance - out);
                let push = if on_jaw {
                    carriers.jaw.transform_vector3(push)
                } else {
                    push
                };
                s.y[v] += push;
            }
        }
    }
    for &(v, e, least) in &m.eyeball_guard {
        let vi = v as usize;
        let c = m.lid_eyes[e as usize].centre;
        let d = s.y[vi] - c;
        let len = d.length();
        if len < least && len > 1e-9 {
            s.y[vi] = c + d * (least / len);
        }
    }
    // The lips: never through each other; where they touch, held together front to back and
    // sideways (they press on each other rather than slide past).
    for (&(u, l, least), rest) in m.lip_pairs.iter().zip(&m.lip_rest_offset) {
        let (ui, li) = (u as usize, l as usize);
        let (mu, ml) = (m.mass[ui], m.mass[li]);
        let (wu, wl) = (ml / (mu + ml), mu / (mu + ml));
        let sep = s.y[ui].y - s.y[li].y;
        if sep < least {
            let fix = least - sep;
            s.y[ui].y += fix * wu;
            s.y[li].y -= fix * wl;
        }
        if sep < rest.y + m.lip_contact {
            // Touching, or nearly, with the jaw closed: pressed together (to their rest
            // separation, so the face at rest stays at rest).
            let press = (sep - rest.y).max(0.0) * m.lip_seal * press;
            s.y[ui].y -= press * wu;
            s.y[li].y += press * wl;
            let d = s.y[ui] - s.y[li];
            let fx = (d.x - rest.x) * m.lip_seal;
            let fz = (d.z - rest.z) * m.lip_seal;
            s.y[ui].x -= fx * wu;
            s.y[li].x += fx * wl;
            s.y[ui].z -= fz * wu;
            s.y[li].z += fz * wl;
        }
    }
}
