//! The app's settings (`assets/app.toml`, compiled in): simulation rate, transition time, window
//! layout, the quality tier and its governor; the user's configuration file
//! (`$XDG_CONFIG_HOME/talking-head/config.toml`) may set `[render] quality`.

use super::sim_thread::SimConfig;
use crate::render::QualityChoice;
use serde::Deserialize;
use std::path::Path;

/// The built-in settings file.
pub const BUILTIN_SETTINGS: &str = include_str!("../../assets/app.toml");

/// Everything in `app.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The simulation thread.
    pub simulation: SimulationSettings,
    /// The window.
    pub window: WindowSettings,
    /// The face's quality tier and the frame-time governor.
    pub render: RenderSettings,
}

/// Table `[render]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSettings {
    /// `auto` or a tier's name.
    pub quality: String,
    /// The frame rate the governor keeps.
    pub target_fps: f64,
    /// Share of missed frames in the window that steps down.
    pub miss_share: f64,
    /// The window judged, seconds.
    pub window_s: f64,
    /// Share of the budget a probe may use to step up.
    pub headroom: f64,
    /// Fitting frames before a probe, seconds.
    pub up_after_s: f64,
    /// Frames of a probe.
    pub probe_frames: u32,
    /// First wait before retrying a tier that had to be left, seconds.
    pub retry_s: f64,
    /// Frames not judged after a change, seconds.
    pub settle_s: f64,
}

impl RenderSettings {
    /// The quality asked for.
    pub fn quality_choice(&self) -> Result<QualityChoice, String> {
        self.quality
            .parse()
            .map_err(|e: crate::render::RenderError| e.to_string())
    }
}

/// Table `[simulation]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSettings {
    /// Steps per second.
    pub rate_hz: f64,
    /// Time to cover 95 % of a transition, seconds.
    pub transition_s: f64,
    /// Most steps run at one wake-up.
    pub max_catch_up: u32,
    /// Commands the channel holds.
    pub channel_capacity: usize,
}

/// Table `[window]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowSettings {
    /// Initial inner width, points.
    pub width: f32,
    /// Initial inner height, points.
    pub height: f32,
    /// Width of the emotion panel, points.
    pub emotion_panel_width: f32,
    /// Width of the expert panel, points.
    pub expert_panel_width: f32,
}

/// A settings file that does not parse or makes no sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct SettingsError {
    /// The file.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

impl Settings {
    /// The built-in settings.
    pub fn builtin() -> Result<Settings, SettingsError> {
        Settings::from_toml(BUILTIN_SETTINGS, "assets/app.toml")
    }

    /// Parses and checks a settings file.
    pub fn from_toml(text: &str, file: &str) -> Result<Settings, SettingsError> {
        let err = |message: String| SettingsError {
            file: file.to_string(),
            message,
        };
        let s: Settings = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        let sim = &s.simulation;
        if !(sim.rate_hz.is_finite() && (1.0..=1000.0).contains(&sim.rate_hz)) {
            return Err(err(format!(
                "simulation.rate_hz = {} is outside 1-1000",
                sim.rate_hz
            )));
        }
        if !(sim.transition_s.is_finite() && sim.transition_s >= 0.0) {
            return Err(err(format!(
                "simulation.transition_s = {} must be a time of 0 s or more",
                sim.transition_s
            )));
        }
        if sim.max_catch_up == 0 || sim.channel_capacity == 0 {
            return Err(err(
                "simulation.max_catch_up and channel_capacity must be at least 1".into(),
            ));
        }
        let w = &s.window;
        for (name, v) in [
            ("width", w.width),
            ("height", w.height),
            ("emotion_panel_width", w.emotion_panel_width),
            ("expert_panel_width", w.expert_panel_width),
        ] {
            if !(v.is_finite() && (100.0..=10_000.0).contains(&v)) {
                return Err(err(format!("window.{name} = {v} must be 100-10000 points")));
            }
        }
        let r = &s.render;
        r.quality_choice()
            .map_err(|e| err(format!("render.quality: {e}")))?;
        for (name, v, lo, hi) in [
            ("target_fps", r.target_fps, 1.0, 240.0),
            ("miss_share", r.miss_share, 0.0, 1.0),
            ("window_s", r.window_s, 0.1, 60.0),
            ("headroom", r.headroom, 0.05, 1.0),
            ("up_after_s", r.up_after_s, 0.1, 600.0),
            ("retry_s", r.retry_s, 0.0, 3600.0),
            ("settle_s", r.settle_s, 0.0, 10.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(err(format!("render.{name} = {v} is outside {lo}-{hi}")));
            }
        }
        if !(1..=100).contains(&r.probe_frames) {
            return Err(err(format!(
                "render.probe_frames = {} is outside 1-100",
                r.probe_frames
            )));
        }
        Ok(s)
    }

    /// Takes `[render] quality` from a user configuration file's text, if it has one (the
    /// file's other tables belong to others and are left alone). Returns whether it did.
    pub fn apply_user_config(&mut self, text: &str, file: &Path) -> Result<bool, SettingsError> {
        #[derive(Deserialize)]
        struct UserConfig {
            render: Option<UserRender>,
        }
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct UserRender {
            quality: Option<String>,
        }
        let err = |message: String| SettingsError {
            file: file.display().to_string(),
            message,
        };
        let c: UserConfig = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        let Some(quality) = c.render.and_then(|r| r.quality) else {
            return Ok(false);
        };
        let choice: QualityChoice = quality
            .parse()
            .map_err(|e: crate::render::RenderError| err(format!("[render] quality: {e}")))?;
        self.render.quality = choice.to_string();
        Ok(true)
    }

    /// The simulation thread's settings.
    pub fn sim_config(&self) -> SimConfig {
        SimConfig {
            rate_hz: self.simulation.rate_hz,
            transition_s: self.simulation.transition_s,
            max_catch_up: self.simulation.max_catch_up,
            channel_capacity: self.simulation.channel_capacity,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_settings_step_at_40_hz() {
        let s = Settings::builtin().expect("settings");
        assert_eq!(s.simulation.rate_hz, 40.0);
        assert_eq!(s.sim_config().dt(), std::time::Duration::from_millis(25));
    }

    #[test]
    fn the_quality_is_automatic_unless_the_user_config_says_otherwise() {
        let mut s = Settings::builtin().expect("settings");
        assert_eq!(s.render.quality_choice(), Ok(QualityChoice::Auto));
        let file = Path::new("config.toml");
        let other = "[voices]\ndirs = [\"/x\"]\n";
        assert_eq!(s.apply_user_config(other, file), Ok(false));
        let text = "[voices]\ndirs = []\n\n[render]\nquality = \"Balanced\"\n";
        assert_eq!(s.apply_user_config(text, file), Ok(true));
        assert_eq!(
            s.render.quality_choice(),
            Ok(QualityChoice::Tier("balanced".into()))
        );
        let err = s
            .apply_user_config("[render]\nqualty = \"fast\"\n", file)
            .expect_err("misspelt");
        assert!(err.to_string().contains("config.toml"), "{err}");
        let err = s
            .apply_user_config("[render]\nquality = \"\"\n", file)
            .expect_err("empty");
        assert!(err.to_string().contains("quality"), "{err}");
    }

    #[test]
    fn bad_settings_name_the_field() {
        let text = BUILTIN_SETTINGS.replace("rate_hz = 40.0", "rate_hz = 0.0");
        let err = Settings::from_toml(&text, "x.toml").expect_err("zero rate");
        assert!(err.to_string().contains("rate_hz = 0"), "{err}");
        let text = BUILTIN_SETTINGS.replace("target_fps = 30.0", "target_fps = 0.0");
        let err = Settings::from_toml(&text, "x.toml").expect_err("zero fps");
        assert!(err.to_string().contains("render.target_fps"), "{err}");
        let err = Settings::from_toml("[simulation]\nrate = 3", "x.toml").expect_err("unknown");
        assert!(err.to_string().starts_with("x.toml:"), "{err}");
    }
}
