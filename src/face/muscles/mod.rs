//! The facial muscles as geometry, after Kähler, Haber and Seidel (2001): linear and sheet
//! muscles as chains of segments from an origin on the bone to an insertion in the skin,
//! sphincters as closed loops around a centre, each with the skin it moves.
//!
//! The layout is data (`assets/head/muscles.toml`): every point is a weighted mean of
//! landmarks plus an offset in millimetres (scaled with the head), placed on a layer: `bone`
//! (the skull or mandible beneath the nearest skin point), `skin` (a fraction of the tissue
//! depth beneath the skin) or `free` (as given, for points deep in the head such as the back of
//! the orbit). The points in between follow the face: each is put back beneath the skin at a
//! depth blended between its ends. So the layout refits to any head with the same landmarks.
//! Left muscles are written once and mirrored to the right.
//!
//! A skin node's influence weight for a linear or sheet muscle is a raised cosine of its
//! distance from the nearest fibre, times a ramp along the fibre (nothing near the origin, full
//! at the insertion, fading past it), in the spirit of Waters' linear muscle (REFERENCE §9);
//! for a sphincter, the raised cosine of its distance from the loop. Each influence records the
//! fibre segment the node is coupled to.
//!
//! Main types: [`Muscle`], [`MuscleKind`], [`Fibre`], [`Influence`], and [`MuscleLayout`]
//! (the parsed file).
//!
//! Two files, one for each half of the work: `spec.rs` is the layout as the data file states
//! it ([`MuscleLayout`], [`MuscleSpec`], [`PointSpec`]: landmarks, offsets, layers, the
//! influence's parameters, and the mirroring of left muscles to the right); `fit.rs` places it
//! on a head (`Fit`: points put on the bone or beneath the skin, fibres and loops that follow
//! the face, and each muscle's influence on the skin).
//!
//! ```
//! use talking_head::controls::Control;
//! use talking_head::face::HeadModel;
//! let head = HeadModel::builtin().unwrap();
//! let zyg = head.muscle(Control::ZygomaticusMajorL).unwrap();
//! assert_eq!(zyg.fibres.len(), 1);
//! assert!(!zyg.influence.is_empty());
//! ```

mod fit;
mod spec;

pub(crate) use fit::{build, Fit};
pub use spec::{
    Defaults, Layer, MuscleLayout, MuscleSpec, PointOrLine, PointSpec, BUILTIN_MUSCLES,
};

use super::bones::Bone;
use crate::controls::Control;
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// The three kinds of muscle of Kähler et al.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuscleKind {
    /// One chain of segments from origin to insertion; contracts toward the origin.
    Linear,
    /// Parallel fibres side by side; contracts along them.
    Sheet,
    /// A closed loop; contracts toward its centre.
    Sphincter,
}

/// One fibre: a chain of points. Segment `i` runs from `points[i]` to `points[i + 1]`; a closed
/// fibre also has a segment from the last point back to the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fibre {
    /// Points along the fibre, head frame, metres. For linear and sheet muscles the first is
    /// the origin and the last the insertion.
    pub points: Vec<Vec3>,
    /// Whether the chain closes on itself (sphincters).
    pub closed: bool,
}

impl Fibre {
    /// Number of segments.
    pub fn segment_count(&self) -> usize {
        if self.closed {
            self.points.len()
        } else {
            self.points.len().saturating_sub(1)
        }
    }

    /// Segment `i` as its two end points.
    pub fn segment(&self, i: usize) -> (Vec3, Vec3) {
        let n = self.points.len();
        (self.points[i], self.points[(i + 1) % n])
    }

    /// Length of the chain, metres.
    pub fn length(&self) -> f32 {
        (0..self.segment_count())
            .map(|i| {
                let (a, b) = self.segment(i);
                a.distance(b)
            })
            .sum()
    }
}

/// How strongly a muscle moves one skin node, and where the node is coupled to it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Influence {
    /// The skin node.
    pub node: u32,
    /// Weight in (0, 1].
    pub weight: f32,
    /// The fibre the node is coupled to.
    pub fibre: u16,
    /// The segment of that fibre.
    pub segment: u16,
    /// Where along the segment (0 at its start, 1 at its end) the node's nearest point lies.
    pub t: f32,
}

/// One muscle of the inventory, as geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Muscle {
    /// Its control (a muscle of [`Control::muscles`]); serialised by name.
    #[serde(with = "control_by_name")]
    pub control: Control,
    /// Linear, sheet or sphincter.
    pub kind: MuscleKind,
    /// The bone the origins sit on (`None` for sphincters, which have no bony origin here).
    pub bone: Option<Bone>,
    /// The fibres.
    pub fibres: Vec<Fibre>,
    /// The point a sphincter contracts toward.
    pub centre: Option<Vec3>,
    /// Rest radius of the segments (their ellipsoids' short axes), metres.
    pub radius_m: f32,
    /// The skin it moves, by node.
    pub influence: Vec<Influence>,
}

/// Serde for a [`Control`] as its snake_case name.
mod control_by_name {
    use crate::controls::Control;
    use serde::{de, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(c: &Control, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(c.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Control, D::Error> {
        let name = String::deserialize(d)?;
        Control::from_name(&name)
            .ok_or_else(|| de::Error::custom(format!("unknown face control `{name}`")))
    }
}
