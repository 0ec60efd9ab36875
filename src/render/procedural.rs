//! A procedural stand-in head for tests and benchmarks (a test fixture, feature `test-support`): a shaped ellipsoid skin with nose,
//! brow ridge, lips, chin and eye sockets, two eyeballs, upper and lower teeth, a tongue, a
//! skull split into cranium and mandible, and a few muscles.
//!
//! It carries the same landmarks as the real asset, so everything placed by landmarks (the skin
//! texture, the inner-mouth shading, camera framing) works on it too. [`ProceduralPose`]
//! deforms it the way a simulation would (lids, smile, brows), which lets the tests check that
//! lids close over the eyes and that expressions change the right part of the picture.
//!
//! ```
//! use talking_head::render::{procedural_head, ProceduralPose};
//! let head = procedural_head();
//! let skin = head.skin().unwrap();
//! let closed = ProceduralPose { lid_close: [1.0, 1.0], ..Default::default() }.frame();
//! assert_eq!(closed.skin_positions.len(), skin.positions.len());
//! ```

use super::scene::{Attachment, FrameState, HeadMesh, Material, MeshPart, MuscleStrand};
use crate::curves::smoothstep;
use glam::{Vec2, Vec3};
use std::collections::BTreeMap;
use std::f32::consts::{PI, TAU};

/// Rows (pole to pole) and columns (around) of the skin grid.
const ROWS: usize = 96;
const COLS: usize = 128;

/// Semi-axes of the skull-shaped ellipsoid, metres.
const HEAD_AXES: Vec3 = Vec3::new(0.075, 0.115, 0.094);
const HEAD_CENTER: Vec3 = Vec3::new(0.0, 0.02, 0.0);
const EYE_RADIUS: f32 = 0.012;
const EYE_Y: f32 = 0.03;
const EYE_X: f32 = 0.032;
const EYE_Z: f32 = 0.066;
const LIP_Y: f32 = -0.043;
const MOUTH_HALF_WIDTH: f32 = 0.024;

/// How the stand-in face is deformed, as a simulation would deform the real one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProceduralPose {
    /// Lid closure, left and right (0 open, 1 closed).
    pub lid_close: [f32; 2],
    /// Mouth corners pulled up and back (0 rest, 1 full smile).
    pub smile: f32,
    /// Brows raised (0 rest, 1 fully raised).
    pub brow_raise: f32,
}

impl ProceduralPose {
    /// The frame state of this pose: deformed skin, everything else at rest.
    pub fn frame(&self) -> FrameState {
        let mut f = FrameState::rest();
        f.skin_positions = grid_dirs().map(|d| skin_point(d, self)).collect();
        f
    }
}

fn grid_dirs() -> impl Iterator<Item = Vec3> {
    (0..=ROWS).flat_map(|i| {
        (0..=COLS).map(move |j| {
            let theta = PI * i as f32 / ROWS as f32;
            let phi = TAU * j as f32 / COLS as f32;
            // phi = 0 looks forward (+Z); +X is the head's left.
            Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            )
        })
    })
}

fn gauss(x: f32, s: f32) -> f32 {
    (-(x / s) * (x / s)).exp()
}

/// The skin point in direction `d` from the head centre, deformed by `pose`.
fn skin_point(d: Vec3, pose: &ProceduralPose) -> Vec3 {
    let mut p = HEAD_CENTER + d * HEAD_AXES;
    if p.z <= 0.0 {
        return p;
    }
    let (x, y) = (p.x, p.y);
    let front = smoothstep(0.0, 0.05, p.z);
    // Nose: rises from the bridge to the tip, falls quickly under it.
    let along = if y > -0.012 {
        smoothstep(0.03, -0.012, y)
    } else {
        smoothstep(-0.024, -0.012, y)
    };
    let nose = 0.019 * along * gauss(x, 0.008 + 0.004 * smoothstep(-0.005, -0.02, y));
    // Brow ridge, cheeks, lips, chin.
    let brow = 0.004 * gauss(y - 0.046, 0.007) * smoothstep(0.065, 0.03, x.abs());
    let cheeks = 0.005 * gauss(x.abs() - 0.04, 0.015) * gauss(y + 0.01, 0.015);
    let lip_width = smoothstep(MOUTH_HALF_WIDTH + 0.004, MOUTH_HALF_WIDTH - 0.006, x.abs());
    let lips = lip_width
        * (0.0055 * gauss(y - LIP_Y - 0.005, 0.004) + 0.006 * gauss(y - LIP_Y + 0.006, 0.0045)
            - 0.003 * gauss(y - LIP_Y, 0.0012));
    let chin = 0.005 * gauss(y + 0.082, 0.01) * gauss(x, 0.02);
    p.z += front * (nose + brow + cheeks + lips + chin);

    // Eye sockets: the skin sinks behind the front of the eyeball inside an almond opening
    // whose height shrinks as the lid closes; closed, the lid lies over the eye.
    for (side, sx) in [(0usize, 1.0f32), (1, -1.0)] {
        let dx = x - sx * EYE_X;
        let dy = y - EYE_Y;
        let open = (1.0 - pose.lid_close[side].clamp(0.0, 1.0)) * 0.0052;
        let half_h = open.max(1e-5);
        let e = (dx / 0.0135).powi(2) + (dy / half_h).powi(2);
        let r = (dx * dx + dy * dy).sqrt();
        // Inside the opening the skin lies behind the front of the eyeball ...
        let socket = EYE_Z + 0.004;
        // ... around it the lids hug the eyeball, and further out the face sinks toward it.
        let lid_r = EYE_RADIUS + 0.0018;
        let lid = if r < lid_r {
            EYE_Z + (lid_r * lid_r - r * r).sqrt()
        } else {
            f32::MIN
        };
        let sink = 0.007 * (1.0 - smoothstep(0.008, 0.024, r));
        let outside = lid.max(p.z - sink);
        p.z = socket + (outside - socket) * smoothstep(1.0, 2.4, e);
    }

    // Expressions, as displacements.
    if pose.smile != 0.0 {
        let corner = gauss(x.abs() - MOUTH_HALF_WIDTH, 0.012) * gauss(y - LIP_Y, 0.012);
        p += pose.smile * corner * Vec3::new(0.004 * x.signum(), 0.006, -0.003);
    }
    if pose.brow_raise != 0.0 {
        let brows = gauss(y - 0.05, 0.012) * smoothstep(0.07, 0.02, x.abs());
        p.y += pose.brow_raise * brows * 0.008;
    }
    p
}

fn grid_mesh(rows: usize, cols: usize, point: impl Fn(usize, usize) -> Vec3) -> MeshPart {
    let mut positions = Vec::with_capacity((rows + 1) * (cols + 1));
    let mut uvs = Vec::with_capacity(positions.capacity());
    for i in 0..=rows {
        for j in 0..=cols {
            positions.push(point(i, j));
            uvs.push(Vec2::new(j as f32 / cols as f32, i as f32 / rows as f32));
        }
    }
    let mut indices = Vec::with_capacity(rows * cols * 6);
    let w = (cols + 1) as u32;
    for i in 0..rows as u32 {
        for j in 0..cols as u32 {
            let a = i * w + j;
            let b = a + w;
            // Counter-clockwise seen from outside (rows go down, columns go toward +X at the
            // front).
            indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    MeshPart {
        name: String::new(),
        material: Material::Skin,
        attachment: Attachment::Skin,
        positions,
        uvs,
        indices,
        pivot: None,
        weld: Vec::new(),
    }
}

fn sphere(name: &str, center: Vec3, radii: Vec3, rows: usize, cols: usize) -> MeshPart {
    let mut m = grid_mesh(rows, cols, |i, j| {
        let theta = PI * i as f32 / rows as f32;
        let phi = TAU * j as f32 / cols as f32;
        center
            + Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ) * radii
    });
    m.name = name.to_string();
    m
}

/// A dental arch: a thick horseshoe band centred on `center`, opening backward.
fn arch(
    name: &str,
    center: Vec3,
    radius: f32,
    y0: f32,
    y1: f32,
    attachment: Attachment,
) -> MeshPart {
    let segs = 40usize;
    let half = 75f32.to_radians();
    let depth = 0.007;
    let ring = |k: usize| -> [Vec3; 4] {
        let a = -half + 2.0 * half * k as f32 / segs as f32;
        let dir = Vec3::new(a.sin(), 0.0, a.cos());
        let outer = center + dir * radius;
        let inner = center + dir * (radius - depth);
        [
            Vec3::new(outer.x, y1, outer.z),
            Vec3::new(outer.x, y0, outer.z),
            Vec3::new(inner.x, y0, inner.z),
            Vec3::new(inner.x, y1, inner.z),
        ]
    };
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for k in 0..=segs {
        for (c, p) in ring(k).into_iter().enumerate() {
            positions.push(p);
            uvs.push(Vec2::new(k as f32 / segs as f32, c as f32 / 4.0));
        }
    }
    let mut indices = Vec::new();
    for k in 0..segs as u32 {
        for c in 0..4u32 {
            let a = k * 4 + c;
            let b = k * 4 + (c + 1) % 4;
            let (a2, b2) = (a + 4, b + 4);
            indices.extend_from_slice(&[a, a2, b, b, a2, b2]);
        }
    }
    // Close the two ends.
    let last = segs as u32 * 4;
    indices.extend_from_slice(&[
        0,
        1,
        2,
        0,
        2,
        3,
        last,
        last + 2,
        last + 1,
        last,
        last + 3,
        last + 2,
    ]);
    MeshPart {
        name: name.to_string(),
        material: Material::Teeth,
        attachment,
        positions,
        uvs,
        indices,
        pivot: None,
        weld: Vec::new(),
    }
}

/// The stand-in head at rest.
pub fn procedural_head() -> HeadMesh {
    let rest = ProceduralPose::default();
    let dirs: Vec<Vec3> = grid_dirs().collect();
    let mut skin = grid_mesh(ROWS, COLS, |i, j| {
        skin_point(dirs[i * (COLS + 1) + j], &rest)
    });
    skin.name = "skin".into();

    let mut parts = vec![skin];
    for (name, sx, att) in [
        ("eye_l", 1.0f32, Attachment::EyeLeft),
        ("eye_r", -1.0, Attachment::EyeRight),
    ] {
        let mut eye = sphere(
            name,
            Vec3::new(sx * EYE_X, EYE_Y, EYE_Z),
            Vec3::splat(EYE_RADIUS),
            32,
            48,
        );
        eye.material = Material::Eye;
        eye.attachment = att;
        parts.push(eye);
    }
    let arch_center = Vec3::new(0.0, 0.0, 0.052);
    parts.push(arch(
        "teeth_upper",
        arch_center,
        0.026,
        LIP_Y + 0.0005,
        LIP_Y + 0.0095,
        Attachment::Head,
    ));
    parts.push(arch(
        "teeth_lower",
        arch_center - Vec3::Z * 0.002,
        0.0245,
        LIP_Y - 0.009,
        LIP_Y - 0.0005,
        Attachment::Jaw,
    ));
    let mut tongue = sphere(
        "tongue",
        Vec3::new(0.0, LIP_Y - 0.007, 0.05),
        Vec3::new(0.019, 0.006, 0.026),
        16,
        24,
    );
    tongue.material = Material::Tongue;
    tongue.attachment = Attachment::Tongue;
    parts.push(tongue);

    // Skull: the ellipsoid shrunk by the soft tissue, split at the mouth into cranium and
    // mandible.
    let mut bone = sphere(
        "skull",
        HEAD_CENTER - Vec3::Z * 0.004,
        HEAD_AXES - Vec3::splat(0.007),
        48,
        64,
    );
    bone.material = Material::Bone;
    bone.attachment = Attachment::Head;
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    for t in bone.indices.chunks_exact(3) {
        let cy = (bone.positions[t[0] as usize].y
            + bone.positions[t[1] as usize].y
            + bone.positions[t[2] as usize].y)
            / 3.0;
        if cy > LIP_Y - 0.005 {
            &mut upper
        } else {
            &mut lower
        }
        .extend_from_slice(t);
    }
    let mut mandible = bone.clone();
    mandible.name = "mandible".into();
    mandible.attachment = Attachment::Jaw;
    mandible.indices = lower;
    bone.indices = upper;
    parts.push(bone);
    parts.push(mandible);

    let landmarks = landmarks(&parts[0].positions);
    HeadMesh { parts, landmarks }
}

/// The skin vertex nearest to (x, y) on the front of the face.
fn front_point(skin: &[Vec3], x: f32, y: f32) -> Vec3 {
    skin.iter()
        .filter(|p| p.z > 0.0)
        .min_by(|a, b| {
            let da = (a.x - x).powi(2) + (a.y - y).powi(2);
            let db = (b.x - x).powi(2) + (b.y - y).powi(2);
            da.total_cmp(&db)
        })
        .copied()
        .unwrap_or(Vec3::new(x, y, 0.0))
}

fn landmarks(skin: &[Vec3]) -> BTreeMap<String, Vec3> {
    let mut m = BTreeMap::new();
    let mut put = |name: &str, p: Vec3| {
        m.insert(name.to_string(), p);
    };
    for (s, sx) in [("l", 1.0f32), ("r", -1.0)] {
        put(
            &format!("eye_center_{s}"),
            Vec3::new(sx * EYE_X, EYE_Y, EYE_Z),
        );
        put(
            &format!("brow_inner_{s}"),
            front_point(skin, sx * 0.014, 0.047),
        );
        put(
            &format!("brow_outer_{s}"),
            front_point(skin, sx * 0.052, 0.046),
        );
        put(
            &format!("upper_lid_{s}"),
            front_point(skin, sx * EYE_X, EYE_Y + 0.006),
        );
        put(
            &format!("lower_lid_{s}"),
            front_point(skin, sx * EYE_X, EYE_Y - 0.006),
        );
        put(&format!("cheek_{s}"), front_point(skin, sx * 0.042, -0.012));
        put(
            &format!("mouth_corner_{s}"),
            front_point(skin, sx * MOUTH_HALF_WIDTH, LIP_Y),
        );
        put(&format!("jaw_joint_{s}"), Vec3::new(sx * 0.06, 0.0, -0.01));
    }
    put("upper_lip_mid", front_point(skin, 0.0, LIP_Y));
    put("lower_lip_mid", front_point(skin, 0.0, LIP_Y));
    put("nose_tip", front_point(skin, 0.0, -0.012));
    put("chin", front_point(skin, 0.0, -0.085));
    m
}

/// Muscles of the stand-in head for the muscle view: zygomatic major, frontalis and corrugator
/// on each side and the orbicularis oris ring, with contractions `[zygomatic, frontalis,
/// corrugator, orbicularis oris]`.
pub fn procedural_muscles(head: &HeadMesh, contraction: [f32; 4]) -> Vec<MuscleStrand> {
    let lm = |n: &str| head.landmark(n).unwrap_or(Vec3::ZERO);
    let inward = |p: Vec3| p - Vec3::Z * 0.004;
    let mut out = Vec::new();
    for s in ["l", "r"] {
        let sx = if s == "l" { 1.0 } else { -1.0 };
        let corner = lm(&format!("mouth_corner_{s}"));
        let origin = Vec3::new(sx * 0.058, 0.005, 0.05);
        out.push(MuscleStrand {
            points: (0..=6)
                .map(|k| inward(origin.lerp(corner, k as f32 / 6.0)))
                .collect(),
            radius_m: 0.003,
            contraction: contraction[0],
        });
        let brow = lm(&format!("brow_inner_{s}")).lerp(lm(&format!("brow_outer_{s}")), 0.4);
        out.push(MuscleStrand {
            points: (0..=6)
                .map(|k| {
                    let t = k as f32 / 6.0;
                    let p = Vec3::new(brow.x, brow.y + 0.05 * (1.0 - t), 0.0);
                    inward(front_point(
                        &head.skin().map(|m| m.positions.clone()).unwrap_or_default(),
                        p.x,
                        p.y,
                    ))
                })
                .collect(),
            radius_m: 0.004,
            contraction: contraction[1],
        });
        out.push(MuscleStrand {
            points: vec![
                inward(lm(&format!("brow_inner_{s}")) - Vec3::new(sx * 0.008, 0.004, 0.0)),
                inward(lm(&format!("brow_inner_{s}")) + Vec3::new(sx * 0.014, 0.002, -0.002)),
            ],
            radius_m: 0.0025,
            contraction: contraction[2],
        });
    }
    let c = lm("upper_lip_mid");
    out.push(MuscleStrand {
        points: (0..=24)
            .map(|k| {
                let a = TAU * k as f32 / 24.0;
                inward(c + Vec3::new(0.028 * a.cos(), 0.011 * a.sin(), -0.006 * a.cos().abs()))
            })
            .collect(),
        radius_m: 0.003,
        contraction: contraction[3],
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stand_in_head_is_valid_and_face_shaped() {
        let head = procedural_head();
        head.validate().expect("valid");
        let lm = |n: &str| head.landmark(n).expect(n);
        assert!(lm("eye_center_l").y > lm("upper_lip_mid").y);
        assert!(lm("eye_center_l").x > 0.0 && lm("eye_center_r").x < 0.0);
        assert!(lm("nose_tip").z > lm("upper_lip_mid").z);
        let h = head.skin().expect("skin").bounds().size().y;
        assert!((0.2..0.26).contains(&h), "height {h}");
    }

    #[test]
    fn an_open_eye_shows_through_the_skin_and_a_closed_one_does_not() {
        let rest = ProceduralPose::default().frame();
        let closed = ProceduralPose {
            lid_close: [1.0, 1.0],
            ..Default::default()
        }
        .frame();
        let eye_front = EYE_Z + EYE_RADIUS;
        let near_eye =
            |p: &&Vec3| (p.x - EYE_X).abs() < 0.002 && (p.y - EYE_Y).abs() < 0.002 && p.z > 0.0;
        let open_z = rest
            .skin_positions
            .iter()
            .filter(near_eye)
            .map(|p| p.z)
            .fold(f32::MIN, f32::max);
        let closed_z = closed
            .skin_positions
            .iter()
            .filter(near_eye)
            .map(|p| p.z)
            .fold(f32::MIN, f32::max);
        assert!(open_z < eye_front - 0.003, "open lid at {open_z}");
        assert!(closed_z > eye_front, "closed lid at {closed_z}");
    }
}
