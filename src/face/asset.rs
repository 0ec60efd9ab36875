//! Reading a head asset: the named meshes of a glTF 2.0 file (`.glb`, or `.gltf` with its
//! buffers) and the landmarks file beside it.
//!
//! Main types: [`HeadAsset`] (every mesh the head needs, in the head frame, and the
//! landmarks), [`LandmarkFile`] (the TOML format of `landmarks.toml`) and [`Landmark`].
//! Everything a file lacks is collected and reported at once, in one [`FaceError::Incomplete`];
//! a file that is not glTF at all gives [`FaceError::Gltf`]. Nothing here panics on bad input:
//! accessor ranges and indices are checked before they are read.
//!
//! ```
//! use talking_head::face::asset::{HeadAsset, REQUIRED_MESHES};
//! let asset = HeadAsset::builtin().unwrap();
//! assert_eq!(REQUIRED_MESHES.len(), 6);
//! assert!(asset.mesh("skin").unwrap().triangles.len() > 8000);
//! assert!(asset.landmarks.contains_key("nose_tip"));
//! ```

use super::geometry::{vertex_normals, TriMesh};
use super::FaceError;
use glam::{Mat4, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The built-in head, compiled into the program.
pub const BUILTIN_GLB: &[u8] = include_bytes!("../../assets/head/head.glb");
/// The built-in head's landmarks.
pub const BUILTIN_LANDMARKS: &str = include_str!("../../assets/head/landmarks.toml");

/// Meshes every head must have.
pub const REQUIRED_MESHES: [&str; 6] = [
    "skin",
    "eye_l",
    "eye_r",
    "teeth_upper",
    "teeth_lower",
    "tongue",
];
/// Meshes a head may have; the model keeps them when present.
pub const OPTIONAL_MESHES: [&str; 2] = ["eyelashes_l", "eyelashes_r"];

/// Landmarks every head must have (the muscle layout and the tissue-depth table may name more;
/// the model checks those too).
pub const REQUIRED_LANDMARKS: [&str; 39] = [
    "mouth_corner_l",
    "mouth_corner_r",
    "upper_lip_mid",
    "lower_lip_mid",
    "brow_inner_l",
    "brow_inner_r",
    "brow_outer_l",
    "brow_outer_r",
    "upper_lid_l",
    "upper_lid_r",
    "lower_lid_l",
    "lower_lid_r",
    "eye_center_l",
    "eye_center_r",
    "nose_tip",
    "chin",
    "jaw_joint_l",
    "jaw_joint_r",
    "cheek_l",
    "cheek_r",
    "eye_corner_inner_l",
    "eye_corner_inner_r",
    "eye_corner_outer_l",
    "eye_corner_outer_r",
    "gonion_l",
    "gonion_r",
    "menton",
    "subnasale",
    "chin_lip_fold",
    "nasion",
    "supraglabella",
    "frontal_eminence_l",
    "frontal_eminence_r",
    "head_top",
    "head_pivot",
    "tongue_tip",
    "tongue_root",
    "alveolar_ridge",
    "palate",
];

/// Landmarks that must be vertices of the skin (the model finds the lips, lids and regions
/// from them on the mesh).
pub const SKIN_VERTEX_LANDMARKS: [&str; 15] = [
    "mouth_corner_l",
    "mouth_corner_r",
    "upper_lip_mid",
    "lower_lip_mid",
    "upper_lid_l",
    "upper_lid_r",
    "lower_lid_l",
    "lower_lid_r",
    "eye_corner_inner_l",
    "eye_corner_inner_r",
    "eye_corner_outer_l",
    "eye_corner_outer_r",
    "nose_tip",
    "chin",
    "head_top",
];

/// A vertex of a landmark further than this from its stated position is an error.
const LANDMARK_TOLERANCE_M: f32 = 0.0005;

/// One named point of the head.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    /// Position in the head frame, metres.
    pub position: Vec3,
    /// The mesh the point is a vertex of (`skin`, `tongue`, ...), if it is one.
    pub mesh: Option<String>,
    /// The vertex of that mesh, as stored in the glTF file.
    pub vertex: Option<u32>,
}

/// `landmarks.toml`: a version number and one `[landmark.NAME]` table per point.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkFile {
    /// Format version; 1.
    pub version: u32,
    /// The points by name.
    pub landmark: BTreeMap<String, LandmarkEntry>,
}

/// One entry of `landmarks.toml`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkEntry {
    /// Mesh the vertex belongs to (default `skin` when `vertex` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    /// Vertex index into that mesh, as stored in the glTF file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertex: Option<u32>,
    /// Position in metres, head frame.
    pub position_m: [f32; 3],
}

/// The meshes and landmarks of a head, read from files, before any anatomy is derived.
#[derive(Debug, Clone)]
pub struct HeadAsset {
    /// Where it came from (a path, or `built-in head`), for messages.
    pub source: String,
    /// Every mesh found, by name, in the head frame (node transforms applied).
    pub meshes: BTreeMap<String, TriMesh>,
    /// For meshes with a `_WELD` vertex attribute: its id per vertex. Vertices with the same id
    /// are one point of the surface (split only for their texture coordinates); without it,
    /// vertices at the same position are.
    pub welds: BTreeMap<String, Vec<u32>>,
    /// The landmarks.
    pub landmarks: BTreeMap<String, Landmark>,
}

impl HeadAsset {
    /// The head compiled into the program.
    pub fn builtin() -> Result<HeadAsset, FaceError> {
        HeadAsset::from_bytes(BUILTIN_GLB, None, BUILTIN_LANDMARKS, "built-in head")
    }

    /// Reads a glTF file and its landmarks. With `landmarks` `None`, the landmarks are read from
    /// `landmarks.toml` in the glTF file's folder.
    pub fn load(gltf_path: &Path, landmarks: Option<&Path>) -> Result<HeadAsset, FaceError> {
        let bytes = std::fs::read(gltf_path).map_err(|source| FaceError::Io {
            path: gltf_path.display().to_string(),
            source,
        })?;
        let lm_path = match landmarks {
            Some(p) => p.to_path_buf(),
            None => gltf_path
                .parent()
                .unwrap_or_else(|| Path::new("."))
                .join("landmarks.toml"),
        };
        let lm_text = std::fs::read_to_string(&lm_path).map_err(|source| FaceError::Io {
            path: lm_path.display().to_string(),
            source,
        })?;
        HeadAsset::from_bytes(
            &bytes,
            gltf_path.parent(),
            &lm_text,
            &gltf_path.display().to_string(),
        )
    }

    /// Reads a head from the bytes of a glTF file (external buffers are looked up in `base`)
    /// and the text of its landmarks file. `source` names it in messages.
    pub fn from_bytes(
        gltf_bytes: &[u8],
        base: Option<&Path>,
        landmarks_toml: &str,
        source: &str,
    ) -> Result<HeadAsset, FaceError> {
        let gltf = gltf::Gltf::from_slice(gltf_bytes).map_err(|e| FaceError::Gltf {
            source_name: source.to_string(),
            message: e.to_string(),
        })?;
        let buffers =
            gltf::import_buffers(&gltf.document, base, gltf.blob.clone()).map_err(|e| {
                FaceError::Gltf {
                    source_name: source.to_string(),
                    message: e.to_string(),
                }
            })?;
        let mut problems = Vec::new();
        let (meshes, welds) = read_meshes(&gltf.document, &buffers, &mut problems);
        for name in REQUIRED_MESHES {
            if !meshes.contains_key(name) {
                problems.push(format!("missing mesh `{name}`"));
            }
        }
        let landmarks = match toml::from_str::<LandmarkFile>(landmarks_toml) {
            Ok(file) => check_landmarks(file, &meshes, &mut problems),
            Err(e) => {
                problems.push(format!(
                    "the landmarks file is not valid: {}",
                    e.message().trim()
                ));
                BTreeMap::new()
            }
        };
        if !problems.is_empty() {
            return Err(FaceError::Incomplete {
                source_name: source.to_string(),
                problems,
            });
        }
        Ok(HeadAsset {
            source: source.to_string(),
            meshes,
            welds,
            landmarks,
        })
    }

    /// A mesh by name.
    pub fn mesh(&self, name: &str) -> Option<&TriMesh> {
        self.meshes.get(name)
    }
}

/// Checks the landmarks against the meshes: required names present, vertex indices in range
/// and at the stated positions, positions finite.
fn check_landmarks(
    file: LandmarkFile,
    meshes: &BTreeMap<String, TriMesh>,
    problems: &mut Vec<String>,
) -> BTreeMap<String, Landmark> {
    if file.version != 1 {
        problems.push(format!(
            "landmarks file version {} is not supported (expected 1)",
            file.version
        ));
    }
    let missing: Vec<&str> = REQUIRED_LANDMARKS
        .iter()
        .copied()
        .filter(|n| !file.landmark.contains_key(*n))
        .collect();
    if !missing.is_empty() {
        problems.push(format!("missing landmarks {}", quoted(&missing)));
    }
    let mut out = BTreeMap::new();
    for (name, entry) in file.landmark {
        let position = Vec3::from(entry.position_m);
        if !position.is_finite() {
            problems.push(format!(
                "landmark `{name}` has a position that is not finite"
            ));
            continue;
        }
        let mesh = match (&entry.mesh, entry.vertex) {
            (Some(m), _) => Some(m.clone()),
            (None, Some(_)) => Some("skin".to_string()),
            (None, None) => None,
        };
        if let (Some(m), Some(v)) = (&mesh, entry.vertex) {
            match meshes.get(m) {
                None if meshes.is_empty() => {}
                None => problems.push(format!(
                    "landmark `{name}` names mesh `{m}`, which the file lacks"
                )),
                Some(tm) => match tm.positions.get(v as usize) {
                    None => problems.push(format!(
                        "landmark `{name}` names vertex {v} of `{m}`, which has {} vertices",
                        tm.positions.len()
                    )),
                    Some(p) if p.distance(position) > LANDMARK_TOLERANCE_M => {
                        problems.push(format!(
                            "landmark `{name}` is {:.1} mm from vertex {v} of `{m}`",
                            p.distance(position) * 1000.0
                        ))
                    }
                    Some(_) => {}
                },
            }
        }
        if SKIN_VERTEX_LANDMARKS.contains(&name.as_str())
            && (mesh.as_deref() != Some("skin") || entry.vertex.is_none())
        {
            problems.push(format!("landmark `{name}` must be a vertex of the skin"));
        }
        out.insert(
            name,
            Landmark {
                position,
                mesh,
                vertex: entry.vertex,
            },
        );
    }
    out
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads every mesh that a node of the default scene (or of any scene, if there is none)
/// refers to, by the node's name or else the mesh's name, with the node's world transform
/// applied. Problems are collected.
fn read_meshes(
    doc: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    problems: &mut Vec<String>,
) -> (BTreeMap<String, TriMesh>, BTreeMap<String, Vec<u32>>) {
    let mut out = BTreeMap::new();
    let mut welds = BTreeMap::new();
    let mut visit: Vec<(gltf::Node, Mat4)> = Vec::new();
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => doc.nodes().collect(),
    };
    for n in roots {
        visit.push((n, Mat4::IDENTITY));
    }
    let mut seen = 0usize;
    while let Some((node, parent)) = visit.pop() {
        seen += 1;
        if seen > 100_000 {
            problems.push("the node hierarchy is too deep or cyclic".into());
            break;
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for child in node.children() {
            visit.push((child, world));
        }
        let Some(mesh) = node.mesh() else { continue };
        let name = node
            .name()
            .or_else(|| mesh.name())
            .unwrap_or_default()
            .to_string();
        if name.is_empty() || out.contains_key(&name) {
            continue;
        }
        match read_mesh(&mesh, buffers, world) {
            Ok((m, weld)) => {
                if let Some(w) = weld {
                    welds.insert(name.clone(), w);
                }
                out.insert(name, m);
            }
            Err(e) => problems.push(format!("mesh `{name}`: {e}")),
        }
    }
    (out, welds)
}

/// The weld attribute's name (`_WELD` in the file).
const WELD: &str = "WELD";

type ReadMesh = (TriMesh, Option<Vec<u32>>);

/// One mesh of the file: every primitive's triangles, in the head frame by `world`, with
/// their texture coordinates and weld ids when every primitive has them.
fn read_mesh(
    mesh: &gltf::Mesh,
    buffers: &[gltf::buffer::Data],
    world: Mat4,
) -> Result<ReadMesh, String> {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut uvs: Vec<Vec2> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut weld: Vec<u32> = Vec::new();
    let mut all_have_uvs = true;
    let mut all_have_weld = true;
    for prim in mesh.primitives() {
        if prim.mode() != gltf::mesh::Mode::Triangles {
            return Err(format!("primitive mode {:?} is not triangles", prim.mode()));
        }
        let base = positions.len() as u32;
        let p = primitive_positions(&prim, buffers, world)?;
        let n = p.len() as u32;
        positions.extend(p);
        match primitive_uvs(&prim, buffers, n as usize)? {
            Some(t) => uvs.extend(t),
            None => {
                all_have_uvs = false;
                uvs.extend(std::iter::repeat_n(Vec2::ZERO, n as usize));
            }
        }
        match primitive_weld_ids(&prim, buffers, n as usize)? {
            Some(ids) => {
                let base_id = weld.iter().max().map_or(0, |m| m + 1);
                weld.extend(ids.into_iter().map(|id| base_id + id));
            }
            None => {
                all_have_weld = false;
                weld.extend(std::iter::repeat_n(0, n as usize));
            }
        }
        let idx = primitive_indices(&prim, buffers, n)?;
        triangles.extend(
            idx.chunks_exact(3)
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    if positions.is_empty() || triangles.is_empty() {
        return Err("it has no triangles".into());
    }
    if all_have_weld {
        check_weld_positions(&positions, &weld)?;
    }
    let normals = vertex_normals(&positions, &triangles);
    Ok((
        TriMesh {
            positions,
            normals,
            uvs: if all_have_uvs { uvs } else { Vec::new() },
            triangles,
        },
        all_have_weld.then_some(weld),
    ))
}

/// A primitive's positions (32-bit floats, finite), moved by `world`.
fn primitive_positions(
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    world: Mat4,
) -> Result<Vec<Vec3>, String> {
    let pos_acc = prim
        .get(&gltf::Semantic::Positions)
        .ok_or("a primitive has no positions")?;
    check_accessor(&pos_acc, buffers, gltf::accessor::Dimensions::Vec3)?;
    if pos_acc.data_type() != gltf::accessor::DataType::F32 {
        return Err("its positions are not 32-bit floats".into());
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let p: Vec<Vec3> = reader
        .read_positions()
        .ok_or("its positions cannot be read")?
        .map(|p| world.transform_point3(Vec3::from(p)))
        .collect();
    if p.len() != pos_acc.count() {
        return Err("its positions are shorter than stated".into());
    }
    if let Some(bad) = p.iter().position(|q| !q.is_finite()) {
        return Err(format!("vertex {bad} is not a finite position"));
    }
    Ok(p)
}

/// A primitive's first texture coordinates, one per vertex, if it has them.
fn primitive_uvs(
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    n: usize,
) -> Result<Option<Vec<Vec2>>, String> {
    let Some(acc) = prim.get(&gltf::Semantic::TexCoords(0)) else {
        return Ok(None);
    };
    check_accessor(&acc, buffers, gltf::accessor::Dimensions::Vec2)?;
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let t: Vec<Vec2> = reader
        .read_tex_coords(0)
        .ok_or("its texture coordinates cannot be read")?
        .into_f32()
        .map(Vec2::from)
        .collect();
    if t.len() != n {
        return Err(format!("{} texture coordinates for {n} vertices", t.len()));
    }
    Ok(Some(t))
}

/// A primitive's `_WELD` ids (whole numbers below 2^24 stored as 32-bit floats), one per
/// vertex, if it has them.
fn primitive_weld_ids(
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    n: usize,
) -> Result<Option<Vec<u32>>, String> {
    let Some(acc) = prim.get(&gltf::Semantic::Extras(WELD.into())) else {
        return Ok(None);
    };
    check_accessor(&acc, buffers, gltf::accessor::Dimensions::Scalar)?;
    if acc.data_type() != gltf::accessor::DataType::F32 {
        return Err("its `_WELD` attribute is not 32-bit floats".into());
    }
    let ids: Vec<f32> =
        gltf::accessor::Iter::<f32>::new(acc, |b| buffers.get(b.index()).map(|d| &d.0[..]))
            .ok_or("its `_WELD` attribute cannot be read")?
            .collect();
    if ids.len() != n {
        return Err(format!("{} `_WELD` ids for {n} vertices", ids.len()));
    }
    ids.into_iter()
        .map(|id| {
            if (0.0..16_777_216.0).contains(&id) && id.fract() == 0.0 {
                Ok(id as u32)
            } else {
                Err(format!("`_WELD` id {id} is not a whole number below 2^24"))
            }
        })
        .collect::<Result<Vec<u32>, String>>()
        .map(Some)
}

/// A primitive's triangle indices (all vertices in order without them), checked to make
/// whole triangles of its `n` vertices.
fn primitive_indices(
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    n: u32,
) -> Result<Vec<u32>, String> {
    let idx: Vec<u32> = match prim.indices() {
        Some(acc) => {
            check_accessor(&acc, buffers, gltf::accessor::Dimensions::Scalar)?;
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let i: Vec<u32> = reader
                .read_indices()
                .ok_or("its indices cannot be read")?
                .into_u32()
                .collect();
            if i.len() != acc.count() {
                return Err("its indices are shorter than stated".into());
            }
            i
        }
        None => (0..n).collect(),
    };
    if idx.len() % 3 != 0 {
        return Err(format!(
            "{} indices is not a whole number of triangles",
            idx.len()
        ));
    }
    if let Some(&bad) = idx.iter().find(|&&i| i >= n) {
        return Err(format!("index {bad} is out of range for {n} vertices"));
    }
    Ok(idx)
}

/// Vertices sharing a weld id must be at one place.
fn check_weld_positions(positions: &[Vec3], weld: &[u32]) -> Result<(), String> {
    let mut at: BTreeMap<u32, Vec3> = BTreeMap::new();
    for (p, id) in positions.iter().zip(weld) {
        let first = *at.entry(*id).or_insert(*p);
        if first.distance(*p) > 1e-5 {
            return Err(format!(
                "its `_WELD` id {id} joins vertices {:.2} mm apart",
                first.distance(*p) * 1000.0
            ));
        }
    }
    Ok(())
}

/// Checks that an accessor can be read without running off its buffer.
fn check_accessor(
    acc: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    dims: gltf::accessor::Dimensions,
) -> Result<(), String> {
    if acc.dimensions() != dims {
        return Err(format!(
            "accessor {} has {:?} elements, expected {:?}",
            acc.index(),
            acc.dimensions(),
            dims
        ));
    }
    if acc.sparse().is_some() {
        return Err(format!(
            "accessor {} is sparse, which is not supported",
            acc.index()
        ));
    }
    let view = acc
        .view()
        .ok_or_else(|| format!("accessor {} has no buffer view", acc.index()))?;
    let buffer_len = buffers
        .get(view.buffer().index())
        .map(|d| d.0.len())
        .ok_or_else(|| format!("buffer {} is missing", view.buffer().index()))?;
    let size = acc.size();
    let stride = view.stride().unwrap_or(size);
    if acc.count() == 0 || size == 0 || stride < size {
        return Err(format!("accessor {} is empty or malformed", acc.index()));
    }
    let end = (acc.count() - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(size))
        .and_then(|x| x.checked_add(acc.offset()));
    let fits_view = end.is_some_and(|e| e <= view.length());
    let fits_buffer = view
        .offset()
        .checked_add(view.length())
        .is_some_and(|e| e <= buffer_len);
    if !fits_view || !fits_buffer {
        return Err(format!(
            "accessor {} runs past the end of its buffer",
            acc.index()
        ));
    }
    Ok(())
}
