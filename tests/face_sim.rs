//! The face simulation: rest, muscles, jaw, symmetry, release, stability, determinism and the
//! six basic expressions, measured on landmarks in millimetres.

use glam::Vec3;
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};
use talking_head::controls::{Control, FaceControls};
use talking_head::emotion::{BlendRule, EmotionModel};
use talking_head::face::{Bone, FaceState, HeadModel, Simulator};

fn head() -> Arc<HeadModel> {
    static HEAD: OnceLock<Arc<HeadModel>> = OnceLock::new();
    HEAD.get_or_init(|| Arc::new(HeadModel::builtin().expect("built-in head")))
        .clone()
}

fn sim() -> Simulator {
    Simulator::new(head()).expect("simulator")
}

/// Runs `seconds` of simulated time under fixed controls.
fn run(sim: &mut Simulator, state: &mut FaceState, c: &FaceControls, seconds: f64) {
    let steps = (seconds / sim.dt()).round() as usize;
    for _ in 0..steps {
        let r = sim.step(state, c);
        assert!(!r.rolled_back, "step rolled back under {c:?}: {r:?}");
    }
}

/// The face after `seconds` under `c`, from rest.
fn settle(c: &FaceControls, seconds: f64) -> FaceState {
    let mut s = sim();
    let mut state = s.rest_state();
    run(&mut s, &mut state, c, seconds);
    state
}

fn lm(state: &FaceState, name: &str) -> Vec3 {
    state.landmark(&head(), name).expect(name) * 1000.0
}

fn rest(name: &str) -> Vec3 {
    let h = head();
    h.skin.rest_positions[h.landmark_nodes[name] as usize] * 1000.0
}

/// Displacement of a landmark from rest, millimetres.
fn moved(state: &FaceState, name: &str) -> Vec3 {
    lm(state, name) - rest(name)
}

fn both(c: Control) -> [Control; 2] {
    [c, c.mirror()]
}

fn with_all(cs: &[Control], v: f32) -> FaceControls {
    let mut c = FaceControls::neutral();
    for &x in cs {
        c.set(x, v);
    }
    c
}

#[test]
fn at_rest_the_face_stays_put_for_a_minute() {
    let state = settle(&FaceControls::neutral(), 60.0);
    let drift = state.max_displacement(&head()) * 1000.0;
    assert!(drift < 0.1, "drift {drift} mm after 60 s");
    assert!((state.time_s - 60.0).abs() < 1e-6);
}

#[test]
fn zygomaticus_major_pulls_the_mouth_corner_up_and_back_toward_the_ear() {
    let state = settle(
        &FaceControls::neutral().with(Control::ZygomaticusMajorL, 1.0),
        1.0,
    );
    let d = moved(&state, "mouth_corner_l");
    assert!(d.y > 3.0, "corner up by {d}");
    assert!(d.x > 1.0, "corner toward the left ear: {d}");
    assert!(d.z < -0.5, "corner back: {d}");
    assert!(d.length() > 5.0, "several millimetres: {d}");
    // The other side hardly moves.
    let other = moved(&state, "mouth_corner_r");
    assert!(other.length() < 0.5 * d.length(), "{other} vs {d}");
}

#[test]
fn orbicularis_oris_closes_and_purses_the_lips() {
    let open = FaceControls::neutral().with(Control::JawOpen, 0.35);
    let a = settle(&open, 1.0);
    let b = settle(&open.with(Control::OrbicularisOris, 1.0), 1.0);
    let gap = |s: &FaceState| lm(s, "upper_lip_mid").y - lm(s, "lower_lip_mid").y;
    let width = |s: &FaceState| lm(s, "mouth_corner_l").x - lm(s, "mouth_corner_r").x;
    assert!(gap(&b) < gap(&a) - 2.0, "gap {} -> {}", gap(&a), gap(&b));
    assert!(
        width(&b) < width(&a) - 3.0,
        "width {} -> {}",
        width(&a),
        width(&b)
    );
    let c = settle(
        &FaceControls::neutral().with(Control::OrbicularisOris, 1.0),
        1.0,
    );
    let push = moved(&c, "upper_lip_mid").z;
    assert!(push > 1.0, "lips pushed out by {push} mm");
}

#[test]
fn frontalis_raises_the_brows() {
    let c = with_all(
        &[
            Control::FrontalisMedialL,
            Control::FrontalisMedialR,
            Control::FrontalisLateralL,
            Control::FrontalisLateralR,
        ],
        1.0,
    );
    let s = settle(&c, 1.0);
    for name in [
        "brow_inner_l",
        "brow_inner_r",
        "brow_outer_l",
        "brow_outer_r",
    ] {
        let d = moved(&s, name);
        assert!(d.y > 3.0, "{name} up by {d}");
    }
}

#[test]
fn corrugator_pulls_the_brows_together_and_down() {
    let c = with_all(&both(Control::CorrugatorL), 1.0);
    let s = settle(&c, 1.0);
    let (l, r) = (moved(&s, "brow_inner_l"), moved(&s, "brow_inner_r"));
    assert!(l.x < -1.0 && r.x > 1.0, "together: {l} {r}");
    assert!(l.y < -0.5 && r.y < -0.5, "down: {l} {r}");
}

#[test]
fn jaw_opening_opens_the_mouth() {
    let s = settle(&FaceControls::neutral().with(Control::JawOpen, 1.0), 1.0);
    let gap = lm(&s, "upper_lip_mid").y - lm(&s, "lower_lip_mid").y;
    let rest_gap = rest("upper_lip_mid").y - rest("lower_lip_mid").y;
    assert!(gap > rest_gap + 12.0, "lips apart by {gap} mm");
    assert!(
        moved(&s, "chin").y < -15.0,
        "chin down {}",
        moved(&s, "chin")
    );
    assert!(moved(&s, "upper_lip_mid").length() < 4.0);
}

fn mirror_name(name: &str) -> String {
    if let Some(s) = name.strip_suffix("_l") {
        format!("{s}_r")
    } else if let Some(s) = name.strip_suffix("_r") {
        format!("{s}_l")
    } else {
        name.to_string()
    }
}

#[test]
fn left_and_right_contractions_mirror_each_other() {
    let h = head();
    let mut worst = (0.0f32, String::new());
    for muscle in [
        Control::ZygomaticusMajorL,
        Control::FrontalisLateralL,
        Control::DepressorAnguliOrisL,
    ] {
        let l = settle(&FaceControls::neutral().with(muscle, 1.0), 0.75);
        let r = settle(&FaceControls::neutral().with(muscle.mirror(), 1.0), 0.75);
        for (name, landmark) in &h.landmarks {
            // Landmarks on the skin only: a point inside the head (the tongue's tip) has some
            // skin node nearest it, not necessarily one on the midline.
            if landmark.mesh.as_deref() != Some("skin")
                || !h.landmark_nodes.contains_key(&mirror_name(name))
            {
                continue;
            }
            let dl = moved(&l, name);
            let dr = moved(&r, &mirror_name(name));
            let err = (dl - Vec3::new(-dr.x, dr.y, dr.z)).length();
            if err > worst.0 {
                worst = (err, format!("{muscle}: {name} {dl} vs mirrored {dr}"));
            }
        }
    }
    assert!(worst.0 < 0.5, "asymmetry {} mm at {}", worst.0, worst.1);
}

#[test]
fn the_face_returns_to_rest_within_a_second_of_release() {
    let h = head();
    let mut s = sim();
    let mut state = s.rest_state();
    let mut c = with_all(&both(Control::ZygomaticusMajorL), 1.0);
    c.set(Control::JawOpen, 0.6);
    c.set(Control::FrontalisMedialL, 1.0);
    c.set(Control::OrbicularisOris, 0.7);
    c.set(Control::LidCloseR, 1.0);
    run(&mut s, &mut state, &c, 1.0);
    assert!(state.max_displacement(&h) > 0.008);
    run(&mut s, &mut state, &FaceControls::neutral(), 1.0);
    let left = state.max_displacement(&h) * 1000.0;
    assert!(left < 0.5, "{left} mm from rest one second after release");
}

/// Whether any node over bone lies beneath its bone point.
fn through_bone(state: &FaceState) -> Option<String> {
    let h = head();
    let jaw = state.jaw_transform(&h);
    for (v, p) in state.skin.iter().enumerate() {
        let (anchor, n) = (h.bones.anchors[v], h.skin.rest_normals[v]);
        let w = h.regions.mandible_weight[v];
        let (b, n) = match h.bones.bone[v] {
            Some(Bone::Skull) if w == 0.0 => (anchor, n),
            Some(Bone::Mandible) if w >= 1.0 => {
                (jaw.transform_point3(anchor), jaw.transform_vector3(n))
            }
            _ => continue,
        };
        // (Nodes whose tissue is thinnest may touch the bone: 10 µm of rounding allowed.)
        if (*p - b).dot(n) < -1e-5 {
            return Some(format!(
                "node {v} {:?} behind its bone",
                h.regions.labels[v]
            ));
        }
    }
    None
}

fn check(state: &FaceState) -> Result<(), TestCaseError> {
    prop_assert!(state
        .skin
        .iter()
        .chain(&state.velocity)
        .all(|p| p.is_finite()));
    prop_assert!(state.max_displacement(&head()) < 0.06);
    if let Some(e) = through_bone(state) {
        return Err(TestCaseError::fail(e));
    }
    let gap = lm(state, "upper_lip_mid").y - lm(state, "lower_lip_mid").y;
    prop_assert!(gap > -0.5, "lips through each other: {gap} mm");
    Ok(())
}

#[test]
fn everything_at_full_contraction_at_once_stays_sane() {
    let mut s = sim();
    let mut state = s.rest_state();
    let mut all = FaceControls::neutral();
    for c in Control::muscles() {
        all.set(c, 1.0);
    }
    for _ in 0..40 {
        s.step(&mut state, &all);
        check(&state).expect("sane");
    }
    // And straight back.
    for _ in 0..4 {
        s.step(&mut state, &FaceControls::neutral());
        check(&state).expect("sane");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]
    #[test]
    fn random_controls_never_break_the_face(
        seq in proptest::collection::vec(
            proptest::collection::vec(-1.5f32..1.5, Control::ALL.len()), 2..6),
        hold in 1usize..6,
    ) {
        let mut s = sim();
        let mut state = s.rest_state();
        for values in &seq {
            let mut c = FaceControls::neutral();
            for (&ctl, &v) in Control::ALL.iter().zip(values) {
                // Most controls jump straight to 0 or 1, the rest anywhere in range.
                let v = if v.abs() > 0.75 { v.signum() } else { v };
                c.set(ctl, v);
            }
            for _ in 0..hold {
                s.step(&mut state, &c);
                check(&state)?;
            }
        }
    }
}

#[test]
fn two_runs_are_bit_identical_and_a_saved_state_resumes_exactly() {
    let c = FaceControls::neutral()
        .with(Control::ZygomaticusMajorL, 0.8)
        .with(Control::JawOpen, 0.4)
        .with(Control::CorrugatorR, 0.6);
    let a = settle(&c, 0.5);
    let b = settle(&c, 0.5);
    assert_eq!(a, b);
    // On one thread and on two.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool")
        .install(|| settle(&c, 0.5));
    assert_eq!(a, one);

    let json = serde_json::to_string(&a).expect("save");
    let mut restored: FaceState = serde_json::from_str(&json).expect("restore");
    assert_eq!(restored, a);
    let mut s = sim();
    let mut original = a.clone();
    run(&mut s, &mut original, &FaceControls::neutral(), 0.25);
    run(&mut s, &mut restored, &FaceControls::neutral(), 0.25);
    assert_eq!(original, restored);
}

#[test]
fn a_broken_state_is_replaced_not_passed_on() {
    let mut s = sim();
    let mut state = s.rest_state();
    state.skin[10] = Vec3::NAN;
    let r = s.step(&mut state, &FaceControls::neutral());
    assert!(r.reset);
    assert!(state.skin.iter().all(|p| p.is_finite()));
    let mut short = s.rest_state();
    short.skin.truncate(5);
    assert!(s.step(&mut short, &FaceControls::neutral()).reset);
    assert_eq!(short.skin.len(), head().skin.node_count());
}

#[test]
fn lids_close_and_follow_the_gaze() {
    let h = head();
    let gap = |s: &FaceState| lm(s, "upper_lid_l").y - lm(s, "lower_lid_l").y;
    let open = settle(&FaceControls::neutral(), 0.1);
    let shut = settle(&FaceControls::neutral().with(Control::LidCloseL, 1.0), 0.5);
    assert!(gap(&open) > 6.0, "open eye: {}", gap(&open));
    assert!(gap(&shut) < 1.5, "closed: {} mm", gap(&shut));
    // The other eye stays open.
    let g_r = lm(&shut, "upper_lid_r").y - lm(&shut, "lower_lid_r").y;
    assert!(g_r > 6.0);
    // No lid node inside the eyeball.
    let c = h.eyes[0].centre;
    for &(v, _) in &h.regions.eyelids[0].upper {
        let d = shut.skin[v as usize].distance(c);
        assert!(d >= h.eyes[0].radius_m * 0.99, "lid node {v} in the eye");
    }
    let down = settle(&FaceControls::neutral().with(Control::EyePitch, -1.0), 0.5);
    assert!(moved(&down, "upper_lid_l").y < -1.0);
}

/// The six basic emotions, as the renderer's golden images show them.
#[test]
fn the_six_basic_emotions_give_distinct_plausible_faces() {
    let model = EmotionModel::builtin().expect("emotions");
    let mut faces: BTreeMap<&str, FaceState> = BTreeMap::new();
    for word in ["joy", "sadness", "anger", "fear", "disgust", "surprise"] {
        let point = model.parse_point(word).expect(word);
        let c = model.blend(&point, BlendRule::Continuous).controls;
        faces.insert(word, settle(&c, 1.0));
    }
    let d = |w: &str, name: &str| moved(&faces[w], name);
    let corners = |w: &str| 0.5 * (d(w, "mouth_corner_l").y + d(w, "mouth_corner_r").y);
    let brows_in = |w: &str| 0.5 * (d(w, "brow_inner_l").y + d(w, "brow_inner_r").y);
    let jaw = |w: &str| d(w, "chin").y;
    // Joy: corners up. Sadness: corners down, inner brows up. Surprise: brows up, jaw down.
    // Anger: brows down. Fear: brows up, mouth open. Disgust: upper lip up.
    assert!(corners("joy") > 1.5, "joy corners {}", corners("joy"));
    assert!(
        corners("sadness") < -0.5,
        "sad corners {}",
        corners("sadness")
    );
    assert!(
        brows_in("sadness") > 1.0,
        "sad brows {}",
        brows_in("sadness")
    );
    assert!(brows_in("surprise") > 3.0 && jaw("surprise") < -5.0);
    assert!(
        brows_in("anger") < -0.5,
        "angry brows {}",
        brows_in("anger")
    );
    assert!(brows_in("fear") > 1.0 && jaw("fear") < -2.0);
    assert!(
        d("disgust", "upper_lip_mid").y > 0.5,
        "disgust lip {}",
        d("disgust", "upper_lip_mid")
    );
    // Every pair differs visibly somewhere on the face.
    let h = head();
    let words: Vec<&str> = faces.keys().copied().collect();
    for (i, a) in words.iter().enumerate() {
        for b in &words[i + 1..] {
            let most = h
                .landmarks
                .keys()
                .map(|n| (lm(&faces[a], n) - lm(&faces[b], n)).length())
                .fold(0.0f32, f32::max);
            assert!(most > 2.0, "{a} and {b} differ by at most {most} mm");
        }
    }
}
