//! The side panels of the app: choosing an emotion (disc, power, word search, neutral) and the
//! expert panel (every control as a slider that shows the blended value and can override it).
//!
//! Both work on plain state structs ([`EmotionPanel`], [`ExpertPanel`]) so the app and tests can
//! drive them without a window.

use super::disc::EmotionDisc;
use super::power::PowerStrip;
use crate::controls::{Control, ControlKind, FaceControls, CONTROL_COUNT};
use crate::emotion::{Blend, BlendMethod, BlendRule, EmotionModel, EmotionPoint, Metric};
use egui::{RichText, Ui};

/// The emotion the user has chosen and the panel's own editing state.
#[derive(Debug, Clone, PartialEq)]
pub struct EmotionPanel {
    /// The chosen point (the face moves toward its expression).
    pub point: EmotionPoint,
    /// The blending rule.
    pub rule: BlendRule,
    /// The text of the word search box.
    pub search: String,
    /// A message about the last search (unknown word and suggestions), if any.
    pub search_message: Option<String>,
}

impl Default for EmotionPanel {
    fn default() -> Self {
        Self {
            point: EmotionPoint::NEUTRAL,
            rule: BlendRule::Continuous,
            search: String::new(),
            search_message: None,
        }
    }
}

impl EmotionPanel {
    /// The rule the face should be blended with: the chosen one, except that the default
    /// continuous rule gives way to the sphere rule when power is not neutral (the
    /// two-dimensional rules cannot show power). The sphere rule is the continuous rule at
    /// power 0, so the face does not jump when power leaves 0.
    pub fn effective_rule(&self) -> BlendRule {
        if self.rule == BlendRule::Continuous && self.point.power != 0.0 {
            BlendRule::Sphere
        } else {
            self.rule
        }
    }

    /// Looks the search text up and, when it is a known word (or coordinates), moves the point
    /// there. Returns whether the point moved.
    pub fn apply_search(&mut self, model: &EmotionModel) -> bool {
        let text = self.search.trim();
        if text.is_empty() {
            self.search_message = None;
            return false;
        }
        match model.parse_point(text) {
            Ok(p) => {
                self.search_message = None;
                let moved = p != self.point;
                self.point = p.clamped();
                moved
            }
            Err(e) => {
                self.search_message = Some(e.to_string());
                false
            }
        }
    }

    /// Draws the panel. Returns whether the chosen point or rule changed.
    pub fn ui(&mut self, ui: &mut Ui, model: &EmotionModel, blend: &Blend) -> bool {
        let mut changed = false;
        let width = ui.available_width().clamp(200.0, 420.0);
        changed |= EmotionDisc::new(&mut self.point, model)
            .diameter(width)
            .show(ui)
            .changed();

        ui.horizontal(|ui| {
            ui.label("Power");
            // A copy, so the slider's display rounding never moves the point by itself.
            let mut power = self.point.power;
            if ui
                .add(
                    egui::Slider::new(&mut power, -100.0..=100.0)
                        .fixed_decimals(0)
                        .clamping(egui::SliderClamping::Edits)
                        .text("submissive to dominant"),
                )
                .changed()
            {
                self.point.power = power;
                changed = true;
            }
        });
        changed |= PowerStrip::new(&mut self.point, &model.lexicon)
            .show(ui)
            .changed();
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(&mut self.search)
                    .hint_text("find a word: nervous, a=30,e=20 …")
                    .desired_width(ui.available_width() - 80.0),
            );
            if edit.changed()
                || (edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)))
            {
                changed |= self.apply_search(model);
            }
            if ui.button("Neutral").clicked() {
                self.point = EmotionPoint::NEUTRAL;
                self.search.clear();
                self.search_message = None;
                changed = true;
            }
        });
        if let Some(msg) = &self.search_message {
            ui.colored_label(ui.visuals().warn_fg_color, msg);
        }

        ui.horizontal_wrapped(|ui| {
            ui.label("Rule");
            changed |= ui
                .selectable_value(&mut self.rule, BlendRule::Continuous, "continuous")
                .changed();
            changed |= ui
                .selectable_value(
                    &mut self.rule,
                    BlendRule::Paper,
                    "paper (eq. 14 as printed)",
                )
                .changed();
            changed |= ui
                .selectable_value(&mut self.rule, BlendRule::Sphere, "sphere (3-D)")
                .on_hover_text("interpolate on the activation-evaluation-power sphere")
                .changed();
        });

        ui.separator();
        let p = &blend.point;
        ui.label(format!(
            "a = {:.1}   e = {:.1}   p = {:.1}",
            p.activation, p.evaluation, p.power
        ));
        ui.label(format!(
            "r = {:.1}   ω = {:.1}°",
            blend.polar.r, blend.polar.omega_deg
        ));
        let near: Vec<String> = model
            .lexicon
            .nearest(p, 3, Metric::Disc)
            .into_iter()
            .map(|(w, d)| format!("{} ({d:.0})", w.name))
            .collect();
        ui.label(format!("nearest: {}", near.join(", ")));
        let basics = match blend.method {
            BlendMethod::Neutral => "neutral face".to_string(),
            _ => blend
                .basics
                .iter()
                .map(|b| format!("{} {:.2} (×{:.2})", b.name, b.weight, b.scale))
                .collect::<Vec<_>>()
                .join(" + "),
        };
        ui.label(RichText::new(format!("from: {basics}")).strong());
        changed
    }
}

/// What the face view shows: the shaded head or one of the renderer's debug views.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DebugView {
    /// The lit, textured head.
    #[default]
    Shaded,
    /// Every mesh edge, hidden lines removed.
    Wireframe,
    /// Skull and mandible with eyes and teeth, skin removed.
    Skull,
    /// The skull with every muscle coloured by its contraction.
    Muscles,
}

impl DebugView {
    /// Every view, in the order of the panel's buttons.
    pub const ALL: [DebugView; 4] = [
        DebugView::Shaded,
        DebugView::Wireframe,
        DebugView::Skull,
        DebugView::Muscles,
    ];

    /// The button's text.
    pub fn label(self) -> &'static str {
        match self {
            DebugView::Shaded => "shaded",
            DebugView::Wireframe => "wireframe",
            DebugView::Skull => "skull",
            DebugView::Muscles => "muscles",
        }
    }
}

/// The expert panel: per-control overrides on top of the blended expression.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpertPanel {
    /// An override value for each control, or `None` to follow the blend.
    pub overrides: [Option<f32>; CONTROL_COUNT],
    /// What the face view shows.
    pub view: DebugView,
}

impl Default for ExpertPanel {
    fn default() -> Self {
        Self {
            overrides: [None; CONTROL_COUNT],
            view: DebugView::Shaded,
        }
    }
}

/// The accessible label of a control's slider in the expert panel.
pub fn slider_label(c: Control) -> String {
    c.name().replace('_', " ")
}

impl ExpertPanel {
    /// The controls the face should take: the blend with the overrides applied.
    pub fn apply(&self, blended: &FaceControls) -> FaceControls {
        let mut out = *blended;
        for (&c, o) in Control::ALL.iter().zip(self.overrides.iter()) {
            if let Some(v) = o {
                out.set(c, *v);
            }
        }
        out
    }

    /// Whether any control is overridden.
    pub fn has_overrides(&self) -> bool {
        self.overrides.iter().any(Option::is_some)
    }

    /// Draws the panel over the blended controls. Returns whether an override or view changed.
    pub fn ui(&mut self, ui: &mut Ui, blended: &FaceControls) -> bool {
        let mut changed = false;
        ui.horizontal(|ui| {
            ui.label("View");
            for v in DebugView::ALL {
                changed |= ui.selectable_value(&mut self.view, v, v.label()).changed();
            }
        });
        if ui
            .add_enabled(
                self.has_overrides(),
                egui::Button::new("Follow the emotion again"),
            )
            .on_hover_text("Drop every override")
            .clicked()
        {
            self.overrides = [None; CONTROL_COUNT];
            changed = true;
        }
        let groups: [(&str, &dyn Fn(Control) -> bool); 5] = [
            ("Brows and forehead", &|c: Control| {
                let n = c.name();
                n.starts_with("frontalis") || n.starts_with("corrugator") || n == "procerus"
            }),
            ("Eyes and lids", &|c: Control| {
                let n = c.name();
                n.starts_with("orbicularis_oculi")
                    || n.starts_with("levator_palpebrae")
                    || matches!(c.info().kind, ControlKind::Eye | ControlKind::Lid)
            }),
            ("Mouth and cheeks", &|c: Control| {
                c.is_muscle() && {
                    let n = c.name();
                    !(n.starts_with("frontalis")
                        || n.starts_with("corrugator")
                        || n == "procerus"
                        || n.starts_with("orbicularis_oculi")
                        || n.starts_with("levator_palpebrae"))
                }
            }),
            ("Jaw and tongue", &|c: Control| {
                matches!(c.info().kind, ControlKind::Jaw | ControlKind::Tongue)
            }),
            ("Head", &|c: Control| c.info().kind == ControlKind::Head),
        ];
        // Narrow sliders leave room for the muscles' long names; what is still too wide scrolls
        // sideways instead of widening the panel.
        ui.spacing_mut().slider_width = 70.0;
        egui::ScrollArea::both().show(ui, |ui| {
            for (title, member) in groups {
                egui::CollapsingHeader::new(title)
                    .default_open(true)
                    .show(ui, |ui| {
                        for &c in Control::ALL.iter().filter(|&&c| member(c)) {
                            changed |= self.control_row(ui, c, blended);
                        }
                    });
            }
        });
        changed
    }

    fn control_row(&mut self, ui: &mut Ui, c: Control, blended: &FaceControls) -> bool {
        let info = c.info();
        let i = c.index();
        let mut changed = false;
        ui.horizontal(|ui| {
            let mut overridden = self.overrides[i].is_some();
            if ui
                .checkbox(&mut overridden, "")
                .on_hover_text("override the blended value")
                .changed()
            {
                self.overrides[i] = overridden.then(|| blended.get(c));
                changed = true;
            }
            let mut value = self.overrides[i].unwrap_or_else(|| blended.get(c));
            let slider = egui::Slider::new(&mut value, info.min..=info.max)
                .fixed_decimals(2)
                // Not `Always`: that rounds the shown value and reports a change every frame.
                .clamping(egui::SliderClamping::Edits)
                .text(slider_label(c));
            let response = ui.add(slider).on_hover_text(info.description);
            if response.changed() {
                self.overrides[i] = Some(value);
                changed = true;
            }
        });
        changed
    }
}
