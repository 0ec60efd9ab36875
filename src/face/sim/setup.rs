//! Everything the solver needs that depends only on the head and the constants, prepared once
//! by [`super::Simulator::new`]: masses, springs by node, columns to the bone, muscle couplings,
//! lids, the dental arches and the lips' contact pairs.
//!
//! `Model::new` runs the preparation as named stages, in this order: the nodes' tissue (depth,
//! area, mass), the columns to the bone, the columns of the lids (with the eyeball guard), the
//! muscles (fibres with arc lengths, loop axes, couplings), the active nodes, the springs
//! (packed into quads), the active triangles, the dental arches and the teeth guard, the lips'
//! contact pairs, and the substeps.

use super::params::{Lids, Physics, Solver, Tissue};
use crate::controls::Control;
use crate::face::{Bone, Eyelid, FaceError, Fibre, HeadModel, Muscle, MuscleKind, Region, Skin};
use glam::{Vec3, Vec4};

/// One spring as seen from one of its ends.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Spring {
    /// The other end.
    pub other: u32,
    /// Rest length, metres.
    pub rest: f32,
    /// One over the rest length.
    pub inv_rest: f32,
    /// Stiffness at rest, N/m.
    pub k: f32,
}

/// Four springs of one node side by side (lanes of one SIMD register in the solver). A node's
/// springs are packed into quads; the last quad is padded with springs of no stiffness to the
/// node itself.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpringQuad {
    /// The other ends.
    pub other: [u32; 4],
    /// Rest lengths, metres.
    pub rest: Vec4,
    /// One over the rest lengths.
    pub inv_rest: Vec4,
    /// Stiffnesses at rest, N/m (0 in padding lanes).
    pub k: Vec4,
}

impl SpringQuad {
    /// Packs `springs` of node `node` into quads.
    fn pack(node: u32, springs: &[Spring], out: &mut Vec<SpringQuad>) {
        for chunk in springs.chunks(4) {
            let (mut other, mut rest, mut inv_rest, mut k) =
                ([node; 4], [1.0; 4], [1.0; 4], [0.0; 4]);
            for (l, sp) in chunk.iter().enumerate() {
                other[l] = sp.other;
                rest[l] = sp.rest;
                inv_rest[l] = sp.inv_rest;
                k[l] = sp.k;
            }
            out.push(SpringQuad {
                other,
                rest: Vec4::from_array(rest),
                inv_rest: Vec4::from_array(inv_rest),
                k: Vec4::from_array(k),
            });
        }
    }
}

/// What moves a node toward where the bones and lids put it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Carrier {
    /// Skull and mandible (weighted by the mandible's share).
    Bones,
    /// An eyelid: eye `eye`, upper or lower lid, how fully (0-1).
    Lid { eye: u8, upper: bool },
}

/// A node's tie to what carries it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Column {
    /// Stiffness against sliding, N/m.
    pub k_shear: f32,
    /// Stiffness against thickness change, N/m.
    pub k_normal: f32,
    /// Rest depth (distance to the anchor), metres.
    pub depth: f32,
    /// Whether bone lies beneath (the skin may not come nearer than `min_thickness`).
    pub on_bone: bool,
    /// The mandible's share.
    pub jaw: f32,
    /// Who carries the node.
    pub carrier: Carrier,
    /// How fully the carrier's motion applies (lids: the follow weight; bones: 1).
    pub follow: f32,
}

/// One skin node's coupling to one muscle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coupling {
    /// The node.
    pub node: u32,
    /// Coupling stiffness, N/m (already times the influence weight).
    pub k: f32,
    /// The influence weight.
    pub weight: f32,
    /// Linear and sheet: the arc length of the coupled point from the origin along its fibre,
    /// metres. Sphincters: unused.
    pub arc: f32,
    /// The fibre.
    pub fibre: u16,
}

/// One muscle, prepared.
#[derive(Debug, Clone)]
pub(crate) struct SimMuscle {
    /// Its control.
    pub control: Control,
    /// Linear, sheet or sphincter.
    pub kind: MuscleKind,
    /// Rest fibres: points and cumulative arc lengths.
    pub fibres: Vec<(Vec<Vec3>, Vec<f32>)>,
    /// Sphincters: the centre and the loop's axis (outward).
    pub centre: Vec3,
    /// Sphincters: unit axis of the loop (pointing out of the face).
    pub axis: Vec3,
    /// Shortening at contraction 1.
    pub shortening: f32,
    /// Sphincters: forward push at contraction 1, metres.
    pub protrude: f32,
    /// Segment radius at rest, metres.
    pub radius: f32,
    /// The skin it holds.
    pub couplings: Vec<Coupling>,
}

/// An eye's lid geometry.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LidEye {
    /// The eye's centre.
    pub centre: Vec3,
    /// The opening's size: the angle (about +X through the centre) from the lower margin's
    /// middle to the upper margin's, radians.
    pub gap: f32,
}

/// A dental arch: the largest horizontal radius of the teeth, by angle around a vertical
/// axis, over a band of heights.
#[derive(Debug, Clone)]
pub(crate) struct Arch {
    /// Axis position (x, z) in the bone's rest frame.
    pub axis: (f32, f32),
    /// Radius by angular bin, metres.
    pub radius: Vec<f32>,
    /// Lowest and highest point of the teeth.
    pub y: (f32, f32),
    /// The bone that carries the teeth.
    pub bone: Bone,
}

impl Arch {
    fn new(points: &[Vec3], bins: usize, bone: Bone) -> Arch {
        let n = points.len().max(1) as f32;
        let cx = points.iter().map(|p| p.x).sum::<f32>() / n;
        let cz = points.iter().map(|p| p.z).sum::<f32>() / n;
        let mut radius = vec![0.0f32; bins];
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for p in points {
            let (dx, dz) = (p.x - cx, p.z - cz);
            let b = Arch::bin(dx, dz, bins);
            radius[b] = radius[b].max((dx * dx + dz * dz).sqrt());
            lo = lo.min(p.y);
            hi = hi.max(p.y);
        }
        // A bin no vertex fell in takes the larger of its neighbours.
        let copy = radius.clone();
        for b in 0..bins {
            if copy[b] == 0.0 {
                radius[b] = copy[(b + bins - 1) % bins].max(copy[(b + 1) % bins]);
            }
        }
        Arch {
            axis: (cx, cz),
            radius,
            y: (lo, hi),
            bone,
        }
    }

    pub(crate) fn bin(dx: f32, dz: f32, bins: usize) -> usize {
        let a = dx.atan2(dz); // 0 straight ahead
        let f = (a / std::f32::consts::TAU + 0.5) * bins as f32;
        (f as usize).min(bins - 1)
    }

    /// How far outside the arch (horizontally) a point in the bone's rest frame lies, or
    /// `None` when it is above or below the teeth. Also the outward horizontal direction.
    pub(crate) fn outside(&self, p: Vec3) -> Option<(f32, Vec3)> {
        if p.y < self.y.0 || p.y > self.y.1 {
            return None;
        }
        let (dx, dz) = (p.x - self.axis.0, p.z - self.axis.1);
        let r = (dx * dx + dz * dz).sqrt();
        if r < 1e-6 {
            return None;
        }
        let b = Arch::bin(dx, dz, self.radius.len());
        Some((r - self.radius[b], Vec3::new(dx / r, 0.0, dz / r)))
    }
}

/// A lip node kept in front of the teeth.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TeethGuard {
    /// The node.
    pub node: u32,
    /// Which arch (0 upper, 1 lower).
    pub arch: u8,
    /// Least distance outside the arch, metres.
    pub clearance: f32,
}

/// The prepared model.
#[derive(Debug, Clone)]
pub(crate) struct Model {
    /// Nodes.
    pub n: usize,
    /// Rest positions.
    pub rest: Vec<Vec3>,
    /// Rest normals.
    pub normal: Vec<Vec3>,
    /// Node masses, kg.
    pub mass: Vec<f32>,
    /// Rest area of each node, m².
    pub area: Vec<f32>,
    /// The nodes that move (the rest stay at rest), ascending.
    pub active: Vec<u32>,
    /// Spring quads of each active node: `quad_start[k]..quad_start[k + 1]` (k the active index).
    pub quad_start: Vec<u32>,
    /// The springs, four at a time.
    pub quads: Vec<SpringQuad>,
    /// Triangles touching an active node.
    pub triangles: Vec<[u32; 3]>,
    /// Each node's column.
    pub column: Vec<Column>,
    /// Muscles in inventory order.
    pub muscles: Vec<SimMuscle>,
    /// The eyes' lids.
    pub lid_eyes: [LidEye; 2],
    /// Nodes kept off the eyeballs: (node, eye, least distance from the centre).
    pub eyeball_guard: Vec<EyeballGuard>,
    /// The upper and lower dental arches.
    pub arches: [Arch; 2],
    /// Lip nodes kept in front of the teeth.
    pub teeth_guard: Vec<TeethGuard>,
    /// Pairs of the lips' contact rows (upper node, lower node, least upward separation).
    pub lip_pairs: Vec<(u32, u32, f32)>,
    /// The pairs' rest offsets (upper minus lower), metres.
    pub lip_rest_offset: Vec<Vec3>,
    /// The upward separation above the rest one below which a pair touches, metres.
    pub lip_contact: f32,
    /// Share of a touching pair's offset from rest removed per substep.
    pub lip_seal: f32,
    /// Jaw opening below which touching lips are also pressed together (0: never).
    pub lip_press_below_jaw: f32,
    /// Muscles that pull the lips apart against the press: (control, gain per contraction).
    pub lip_parting: Vec<(Control, f32)>,
    /// What orbicularis oris at 1 adds to the press's sealing strength.
    pub lip_press_sphincter: f32,
    /// Substeps per step.
    pub substeps: u32,
}

fn lid_angle(centre: Vec3, p: Vec3) -> f32 {
    (p.y - centre.y).atan2(p.z - centre.z)
}

/// Millimetres of the reference head to metres of this one.
fn mm(head: &HeadModel, x: f32) -> f32 {
    x * 1e-3 * head.scale
}

/// An error in the head's data, naming its source.
fn data_error(head: &HeadModel, message: &str) -> FaceError {
    FaceError::Data {
        source_name: head.source.clone(),
        message: message.into(),
    }
}

/// A node kept off an eyeball: (node, eye, least distance from the eye's centre).
type EyeballGuard = (u32, u8, f32);

impl Model {
    /// Prepares a head for the solver under the constants `ph`, stage by stage.
    pub(crate) fn new(head: &HeadModel, ph: &Physics) -> Result<Model, FaceError> {
        let skin = &head.skin;
        let n = skin.node_count();
        check_sizes(head, n)?;
        let t = &ph.tissue;
        let rest = skin.rest_positions.clone();
        let normal = skin.rest_normals.clone();
        let (depth, area, mass) = node_tissue(head, t);

        let mut column = bone_columns(head, t, &area, &depth);
        let (lid_eyes, eyeball_guard) =
            lid_columns(head, &ph.lids, &rest, &area, &depth, &mut column)?;

        let mut driven = vec![false; n];
        let muscles = sim_muscles(head, ph, &normal, &area, &depth, &mut driven);

        let (active, active_index) = active_nodes(head, ph, &column, &mut driven);
        let per_node = node_springs(head, t, &rest, &active_index, active.len());
        let (quad_start, quads) = pack_springs(&per_node, &active);
        let triangles = active_triangles(head, &active_index);

        let arches = dental_arches(head, ph.mouth.arch_bins as usize);
        let teeth_guard = teeth_guard(head, ph, &arches, &rest);
        let lip_pairs = lip_pairs(head, &rest);
        let lip_rest_offset = lip_pairs
            .iter()
            .map(|&(u, l, _)| rest[u as usize] - rest[l as usize])
            .collect();

        let substeps = substeps(&ph.solver, &active, &per_node, &column, &mass);

        Ok(Model {
            n,
            rest,
            normal,
            mass,
            area,
            active,
            quad_start,
            quads,
            triangles,
            column,
            muscles,
            lid_eyes,
            eyeball_guard,
            arches,
            teeth_guard,
            lip_pairs,
            lip_rest_offset,
            lip_contact: mm(head, ph.mouth.lip_contact_mm),
            lip_seal: ph.mouth.lip_seal,
            lip_press_below_jaw: ph.mouth.lip_press_below_jaw,
            lip_parting: lip_parting(ph),
            lip_press_sphincter: ph.mouth.lip_press_sphincter,
            substeps,
        })
    }
}

/// The head's skin, bones and regions must describe the same nodes.
fn check_sizes(head: &HeadModel, n: usize) -> Result<(), FaceError> {
    if n == 0 || head.bones.anchors.len() != n || head.regions.labels.len() != n {
        return Err(data_error(
            head,
            "the head's skin, bones and regions do not match",
        ));
    }
    Ok(())
}

/// Every node's tissue: its depth (at least the tissue's least depth), its rest area and its
/// mass (density times area times depth).
fn node_tissue(head: &HeadModel, t: &Tissue) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let skin = &head.skin;
    let n = skin.node_count();
    let min_depth = mm(head, t.min_depth_mm);
    let depth: Vec<f32> = head
        .bones
        .depth_m
        .iter()
        .map(|d| d.max(min_depth))
        .collect();
    let area: Vec<f32> = skin.node_area_m2.iter().map(|a| a.max(1e-9)).collect();
    let mass: Vec<f32> = (0..n)
        .map(|v| t.density_kg_m3 * area[v] * depth[v])
        .collect();
    (depth, area, mass)
}

/// Columns: every node tied to the bones beneath it (skull and mandible by the mandible's
/// share), stiff by the tissue's moduli over its area and depth.
fn bone_columns(head: &HeadModel, t: &Tissue, area: &[f32], depth: &[f32]) -> Vec<Column> {
    (0..head.skin.node_count())
        .map(|v| {
            let label = head.regions.labels[v];
            let f = t.shear_factor.get(label.name()).copied().unwrap_or(1.0);
            Column {
                k_shear: t.shear_modulus_pa * f * area[v] / depth[v],
                k_normal: t.normal_modulus_pa * area[v] / depth[v],
                depth: head.bones.depth_m[v],
                on_bone: head.bones.bone[v].is_some(),
                jaw: head.regions.mandible_weight[v],
                carrier: Carrier::Bones,
                follow: 1.0,
            }
        })
        .collect()
}

/// Columns of the lids: the lids' nodes and the sockets behind them are carried by the eyelids
/// instead of the bones; also each eye's opening and the nodes kept off the eyeballs (sorted
/// by node, one entry each).
fn lid_columns(
    head: &HeadModel,
    lp: &Lids,
    rest: &[Vec3],
    area: &[f32],
    depth: &[f32],
    column: &mut [Column],
) -> Result<([LidEye; 2], Vec<EyeballGuard>), FaceError> {
    let mut lid_eyes = [LidEye {
        centre: Vec3::ZERO,
        gap: 0.0,
    }; 2];
    let mut eyeball_guard = Vec::new();
    for (e, lid) in head.regions.eyelids.iter().enumerate() {
        let eye = &head.eyes[e];
        let mid = |row: &[u32]| rest[row[row.len() / 2] as usize];
        if lid.upper_margin.is_empty() || lid.lower_margin.is_empty() {
            return Err(data_error(head, "an eyelid has no margin"));
        }
        let gap = lid_angle(eye.centre, mid(&lid.upper_margin))
            - lid_angle(eye.centre, mid(&lid.lower_margin));
        lid_eyes[e] = LidEye {
            centre: eye.centre,
            gap: gap.max(0.05),
        };
        let follow_k = |v: usize| lp.follow_modulus_pa * area[v] / depth[v];
        carry_lid_nodes(lid, e, &follow_k, column);
        // The socket behind the lids follows the nearer margin's motion halfway.
        for &v in &lid.socket {
            let vi = v as usize;
            let p = rest[vi];
            let a = lid_angle(eye.centre, p);
            let upper = a > lid_angle(eye.centre, mid(&lid.lower_margin)) + 0.5 * gap;
            let c = &mut column[vi];
            c.carrier = Carrier::Lid {
                eye: e as u8,
                upper,
            };
            c.follow = 0.5;
            c.k_shear = c.k_shear.max(follow_k(vi) * 0.5);
            c.on_bone = false;
            c.jaw = 0.0;
        }
        guard_eyeball(head, lp, lid, e, rest, &mut eyeball_guard);
    }
    eyeball_guard.sort_by_key(|g| g.0);
    eyeball_guard.dedup_by_key(|g| g.0);
    Ok((lid_eyes, eyeball_guard))
}

/// The lid's own nodes (its skin by weight, its margins fully) are carried by eye `e`'s
/// upper or lower lid, at least as stiffly as the lid's follow modulus says.
fn carry_lid_nodes(lid: &Eyelid, e: usize, follow_k: &dyn Fn(usize) -> f32, column: &mut [Column]) {
    let mut lid_nodes: Vec<(u32, bool, f32)> = Vec::new();
    lid_nodes.extend(lid.upper.iter().map(|&(v, w)| (v, true, w)));
    lid_nodes.extend(lid.lower.iter().map(|&(v, w)| (v, false, w)));
    lid_nodes.extend(lid.upper_margin.iter().map(|&v| (v, true, 1.0)));
    lid_nodes.extend(lid.lower_margin.iter().map(|&v| (v, false, 1.0)));
    for (v, upper, w) in lid_nodes {
        let vi = v as usize;
        let c = &mut column[vi];
        c.carrier = Carrier::Lid {
            eye: e as u8,
            upper,
        };
        c.follow = w.clamp(0.0, 1.0);
        c.k_shear = c.k_shear.max(follow_k(vi) * c.follow);
        c.on_bone = false;
        c.jaw = 0.0;
    }
}

/// The eyeball guard of one lid: its nodes and margins kept at least the eye's radius and the
/// clearance from the eye's centre (or where they rest, if nearer).
fn guard_eyeball(
    head: &HeadModel,
    lp: &Lids,
    lid: &Eyelid,
    e: usize,
    rest: &[Vec3],
    eyeball_guard: &mut Vec<EyeballGuard>,
) {
    let eye = &head.eyes[e];
    let clearance = mm(head, lp.eyeball_clearance_mm);
    for &(v, _) in lid.upper.iter().chain(&lid.lower) {
        let d = rest[v as usize].distance(eye.centre);
        let least = (eye.radius_m + clearance).min(d);
        eyeball_guard.push((v, e as u8, least));
    }
    for &v in lid.upper_margin.iter().chain(&lid.lower_margin) {
        let d = rest[v as usize].distance(eye.centre);
        eyeball_guard.push((v, e as u8, (eye.radius_m + clearance).min(d)));
    }
}

/// Muscles: every muscle of the head prepared (fibres with arc lengths, a loop's axis, the
/// couplings to the skin it holds); the nodes they hold are marked `driven`.
fn sim_muscles(
    head: &HeadModel,
    ph: &Physics,
    normal: &[Vec3],
    area: &[f32],
    depth: &[f32],
    driven: &mut [bool],
) -> Vec<SimMuscle> {
    let mp = &ph.muscles;
    let mut muscles = Vec::with_capacity(head.muscles.len());
    for m in &head.muscles {
        let params = ph.muscle(m.control.name());
        let fibres: Vec<(Vec<Vec3>, Vec<f32>)> = m.fibres.iter().map(fibre_arcs).collect();
        let centre = m.centre.unwrap_or(Vec3::ZERO);
        let axis = loop_axis(m, normal);
        let coupling = mp.coupling_modulus_pa * params.coupling.unwrap_or(1.0);
        let couplings = couplings(m, &fibres, coupling, area, depth, driven);
        muscles.push(SimMuscle {
            control: m.control,
            kind: m.kind,
            fibres,
            centre,
            axis,
            shortening: params.shortening.unwrap_or(mp.shortening),
            protrude: mm(head, params.protrude_mm.unwrap_or(0.0)),
            radius: m.radius_m,
            couplings,
        });
    }
    muscles
}

/// A fibre's points (a closed one with its first point again at the end) and the arc length
/// from its start at each.
fn fibre_arcs(f: &Fibre) -> (Vec<Vec3>, Vec<f32>) {
    let mut pts = f.points.clone();
    if f.closed && !pts.is_empty() {
        pts.push(pts[0]);
    }
    let mut arc = Vec::with_capacity(pts.len());
    let mut s = 0.0;
    for (i, p) in pts.iter().enumerate() {
        if i > 0 {
            s += p.distance(pts[i - 1]);
        }
        arc.push(s);
    }
    (pts, arc)
}

/// A loop's axis: the mean normal of the skin it holds.
fn loop_axis(m: &Muscle, normal: &[Vec3]) -> Vec3 {
    let mut axis = Vec3::ZERO;
    for inf in &m.influence {
        axis += normal[inf.node as usize] * inf.weight;
    }
    axis.normalize_or(Vec3::Z)
}

/// The muscle's couplings: one per node it influences, stiff by the coupling modulus and the
/// weight over the node's area and depth, at the arc length of the coupled point.
fn couplings(
    m: &Muscle,
    fibres: &[(Vec<Vec3>, Vec<f32>)],
    coupling: f32,
    area: &[f32],
    depth: &[f32],
    driven: &mut [bool],
) -> Vec<Coupling> {
    let n = driven.len();
    m.influence
        .iter()
        .filter(|inf| (inf.node as usize) < n)
        .map(|inf| {
            let v = inf.node as usize;
            driven[v] = true;
            let arc = fibres
                .get(inf.fibre as usize)
                .map(|(pts, arc)| {
                    let s = inf.segment as usize;
                    if s + 1 < pts.len() {
                        arc[s] + inf.t.clamp(0.0, 1.0) * (arc[s + 1] - arc[s])
                    } else {
                        arc.last().copied().unwrap_or(0.0)
                    }
                })
                .unwrap_or(0.0);
            Coupling {
                node: inf.node,
                k: coupling * inf.weight * area[v] / depth[v],
                weight: inf.weight,
                arc,
                fibre: inf.fibre,
            }
        })
        .collect()
}

/// Which nodes move: those something drives (muscles, the mandible, the lids, the lips and the
/// inside of the mouth), and those within the solver's margin of them. Also each node's index
/// among the active ones (`u32::MAX` for a node at rest).
fn active_nodes(
    head: &HeadModel,
    ph: &Physics,
    column: &[Column],
    driven: &mut [bool],
) -> (Vec<u32>, Vec<u32>) {
    let n = driven.len();
    for (v, c) in column.iter().enumerate() {
        if c.jaw > 0.0 || c.carrier != Carrier::Bones {
            driven[v] = true;
        }
        if matches!(
            head.regions.labels[v],
            Region::UpperLip | Region::LowerLip | Region::MouthInterior
        ) {
            driven[v] = true;
        }
    }
    let seeds: Vec<u32> = (0..n as u32).filter(|&v| driven[v as usize]).collect();
    let (dist, _) = head.skin.graph.distances(&seeds, &vec![false; n]);
    let margin = mm(head, ph.solver.active_margin_mm);
    let active: Vec<u32> = (0..n as u32)
        .filter(|&v| dist[v as usize] <= margin)
        .collect();
    let mut active_index = vec![u32::MAX; n];
    for (k, &v) in active.iter().enumerate() {
        active_index[v as usize] = k as u32;
    }
    (active, active_index)
}

/// Springs: edges and across faces, stiffness from the 2-D moduli and the area they span; each
/// active node's list (by active index), edges first.
fn node_springs(
    head: &HeadModel,
    t: &Tissue,
    rest: &[Vec3],
    active_index: &[u32],
    active_count: usize,
) -> Vec<Vec<Spring>> {
    let skin = &head.skin;
    let tri_area = edge_areas(skin, rest);
    let mut per_node: Vec<Vec<Spring>> = vec![Vec::new(); active_count];
    let mut add = |a: u32, b: u32, k: f32| {
        let rest_len = rest[a as usize].distance(rest[b as usize]);
        if rest_len < 1e-7 || !k.is_finite() {
            return;
        }
        for (x, y) in [(a, b), (b, a)] {
            let ix = active_index[x as usize];
            if ix != u32::MAX {
                per_node[ix as usize].push(Spring {
                    other: y,
                    rest: rest_len,
                    inv_rest: 1.0 / rest_len,
                    k,
                });
            }
        }
    };
    for &[a, b] in &skin.edges {
        let l2 = rest[a as usize]
            .distance_squared(rest[b as usize])
            .max(1e-12);
        let ar = tri_area.get(&[a, b]).copied().unwrap_or(0.0);
        add(a, b, t.edge_n_per_m * ar / l2);
    }
    for &[a, b, c, d] in &skin.bending {
        let l2 = rest[c as usize]
            .distance_squared(rest[d as usize])
            .max(1e-12);
        let ar = tri_area.get(&[a.min(b), a.max(b)]).copied().unwrap_or(0.0);
        add(c, d, t.cross_n_per_m * ar / l2);
    }
    per_node
}

/// The area of the triangles beside each edge (its ends in ascending order), m².
fn edge_areas(skin: &Skin, rest: &[Vec3]) -> std::collections::HashMap<[u32; 2], f32> {
    let mut tri_area = std::collections::HashMap::<[u32; 2], f32>::new();
    for &[a, b, c] in &skin.triangles {
        let ar = (rest[b as usize] - rest[a as usize])
            .cross(rest[c as usize] - rest[a as usize])
            .length()
            * 0.5;
        for (x, y) in [(a, b), (b, c), (c, a)] {
            *tri_area.entry([x.min(y), x.max(y)]).or_default() += ar;
        }
    }
    tri_area
}

/// Every active node's springs packed into quads, and where each node's quads start.
fn pack_springs(per_node: &[Vec<Spring>], active: &[u32]) -> (Vec<u32>, Vec<SpringQuad>) {
    let mut quad_start = Vec::with_capacity(active.len() + 1);
    let mut quads = Vec::new();
    for (list, &v) in per_node.iter().zip(active) {
        quad_start.push(quads.len() as u32);
        SpringQuad::pack(v, list, &mut quads);
    }
    quad_start.push(quads.len() as u32);
    (quad_start, quads)
}

/// The triangles with at least one active corner.
fn active_triangles(head: &HeadModel, active_index: &[u32]) -> Vec<[u32; 3]> {
    head.skin
        .triangles
        .iter()
        .copied()
        .filter(|tri| tri.iter().any(|&v| active_index[v as usize] != u32::MAX))
        .collect()
}

/// Teeth: the upper and lower dental arches.
fn dental_arches(head: &HeadModel, bins: usize) -> [Arch; 2] {
    [
        Arch::new(
            &head.teeth_upper.mesh.positions,
            bins,
            head.teeth_upper.bone,
        ),
        Arch::new(
            &head.teeth_lower.mesh.positions,
            bins,
            head.teeth_lower.bone,
        ),
    ]
}

/// The lip nodes that rest outside their arch, kept in front of the teeth by the clearance
/// (or by as much as they rest outside, if less).
fn teeth_guard(
    head: &HeadModel,
    ph: &Physics,
    arches: &[Arch; 2],
    rest: &[Vec3],
) -> Vec<TeethGuard> {
    let clearance = mm(head, ph.mouth.teeth_clearance_mm);
    let mut teeth_guard = Vec::new();
    for (v, &label) in head.regions.labels.iter().enumerate() {
        if !matches!(label, Region::UpperLip | Region::LowerLip) {
            continue;
        }
        let arch = if label == Region::UpperLip { 0 } else { 1 };
        if let Some((out, _)) = arches[arch].outside(rest[v]) {
            if out > 0.0 {
                teeth_guard.push(TeethGuard {
                    node: v as u32,
                    arch: arch as u8,
                    clearance: clearance.min(out),
                });
            }
        }
    }
    teeth_guard
}

/// Lips: each node of the upper contact row (corners aside) paired with the lower row's node
/// nearest across, with their least upward separation.
fn lip_pairs(head: &HeadModel, rest: &[Vec3]) -> Vec<(u32, u32, f32)> {
    let lips = &head.regions.lips;
    let mut lip_pairs = Vec::new();
    for &u in &lips.upper_contact {
        if lips.corners.contains(&u) {
            continue;
        }
        let pu = rest[u as usize];
        let best = lips
            .lower_contact
            .iter()
            .copied()
            .filter(|l| !lips.corners.contains(l))
            .min_by(|&a, &b| {
                (rest[a as usize].x - pu.x)
                    .abs()
                    .total_cmp(&(rest[b as usize].x - pu.x).abs())
            });
        if let Some(l) = best {
            let gap = pu.y - rest[l as usize].y;
            lip_pairs.push((u, l, gap.min(0.0)));
        }
    }
    lip_pairs
}

/// Substeps: omega·h below the accuracy for the chosen share of the active nodes.
fn substeps(
    s: &Solver,
    active: &[u32],
    per_node: &[Vec<Spring>],
    column: &[Column],
    mass: &[f32],
) -> u32 {
    let mut omega: Vec<f32> = active
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let vi = v as usize;
            let ks: f32 = per_node[k].iter().map(|s| s.k).sum();
            let c = column[vi];
            ((ks + c.k_shear + c.k_normal) / mass[vi]).sqrt()
        })
        .collect();
    omega.sort_by(f32::total_cmp);
    let w = omega
        .get(((omega.len() as f32 * s.substep_percentile) as usize).min(omega.len().max(1) - 1))
        .copied()
        .unwrap_or(0.0);
    let wanted = (w * s.step_ms * 1e-3 / s.substep_accuracy).ceil();
    if wanted.is_finite() {
        (wanted as u32).clamp(s.min_substeps, s.max_substeps)
    } else {
        s.max_substeps
    }
}

/// The muscles that part the lips, each group's gain shared among its controls.
fn lip_parting(ph: &Physics) -> Vec<(Control, f32)> {
    ph.mouth
        .lip_parting
        .iter()
        .flat_map(|(name, &gain)| {
            let cs = super::params::lip_parting_controls(name);
            let share = gain / cs.len().max(1) as f32;
            cs.into_iter().map(move |c| (c, share))
        })
        .collect()
}
