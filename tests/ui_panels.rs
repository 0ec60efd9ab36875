//! The emotion disc and panels driven through egui_kittest, as a user would: clicks, typing,
//! reading the sliders.
#![cfg(feature = "app")]

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use talking_head::controls::Control;
use talking_head::emotion::{BlendRule, EmotionModel, EmotionPoint};
use talking_head::ui::{point_to_screen, slider_label, EmotionPanel, ExpertPanel, DISC_LABEL};

struct State {
    model: EmotionModel,
    panel: EmotionPanel,
    expert: ExpertPanel,
}

fn state() -> State {
    State {
        model: EmotionModel::builtin().expect("emotion data"),
        panel: EmotionPanel::default(),
        expert: ExpertPanel::default(),
    }
}

fn harness() -> Harness<'static, State> {
    Harness::builder()
        .with_size(egui::vec2(460.0, 1400.0))
        .build_ui_state(
            |ui, s: &mut State| {
                let blend = s.model.blend(&s.panel.point, s.panel.rule);
                s.panel.ui(ui, &s.model, &blend);
                let blend = s.model.blend(&s.panel.point, s.panel.rule);
                s.expert.ui(ui, &blend.controls);
            },
            state(),
        )
}

#[test]
fn clicking_the_disc_at_anger_chooses_anger() {
    let mut h = harness();
    h.run();
    let rect = h.get_by_label(DISC_LABEL).rect();
    let anger = h
        .state()
        .model
        .lexicon
        .lookup("anger")
        .expect("anger")
        .point;
    let pos = point_to_screen(rect, &anger);
    h.drag_at(pos);
    h.run();
    h.drop_at(pos);
    h.run();
    let p = h.state().panel.point;
    // One screen point is 100 / radius ≈ 0.5 units of the space.
    assert!((p.activation - anger.activation).abs() < 1.0, "{p}");
    assert!((p.evaluation - anger.evaluation).abs() < 1.0, "{p}");
    let blend = h.state().model.blend(&p, BlendRule::Continuous);
    assert_eq!(blend.basics[0].name, "anger");
}

fn type_into_search(h: &mut Harness<'static, State>, text: &str) {
    h.get_by_role(Role::TextInput).focus();
    h.run();
    h.get_by_role(Role::TextInput).type_text(text);
    h.run();
}

#[test]
fn typing_a_word_in_the_search_moves_the_point() {
    let mut h = harness();
    h.run();
    type_into_search(&mut h, "nervous");
    let nervous = h
        .state()
        .model
        .lexicon
        .lookup("nervous")
        .expect("word")
        .point;
    assert_eq!(h.state().panel.point, nervous);
    // An unknown word leaves the point and says what it could be.
    type_into_search(&mut h, "zz");
    assert_eq!(h.state().panel.point, nervous);
    assert!(h
        .state()
        .panel
        .search_message
        .as_deref()
        .is_some_and(|m| m.contains("did you mean")));
}

#[test]
fn the_neutral_button_returns_to_the_centre() {
    let mut h = harness();
    h.state_mut().panel.point = EmotionPoint::new(50.0, 50.0, 10.0);
    h.run();
    h.get_by_label("Neutral").click();
    h.run();
    assert_eq!(h.state().panel.point, EmotionPoint::NEUTRAL);
}

#[test]
fn the_muscle_sliders_show_the_blended_values() {
    let mut h = harness();
    let joy = h.state().model.lexicon.lookup("joy").expect("joy").point;
    h.state_mut().panel.point = joy;
    h.run();
    let blend = h.state().model.blend(&joy, BlendRule::Continuous);
    for c in [
        Control::ZygomaticusMajorL,
        Control::OrbicularisOculiOrbitalR,
        Control::CorrugatorL,
    ] {
        let label = slider_label(c);
        let node = h.get_by_role_and_label(Role::Slider, &label);
        let shown = node.accesskit_node().numeric_value().expect("slider value");
        assert!(
            (shown - f64::from(blend.controls[c])).abs() < 1e-3,
            "{c}: slider {shown}, blend {}",
            blend.controls[c]
        );
    }
    assert!(blend.controls[Control::ZygomaticusMajorL] > 0.5);
}

#[test]
fn the_power_slider_sets_the_third_dimension() {
    let mut h = harness();
    h.run();
    h.get_by_role_and_label(Role::Slider, "submissive to dominant")
        .set_value_accesskit(40.0);
    h.run();
    assert_eq!(h.state().panel.point.power, 40.0);
}

#[test]
fn showing_the_expert_panel_does_not_override_anything() {
    let mut h = harness();
    h.state_mut().panel.point = EmotionPoint::new(25.0, -50.0, 0.0);
    h.run();
    assert!(!h.state().expert.has_overrides());
    let label = slider_label(Control::RisoriusL);
    h.get_by_role_and_label(Role::Slider, &label)
        .set_value_accesskit(0.9);
    h.run();
    assert_eq!(
        h.state().expert.overrides[Control::RisoriusL.index()],
        Some(0.9)
    );
    let blend = h
        .state()
        .model
        .blend(&h.state().panel.point, BlendRule::Continuous);
    let effective = h.state().expert.apply(&blend.controls);
    assert_eq!(effective[Control::RisoriusL], 0.9);
    assert_eq!(
        effective[Control::CorrugatorL],
        blend.controls[Control::CorrugatorL]
    );
}

#[test]
fn the_power_strip_tells_anger_from_fear_and_sets_power() {
    use talking_head::ui::{word_dot, x_to_power, POWER_STRIP_LABEL};
    let mut h = harness();
    h.run();
    let lexicon = &h.state().model.lexicon;
    let anger = lexicon.lookup("anger").expect("anger").clone();
    let fear = lexicon.lookup("fear").expect("fear").clone();
    h.state_mut().panel.point = anger.point;
    h.run();
    let strip = h.get_by_label_contains(POWER_STRIP_LABEL).rect();
    // Clicking fear's dot on the strip jumps to fear: same region of the disc, other power.
    let dot = word_dot(strip, &fear);
    click(&mut h, dot);
    assert_eq!(h.state().panel.point, fear.point);
    // Clicking elsewhere on the axis sets the power only.
    let x = strip.left() + strip.width() * 0.8;
    click(&mut h, egui::pos2(x, dot.y + 30.0));
    let p = h.state().panel.point;
    assert_eq!(
        (p.activation, p.evaluation),
        (fear.point.activation, fear.point.evaluation)
    );
    assert!((p.power - x_to_power(strip, x).round()).abs() < 1e-9, "{p}");
    assert!(p.power > 40.0);
}

fn click(h: &mut Harness<'static, State>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.run();
    h.drag_at(pos);
    h.run();
    h.drop_at(pos);
    h.run();
}
