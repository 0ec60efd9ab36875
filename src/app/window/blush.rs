//! The blush: the level shown fades toward the chosen emotion's blush (the rules of
//! `emotions/bodily.toml`), and paints the skin's region tints of each frame.

use super::App;
use crate::emotion::bodily::BodilySigns;
use crate::render::{FrameState, RegionTint};
use glam::Vec3;

/// Steps of the blush level (0-1) that draw the face anew: finer than 8-bit colour shows.
pub(super) const BLUSH_STEPS: f32 = 1024.0;

impl App {
    /// The blushing and breathing rules, or a notice that there is no blushing.
    pub(super) fn with_bodily_signs(mut self) -> App {
        match BodilySigns::builtin(&self.model.lexicon) {
            Ok(signs) => self.bodily = Some(signs),
            Err(e) => self.notices.push(format!("no blushing: {e}")),
        }
        self
    }

    /// Fades the blush toward the chosen emotion's. Returns whether it is still changing.
    pub(super) fn update_blush(&mut self) -> bool {
        let Some(signs) = &self.bodily else {
            return false;
        };
        let now = self.clock.now();
        let dt = self
            .blush_at
            .map(|t| now.saturating_sub(t).as_secs_f32())
            .unwrap_or(0.0)
            .min(0.5);
        self.blush_at = Some(now);
        let target = signs.blush_target(&self.emotion.point);
        let level = self.blush.update(target, dt, &signs.blush);
        (target - level).abs() > 0.005
    }

    /// Paints the blush level shown into `frame`'s skin tints.
    pub(super) fn paint_blush(&self, frame: &mut FrameState) {
        let Some(signs) = &self.bodily else {
            return;
        };
        let c = signs.blush.colour;
        let strengths = signs.blush.region_strength(self.blush.level);
        for (tint, strength) in frame.tint.iter_mut().zip(strengths) {
            *tint = RegionTint {
                color: Vec3::new(c[0], c[1], c[2]),
                strength,
            };
        }
    }

    /// The blush level shown (0-1).
    pub fn blush_level(&self) -> f32 {
        self.blush.level
    }
}
