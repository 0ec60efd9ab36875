//! Regions of the skin and the structures found on it: where the lips meet, the eyelids and
//! their margins, the eye sockets, the inside of the mouth, and how much of each node the
//! mandible carries.
//!
//! The lips and lids are found from the mesh, not from coordinates: the shortest surface path
//! from one mouth corner through `upper_lip_mid` to the other corner is the upper lip's contact
//! row, the path through `lower_lip_mid` (not crossing the first) the lower one; together they
//! outline the mouth opening, and removing them cuts the inside of the mouth off the face. The
//! eyes work the same way with the eye corners and `upper_lid_*`/`lower_lid_*`. Every other
//! node takes the region of the nearest seed landmark along the surface (`anatomy.toml`).
//!
//! The mandible weight of a node (0 to 1) says how fully it follows the jaw. Near the mouth the
//! lips decide: nodes nearer the lower lip's contact row than the upper one's (along the
//! surface, so that the inside of the mouth splits into palate and floor) follow it, the
//! corners by half. Farther away, what lies below the plane through the hinge and the mouth
//! corners turns with the mandible, fading in over a band, and fading out below the jaw line
//! (menton and gonions) and behind the ramus (jaw joint to gonion).
//!
//! Main types: [`Region`], [`Regions`] (a label and a mandible weight per node), [`Lips`],
//! [`Eyelid`].
//!
//! ```
//! use talking_head::face::regions::Region;
//! assert_eq!(Region::from_name("upper_lid_l"), Some(Region::UpperLidL));
//! assert!(!Region::UpperLidL.has_bone_beneath());
//! assert!(Region::Forehead.has_bone_beneath());
//! assert_eq!(Region::CheekL.mirror(), Region::CheekR);
//! ```

use super::anatomy::{Anatomy, RegionParams};
use super::geometry::smoothstep;
use super::skin::Skin;
use super::FaceError;
use crate::controls::Side;
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

macro_rules! regions {
    ($( $variant:ident = $name:literal, $side:ident, $bone:literal; )*) => {
        /// A region of the skin.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum Region { $( #[doc = $name] $variant, )* }

        impl Region {
            /// Every region.
            pub const ALL: &'static [Region] = &[ $( Region::$variant, )* ];

            /// The snake_case name used in data files.
            pub fn name(self) -> &'static str {
                match self { $( Region::$variant => $name, )* }
            }

            /// Which side of the face it is on.
            pub fn side(self) -> Side {
                match self { $( Region::$variant => Side::$side, )* }
            }

            /// Whether bone lies beneath it (it has a skull or mandible point); lids, eye
            /// sockets and lips have none.
            pub fn has_bone_beneath(self) -> bool {
                match self { $( Region::$variant => $bone, )* }
            }
        }
    };
}

regions! {
    Scalp = "scalp", Centre, true;
    Forehead = "forehead", Centre, true;
    BrowL = "brow_l", Left, true;
    BrowR = "brow_r", Right, true;
    UpperLidL = "upper_lid_l", Left, false;
    UpperLidR = "upper_lid_r", Right, false;
    LowerLidL = "lower_lid_l", Left, false;
    LowerLidR = "lower_lid_r", Right, false;
    EyeSocketL = "eye_socket_l", Left, false;
    EyeSocketR = "eye_socket_r", Right, false;
    Nose = "nose", Centre, true;
    CheekL = "cheek_l", Left, true;
    CheekR = "cheek_r", Right, true;
    UpperLip = "upper_lip", Centre, false;
    LowerLip = "lower_lip", Centre, false;
    MouthInterior = "mouth_interior", Centre, true;
    Chin = "chin", Centre, true;
    JawL = "jaw_l", Left, true;
    JawR = "jaw_r", Right, true;
    Neck = "neck", Centre, true;
}

impl Region {
    /// Looks a region up by name.
    pub fn from_name(name: &str) -> Option<Region> {
        Region::ALL.iter().copied().find(|r| r.name() == name)
    }

    /// The same region on the other side (itself for midline regions).
    pub fn mirror(self) -> Region {
        let n = self.name();
        let other = if let Some(s) = n.strip_suffix("_l") {
            format!("{s}_r")
        } else if let Some(s) = n.strip_suffix("_r") {
            format!("{s}_l")
        } else {
            return self;
        };
        Region::from_name(&other).unwrap_or(self)
    }
}

/// Where the lips meet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lips {
    /// The upper lip's contact row, node by node from the right mouth corner to the left.
    pub upper_contact: Vec<u32>,
    /// The lower lip's contact row, from the right corner to the left.
    pub lower_contact: Vec<u32>,
    /// The mouth corners, left then right.
    pub corners: [u32; 2],
}

/// One eye's lids.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Eyelid {
    /// The upper lid's margin, node by node from the inner eye corner to the outer.
    pub upper_margin: Vec<u32>,
    /// The lower lid's margin, from the inner corner to the outer.
    pub lower_margin: Vec<u32>,
    /// Upper-lid nodes with how fully each follows the lid's closing (1 at the margin).
    pub upper: Vec<(u32, f32)>,
    /// Lower-lid nodes with how fully each follows (1 at the margin).
    pub lower: Vec<(u32, f32)>,
    /// Nodes of the socket behind the lids (around the eyeball).
    pub socket: Vec<u32>,
}

/// Labels of every skin node, and what the mandible carries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Regions {
    /// The region of each node.
    pub labels: Vec<Region>,
    /// How fully each node follows the mandible, 0 (not at all) to 1.
    pub mandible_weight: Vec<f32>,
    /// Where the lips meet.
    pub lips: Lips,
    /// The left eye's lids, then the right eye's.
    pub eyelids: [Eyelid; 2],
}

/// Skin nodes of the landmarks the regions are found from.
pub(crate) struct Marks<'a> {
    pub node: &'a BTreeMap<String, u32>,
    pub position: &'a BTreeMap<String, Vec3>,
}

impl Marks<'_> {
    fn node(&self, name: &str) -> Result<u32, FaceError> {
        self.node
            .get(name)
            .copied()
            .ok_or_else(|| FaceError::Geometry(format!("landmark `{name}` is missing")))
    }

    fn pos(&self, name: &str) -> Result<Vec3, FaceError> {
        self.position
            .get(name)
            .copied()
            .ok_or_else(|| FaceError::Geometry(format!("landmark `{name}` is missing")))
    }
}

/// A closed outline on the skin: two rows between the same two corner nodes.
struct Outline {
    first: Vec<u32>,
    second: Vec<u32>,
    /// Nodes cut off from the rest of the skin by the outline (the component(s) not holding
    /// the outside reference node).
    inside: Vec<u32>,
}

fn outline(
    skin: &Skin,
    from: u32,
    via_first: u32,
    via_second: u32,
    to: u32,
    outside_ref: u32,
    what: &str,
) -> Result<Outline, FaceError> {
    let n = skin.node_count();
    let bad = || {
        FaceError::Geometry(format!(
            "the {what} landmarks do not outline an opening of the skin"
        ))
    };
    let ends = [from, via_first, via_second, to];
    if (0..4).any(|i| (i + 1..4).any(|j| ends[i] == ends[j])) {
        return Err(FaceError::Geometry(format!(
            "the {what} landmarks must be four different points of the skin"
        )));
    }
    let free = vec![false; n];
    let mut first = skin
        .graph
        .shortest_path(from, via_first, &free)
        .ok_or_else(bad)?;
    let rest = skin
        .graph
        .shortest_path(via_first, to, &free)
        .ok_or_else(bad)?;
    first.extend_from_slice(&rest[1..]);
    let mut blocked = vec![false; n];
    for &v in &first[1..first.len() - 1] {
        blocked[v as usize] = true;
    }
    let mut second = skin
        .graph
        .shortest_path(from, via_second, &blocked)
        .ok_or_else(bad)?;
    for &v in &second {
        if v != from {
            blocked[v as usize] = true;
        }
    }
    blocked[to as usize] = false;
    let rest = skin
        .graph
        .shortest_path(via_second, to, &blocked)
        .ok_or_else(bad)?;
    second.extend_from_slice(&rest[1..]);
    let mut cut = vec![false; n];
    for &v in first.iter().chain(&second) {
        cut[v as usize] = true;
    }
    if cut[outside_ref as usize] {
        return Err(bad());
    }
    let (comp, _) = skin.graph.components(&cut);
    let outside = comp[outside_ref as usize];
    let inside: Vec<u32> = (0..n as u32)
        .filter(|&v| !cut[v as usize] && comp[v as usize] != outside)
        .collect();
    if inside.len() < 8 || inside.len() > n / 3 {
        return Err(bad());
    }
    Ok(Outline {
        first,
        second,
        inside,
    })
}

fn mask(n: usize, nodes: &[u32]) -> Vec<bool> {
    let mut m = vec![false; n];
    for &v in nodes {
        m[v as usize] = true;
    }
    m
}

/// Distances along the skin from the lips' contact rows (each never crossing the other row):
/// which side of the mouth a node is on.
struct LipSides {
    /// From the upper contact row.
    up: Vec<f32>,
    /// From the lower contact row.
    lo: Vec<f32>,
}

impl Regions {
    /// Finds the regions of `skin`. `eye_radius_m` is the left and right eyeball radius.
    pub(crate) fn find(
        skin: &Skin,
        marks: &Marks,
        anatomy: &Anatomy,
        scale: f32,
        eye_radius_m: [f32; 2],
    ) -> Result<Regions, FaceError> {
        let n = skin.node_count();
        let params = &anatomy.regions;
        let mouth = mouth_outline(skin, marks)?;
        let lids = eye_outlines(skin, marks)?;
        let (mut labels, blocked_socket) = label_openings(n, &mouth, &lids);
        let corners = [marks.node("mouth_corner_l")?, marks.node("mouth_corner_r")?];
        let upper_row = mouth.first;
        let lower_row = mouth.second;
        let sides = lip_sides(skin, &upper_row, &lower_row, corners);
        label_lips(skin, marks, params, scale, &sides, &mut labels)?;
        for &v in &upper_row {
            labels[v as usize] = Some(Region::UpperLip);
        }
        for &v in &lower_row {
            if !corners.contains(&v) {
                labels[v as usize] = Some(Region::LowerLip);
            }
        }
        let mut eyelids = Vec::new();
        for (o, s) in &lids {
            let lid = EyelidSearch {
                skin,
                params,
                centre: marks.pos(&format!("eye_center_{}", if *s == 0 { "l" } else { "r" }))?,
                radius_m: eye_radius_m[*s],
                blocked_socket: &blocked_socket,
            };
            eyelids.push(lid.find(o, *s, &mut labels));
        }
        let labels = label_by_seeds(skin, marks, params, labels)?;
        let mandible_weight =
            mandible_weights(skin, marks, anatomy, scale, &labels, &sides, corners)?;
        let [left, right]: [Eyelid; 2] = eyelids
            .try_into()
            .map_err(|_| FaceError::Geometry("expected two eyes".into()))?;
        Ok(Regions {
            labels,
            mandible_weight,
            lips: Lips {
                upper_contact: upper_row,
                lower_contact: lower_row,
                corners,
            },
            eyelids: [left, right],
        })
    }

    /// Nodes of a region.
    pub fn nodes(&self, region: Region) -> Vec<u32> {
        (0..self.labels.len() as u32)
            .filter(|&v| self.labels[v as usize] == region)
            .collect()
    }

    /// Whether a node rides on the mandible (its weight is at least one half).
    pub fn on_mandible(&self, node: u32) -> bool {
        self.mandible_weight
            .get(node as usize)
            .is_some_and(|&w| w >= 0.5)
    }
}
/// The mouth's outline: the upper contact row (corner to corner through upper_lip_mid), the
/// lower one, and the inside of the mouth they enclose.
fn mouth_outline(skin: &Skin, marks: &Marks) -> Result<Outline, FaceError> {
    let nose = marks.node("nose_tip")?;
    let corner_l = marks.node("mouth_corner_l")?;
    let corner_r = marks.node("mouth_corner_r")?;
    if marks.node("upper_lip_mid")? == marks.node("lower_lip_mid")? {
        return Err(FaceError::Geometry(
            "upper_lip_mid and lower_lip_mid are one point of the skin: lips that touch need \
             a `_WELD` vertex attribute saying which vertices are one point (see \
             assets/README.md), or must be parted slightly"
                .into(),
        ));
    }
    outline(
        skin,
        corner_r,
        marks.node("upper_lip_mid")?,
        marks.node("lower_lip_mid")?,
        corner_l,
        nose,
        "mouth (mouth_corner_l/_r, upper_lip_mid, lower_lip_mid)",
    )
}

/// Each eye's outline (upper and lower lid margins, the socket inside), with its side (0 left,
/// 1 right).
fn eye_outlines(skin: &Skin, marks: &Marks) -> Result<Vec<(Outline, usize)>, FaceError> {
    let nose = marks.node("nose_tip")?;
    let mut lids = Vec::new();
    for (side, s) in [("l", 0usize), ("r", 1usize)] {
        let o = outline(
            skin,
            marks.node(&format!("eye_corner_inner_{side}"))?,
            marks.node(&format!("upper_lid_{side}"))?,
            marks.node(&format!("lower_lid_{side}"))?,
            marks.node(&format!("eye_corner_outer_{side}"))?,
            nose,
            &format!("eye (eye_corner_inner_{side}, upper_lid_{side}, lower_lid_{side}, eye_corner_outer_{side})"),
        )?;
        lids.push((o, s));
    }
    Ok(lids)
}

/// The inside of the mouth and the eye sockets labelled; the sockets also returned as a mask.
fn label_openings(
    n: usize,
    mouth: &Outline,
    lids: &[(Outline, usize)],
) -> (Vec<Option<Region>>, Vec<bool>) {
    let mut labels: Vec<Option<Region>> = vec![None; n];
    for &v in &mouth.inside {
        labels[v as usize] = Some(Region::MouthInterior);
    }
    let mut blocked_socket = vec![false; n];
    for (o, s) in lids {
        let r = if *s == 0 {
            Region::EyeSocketL
        } else {
            Region::EyeSocketR
        };
        for &v in &o.inside {
            labels[v as usize] = Some(r);
            blocked_socket[v as usize] = true;
        }
    }
    (labels, blocked_socket)
}

/// Sides of the mouth: distances from each contact row, never crossing the other.
fn lip_sides(skin: &Skin, upper_row: &[u32], lower_row: &[u32], corners: [u32; 2]) -> LipSides {
    let n = skin.node_count();
    let mut not_upper = mask(n, lower_row);
    let mut not_lower = mask(n, upper_row);
    for c in corners {
        not_upper[c as usize] = false;
        not_lower[c as usize] = false;
    }
    let (up, _) = skin.graph.distances(upper_row, &not_upper);
    let (lo, _) = skin.graph.distances(lower_row, &not_lower);
    LipSides { up, lo }
}

/// The lips: nodes within reach of a contact row (a share of the distance to the subnasale or
/// the chin-lip fold), on its side, no wider than the mouth plus a margin.
fn label_lips(
    skin: &Skin,
    marks: &Marks,
    params: &RegionParams,
    scale: f32,
    sides: &LipSides,
    labels: &mut [Option<Region>],
) -> Result<(), FaceError> {
    let p = &skin.rest_positions;
    let (corner_l, corner_r) = (marks.node("mouth_corner_l")?, marks.node("mouth_corner_r")?);
    let lip_mid = marks.pos("upper_lip_mid")?;
    let up_reach = params.upper_lip_reach * lip_mid.distance(marks.pos("subnasale")?);
    let lo_reach = params.lower_lip_reach
        * marks
            .pos("lower_lip_mid")?
            .distance(marks.pos("chin_lip_fold")?);
    let half_width = 0.5 * (p[corner_l as usize].x - p[corner_r as usize].x).abs()
        + params.lip_beyond_corner_mm * 1e-3 * scale;
    let (d_up, d_lo) = (&sides.up, &sides.lo);
    for v in 0..skin.node_count() {
        if labels[v].is_some() || p[v].x.abs() > half_width {
            continue;
        }
        if d_up[v] < up_reach && d_up[v] <= d_lo[v] {
            labels[v] = Some(Region::UpperLip);
        } else if d_lo[v] < lo_reach && d_lo[v] < d_up[v] {
            labels[v] = Some(Region::LowerLip);
        }
    }
    // The lips' inner side at the corners: the part of the mouth's inside nearest where the
    // lips meet, near a corner.
    let inner = params.inner_lip_mm * 1e-3 * scale;
    let near_corner = params.inner_lip_corner_mm * 1e-3 * scale;
    let (cl, cr) = (p[corner_l as usize], p[corner_r as usize]);
    for v in 0..skin.node_count() {
        if labels[v] != Some(Region::MouthInterior)
            || d_up[v].min(d_lo[v]) >= inner
            || p[v].distance(cl).min(p[v].distance(cr)) >= near_corner
        {
            continue;
        }
        labels[v] = Some(if d_up[v] <= d_lo[v] {
            Region::UpperLip
        } else {
            Region::LowerLip
        });
    }
    Ok(())
}

/// What finding one eye's lids reads.
struct EyelidSearch<'a> {
    skin: &'a Skin,
    params: &'a RegionParams,
    /// The eyeball's centre and radius.
    centre: Vec3,
    radius_m: f32,
    /// Both eye sockets, which no lid distance crosses.
    blocked_socket: &'a [bool],
}

impl EyelidSearch<'_> {
    /// One eye's lids: nodes near the eyeball within reach of a margin (a share of the eye's
    /// radius), weighted by closeness to the margin; the margins themselves labelled last.
    fn find(&self, o: &Outline, s: usize, labels: &mut [Option<Region>]) -> Eyelid {
        let (skin, params) = (self.skin, self.params);
        let n = skin.node_count();
        let p = &skin.rest_positions;
        let r = self.radius_m;
        let (upper_region, lower_region) = if s == 0 {
            (Region::UpperLidL, Region::LowerLidL)
        } else {
            (Region::UpperLidR, Region::LowerLidR)
        };
        let ends = [o.first[0], o.first[o.first.len() - 1]];
        let mut not_upper = mask(n, &o.second);
        let mut not_lower = mask(n, &o.first);
        for e in ends {
            not_upper[e as usize] = false;
            not_lower[e as usize] = false;
        }
        for (v, b) in self.blocked_socket.iter().enumerate() {
            if *b {
                not_upper[v] = true;
                not_lower[v] = true;
            }
        }
        let (du, _) = skin.graph.distances(&o.first, &not_upper);
        let (dl, _) = skin.graph.distances(&o.second, &not_lower);
        let (ru, rl) = (params.upper_lid_reach * r, params.lower_lid_reach * r);
        let mut upper = Vec::new();
        let mut lower = Vec::new();
        for v in 0..n {
            let near = p[v].distance(self.centre) < params.lid_max_distance * r;
            let free = labels[v].is_none() || labels[v] == Some(upper_region);
            if !near || !free {
                continue;
            }
            if du[v] < ru && du[v] <= dl[v] {
                labels[v] = Some(upper_region);
                upper.push((v as u32, 1.0 - smoothstep(0.0, ru, du[v])));
            } else if dl[v] < rl && dl[v] < du[v] {
                labels[v] = Some(lower_region);
                lower.push((v as u32, 1.0 - smoothstep(0.0, rl, dl[v])));
            }
        }
        for &v in &o.first {
            labels[v as usize] = Some(upper_region);
        }
        for &v in &o.second {
            if !ends.contains(&v) {
                labels[v as usize] = Some(lower_region);
            }
        }
        Eyelid {
            upper_margin: o.first.clone(),
            lower_margin: o.second.clone(),
            upper,
            lower,
            socket: o.inside.clone(),
        }
    }
}

/// Everything not yet labelled: the region of the nearest seed along the surface (the
/// anatomy's seed landmarks, and the neck at the skin's open boundary).
fn label_by_seeds(
    skin: &Skin,
    marks: &Marks,
    params: &RegionParams,
    labels: Vec<Option<Region>>,
) -> Result<Vec<Region>, FaceError> {
    let mut seeds: Vec<u32> = Vec::new();
    let mut seed_region: BTreeMap<u32, Region> = BTreeMap::new();
    for (name, lms) in &params.seeds {
        let region = Region::from_name(name)
            .ok_or_else(|| FaceError::Geometry(format!("unknown region `{name}` in the seeds")))?;
        for lm in lms {
            let v = marks.node(lm)?;
            seeds.push(v);
            seed_region.insert(v, region);
        }
    }
    for &v in &skin.boundary {
        seeds.push(v);
        seed_region.insert(v, Region::Neck);
    }
    let special: Vec<bool> = labels.iter().map(|l| l.is_some()).collect();
    let (_, from) = skin.graph.distances(&seeds, &special);
    Ok(labels
        .into_iter()
        .enumerate()
        .map(|(v, l)| {
            l.or_else(|| seed_region.get(&from[v]).copied())
                .unwrap_or(Region::Scalp)
        })
        .collect())
}

/// The planes that bound what the mandible carries: the jaw line's (top of the head on its
/// positive side) and each ramus's (through the joint-gonion line, the chin in front).
struct MandibleFrame {
    menton: Vec3,
    joint: [Vec3; 2],
    hinge: Vec3,
    jaw_n: Vec3,
    ramus_n: [Vec3; 2],
    /// The angle about the hinge (sagittal plane, from +Z toward +Y) of the mouth corners.
    cut: f32,
}

impl MandibleFrame {
    fn new(marks: &Marks, skin: &Skin, corners: [u32; 2]) -> Result<Self, FaceError> {
        let p = &skin.rest_positions;
        let menton = marks.pos("menton")?;
        let gonion = [marks.pos("gonion_l")?, marks.pos("gonion_r")?];
        let joint = [marks.pos("jaw_joint_l")?, marks.pos("jaw_joint_r")?];
        let top = marks.pos("head_top")?;
        let chin = marks.pos("chin")?;
        let hinge = 0.5 * (joint[0] + joint[1]);
        let mut jaw_n = (gonion[0] - menton)
            .cross(gonion[1] - menton)
            .normalize_or_zero();
        if jaw_n.dot(top - menton) < 0.0 {
            jaw_n = -jaw_n;
        }
        let ramus = |s: usize| {
            let mut nrm = Vec3::X.cross(gonion[s] - joint[s]).normalize_or_zero();
            if nrm.dot(chin - joint[s]) < 0.0 {
                nrm = -nrm;
            }
            nrm
        };
        let mut frame = MandibleFrame {
            menton,
            joint,
            hinge,
            jaw_n,
            ramus_n: [ramus(0), ramus(1)],
            cut: 0.0,
        };
        frame.cut =
            0.5 * (frame.angle(p[corners[0] as usize]) + frame.angle(p[corners[1] as usize]));
        Ok(frame)
    }

    /// Angle about the hinge, in the sagittal plane, from straight ahead (+Z) toward +Y.
    fn angle(&self, q: Vec3) -> f32 {
        (q.y - self.hinge.y).atan2(q.z - self.hinge.z)
    }
}

/// The mandible's share of every node: near the mouth the lips' sides decide (easing to one
/// half at the corners); farther away, what lies below the plane through the hinge and the
/// mouth corners turns with the mandible; it fades below the jaw line and behind the rami;
/// never in the lids and sockets.
fn mandible_weights(
    skin: &Skin,
    marks: &Marks,
    anatomy: &Anatomy,
    scale: f32,
    labels: &[Region],
    sides: &LipSides,
    corners: [u32; 2],
) -> Result<Vec<f32>, FaceError> {
    let p = &skin.rest_positions;
    let mp = &anatomy.mandible;
    let mm = |x: f32| x * 1e-3 * scale;
    let f = MandibleFrame::new(marks, skin, corners)?;
    Ok((0..skin.node_count())
        .map(|v| {
            if matches!(
                labels[v],
                Region::EyeSocketL
                    | Region::EyeSocketR
                    | Region::UpperLidL
                    | Region::UpperLidR
                    | Region::LowerLidL
                    | Region::LowerLidR
            ) {
                return 0.0;
            }
            let q = p[v];
            let (du, dl) = (sides.up[v], sides.lo[v]);
            let by_side = if dl < du {
                0.5 + 0.5 * smoothstep(0.0, mm(mp.corner_band_mm), du)
            } else if du < dl {
                0.5 - 0.5 * smoothstep(0.0, mm(mp.corner_band_mm), dl)
            } else {
                0.5
            };
            let r = Vec2::new(q.y - f.hinge.y, q.z - f.hinge.z).length();
            let below = (f.cut - f.angle(q)) * r;
            let by_angle = smoothstep(0.0, mm(mp.cheek_band_mm), below);
            let near = 1.0 - smoothstep(mm(mp.mouth_near_mm), mm(mp.mouth_far_mm), du.min(dl));
            let mut w = near * by_side + (1.0 - near) * by_angle;
            let under = -(q - f.menton).dot(f.jaw_n);
            w *= 1.0 - smoothstep(0.0, mm(mp.neck_band_mm), under);
            let side = if q.x >= 0.0 { 0 } else { 1 };
            let behind = -(q - f.joint[side]).dot(f.ramus_n[side]);
            w *= 1.0 - smoothstep(0.0, mm(mp.back_band_mm), behind);
            w
        })
        .collect())
}
