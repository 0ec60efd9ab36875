//! The sphere rule: the paper's proposed three-dimensional interpolation (section 6).

use glam::DVec3;
use proptest::prelude::*;
use talking_head::controls::Control;
use talking_head::emotion::{BlendMethod, BlendRule, EmotionModel, EmotionPoint};

fn model() -> EmotionModel {
    EmotionModel::builtin().expect("built-in emotion data loads")
}

fn dir(p: &EmotionPoint) -> DVec3 {
    DVec3::new(p.activation, p.evaluation, p.power).normalize()
}

#[test]
fn the_basics_surround_the_centre_so_every_direction_is_covered() {
    let m = model();
    assert!(
        m.blender.sphere().warnings.is_empty(),
        "{:?}",
        m.blender.sphere().warnings
    );
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    // Anger and hate (2.9° apart) share one vertex; every direction is well within 90° of a
    // basic.
    let merged = m.blender.sphere().merged();
    assert_eq!(merged.len(), 1, "{merged:?}");
    let names: Vec<&str> = merged[0]
        .iter()
        .map(|&i| m.blender.basics()[i].name.as_str())
        .collect();
    assert_eq!(names, ["anger", "disgust"]);
    let cover = m.blender.sphere().cover_deg();
    assert!(cover < 75.0, "a direction is {cover:.0}° from every basic");
    // The six axis directions each get positive weights summing to one.
    for d in [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ] {
        let w = m.blender.sphere().weights(d);
        let sum: f64 = w.iter().map(|(_, w)| w).sum();
        assert!(
            (sum - 1.0).abs() < 1e-9 && w.iter().all(|(_, w)| *w > 0.0),
            "{d}: {w:?}"
        );
    }
}

#[test]
fn each_basic_is_exact_at_its_direction_and_scaled_along_it() {
    let m = model();
    for b in m.blender.basics() {
        let own = m.blend(&b.point, BlendRule::Sphere);
        assert_eq!(own.method, BlendMethod::Scaled, "{}", b.name);
        assert_eq!(own.controls, b.controls, "{}", b.name);
        // Half the radius along the same direction: the basic at half intensity.
        let half = EmotionPoint::new(
            b.point.activation / 2.0,
            b.point.evaluation / 2.0,
            b.point.power / 2.0,
        );
        let blend = m.blend(&half, BlendRule::Sphere);
        for (c, v) in b.controls.iter() {
            assert!((blend.controls[c] - v / 2.0).abs() < 1e-5, "{} {c}", b.name);
        }
    }
}

#[test]
fn power_tells_anger_from_fear_like_faces() {
    // Fear and anger differ mostly in power (-79.4 vs +20); at the same activation and
    // evaluation the sphere rule follows power to the matching basic.
    let m = model();
    let fearful = m.blend(&EmotionPoint::new(25.0, -40.0, -80.0), BlendRule::Sphere);
    let angry = m.blend(&EmotionPoint::new(25.0, -40.0, 25.0), BlendRule::Sphere);
    let top = |b: &talking_head::emotion::Blend| {
        b.basics
            .iter()
            .max_by(|x, y| x.weight.total_cmp(&y.weight))
            .map(|w| w.name.clone())
            .expect("weights")
    };
    assert_eq!(top(&fearful), "fear", "{:?}", fearful.basics);
    assert_eq!(top(&angry), "anger", "{:?}", angry.basics);
    assert!(
        fearful.controls[Control::FrontalisMedialL] > angry.controls[Control::FrontalisMedialL]
    );
    assert!(angry.controls[Control::CorrugatorL] > fearful.controls[Control::CorrugatorL]);
    // The two-dimensional rules cannot tell them apart.
    let a = m.blend(
        &EmotionPoint::new(25.0, -40.0, -80.0),
        BlendRule::Continuous,
    );
    let b = m.blend(&EmotionPoint::new(25.0, -40.0, 25.0), BlendRule::Continuous);
    assert_eq!(a.controls, b.controls);
}

#[test]
fn between_two_basics_the_weights_pass_smoothly_from_one_to_the_other() {
    // On the great circle from sadness to fear (25° apart) sadness's weight falls and fear's
    // rises, step by step, without a jump.
    let m = model();
    let basics = m.blender.basics();
    let index = |name: &str| basics.iter().position(|b| b.name == name).expect(name);
    let (i, j) = (index("sadness"), index("fear"));
    let (u1, u2) = (dir(&basics[i].point), dir(&basics[j].point));
    let arc = u1.angle_between(u2);
    let axis = u1.cross(u2).normalize();
    let weight = |w: &[(usize, f64)], k: usize| {
        w.iter()
            .find(|(x, _)| *x == k)
            .map(|(_, w)| *w)
            .unwrap_or(0.0)
    };
    let mut last = (1.0, 0.0);
    for step in 0..=50 {
        let u = glam::DQuat::from_axis_angle(axis, arc * step as f64 / 50.0) * u1;
        let w = m.blender.sphere().weights(u);
        let (a, b) = (weight(&w, i), weight(&w, j));
        assert!(
            a <= last.0 + 1e-9 && b >= last.1 - 1e-9,
            "step {step}: {w:?}"
        );
        assert!(
            (a - last.0).abs() < 0.1 && (b - last.1).abs() < 0.1,
            "step {step}: {w:?}"
        );
        last = (a, b);
    }
    assert!(last.1 > 0.999, "fear at its own direction: {last:?}");
}

#[test]
fn the_sphere_rule_is_reported_on_the_command_line() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_talking-head"))
        .args([
            "expression",
            "a=25,e=-40,p=-80",
            "--rule",
            "sphere",
            "--json",
        ])
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["rule"], "sphere");
    assert_eq!(v["power"], -80.0);
    let basics = v["basics"].as_array().expect("basics");
    assert!(!basics.is_empty());
    let sum: f64 = basics
        .iter()
        .map(|b| b["weight"].as_f64().expect("w"))
        .sum();
    assert!((sum - 1.0).abs() < 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn the_sphere_rule_is_continuous(
        a in -100.0..100.0f64, e in -100.0..100.0f64, p in -100.0..100.0f64,
        da in -1.0..1.0f64, de in -1.0..1.0f64, dp in -1.0..1.0f64,
    ) {
        let m = model();
        let x = EmotionPoint::new(a, e, p);
        let d = 0.01;
        let y = EmotionPoint::new(a + d * da, e + d * de, p + d * dp);
        let bx = m.blend(&x, BlendRule::Sphere);
        let by = m.blend(&y, BlendRule::Sphere);
        // A step of at most 0.017 units never moves a control by more than 0.05. (Near power 0
        // the rule is the continuous one, whose steepest arc, anger to disgust 1.3° apart on
        // the disc, changes about 3 per degree: 0.017 units there are up to 0.02°.)
        prop_assert!(bx.controls.max_abs_diff(&by.controls) < 0.05, "{} vs {}", x, y);
        prop_assert!(!bx.basics.is_empty() || bx.controls == talking_head::controls::FaceControls::neutral());
    }
}

/// The face the window shows for a point: the panel's rule (the continuous rule, which gives
/// way to the sphere rule as soon as power is not 0), blended. The panel is the window's
/// (feature `app`).
#[cfg(feature = "app")]
fn window_face(m: &EmotionModel, p: EmotionPoint) -> talking_head::controls::FaceControls {
    let panel = talking_head::ui::EmotionPanel {
        point: p,
        ..Default::default()
    };
    m.blend(&p, panel.effective_rule()).controls
}

#[cfg(feature = "app")]
#[test]
fn no_jump_when_power_leaves_zero() {
    // The two cases that jumped: at a=30, e=-90 platysma went from 0 to 1 and at a=10, e=-40 a
    // muscle moved by 0.62 when power went from 0 to 1.
    let m = model();
    for (a, e) in [(30.0, -90.0), (10.0, -40.0)] {
        let at0 = window_face(&m, EmotionPoint::new(a, e, 0.0));
        for p in [1.0, -1.0] {
            let at1 = window_face(&m, EmotionPoint::new(a, e, p));
            let d = at0.max_abs_diff(&at1);
            assert!(
                d <= 0.05,
                "a={a}, e={e}: power 0 -> {p} moves a control by {d}"
            );
        }
    }
    // At power 0 the sphere rule is the continuous rule, exactly.
    for a in (-100..=100).step_by(20) {
        for e in (-100..=100).step_by(20) {
            let p = EmotionPoint::new(a as f64, e as f64, 0.0);
            assert_eq!(
                m.blend(&p, BlendRule::Sphere).controls,
                m.blend(&p, BlendRule::Continuous).controls,
                "{p}"
            );
        }
    }
}

#[cfg(feature = "app")]
#[test]
fn a_power_step_of_one_moves_no_control_by_more_than_five_hundredths() {
    // Every point of a grid over the space the user can drag (activation and evaluation in
    // steps of 10, every power from -100 to 100): the window's face at p and at p + 1.
    let m = model();
    let mut worst = (0.0f32, String::new());
    for a in (-100..=100).step_by(10) {
        for e in (-100..=100).step_by(10) {
            let mut previous = window_face(&m, EmotionPoint::new(a as f64, e as f64, -100.0));
            for p in -99..=100 {
                let point = EmotionPoint::new(a as f64, e as f64, p as f64);
                let face = window_face(&m, point);
                let d = previous.max_abs_diff(&face);
                if d > worst.0 {
                    worst = (d, format!("{point}"));
                }
                previous = face;
            }
        }
    }
    assert!(
        worst.0 <= 0.05,
        "a power step of 1 moves a control by {} (ending at {})",
        worst.0,
        worst.1
    );
}
