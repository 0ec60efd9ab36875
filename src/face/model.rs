//! [`HeadModel`]: the whole anatomical head, built from an asset (meshes and landmarks), the
//! anatomy file and the muscle layout.
//!
//! It holds the skin ([`Skin`]: render mesh, simulation nodes, edges), its regions and what the
//! mandible carries ([`Regions`]), the bones and the anchor beneath every skin node
//! ([`Bones`]), the eyes, teeth, tongue and eyelashes, every muscle of the inventory
//! ([`Muscle`]), the landmarks and the ranges of the jaw, eye and head controls. Everything is
//! in the head frame: metres, +Y up, +Z out of the face, +X the head's own left, the origin at
//! the head's pivot.
//!
//! ```
//! use talking_head::face::HeadModel;
//! let head = HeadModel::builtin().unwrap();
//! let eye = head.landmark("eye_center_l").unwrap();
//! let mouth = head.landmark("upper_lip_mid").unwrap();
//! assert!(eye.y > mouth.y && eye.x > 0.0);
//! assert_eq!(head.muscles.len(), 34);
//! ```

use super::anatomy::{Anatomy, Hinge, JointLimits};
use super::asset::{HeadAsset, Landmark};
use super::bones::{Bone, Bones};
use super::geometry::{bounds, Bvh, TriMesh};
use super::muscles::{self, Fit, Muscle, MuscleLayout};
use super::regions::{Marks, Region, Regions};
use super::skin::Skin;
use super::FaceError;
use crate::controls::{Control, FaceControls, Side};
use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// An eyeball.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Eye {
    /// The head's left or right eye.
    pub side: Side,
    /// Its surface at rest, looking along +Z.
    pub mesh: TriMesh,
    /// The point it rotates about (the `eye_center_*` landmark).
    pub centre: Vec3,
    /// Its radius (the median distance of its vertices from the centre), metres.
    pub radius_m: f32,
}

/// A rigid part of the head (the teeth): its surface at rest and the bone that carries it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidPart {
    /// Its mesh name in the asset.
    pub name: String,
    /// Its surface at rest, head frame (the asset's node transform already applied).
    pub mesh: TriMesh,
    /// The bone it moves with.
    pub bone: Bone,
    /// The asset's `_WELD` ids, one per vertex, where it has them: copies of a point with
    /// different ids keep their own normals (a crease such as the teeth's biting edge). Empty:
    /// vertices at the same place share their normals.
    #[serde(default)]
    pub weld: Vec<u32>,
}

/// The tongue: carried by the mandible, and bent by the tongue controls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tongue {
    /// Its surface at rest.
    pub mesh: TriMesh,
    /// Its root (the `tongue_root` landmark).
    pub root: Vec3,
    /// Its tip (the `tongue_tip` landmark).
    pub tip: Vec3,
    /// For each vertex, where it lies from root (0) to tip (1).
    pub along: Vec<f32>,
}

/// A part that follows the skin (the eyelashes): each vertex rides on its nearest skin node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkinAttached {
    /// Its mesh name in the asset.
    pub name: String,
    /// Its surface at rest.
    pub mesh: TriMesh,
    /// The skin node each vertex follows.
    pub node: Vec<u32>,
}

/// The anatomical head.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeadModel {
    /// Where the asset came from.
    pub source: String,
    /// The skin.
    pub skin: Skin,
    /// Regions, lips, lids and the mandible's share of each node.
    pub regions: Regions,
    /// Skull, mandible and the anchors beneath the skin.
    pub bones: Bones,
    /// The left eye, then the right eye.
    pub eyes: [Eye; 2],
    /// The upper teeth (on the skull).
    pub teeth_upper: RigidPart,
    /// The lower teeth (on the mandible).
    pub teeth_lower: RigidPart,
    /// The tongue.
    pub tongue: Tongue,
    /// Eyelashes, when the asset has them.
    pub eyelashes: Vec<SkinAttached>,
    /// Every muscle of the inventory, in inventory order.
    pub muscles: Vec<Muscle>,
    /// Landmarks by name.
    pub landmarks: BTreeMap<String, Landmark>,
    /// The skin node of every landmark (its vertex's node, or the node nearest to it).
    pub landmark_nodes: BTreeMap<String, u32>,
    /// Ranges of the jaw, eye and head controls.
    pub limits: JointLimits,
    /// This head's size relative to the reference head of the data files (eye distance ratio).
    pub scale: f32,
}

/// The skin node nearest to `p`: the nearest corner of the nearest skin triangle.
fn nearest_corner(skin: &Skin, bvh: &Bvh, p: Vec3) -> u32 {
    match bvh.nearest(p) {
        Some(near) => {
            let tri = skin.triangles[near.triangle as usize];
            let b = near.barycentric;
            if b.x >= b.y && b.x >= b.z {
                tri[0]
            } else if b.y >= b.z {
                tri[1]
            } else {
                tri[2]
            }
        }
        None => skin.nearest_node(p),
    }
}

impl HeadModel {
    /// The head compiled into the program, with the built-in anatomy and muscle layout.
    pub fn builtin() -> Result<HeadModel, FaceError> {
        HeadModel::from_asset(
            HeadAsset::builtin()?,
            &Anatomy::builtin()?,
            &MuscleLayout::builtin()?,
        )
    }

    /// Loads a user's head: a glTF file with the meshes `skin`, `eye_l`, `eye_r`,
    /// `teeth_upper`, `teeth_lower` and `tongue`, and `landmarks.toml` in the same folder. An
    /// `anatomy.toml` or `muscles.toml` there replaces the built-in one.
    pub fn load(path: &Path) -> Result<HeadModel, FaceError> {
        let asset = HeadAsset::load(path, None)?;
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        let read = |name: &str| -> Result<Option<(String, String)>, FaceError> {
            let p = dir.join(name);
            if !p.exists() {
                return Ok(None);
            }
            std::fs::read_to_string(&p)
                .map(|t| Some((t, p.display().to_string())))
                .map_err(|source| FaceError::Io {
                    path: p.display().to_string(),
                    source,
                })
        };
        let anatomy = match read("anatomy.toml")? {
            Some((t, src)) => Anatomy::from_toml(&t, &src)?,
            None => Anatomy::builtin()?,
        };
        let layout = match read("muscles.toml")? {
            Some((t, src)) => MuscleLayout::from_toml(&t, &src)?,
            None => MuscleLayout::builtin()?,
        };
        HeadModel::from_asset(asset, &anatomy, &layout)
    }

    /// Builds the anatomy of an asset.
    pub fn from_asset(
        asset: HeadAsset,
        anatomy: &Anatomy,
        layout: &MuscleLayout,
    ) -> Result<HeadModel, FaceError> {
        let source = asset.source.clone();
        let in_source = |e: FaceError| match e {
            FaceError::Geometry(m) => FaceError::Data {
                source_name: source.clone(),
                message: m,
            },
            other => other,
        };
        check_landmarks(&asset, anatomy, layout)?;

        let skin = Skin::new(
            asset_mesh(&asset, "skin")?,
            asset.welds.get("skin").map(Vec::as_slice),
        );
        let (landmark_nodes, positions) = landmark_table(&asset, &skin);
        let lm = |name: &str| landmark_position(&source, &positions, name);

        let eyes = [
            build_eye(&asset, &positions, Side::Left, "eye_l", "eye_center_l")?,
            build_eye(&asset, &positions, Side::Right, "eye_r", "eye_center_r")?,
        ];
        let scale = head_scale(&source, &eyes, anatomy)?;

        let marks = Marks {
            node: &landmark_nodes,
            position: &positions,
        };
        let regions = Regions::find(
            &skin,
            &marks,
            anatomy,
            scale,
            [eyes[0].radius_m, eyes[1].radius_m],
        )
        .map_err(in_source)?;
        let hinge = Hinge {
            left: lm("jaw_joint_l")?,
            right: lm("jaw_joint_r")?,
        };
        let bvh = Bvh::new(&skin.rest_positions, &skin.triangles);
        let bones = Bones::build(&skin, &bvh, &regions, anatomy, &landmark_nodes, hinge)
            .map_err(in_source)?;
        let muscles =
            fit_muscles(layout, &skin, &regions, &bones, &positions, scale).map_err(in_source)?;

        let tongue = build_tongue(&asset, &positions)?;
        let eyelashes = eyelashes(&asset, &skin, &bvh);

        Ok(HeadModel {
            source: source.clone(),
            teeth_upper: RigidPart {
                name: "teeth_upper".into(),
                mesh: asset_mesh(&asset, "teeth_upper")?,
                bone: Bone::Skull,
                weld: asset.welds.get("teeth_upper").cloned().unwrap_or_default(),
            },
            teeth_lower: RigidPart {
                name: "teeth_lower".into(),
                mesh: asset_mesh(&asset, "teeth_lower")?,
                bone: Bone::Mandible,
                weld: asset.welds.get("teeth_lower").cloned().unwrap_or_default(),
            },
            skin,
            regions,
            bones,
            eyes,
            tongue,
            eyelashes,
            muscles,
            landmarks: asset.landmarks,
            landmark_nodes,
            limits: anatomy.joints,
            scale,
        })
    }

    /// A landmark's rest position.
    pub fn landmark(&self, name: &str) -> Option<Vec3> {
        self.landmarks.get(name).map(|l| l.position)
    }

    /// The geometry of one muscle.
    pub fn muscle(&self, control: Control) -> Option<&Muscle> {
        self.muscles.iter().find(|m| m.control == control)
    }

    /// The mandible's hinge.
    pub fn hinge(&self) -> Hinge {
        self.bones.hinge
    }

    /// The mandible's rigid motion for the jaw controls.
    pub fn jaw_transform(&self, controls: &FaceControls) -> Affine3A {
        self.bones.hinge.jaw_transform(controls, &self.limits)
    }

    /// The gaze rotation of both eyes (about their centres) for the eye controls.
    pub fn eye_rotation(&self, controls: &FaceControls) -> Quat {
        self.limits.eye_rotation(controls)
    }

    /// The whole head's rigid motion (about the pivot, the frame's origin) for the head
    /// controls.
    pub fn head_transform(&self, controls: &FaceControls) -> Affine3A {
        let pivot = self.landmark("head_pivot").unwrap_or(Vec3::ZERO);
        Affine3A::from_translation(pivot)
            * Affine3A::from_quat(self.limits.head_rotation(controls))
            * Affine3A::from_translation(-pivot)
    }

    /// Smallest and largest corner of the box around the skin.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        bounds(&self.skin.rest_positions)
    }
}

/// Landmark positions by name.
type Positions = BTreeMap<String, Vec3>;

/// Everything the data files name must be there: the landmarks the anatomy and the muscle
/// layout use, all missing ones named in one error.
fn check_landmarks(
    asset: &HeadAsset,
    anatomy: &Anatomy,
    layout: &MuscleLayout,
) -> Result<(), FaceError> {
    let mut missing: Vec<String> = anatomy
        .landmark_names()
        .into_iter()
        .map(str::to_string)
        .chain(layout.landmark_names())
        .filter(|n| !asset.landmarks.contains_key(n))
        .collect();
    missing.sort();
    missing.dedup();
    if missing.is_empty() {
        return Ok(());
    }
    Err(FaceError::Incomplete {
        source_name: asset.source.clone(),
        problems: vec![format!(
            "missing landmarks {} (named by the anatomy and muscle files)",
            missing
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )],
    })
}

/// A mesh of the asset by name, or an error that names it.
fn asset_mesh(asset: &HeadAsset, name: &str) -> Result<TriMesh, FaceError> {
    asset
        .mesh(name)
        .cloned()
        .ok_or_else(|| FaceError::Incomplete {
            source_name: asset.source.clone(),
            problems: vec![format!("missing mesh `{name}`")],
        })
}

/// Every landmark's skin node (its vertex's node when it names a skin vertex, else the node
/// nearest to it) and its position.
fn landmark_table(asset: &HeadAsset, skin: &Skin) -> (BTreeMap<String, u32>, Positions) {
    let mut landmark_nodes = BTreeMap::new();
    let mut positions = BTreeMap::new();
    for (name, lm) in &asset.landmarks {
        let node = match (lm.mesh.as_deref(), lm.vertex) {
            (Some("skin"), Some(v)) => skin.vertex_node[v as usize],
            _ => skin.nearest_node(lm.position),
        };
        landmark_nodes.insert(name.clone(), node);
        positions.insert(name.clone(), lm.position);
    }
    (landmark_nodes, positions)
}

/// A landmark's position by name, or an error that names it.
fn landmark_position(source: &str, positions: &Positions, name: &str) -> Result<Vec3, FaceError> {
    positions
        .get(name)
        .copied()
        .ok_or_else(|| FaceError::Incomplete {
            source_name: source.to_string(),
            problems: vec![format!("missing landmark `{name}`")],
        })
}

/// An eye: its mesh, the landmark it turns about and its radius (the median distance of its
/// vertices from that centre).
fn build_eye(
    asset: &HeadAsset,
    positions: &Positions,
    side: Side,
    name: &str,
    centre_name: &str,
) -> Result<Eye, FaceError> {
    let mesh = asset_mesh(asset, name)?;
    let centre = landmark_position(&asset.source, positions, centre_name)?;
    let mut d: Vec<f32> = mesh.positions.iter().map(|p| p.distance(centre)).collect();
    d.sort_by(f32::total_cmp);
    let radius_m = d[d.len() / 2];
    Ok(Eye {
        side,
        mesh,
        centre,
        radius_m,
    })
}

/// The head's size relative to the reference head: the ratio of the eye distances. Eyes less
/// than 1 cm or more than 20 cm apart say the head is not in metres.
fn head_scale(source: &str, eyes: &[Eye; 2], anatomy: &Anatomy) -> Result<f32, FaceError> {
    let eye_distance = eyes[0].centre.distance(eyes[1].centre);
    if !(eye_distance > 0.01 && eye_distance < 0.2) {
        return Err(FaceError::Data {
            source_name: source.to_string(),
            message: format!(
                "the eye centres are {:.1} mm apart; is the head in metres?",
                eye_distance * 1000.0
            ),
        });
    }
    Ok(eye_distance / (anatomy.reference_eye_distance_mm * 1e-3))
}

/// Muscles are placed on the face's surface, not inside the mouth or the eye sockets (behind a
/// thin lip or lid, those can be nearer): the layout fitted to the skin's other triangles.
fn fit_muscles(
    layout: &MuscleLayout,
    skin: &Skin,
    regions: &Regions,
    bones: &Bones,
    positions: &Positions,
    scale: f32,
) -> Result<Vec<Muscle>, FaceError> {
    let surface: Vec<[u32; 3]> = skin
        .triangles
        .iter()
        .copied()
        .filter(|t| {
            t.iter().all(|&v| {
                !matches!(
                    regions.labels[v as usize],
                    Region::MouthInterior | Region::EyeSocketL | Region::EyeSocketR
                )
            })
        })
        .collect();
    let surface_bvh = Bvh::new(&skin.rest_positions, &surface);
    let fit = Fit {
        skin,
        regions,
        bones,
        landmarks: positions,
        scale,
        surface: &surface,
        bvh: &surface_bvh,
    };
    muscles::build(layout, &fit)
}

/// The tongue: its mesh, root and tip, and where each vertex lies between them.
fn build_tongue(asset: &HeadAsset, positions: &Positions) -> Result<Tongue, FaceError> {
    let tongue_mesh = asset_mesh(asset, "tongue")?;
    let lm = |name: &str| landmark_position(&asset.source, positions, name);
    let (root, tip) = (lm("tongue_root")?, lm("tongue_tip")?);
    let axis = tip - root;
    let along = tongue_mesh
        .positions
        .iter()
        .map(|p| ((*p - root).dot(axis) / axis.length_squared().max(1e-12)).clamp(0.0, 1.0))
        .collect();
    Ok(Tongue {
        mesh: tongue_mesh,
        root,
        tip,
        along,
    })
}

/// The asset's optional meshes (the eyelashes), each vertex riding on its nearest skin corner.
fn eyelashes(asset: &HeadAsset, skin: &Skin, bvh: &Bvh) -> Vec<SkinAttached> {
    super::asset::optional_meshes()
        .filter_map(|name| asset.mesh(name).map(|m| (name, m.clone())))
        .map(|(name, mesh)| SkinAttached {
            name: name.to_string(),
            node: mesh
                .positions
                .iter()
                .map(|p| nearest_corner(skin, bvh, *p))
                .collect(),
            mesh,
        })
        .collect()
}
