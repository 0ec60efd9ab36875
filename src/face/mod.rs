//! The head model: an anatomical head made of skin, skull, mandible, eyes, teeth, tongue and
//! the muscles of the inventory, built from a glTF asset and its landmarks.
//!
//! The built-in head ([`HeadModel::builtin`]) is MakeHuman's CC0 "hm08" mesh
//! (`assets/head/`, imported by `tools/import_head.py`). Building the anatomy goes in layers:
//!
//! - [`asset`]: the named meshes of the glTF file and `landmarks.toml`, with every missing
//!   piece reported at once;
//! - [`skin`]: the skin welded into simulation nodes with edges and bending pairs;
//! - [`regions`]: the lips' contact rows, the eyelids and their margins, the eye sockets, the
//!   inside of the mouth, a region per node and the share of each node the mandible carries;
//! - [`bones`]: the anchor beneath every node at the forensic soft-tissue depth, and from them
//!   the skull and mandible surfaces and the hinge;
//! - [`muscles`]: every muscle of [`crate::controls::Control::muscles`] as fibres (chains of
//!   segments, or loops) with the skin it moves, from `assets/head/muscles.toml`;
//! - [`anatomy`]: the data behind the last three (`assets/head/anatomy.toml`) and the rigid
//!   motions of the jaw, eyes and head for the controls;
//! - [`geometry`]: meshes, ray casts, nearest points, winding numbers, surface paths;
//! - [`sim`]: the fixed-step (25 ms) mass-spring simulation of skin, muscles, jaw, lids:
//!   [`Simulator`], [`FaceState`].
//!
//! Frame: metres, +Y up, +Z out of the face, +X the head's own left, origin at the head's pivot.
//!
//! ```
//! use talking_head::controls::{Control, FaceControls};
//! use talking_head::face::HeadModel;
//! let head = HeadModel::builtin().unwrap();
//! // Opening the jaw moves the chin down, around the hinge through both jaw joints.
//! let chin = head.landmark("chin").unwrap();
//! let open = head.jaw_transform(&FaceControls::neutral().with(Control::JawOpen, 1.0));
//! assert!(open.transform_point3(chin).y < chin.y - 0.02);
//! ```

pub mod anatomy;
pub mod asset;
pub mod bones;
pub mod geometry;
pub mod model;
pub mod muscles;
pub mod obj;
pub mod regions;
pub mod response;
pub mod sim;
pub mod skin;

pub use anatomy::{Anatomy, Hinge, JointLimits};
pub use asset::{HeadAsset, Landmark};
pub use bones::{Bone, BoneMesh, Bones};
pub use geometry::TriMesh;
pub use model::{Eye, HeadModel, RigidPart, SkinAttached, Tongue};
pub use muscles::{Fibre, Influence, Muscle, MuscleKind};
pub use regions::{Eyelid, Lips, Region, Regions};
pub use sim::{FaceState, Simulator, StepReport};
pub use skin::Skin;

/// What can go wrong building a head.
#[derive(Debug, thiserror::Error)]
pub enum FaceError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The bytes are not a glTF file (truncated, corrupt, or something else).
    #[error("{source_name} is not a readable glTF file: {message}")]
    Gltf {
        /// The file.
        source_name: String,
        /// What the glTF reader said.
        message: String,
    },
    /// The file is glTF but lacks what a head needs; every problem is listed.
    #[error("{source_name} is incomplete: {}", .problems.join("; "))]
    Incomplete {
        /// The file.
        source_name: String,
        /// Missing meshes and landmarks, bad indices, ...
        problems: Vec<String>,
    },
    /// A data file is malformed, or the head's geometry does not fit it.
    #[error("{source_name}: {message}")]
    Data {
        /// The file.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// The geometry does not fit what the model needs (reported with the source by
    /// [`HeadModel`]).
    #[error("{0}")]
    Geometry(String),
}
