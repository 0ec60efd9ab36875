//! The emotion disc: Cowie's activation-evaluation disc as an egui widget.
//!
//! Evaluation runs horizontally (negative left, positive right), activation vertically (active at
//! the top, passive at the bottom); the distance from the centre is the intensity. Rings mark
//! intensities 25, 50, 75 and 100; every word of the lexicon is a dot at its point, labelled
//! where the label does not overlap another, the six basic expressions are marked larger, and the
//! chosen point is a ring with a cross. Clicking or dragging inside the disc chooses a point; the
//! power of the chosen point is kept (it is set elsewhere, e.g. by a slider).
//!
//! ```no_run
//! # fn ui_fn(ui: &mut egui::Ui, model: &talking_head::emotion::EmotionModel,
//! #          point: &mut talking_head::emotion::EmotionPoint) {
//! use talking_head::ui::EmotionDisc;
//! if EmotionDisc::new(point, model).diameter(320.0).show(ui).changed() {
//!     // the user picked a new point
//! }
//! # }
//! ```

use crate::emotion::{EmotionModel, EmotionPoint, AXIS_MAX};
use egui::{
    Align2, Color32, FontId, Painter, Pos2, Rect, Response, Sense, Stroke, Ui, Vec2, Visuals,
};

/// The accessible label of the disc widget (tests and screen readers find it by this).
pub const DISC_LABEL: &str = "Emotion disc";

/// Space around the disc for the axis captions, in points.
const MARGIN: f32 = 26.0;

/// The disc widget. Build it with [`EmotionDisc::new`], then call [`EmotionDisc::show`].
pub struct EmotionDisc<'a> {
    point: &'a mut EmotionPoint,
    model: &'a EmotionModel,
    diameter: f32,
    labels: bool,
}

impl<'a> EmotionDisc<'a> {
    /// A disc that edits `point` and shows the words and basics of `model`.
    pub fn new(point: &'a mut EmotionPoint, model: &'a EmotionModel) -> Self {
        Self {
            point,
            model,
            diameter: 320.0,
            labels: true,
        }
    }

    /// The outer size of the widget in points (the disc itself is a little smaller).
    pub fn diameter(mut self, diameter: f32) -> Self {
        self.diameter = diameter.max(4.0 * MARGIN);
        self
    }

    /// Whether to draw word labels (dots are always drawn).
    pub fn labels(mut self, labels: bool) -> Self {
        self.labels = labels;
        self
    }

    /// Draws the disc and handles clicks and drags. The response is `changed()` when the point
    /// moved.
    pub fn show(mut self, ui: &mut Ui) -> Response {
        let (response, painter) =
            ui.allocate_painter(Vec2::splat(self.diameter), Sense::click_and_drag());
        let rect = response.rect;
        let visuals = ui.visuals();
        draw_background(&painter, rect, visuals);
        self.draw_words(&painter, rect, visuals);
        let response = self.interact(response, rect);
        draw_chosen(&painter, point_to_screen(rect, self.point));

        let (a, e) = (self.point.activation, self.point.evaluation);
        response.widget_info(|| {
            let mut info = egui::WidgetInfo::labeled(egui::Role::Canvas, true, DISC_LABEL);
            info.value = Some(a.hypot(e));
            info.current_text_value = Some(format!("activation {a:.1}, evaluation {e:.1}"));
            info
        });
        response
    }

    /// Words: dots everywhere, labels where they fit. Basics first, then by source order.
    fn draw_words(&self, painter: &Painter, rect: Rect, visuals: &Visuals) {
        let text_color = visuals.text_color();
        let weak = visuals.weak_text_color();
        let word_font = FontId::proportional(10.5);
        let basic_font = FontId::proportional(12.5);
        let mut taken: Vec<Rect> = Vec::new();
        let basics = self.model.blender.basics();
        for b in basics {
            let pos = point_to_screen(rect, &b.point);
            painter.circle_filled(pos, 4.5, visuals.selection.bg_fill);
            painter.circle_stroke(pos, 4.5, Stroke::new(1.0, text_color));
            if self.labels {
                place_label(
                    painter,
                    &mut taken,
                    rect,
                    pos,
                    &b.name,
                    &basic_font,
                    text_color,
                    6.0,
                );
            }
        }
        for w in self.model.lexicon.words() {
            let pos = point_to_screen(rect, &w.point);
            painter.circle_filled(pos, 1.8, weak);
            if self.labels && !basics.iter().any(|b| b.name == w.name) {
                place_label(
                    painter, &mut taken, rect, pos, &w.name, &word_font, weak, 3.0,
                );
            }
        }
    }

    /// Interaction: a click or drag chooses the point under the pointer (its power kept); the
    /// hover text names the point under the pointer and the nearest word.
    fn interact(&mut self, mut response: Response, rect: Rect) -> Response {
        if response.clicked() || response.dragged() {
            if let Some(pos) = response.interact_pointer_pos() {
                let p = screen_to_point(rect, pos, self.point.power);
                if p != *self.point {
                    *self.point = p;
                    response.mark_changed();
                }
            }
        }
        if let Some(hover) = response.hover_pos() {
            let p = screen_to_point(rect, hover, self.point.power);
            let near = self
                .model
                .lexicon
                .nearest(&p, 1, crate::emotion::Metric::Disc);
            if let Some((w, _)) = near.first() {
                let polar = p.polar();
                response = response.on_hover_text_at_pointer(format!(
                    "a={:.0} e={:.0}  r={:.0} ω={:.0}°\nnearest: {}",
                    p.activation, p.evaluation, polar.r, polar.omega_deg, w.name
                ));
            }
        }
        response
    }
}

/// Background, rings and axes, with the axes' captions.
fn draw_background(painter: &Painter, rect: Rect, visuals: &Visuals) {
    let centre = rect.center();
    let radius = disc_radius(rect);
    let weak = visuals.weak_text_color();
    let faint = visuals.widgets.noninteractive.bg_stroke.color;
    painter.circle_filled(centre, radius, visuals.extreme_bg_color);
    for ring in [0.25, 0.5, 0.75, 1.0] {
        let width = if ring == 1.0 { 1.5 } else { 0.5 };
        painter.circle_stroke(centre, radius * ring, Stroke::new(width, faint));
    }
    painter.line_segment(
        [centre - Vec2::X * radius, centre + Vec2::X * radius],
        Stroke::new(0.5, faint),
    );
    painter.line_segment(
        [centre - Vec2::Y * radius, centre + Vec2::Y * radius],
        Stroke::new(0.5, faint),
    );
    let caption = FontId::proportional(10.0);
    painter.text(
        centre - Vec2::Y * (radius + 2.0),
        Align2::CENTER_BOTTOM,
        "active",
        caption.clone(),
        weak,
    );
    painter.text(
        centre + Vec2::Y * (radius + 2.0),
        Align2::CENTER_TOP,
        "passive",
        caption.clone(),
        weak,
    );
    painter.text(
        centre - Vec2::X * (radius + 2.0),
        Align2::RIGHT_CENTER,
        "neg",
        caption.clone(),
        weak,
    );
    painter.text(
        centre + Vec2::X * (radius + 2.0),
        Align2::LEFT_CENTER,
        "pos",
        caption,
        weak,
    );
}

/// The chosen point: a ring with a cross.
fn draw_chosen(painter: &Painter, pos: Pos2) {
    let accent = Color32::from_rgb(230, 80, 60);
    painter.circle_stroke(pos, 7.0, Stroke::new(2.0, accent));
    painter.line_segment(
        [pos - Vec2::X * 4.0, pos + Vec2::X * 4.0],
        Stroke::new(1.5, accent),
    );
    painter.line_segment(
        [pos - Vec2::Y * 4.0, pos + Vec2::Y * 4.0],
        Stroke::new(1.5, accent),
    );
}

/// Radius of the disc inside a widget rectangle, in points.
pub fn disc_radius(rect: Rect) -> f32 {
    (0.5 * rect.width().min(rect.height()) - MARGIN).max(1.0)
}

/// Where a point of the space is drawn inside the widget rectangle `rect`.
pub fn point_to_screen(rect: Rect, point: &EmotionPoint) -> Pos2 {
    let p = point.clamped();
    let scale = disc_radius(rect) / AXIS_MAX as f32;
    rect.center() + Vec2::new(p.evaluation as f32 * scale, -(p.activation as f32) * scale)
}

/// The point of the space under a screen position (clamped onto the disc), with a given power.
pub fn screen_to_point(rect: Rect, pos: Pos2, power: f64) -> EmotionPoint {
    let scale = AXIS_MAX as f32 / disc_radius(rect);
    let d = (pos - rect.center()) * scale;
    EmotionPoint::new(f64::from(-d.y), f64::from(d.x), power).clamped()
}

/// Draws `text` next to a dot at `pos` if some side of it is free; records the space used.
#[allow(clippy::too_many_arguments)]
fn place_label(
    painter: &egui::Painter,
    taken: &mut Vec<Rect>,
    bounds: Rect,
    pos: Pos2,
    text: &str,
    font: &FontId,
    color: Color32,
    gap: f32,
) {
    let galley = painter.layout_no_wrap(text.to_string(), font.clone(), color);
    let size = galley.size();
    let candidates = [
        Rect::from_min_size(pos + Vec2::new(gap, -0.5 * size.y), size),
        Rect::from_min_size(pos + Vec2::new(-gap - size.x, -0.5 * size.y), size),
        Rect::from_min_size(pos + Vec2::new(-0.5 * size.x, -gap - size.y), size),
        Rect::from_min_size(pos + Vec2::new(-0.5 * size.x, gap), size),
    ];
    for r in candidates {
        if bounds.contains_rect(r) && !taken.iter().any(|t| t.expand(1.0).intersects(r)) {
            painter.galley(r.min, galley, color);
            taken.push(r);
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapping_round_trips_and_follows_cowie_layout() {
        let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::splat(300.0));
        let anger = EmotionPoint::new(34.0, -35.6, 20.0);
        let pos = point_to_screen(rect, &anger);
        // Negative evaluation is left of centre, positive activation above it.
        assert!(pos.x < rect.center().x && pos.y < rect.center().y);
        let back = screen_to_point(rect, pos, 20.0);
        assert!((back.activation - 34.0).abs() < 1e-3 && (back.evaluation + 35.6).abs() < 1e-3);
        assert_eq!(back.power, 20.0);
        // Outside the disc clamps onto its edge.
        let far = screen_to_point(rect, rect.right_top(), 0.0);
        assert!((far.polar().r - 100.0).abs() < 1e-6);
    }
}
