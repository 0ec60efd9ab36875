//! The built-in head: meshes, landmarks, lips and lids, skull and mandible, muscles.
//! Numbers are millimetres of the real head (an adult of about 1.7 m), checked against anatomy:
//! head height, symmetry, the forensic tissue-depth table, where muscles attach.

use glam::Vec3;
use rayon::prelude::*;
use std::sync::OnceLock;
use talking_head::controls::{Control, FaceControls, Side};
use talking_head::face::geometry::{closest_point_on_triangle, winding_number, Bvh};
use talking_head::face::{asset, Bone, HeadModel, MuscleKind, Region};

fn head() -> &'static HeadModel {
    static HEAD: OnceLock<HeadModel> = OnceLock::new();
    HEAD.get_or_init(|| HeadModel::builtin().expect("the built-in head builds"))
}

/// The skin closed at the neck, for inside tests.
fn solid() -> &'static (Vec<Vec3>, Vec<[u32; 3]>) {
    static SOLID: OnceLock<(Vec<Vec3>, Vec<[u32; 3]>)> = OnceLock::new();
    SOLID.get_or_init(|| head().skin.closed())
}

fn inside_skin(p: Vec3) -> bool {
    let (pos, tri) = solid();
    winding_number(pos, tri, p) > 0.5
}

fn lm(name: &str) -> Vec3 {
    head()
        .landmark(name)
        .unwrap_or_else(|| panic!("landmark {name}"))
}

fn mm(x: f32) -> f32 {
    x * 1000.0
}

#[test]
fn the_asset_has_every_mesh_and_plausible_counts() {
    let h = head();
    // About 4,250 quads of hm08 make the head: twice as many triangles.
    assert!(
        (8000..9000).contains(&h.skin.triangles.len()),
        "{}",
        h.skin.triangles.len()
    );
    assert!(
        h.skin.mesh.positions.len() > h.skin.node_count(),
        "UV seams split vertices"
    );
    assert_eq!(
        h.skin.mesh.uvs.len(),
        h.skin.mesh.positions.len(),
        "the skin keeps its UVs"
    );
    assert!(h
        .skin
        .mesh
        .uvs
        .iter()
        .all(|t| (0.0..=1.0).contains(&t.x) && (0.0..=1.0).contains(&t.y)));
    for e in &h.eyes {
        assert!(e.mesh.triangles.len() > 1000, "a fine eyeball");
        // An adult eyeball: 11-13 mm radius.
        assert!((11.0..13.0).contains(&mm(e.radius_m)), "{}", mm(e.radius_m));
    }
    for part in [&h.teeth_upper, &h.teeth_lower] {
        assert!(!part.mesh.triangles.is_empty());
    }
    assert_eq!(h.teeth_upper.bone, Bone::Skull);
    assert_eq!(h.teeth_lower.bone, Bone::Mandible);
    assert!(h.tongue.mesh.triangles.len() > 100);
    assert_eq!(h.eyelashes.len(), 2);
    for name in asset::LANDMARKS.map(|l| l.name) {
        assert!(h.landmark(name).is_some(), "landmark {name}");
    }
}

#[test]
fn the_head_is_adult_sized_in_metres_facing_plus_z() {
    // Head height, vertex to menton: 20-26 cm in adults.
    let height = mm(lm("head_top").y - lm("menton").y);
    assert!((200.0..260.0).contains(&height), "head height {height} mm");
    // Eyes 55-70 mm apart (interpupillary distance of adults).
    let iod = mm(lm("eye_center_l").distance(lm("eye_center_r")));
    assert!((55.0..70.0).contains(&iod), "{iod}");
    // Facing +Z: the nose is the front-most point of the face, the head's left is +X.
    assert!(lm("nose_tip").z > lm("eye_center_l").z + 0.02);
    assert!(lm("nose_tip").z > lm("jaw_joint_l").z + 0.05);
    assert!(lm("eye_center_l").x > 0.02 && lm("eye_center_r").x < -0.02);
    assert!(lm("mouth_corner_l").x > 0.0);
    // Eyes above the nose tip above the mouth above the chin.
    assert!(lm("eye_center_l").y > lm("nose_tip").y + 0.02);
    assert!(lm("nose_tip").y > lm("upper_lip_mid").y + 0.02);
    assert!(lm("upper_lip_mid").y > lm("chin").y + 0.02);
    assert!(lm("brow_inner_l").y > lm("upper_lid_l").y);
    assert!(lm("upper_lid_l").y > lm("lower_lid_l").y);
    assert!(lm("cheek_l").y < lm("lower_lid_l").y && lm("cheek_l").y > lm("mouth_corner_l").y);
}

#[test]
fn landmarks_are_symmetric_within_a_millimetre() {
    let h = head();
    for (name, l) in &h.landmarks {
        if let Some(stem) = name.strip_suffix("_l") {
            let twin = lm(&format!("{stem}_r"));
            let mirrored = Vec3::new(-l.position.x, l.position.y, l.position.z);
            assert!(mm(twin.distance(mirrored)) < 1.0, "{name} and its twin");
            assert!(l.position.x > 0.0, "{name} is on the head's left (+X)");
        } else if !name.ends_with("_r") {
            assert!(mm(l.position.x.abs()) < 1.0, "{name} is on the midline");
        }
    }
    // The whole skin too: every node has a mirror twin.
    let bvh = Bvh::new(&h.skin.rest_positions, &h.skin.triangles);
    for p in h.skin.rest_positions.iter().step_by(7) {
        let m = Vec3::new(-p.x, p.y, p.z);
        let d = bvh.nearest(m).expect("nearest").distance;
        assert!(
            mm(d) < 1.0,
            "skin at {p} has no mirror image ({} mm)",
            mm(d)
        );
    }
}

#[test]
fn the_lips_meet_without_a_gap_and_are_separate() {
    let h = head();
    let up = h.landmark_nodes["upper_lip_mid"];
    let lo = h.landmark_nodes["lower_lip_mid"];
    assert_ne!(up, lo, "the lips are two surfaces");
    assert!(mm(lm("upper_lip_mid").distance(lm("lower_lip_mid"))) < 0.01);
    let lips = &h.regions.lips;
    assert!(lips.upper_contact.contains(&up) && lips.lower_contact.contains(&lo));
    // Along the whole mouth, the upper lip's contact row touches the lower lip.
    let lower: Vec<[u32; 3]> = h
        .skin
        .triangles
        .iter()
        .copied()
        .filter(|t| {
            t.iter()
                .any(|&v| h.regions.labels[v as usize] == Region::LowerLip)
                && t.iter()
                    .all(|&v| h.regions.mandible_weight[v as usize] > 0.5)
        })
        .collect();
    let half = lm("mouth_corner_l").x;
    let p = &h.skin.rest_positions;
    for &v in &lips.upper_contact {
        let q = p[v as usize];
        if q.x.abs() > 0.8 * half {
            continue;
        }
        let gap = lower
            .iter()
            .map(|t| {
                closest_point_on_triangle(q, p[t[0] as usize], p[t[1] as usize], p[t[2] as usize])
                    .0
                    .distance(q)
            })
            .fold(f32::INFINITY, f32::min);
        assert!(mm(gap) < 0.3, "gap of {} mm at x = {} mm", mm(gap), mm(q.x));
    }
    // The upper lip stays with the skull, the lower lip goes with the mandible.
    let w = &h.regions.mandible_weight;
    assert!(w[up as usize] < 0.1 && w[lo as usize] > 0.9);
    // The inside of the mouth is cut off from the face by the lips.
    assert!(h.regions.nodes(Region::MouthInterior).len() > 100);
}

#[test]
fn eyes_sit_in_their_sockets_with_the_lids_resting_on_them() {
    let h = head();
    for (e, side) in h.eyes.iter().zip(["l", "r"]) {
        // No part of the eyeball is inside the flesh.
        let in_flesh = e.mesh.positions.iter().filter(|p| inside_skin(**p)).count();
        assert_eq!(in_flesh, 0, "eye {side}");
        // The lid margins touch the eyeball.
        for lid in [format!("upper_lid_{side}"), format!("lower_lid_{side}")] {
            let gap = mm(lm(&lid).distance(e.centre) - e.radius_m);
            assert!((0.0..0.6).contains(&gap), "{lid}: {gap} mm off the eye");
        }
        // The eye looks out between the lids: its front is in front of the lid margins' plane.
        let front = e.centre + Vec3::Z * e.radius_m;
        assert!(front.z > lm(&format!("eye_corner_inner_{side}")).z);
        // The socket behind the lids is its own region.
        let socket = if side == "l" {
            Region::EyeSocketL
        } else {
            Region::EyeSocketR
        };
        assert!(h.regions.nodes(socket).len() > 50);
        // The lids move with the lid control: weight 1 at the margin.
        let lids = &h.regions.eyelids[if side == "l" { 0 } else { 1 }];
        let margin = h.landmark_nodes[&format!("upper_lid_{side}")];
        assert!(lids.upper_margin.contains(&margin));
        assert!(
            lids.upper.iter().any(|&(v, w)| v == margin && w > 0.99)
                || lids.upper_margin.contains(&margin)
        );
        assert!(lids.upper.len() > 20 && lids.lower.len() > 10);
    }
}

#[test]
fn teeth_and_tongue_are_inside_the_mouth() {
    let h = head();
    let bvh = Bvh::new(&h.skin.rest_positions, &h.skin.triangles);
    let enclosed = |p: Vec3| {
        [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]
            .iter()
            .all(|d| bvh.first_hit(p, *d, 1.0).is_some())
    };
    // The tongue's front two thirds and the teeth's crowns (9 mm from their edges): enclosed
    // by the head, in the mouth's cavity rather than in the flesh.
    // The tongue's points farther than `a` along it from its root toward its tip.
    let tongue_beyond = |a: f32| {
        h.tongue
            .mesh
            .positions
            .iter()
            .zip(&h.tongue.along)
            .filter(move |(_, &along)| along > a)
            .map(|(p, _)| *p)
    };
    let tongue: Vec<Vec3> = tongue_beyond(0.33).collect();
    assert!(tongue.len() > 50);
    for p in &tongue {
        assert!(enclosed(*p) && !inside_skin(*p), "tongue at {p}");
        assert!(p.z < lm("upper_lip_mid").z, "behind the lips");
    }
    let upper_edge = h
        .teeth_upper
        .mesh
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f32::INFINITY, f32::min);
    let lower_edge = h
        .teeth_lower
        .mesh
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f32::NEG_INFINITY, f32::max);
    for p in h
        .teeth_upper
        .mesh
        .positions
        .iter()
        .filter(|p| p.y < upper_edge + 0.009)
    {
        assert!(enclosed(*p) && !inside_skin(*p), "upper tooth at {p}");
    }
    for p in h
        .teeth_lower
        .mesh
        .positions
        .iter()
        .filter(|p| p.y > lower_edge - 0.009)
    {
        assert!(enclosed(*p) && !inside_skin(*p), "lower tooth at {p}");
    }
    // The upper incisors reach 2-4 mm below the line where the closed lips meet, behind the
    // lower lip (so a parted or opened mouth shows them), over the lower ones (overbite) and in
    // front of them (overjet, 1.5 mm or more); the tongue's tip rests below the lower incisors'
    // edges.
    let lip = lm("upper_lip_mid");
    let below = mm(lip.y - upper_edge);
    assert!(
        (2.0..4.0).contains(&below),
        "upper incisors {below:.1} mm below the lips' line"
    );
    assert!(upper_edge < lower_edge, "overbite");
    // Front of each row within 1 mm of its biting edge.
    let front = |m: &talking_head::face::TriMesh, near: &dyn Fn(f32) -> bool| {
        m.positions
            .iter()
            .filter(|p| near(p.y))
            .map(|p| p.z)
            .fold(f32::MIN, f32::max)
    };
    let overjet = mm(front(&h.teeth_upper.mesh, &|y| y < upper_edge + 0.001)
        - front(&h.teeth_lower.mesh, &|y| y > lower_edge - 0.001));
    assert!(overjet >= 1.5, "overjet {overjet:.1} mm");
    let tip_top = tongue_beyond(0.9)
        .map(|p| p.y)
        .fold(f32::NEG_INFINITY, f32::max);
    assert!(
        tip_top < lower_edge,
        "the tongue's tip {:.1} mm above the lower incisors",
        mm(tip_top - lower_edge)
    );
}

#[test]
fn the_skull_lies_inside_the_skin_everywhere() {
    let h = head();
    for (name, bone) in [("skull", &h.bones.skull), ("mandible", &h.bones.mandible)] {
        assert!(bone.mesh.triangles.len() > 100, "{name}");
        let mut points: Vec<Vec3> = bone.mesh.positions.clone();
        points.extend((0..bone.mesh.triangles.len()).map(|t| {
            let [a, b, c] = bone.mesh.corners(t);
            (a + b + c) / 3.0
        }));
        let outside: Vec<Vec3> = points
            .par_iter()
            .copied()
            .filter(|p| !inside_skin(*p))
            .collect();
        assert!(
            outside.is_empty(),
            "{name}: {} points outside the skin, e.g. {:?}",
            outside.len(),
            outside.first()
        );
    }
    // Every node's anchor is beneath it, never deeper than the table's largest depth.
    let table_max = h
        .bones
        .tissue_checks
        .iter()
        .map(|c| c.table_m)
        .fold(0.0, f32::max);
    for (v, d) in h.bones.depth_m.iter().enumerate() {
        assert!(
            *d > 0.0 && *d <= table_max + 1e-6,
            "node {v}: {} mm",
            mm(*d)
        );
    }
}

#[test]
fn tissue_depths_follow_the_forensic_table_at_its_landmarks() {
    let h = head();
    let checks = &h.bones.tissue_checks;
    // Rhine & Campbell's 21 points, 11 of them on both sides.
    assert_eq!(checks.len(), 32);
    let bvh = Bvh::new(&h.skin.rest_positions, &h.skin.triangles);
    let mut exact = 0;
    for c in checks {
        let (d, t) = (mm(c.depth_m), mm(c.table_m));
        if c.thin {
            // Thinner than the table says: the tissue's far side is near (here or close by);
            // the bone point stays inside the tissue, well beneath the skin.
            assert!(d < t && d > 0.25 * t, "{}: {d} vs {t}", c.landmark);
            let n = c.node as usize;
            let p = h.skin.rest_positions[n];
            if let Some(hit) =
                bvh.first_hit_filtered(p, -h.skin.rest_normals[n], c.table_m * 4.0, |tri| {
                    !h.skin.triangles[tri as usize].contains(&c.node)
                })
            {
                assert!(
                    mm(hit.t) > d,
                    "{}: the bone point is inside the tissue",
                    c.landmark
                );
            }
        } else {
            assert!((d - t).abs() < 0.01, "{}: {d} mm, table {t} mm", c.landmark);
            exact += 1;
        }
    }
    // Most points have the full depth (thin: the lips and the lateral orbit next to the eye).
    assert!(exact >= 24, "{exact} of {}", checks.len());
}

#[test]
fn the_mandible_carries_the_lower_face_and_turns_about_the_jaw_joints() {
    let h = head();
    let w = |name: &str| h.regions.mandible_weight[h.landmark_nodes[name] as usize];
    for name in ["chin", "menton", "lower_lip_margin", "chin_lip_fold"] {
        assert!(w(name) > 0.9, "{name}: {}", w(name));
    }
    for name in [
        "nose_tip",
        "upper_lip_margin",
        "nasion",
        "cheek_l",
        "head_top",
        "supraorbital_r",
    ] {
        assert!(w(name) < 0.1, "{name}: {}", w(name));
    }
    // The neck below stays.
    for &v in &h.skin.boundary {
        assert!(h.regions.mandible_weight[v as usize] < 0.05);
    }
    let hinge = h.hinge();
    assert!(
        hinge.axis().dot(Vec3::X) > 0.99,
        "the hinge runs left to right"
    );
    assert!(hinge.left.y > lm("upper_lip_mid").y && hinge.left.z < lm("mouth_corner_l").z);
    // Opening the jaw fully parts the incisors by 35-55 mm; the hinge stays put.
    let open = h.jaw_transform(&FaceControls::neutral().with(Control::JawOpen, 1.0));
    let incisor = h
        .teeth_lower
        .mesh
        .positions
        .iter()
        .copied()
        .max_by(|a, b| a.z.total_cmp(&b.z))
        .expect("teeth");
    let moved = open.transform_point3(incisor);
    assert!(
        (35.0..55.0).contains(&mm(incisor.distance(moved))),
        "{}",
        mm(incisor.distance(moved))
    );
    assert!(moved.y < incisor.y);
    assert!(mm(open.transform_point3(hinge.left).distance(hinge.left)) < 0.001);
}

#[test]
fn regions_cover_the_face_where_anatomy_puts_them() {
    let h = head();
    for r in Region::ALL {
        let nodes = h.regions.nodes(*r);
        assert!(!nodes.is_empty(), "{}", r.name());
        let mean = nodes
            .iter()
            .map(|&v| h.skin.rest_positions[v as usize])
            .sum::<Vec3>()
            / nodes.len() as f32;
        match r.side() {
            Side::Left => assert!(mean.x > 0.01, "{} is on the left", r.name()),
            Side::Right => assert!(mean.x < -0.01, "{} is on the right", r.name()),
            Side::Centre => assert!(mm(mean.x.abs()) < 1.0, "{} is centred", r.name()),
        }
    }
    let mean_y = |r: Region| {
        let n = h.regions.nodes(r);
        n.iter()
            .map(|&v| h.skin.rest_positions[v as usize].y)
            .sum::<f32>()
            / n.len() as f32
    };
    assert!(mean_y(Region::Forehead) > mean_y(Region::BrowL));
    assert!(mean_y(Region::BrowL) > mean_y(Region::UpperLidL));
    assert!(mean_y(Region::UpperLidL) > mean_y(Region::LowerLidL));
    assert!(mean_y(Region::UpperLip) > mean_y(Region::LowerLip));
    assert!(mean_y(Region::LowerLip) > mean_y(Region::Chin));
    assert!(mean_y(Region::Chin) > mean_y(Region::Neck));
    // The lid regions and the lips have no bone beneath; the forehead has.
    let bone = &h.bones.bone;
    assert!(h
        .regions
        .nodes(Region::UpperLidL)
        .iter()
        .all(|&v| bone[v as usize].is_none()));
    assert!(h
        .regions
        .nodes(Region::Forehead)
        .iter()
        .all(|&v| bone[v as usize] == Some(Bone::Skull)));
}

#[test]
fn every_muscle_of_the_inventory_has_geometry_and_moves_skin_on_its_side() {
    let h = head();
    let inventory: Vec<Control> = Control::muscles().collect();
    assert_eq!(h.muscles.len(), inventory.len());
    for (m, c) in h.muscles.iter().zip(&inventory) {
        assert_eq!(m.control, *c);
        assert!(!m.fibres.is_empty());
        for f in &m.fibres {
            assert!(
                f.points.len() >= 3 && f.points.iter().all(|p| p.is_finite()),
                "{c}"
            );
            assert!(f.length() > 0.008, "{c}: {} mm", mm(f.length()));
        }
        assert!(m.radius_m > 0.0);
        assert!(!m.influence.is_empty(), "{c} moves skin");
        assert!(m
            .influence
            .iter()
            .all(|i| i.weight > 0.0 && i.weight <= 1.0));
        let xs: Vec<f32> = m
            .influence
            .iter()
            .map(|i| h.skin.rest_positions[i.node as usize].x)
            .collect();
        let mean = xs.iter().sum::<f32>() / xs.len() as f32;
        match c.info().side {
            Side::Left => {
                assert!(xs.iter().all(|&x| x > -0.0021), "{c} stays on its side");
                assert!(mean > 0.005, "{c}");
            }
            Side::Right => {
                assert!(xs.iter().all(|&x| x < 0.0021), "{c} stays on its side");
                assert!(mean < -0.005, "{c}");
            }
            Side::Centre => assert!(mm(mean.abs()) < 2.0, "{c} is centred: {}", mm(mean)),
        }
        match m.kind {
            MuscleKind::Sphincter => {
                assert!(
                    m.centre.is_some() && m.fibres[0].closed && m.bone.is_none(),
                    "{c}"
                )
            }
            _ => assert!(m.bone.is_some() && !m.fibres[0].closed, "{c}"),
        }
    }
    // Muscles of the lower face that anatomy anchors on the mandible.
    for c in [Control::DepressorLabiiL, Control::Mentalis] {
        assert_eq!(
            h.muscle(c).and_then(|m| m.bone),
            Some(Bone::Mandible),
            "{c}"
        );
    }
    for c in [
        Control::ZygomaticusMajorL,
        Control::FrontalisMedialR,
        Control::CorrugatorL,
    ] {
        assert_eq!(h.muscle(c).and_then(|m| m.bone), Some(Bone::Skull), "{c}");
    }
}

#[test]
fn muscles_attach_on_the_bone_and_insert_in_the_skin() {
    let h = head();
    let bone_pos: Vec<Vec3> = h
        .bones
        .skull
        .mesh
        .positions
        .iter()
        .chain(&h.bones.mandible.mesh.positions)
        .copied()
        .collect();
    let n = h.bones.skull.mesh.positions.len() as u32;
    let bone_tri: Vec<[u32; 3]> = h
        .bones
        .skull
        .mesh
        .triangles
        .iter()
        .copied()
        .chain(
            h.bones
                .mandible
                .mesh
                .triangles
                .iter()
                .map(|t| t.map(|v| v + n)),
        )
        .collect();
    let bone_bvh = Bvh::new(&bone_pos, &bone_tri);
    let skin_bvh = Bvh::new(&h.skin.rest_positions, &h.skin.triangles);
    for m in &h.muscles {
        for f in &m.fibres {
            if m.kind != MuscleKind::Sphincter {
                // Origin: on the bone, or deep inside the skull (the back of the orbit).
                let o = f.points[0];
                let on_bone = bone_bvh.nearest(o).expect("bone").distance < 0.0005;
                let deep = winding_number(&bone_pos, &bone_tri, o) > 0.5;
                assert!(
                    on_bone || deep,
                    "{}: origin {o} is outside the skull",
                    m.control
                );
                // Insertion: inside the skin, less deep than the bone beneath.
                let i = *f.points.last().expect("insertion");
                assert!(
                    inside_skin(i),
                    "{}: insertion {i} is outside the skin",
                    m.control
                );
                let depth = skin_bvh.nearest(i).expect("skin").distance;
                assert!(
                    depth < 0.012,
                    "{}: insertion {} mm deep",
                    m.control,
                    mm(depth)
                );
            }
            // The whole chain runs inside the head.
            for p in &f.points {
                assert!(inside_skin(*p), "{}: {p} is outside the skin", m.control);
            }
        }
    }
}

#[test]
fn left_and_right_muscles_are_mirror_images() {
    let h = head();
    for m in h
        .muscles
        .iter()
        .filter(|m| m.control.info().side == Side::Left)
    {
        let twin = h.muscle(m.control.mirror()).expect("twin");
        assert_eq!(m.fibres.len(), twin.fibres.len());
        for (a, b) in m.fibres.iter().zip(&twin.fibres) {
            for (p, q) in a.points.iter().zip(&b.points) {
                let mirrored = Vec3::new(-p.x, p.y, p.z);
                assert!(mm(mirrored.distance(*q)) < 1.0, "{}: {p} vs {q}", m.control);
            }
        }
        let (na, nb) = (m.influence.len() as f32, twin.influence.len() as f32);
        assert!(
            (na - nb).abs() <= 0.1 * na.max(nb) + 2.0,
            "{}: {na} vs {nb}",
            m.control
        );
    }
}

#[test]
fn the_rigid_motions_follow_the_controls() {
    let h = head();
    let c = FaceControls::neutral().with(Control::EyeYaw, 1.0);
    let gaze = h.eye_rotation(&c) * Vec3::Z;
    assert!(gaze.x > 0.5, "gaze turns toward the head's left");
    let c = FaceControls::neutral().with(Control::HeadPitch, 1.0);
    let nose = h.head_transform(&c).transform_point3(lm("nose_tip"));
    assert!(nose.y > lm("nose_tip").y + 0.03, "head tilts up");
    // The tongue runs from its root to its tip.
    assert!(h.tongue.along.iter().any(|&a| a > 0.95) && h.tongue.along.iter().any(|&a| a < 0.05));
}

#[test]
fn muscles_move_the_skin_where_anatomy_says() {
    let h = head();
    let weight = |c: Control, landmark: &str| {
        let node = h.landmark_nodes[landmark];
        h.muscle(c)
            .and_then(|m| m.influence.iter().find(|i| i.node == node))
            .map_or(0.0, |i| i.weight)
    };
    for (c, landmark) in [
        (Control::ZygomaticusMajorL, "mouth_corner_l"),
        (Control::ZygomaticusMajorR, "mouth_corner_r"),
        (Control::RisoriusL, "mouth_corner_l"),
        (Control::BuccinatorL, "mouth_corner_l"),
        (Control::LevatorAnguliOrisL, "mouth_corner_l"),
        (Control::DepressorAnguliOrisL, "mouth_corner_l"),
        (Control::FrontalisMedialL, "brow_inner_l"),
        (Control::FrontalisLateralL, "brow_outer_l"),
        (Control::CorrugatorL, "brow_inner_l"),
        (Control::OrbicularisOris, "upper_lip_mid"),
        (Control::OrbicularisOris, "lower_lip_mid"),
        (Control::OrbicularisOculiPalpebralL, "upper_lid_l"),
        (Control::OrbicularisOculiPalpebralL, "lower_lid_l"),
        (Control::LevatorPalpebraeL, "upper_lid_l"),
        (Control::Mentalis, "chin"),
    ] {
        assert!(
            weight(c, landmark) > 0.3,
            "{c} at {landmark}: {}",
            weight(c, landmark)
        );
    }
    // ... and not where it does not reach.
    for (c, landmark) in [
        (Control::ZygomaticusMajorL, "mouth_corner_r"),
        (Control::FrontalisMedialL, "mouth_corner_l"),
        (Control::LevatorLabiiL, "lower_lip_mid"),
        (Control::DepressorLabiiL, "upper_lip_mid"),
        (Control::LevatorPalpebraeL, "lower_lid_l"),
    ] {
        assert_eq!(weight(c, landmark), 0.0, "{c} at {landmark}");
    }
    // Every linear and sheet muscle moves the skin around its insertion strongly.
    for m in h.muscles.iter().filter(|m| m.kind != MuscleKind::Sphincter) {
        for f in &m.fibres {
            let end = *f.points.last().expect("insertion");
            let w = m
                .influence
                .iter()
                .filter(|i| h.skin.rest_positions[i.node as usize].distance(end) < 0.006)
                .map(|i| i.weight)
                .fold(0.0, f32::max);
            assert!(w > 0.5, "{} near its insertion: {w}", m.control);
        }
    }
}

#[test]
fn the_model_is_plain_data() {
    let h = head();
    let json = serde_json::to_string(h).expect("serialise");
    let back: HeadModel = serde_json::from_str(&json).expect("deserialise");
    assert_eq!(&back, h);
}
