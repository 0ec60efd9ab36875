//! Skull and mandible, made from the skin by an inward offset with regional soft-tissue
//! depths.
//!
//! Every skin node gets an anchor: the point straight beneath it (against its outward normal)
//! at the local tissue depth. The depth is the forensic table of `anatomy.toml` (Rhine &
//! Campbell 1980) at its landmarks and an inverse-distance blend of the table between them;
//! inside the mouth it is the mucosa's thickness. Where the tissue is thinner than that (a ray
//! into the tissue meets the skin again: lips, ears, the nose's wings), the anchor stays inside
//! the tissue, short of the far surface. Nodes over bone (everything but lids, eye sockets and
//! lips, see [`Region::has_bone_beneath`]) carry the skull and mandible meshes: the skin's
//! triangles over such nodes, moved to the anchors, split into the two bones by the mandible
//! weight.
//!
//! Main types: [`Bones`] (anchors, depths, [`BoneMesh`] skull and mandible, [`Hinge`]),
//! [`Bone`], [`TissueCheck`].
//!
//! ```
//! use talking_head::face::HeadModel;
//! let head = HeadModel::builtin().unwrap();
//! let nasion = head.bones.tissue_checks.iter().find(|c| c.landmark == "nasion").unwrap();
//! assert!((nasion.depth_m * 1000.0 - 6.5).abs() < 0.01);
//! ```

use super::anatomy::{Anatomy, Hinge, Tissue};
use super::geometry::{Bvh, TriMesh};
use super::regions::{Region, Regions};
use super::skin::Skin;
use super::FaceError;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A bone of the head.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bone {
    /// The skull (cranium and upper jaw): fixed in the head frame.
    Skull,
    /// The mandible: rotates about the [`Hinge`].
    Mandible,
}

/// A bone's surface: a triangle mesh whose every vertex is the anchor of a skin node.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BoneMesh {
    /// The surface, head frame, metres.
    pub mesh: TriMesh,
    /// The skin node each vertex lies beneath.
    pub node: Vec<u32>,
}

/// The tissue depth reached at one landmark of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TissueCheck {
    /// The table's name of the point.
    pub name: String,
    /// The landmark it was placed at.
    pub landmark: String,
    /// The skin node of the landmark.
    pub node: u32,
    /// The table's depth, metres.
    pub table_m: f32,
    /// The depth of the anchor beneath the node, metres.
    pub depth_m: f32,
    /// Whether thin tissue limited the depth: here (the far surface is nearer than the table
    /// says) or close by (the depth may only rise so fast along the skin).
    pub thin: bool,
}

/// Skull, mandible and the anchors of the skin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bones {
    /// The point beneath each skin node (on the bone where there is bone).
    pub anchors: Vec<Vec3>,
    /// Distance from each node to its anchor, metres.
    pub depth_m: Vec<f32>,
    /// The table's (interpolated) depth at each node, before thin tissue limited it, metres.
    pub table_depth_m: Vec<f32>,
    /// Whether each node's anchor is on bone, and which.
    pub bone: Vec<Option<Bone>>,
    /// The skull's surface under the skin.
    pub skull: BoneMesh,
    /// The mandible's surface under the skin.
    pub mandible: BoneMesh,
    /// The mandible's hinge.
    pub hinge: Hinge,
    /// The depth reached at every landmark of the table.
    pub tissue_checks: Vec<TissueCheck>,
}

/// One table point placed at a landmark's node: (table name, landmark, node, depth in m).
type Placed = (String, String, u32, f32);
/// A depth of the table at a place: (position, depth in m).
type DepthSample = (Vec3, f32);

impl Bones {
    /// Builds the anchors and bones of `skin`.
    /// `bvh` is the hierarchy over the skin's triangles.
    pub(crate) fn build(
        skin: &Skin,
        bvh: &Bvh,
        regions: &Regions,
        anatomy: &Anatomy,
        landmark_nodes: &BTreeMap<String, u32>,
        hinge: Hinge,
    ) -> Result<Bones, FaceError> {
        let t = &anatomy.tissue;
        let (samples, placed) = table_samples(skin, t, landmark_nodes)?;
        let table_depth_m = table_depths(skin, regions, &samples, t);
        let limited = thin_tissue_limits(skin, bvh, &table_depth_m, t);
        let bone = bone_beneath(regions, skin.node_count());
        let depth_m = smooth_depths(skin, &limited, &bone, t);
        let anchors: Vec<Vec3> = (0..skin.node_count())
            .map(|v| skin.rest_positions[v] - skin.rest_normals[v] * depth_m[v])
            .collect();
        let depths = Depths {
            anchors: &anchors,
            depth_m: &depth_m,
            table_depth_m: &table_depth_m,
            bone: &bone,
        };
        let keep = bone_triangles(skin, bvh, &depths);
        let (skull, mandible) = split_bones(skin, &keep, &bone, &anchors);
        let tissue_checks = placed
            .into_iter()
            .map(|(name, landmark, node, table_m)| TissueCheck {
                name,
                landmark,
                node,
                table_m,
                depth_m: depth_m[node as usize],
                thin: depth_m[node as usize] < table_m - 1e-6,
            })
            .collect();
        Ok(Bones {
            anchors,
            depth_m,
            table_depth_m,
            bone,
            skull,
            mandible,
            hinge,
            tissue_checks,
        })
    }
}

/// What the bone triangles are judged by.
struct Depths<'a> {
    anchors: &'a [Vec3],
    depth_m: &'a [f32],
    table_depth_m: &'a [f32],
    bone: &'a [Option<Bone>],
}

/// The table's depths at the nodes of its landmarks.
fn table_samples(
    skin: &Skin,
    t: &Tissue,
    landmark_nodes: &BTreeMap<String, u32>,
) -> Result<(Vec<DepthSample>, Vec<Placed>), FaceError> {
    let p = &skin.rest_positions;
    let mut samples: Vec<DepthSample> = Vec::new();
    let mut placed: Vec<Placed> = Vec::new();
    for point in &t.point {
        for lm in &point.landmarks {
            let v = *landmark_nodes.get(lm).ok_or_else(|| {
                FaceError::Geometry(format!("tissue depth landmark `{lm}` is missing"))
            })?;
            let d = point.depth_mm * 1e-3;
            samples.push((p[v as usize], d));
            placed.push((point.name.clone(), lm.clone(), v, d));
        }
    }
    Ok((samples, placed))
}

/// The table blended to every node (the mucosa's thickness inside the mouth).
fn table_depths(skin: &Skin, regions: &Regions, samples: &[DepthSample], t: &Tissue) -> Vec<f32> {
    let interior = t.mouth_interior_mm * 1e-3;
    (0..skin.node_count())
        .map(|v| {
            if regions.labels[v] == Region::MouthInterior {
                return interior;
            }
            idw(samples, skin.rest_positions[v])
        })
        .collect()
}

/// Thin tissue: how far a ray into the tissue goes before it meets the skin again; the
/// depth stays short of that far surface (and whether it had to).
fn thin_tissue_limits(
    skin: &Skin,
    bvh: &Bvh,
    table_depth_m: &[f32],
    t: &Tissue,
) -> Vec<(f32, bool)> {
    let p = &skin.rest_positions;
    let nrm = &skin.rest_normals;
    let margin = t.far_surface_margin_mm * 1e-3;
    let min_frac = t.min_fraction_of_thickness;
    (0..skin.node_count())
        .map(|v| {
            let d = table_depth_m[v];
            let dir = -nrm[v];
            if dir == Vec3::ZERO {
                return (d, false);
            }
            let node = v as u32;
            // Only a far surface nearer than this can limit the depth (see `room`).
            let reach = (d + margin).min(d / min_frac.max(1e-3));
            let hit = bvh.first_hit_filtered(p[v], dir, reach, |tri| {
                !skin.triangles[tri as usize].contains(&node)
            });
            match hit {
                Some(h) => {
                    let room = (h.t - margin).max(min_frac * h.t);
                    if room < d {
                        (room, true)
                    } else {
                        (d, false)
                    }
                }
                None => (d, false),
            }
        })
        .collect()
}

/// Which bone lies beneath each node, if any.
fn bone_beneath(regions: &Regions, n: usize) -> Vec<Option<Bone>> {
    (0..n)
        .map(|v| {
            if !regions.labels[v].has_bone_beneath() {
                None
            } else if regions.on_mandible(v as u32) {
                Some(Bone::Mandible)
            } else {
                Some(Bone::Skull)
            }
        })
        .collect()
}

/// Over bone, the depth may rise by at most `max_depth_slope` per millimetre along the
/// skin, so that thin spots (the ear's tragus, the cheek over the mouth) pull their
/// surroundings up with them and the bone surface has no steps.
fn smooth_depths(
    skin: &Skin,
    limited: &[(f32, bool)],
    bone: &[Option<Bone>],
    t: &Tissue,
) -> Vec<f32> {
    let limited_depth: Vec<f32> = limited.iter().map(|l| l.0).collect();
    let no_bone: Vec<bool> = bone.iter().map(Option::is_none).collect();
    let smooth = skin
        .graph
        .limit_slope(&limited_depth, t.max_depth_slope, &no_bone);
    (0..skin.node_count())
        .map(|v| {
            if no_bone[v] {
                limited_depth[v]
            } else {
                smooth[v]
            }
        })
        .collect()
}

/// Which skin triangles, moved to their anchors, make bone. A bone triangle whose middle
/// falls outside the skin (it bridges a fold of the skin, as in the ear) is left out, so the
/// bone stays inside the skin everywhere. Only triangles where thin tissue limited a
/// corner's depth, or near the open neck, can. Their middles are tested with a short ray
/// outward: from inside the tissue it meets the skin from behind (the skin faces the way the
/// ray goes); otherwise, or when the ray meets nothing, a parity test on the skin closed at
/// the neck decides.
fn bone_triangles(skin: &Skin, bvh: &Bvh, d: &Depths) -> Vec<bool> {
    let n = skin.node_count();
    let mut near_edge = vec![false; n];
    for &v in &skin.boundary {
        for (u, _) in skin.graph.neighbors(v) {
            near_edge[u as usize] = true;
        }
        near_edge[v as usize] = true;
    }
    let risky = |v: u32| {
        let v = v as usize;
        near_edge[v] || d.depth_m[v] < d.table_depth_m[v] - 1e-6
    };
    let verdicts: Vec<Verdict> = skin
        .triangles
        .iter()
        .map(|tri| {
            if tri.iter().any(|&v| d.bone[v as usize].is_none()) {
                return Verdict::Drop;
            }
            if !tri.iter().any(|&v| risky(v)) {
                return Verdict::Keep;
            }
            outward_ray_check(skin, bvh, d, tri).into()
        })
        .collect();
    // The unsure ones, by parity.
    let mut solid: Option<Bvh> = None;
    verdicts
        .into_iter()
        .zip(&skin.triangles)
        .map(|(k, tri)| match k {
            Verdict::Keep => true,
            Verdict::Drop => false,
            Verdict::Test => {
                let solid = solid.get_or_insert_with(|| {
                    let (cp, ct) = skin.closed();
                    Bvh::new(&cp, &ct)
                });
                let c = tri.iter().map(|&v| d.anchors[v as usize]).sum::<Vec3>() / 3.0;
                solid.contains(c)
            }
        })
        .collect()
}

/// The quick test of a bone triangle's middle: a short ray outward meets the skin from
/// behind when the middle is inside the tissue.
fn outward_ray_check(skin: &Skin, bvh: &Bvh, d: &Depths, tri: &[u32; 3]) -> Check {
    let p = &skin.rest_positions;
    let nrm = &skin.rest_normals;
    let c = tri.iter().map(|&v| d.anchors[v as usize]).sum::<Vec3>() / 3.0;
    let out = tri
        .iter()
        .map(|&v| nrm[v as usize])
        .sum::<Vec3>()
        .normalize_or_zero();
    let reach = 2.0
        * tri
            .iter()
            .map(|&v| d.depth_m[v as usize])
            .fold(0.0, f32::max);
    match bvh.first_hit(c, out, reach) {
        Some(h) => {
            let [a, b2, c2] = skin.triangles[h.triangle as usize].map(|v| p[v as usize]);
            let facing = (b2 - a).cross(c2 - a).dot(out);
            if facing > 0.0 {
                Check::Inside
            } else {
                Check::Unsure
            }
        }
        None => Check::Unsure,
    }
}

/// The kept triangles split into skull and mandible: a triangle with two or more corners
/// on the mandible belongs to it.
fn split_bones(
    skin: &Skin,
    keep: &[bool],
    bone: &[Option<Bone>],
    anchors: &[Vec3],
) -> (BoneMesh, BoneMesh) {
    let mut skull = MeshBuilder::default();
    let mut mandible = MeshBuilder::default();
    for (tri, _) in skin.triangles.iter().zip(keep).filter(|(_, k)| **k) {
        let on_jaw = tri
            .iter()
            .filter(|&&v| bone[v as usize] == Some(Bone::Mandible))
            .count();
        let target = if on_jaw >= 2 {
            &mut mandible
        } else {
            &mut skull
        };
        target.push(*tri, anchors);
    }
    (skull.finish(), mandible.finish())
}

/// What the quick outward-ray test says of a bone triangle's middle.
enum Check {
    Inside,
    Unsure,
}

/// Whether a bone triangle is kept.
enum Verdict {
    Keep,
    Drop,
    Test,
}

impl From<Check> for Verdict {
    fn from(c: Check) -> Verdict {
        match c {
            Check::Inside => Verdict::Keep,
            Check::Unsure => Verdict::Test,
        }
    }
}

/// Inverse-distance weighting (power 3) of the table's samples; exact at a sample.
fn idw(samples: &[(Vec3, f32)], q: Vec3) -> f32 {
    let mut num = 0.0f64;
    let mut den = 0.0f64;
    for &(s, d) in samples {
        let r = s.distance(q) as f64;
        if r < 1e-7 {
            return d;
        }
        let w = 1.0 / (r * r * r);
        num += w * d as f64;
        den += w;
    }
    if den > 0.0 {
        (num / den) as f32
    } else {
        0.0
    }
}

#[derive(Default)]
struct MeshBuilder {
    index: BTreeMap<u32, u32>,
    positions: Vec<Vec3>,
    node: Vec<u32>,
    triangles: Vec<[u32; 3]>,
}

impl MeshBuilder {
    fn push(&mut self, tri: [u32; 3], anchors: &[Vec3]) {
        let t = tri.map(|v| {
            *self.index.entry(v).or_insert_with(|| {
                self.positions.push(anchors[v as usize]);
                self.node.push(v);
                (self.positions.len() - 1) as u32
            })
        });
        self.triangles.push(t);
    }

    fn finish(self) -> BoneMesh {
        BoneMesh {
            mesh: TriMesh::from_triangles(self.positions, self.triangles),
            node: self.node,
        }
    }
}
