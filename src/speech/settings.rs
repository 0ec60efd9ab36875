//! Prosodic settings as MaryXML's `prosody` element carries them, and how MARY applies them:
//! relative settings add up as `100 + Σ delta` over nested elements; pitch, range and their
//! dynamics reshape a phrase's topline and baseline in MARY's order (pitch, range,
//! pitch-dynamics, range-dynamics).
//!
//! Main types: [`ProsodyAttrs`] (one element's attributes), [`Settings`] (the effect of a
//! nesting chain), [`PitchLines`] (a phrase's topline and baseline).
//!
//! ```
//! use talking_head::speech::settings::{PitchLines, ProsodyAttrs, Settings};
//! let mut a = ProsodyAttrs::default();
//! a.set("rate", "+25%").unwrap();
//! a.set("range", "6st").unwrap();
//! a.set("pitch", "+15%").unwrap();
//! assert_eq!(Settings::of(&[a.clone()]).rate, 125.0);
//! let voice = PitchLines::flat(130.0, 100.0);
//! let lines = voice.apply(&a);
//! assert!((lines.base_start_hz - 115.0).abs() < 1e-9);
//! assert!((lines.top_start_hz / lines.base_start_hz - 1.0595f64.powf(6.0)).abs() < 1e-9);
//! ```

use crate::emotion::EmotionPoint;
use crate::limits::compact;

/// The range of a percentage setting (a delta such as `rate="+20%"`, or a percent pitch or
/// range change): ten times either way. (MARY's emotion rules go a little past −100 % for
/// extreme emotions, e.g. an accent slope of −104 %; what such a setting computes is kept in
/// range where it is used.) Wider values are refused, so sums over nested elements stay
/// finite.
pub const PERCENT_RANGE: (f64, f64) = (-1000.0, 1000.0);
/// The largest change in semitones (four octaves either way).
pub const MAX_SEMITONES: f64 = 48.0;
/// The largest pitch, range or pitch change in Hz.
pub const MAX_HZ: f64 = 2000.0;
/// The lines a chain of `prosody` elements gives stay within these frequencies after each
/// element (Hz), so no nesting of finite settings makes them infinite.
pub const LINE_HZ: (f64, f64) = (1.0, 20_000.0);

/// A `pitch` value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PitchValue {
    /// `+15%`: scale top- and baseline.
    Percent(f64),
    /// `+2st`: shift by semitones.
    Semitones(f64),
    /// `+20`: shift by Hz.
    HzDelta(f64),
    /// `120`: move the baseline mean to this many Hz.
    Hz(f64),
}

/// A `range` value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RangeValue {
    /// `+25%`: stretch top − base.
    Percent(f64),
    /// `+2st`: stretch top − base by semitones.
    SemitonesDelta(f64),
    /// `+15`: raise the topline by Hz.
    HzDelta(f64),
    /// `6st`: the topline lies this many semitones above the baseline.
    Semitones(f64),
    /// `60`: the topline lies this many Hz above the baseline mean.
    Hz(f64),
}

/// A `pitch-dynamics` or `range-dynamics` value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DynamicsValue {
    /// `-15%`: end/start = 1 − 0.15, mean kept.
    Percent(f64),
    /// `+15`: start − end = 15 Hz, mean kept.
    HzDelta(f64),
    /// `+2st`: end/start = 1.0595², mean kept.
    Semitones(f64),
}

/// A `volume` value on MARY's 0-100 scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VolumeValue {
    /// `+10%`: add to the volume.
    Delta(f64),
    /// `63`: set the volume.
    Absolute(f64),
}

/// MARY's `preferred-accent-shape`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AccentShape {
    /// L+H*.
    Rising,
    /// H+L*.
    Falling,
    /// L* and H* in turn.
    Alternating,
}

/// MARY's `preferred-boundary-type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoundaryType {
    /// H-H% and H-.
    High,
    /// L-L% and L-.
    Low,
}

/// The attributes of one `prosody` element (all optional), plus the emotion it realises
/// (written as our `emotion` attribute so a read document knows it).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProsodyAttrs {
    /// The emotion these settings come from.
    pub emotion: Option<EmotionPoint>,
    /// `pitch`.
    pub pitch: Option<PitchValue>,
    /// `pitch-dynamics`.
    pub pitch_dynamics: Option<DynamicsValue>,
    /// `range`.
    pub range: Option<RangeValue>,
    /// `range-dynamics`.
    pub range_dynamics: Option<DynamicsValue>,
    /// `accent-prominence` (percent delta).
    pub accent_prominence: Option<f64>,
    /// `preferred-accent-shape`.
    pub accent_shape: Option<AccentShape>,
    /// `accent-slope` (percent delta).
    pub accent_slope: Option<f64>,
    /// `preferred-boundary-type`.
    pub boundary_type: Option<BoundaryType>,
    /// `rate` (percent delta).
    pub rate: Option<f64>,
    /// `number-of-pauses` (percent delta).
    pub number_of_pauses: Option<f64>,
    /// `pause-duration` (percent delta).
    pub pause_duration: Option<f64>,
    /// `vowel-duration` (percent delta).
    pub vowel_duration: Option<f64>,
    /// `nasal-duration` (percent delta).
    pub nasal_duration: Option<f64>,
    /// `liquid-duration` (percent delta).
    pub liquid_duration: Option<f64>,
    /// `plosive-duration` (percent delta).
    pub plosive_duration: Option<f64>,
    /// `fricative-duration` (percent delta).
    pub fricative_duration: Option<f64>,
    /// `glide-duration` (percent delta).
    pub glide_duration: Option<f64>,
    /// `volume`.
    pub volume: Option<VolumeValue>,
}

/// A number with at most two decimals, no trailing zeros (`6`, `5.4`, `-0.25`).
pub fn fmt_num(x: f64) -> String {
    let r = round2(x);
    let r = if r == 0.0 { 0.0 } else { r };
    let s = format!("{r:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Why a prosody setting or a markup value cannot be used ([`ProsodyAttrs::set`],
/// [`ProsodyAttrs::check`], an SSML break's time).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SettingError {
    /// No setting has this name (readers warn and go on).
    #[error("unknown prosody attribute `{}`", crate::limits::quote(.name))]
    Unknown {
        /// The name given.
        name: String,
    },
    /// The value is unreadable or out of its range; the message says which and why.
    #[error("{0}")]
    Invalid(String),
}

impl From<String> for SettingError {
    /// A message of what is wrong with a value.
    fn from(message: String) -> Self {
        SettingError::Invalid(message)
    }
}

/// A signed number (`+15`, `-3`, `+0`).
pub fn fmt_signed(x: f64) -> String {
    let s = fmt_num(x);
    if s.starts_with('-') {
        s
    } else {
        format!("+{s}")
    }
}

fn parse_num(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number", crate::limits::quote(s)))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "`{}` is not a finite number",
            crate::limits::quote(s)
        ))
    }
}

fn is_signed(s: &str) -> bool {
    s.starts_with('+') || s.starts_with('-')
}

fn parse_percent_delta(name: &str, s: &str) -> Result<f64, String> {
    let t = s.trim();
    match t.strip_suffix('%') {
        Some(n) if is_signed(n) => parse_num(n),
        _ => Err(format!(
            "`{name}` takes a signed percentage such as `+20%`, got `{s}`"
        )),
    }
}

fn parse_dynamics(name: &str, s: &str) -> Result<DynamicsValue, String> {
    let t = s.trim();
    if let Some(n) = t.strip_suffix('%') {
        if is_signed(n) {
            return Ok(DynamicsValue::Percent(parse_num(n)?));
        }
    } else if let Some(n) = t.strip_suffix("st") {
        if is_signed(n) {
            return Ok(DynamicsValue::Semitones(parse_num(n)?));
        }
    } else if is_signed(t) {
        return Ok(DynamicsValue::HzDelta(parse_num(t.trim_end_matches("Hz"))?));
    }
    Err(format!(
        "`{name}` takes `+20%`, `+2st` or `+15` (Hz), got `{s}`"
    ))
}

/// `x` rounded to two decimals, as MaryXML writes numbers. Numbers too large to have
/// decimals (beyond 2^52 / 100) are themselves, so that no finite number overflows here.
pub fn round2(x: f64) -> f64 {
    if x.abs() < 4.5e13 {
        (x * 100.0).round() / 100.0
    } else {
        x
    }
}

impl ProsodyAttrs {
    /// The same settings with every number rounded to what MaryXML writes (two decimals), so
    /// that a document read back from its MaryXML is exactly the document written.
    pub fn quantized(mut self) -> Self {
        let r = round2;
        self.emotion = self
            .emotion
            .map(|p| EmotionPoint::new(r(p.activation), r(p.evaluation), r(p.power)));
        self.pitch = self.pitch.map(|v| match v {
            PitchValue::Percent(x) => PitchValue::Percent(r(x)),
            PitchValue::Semitones(x) => PitchValue::Semitones(r(x)),
            PitchValue::HzDelta(x) => PitchValue::HzDelta(r(x)),
            PitchValue::Hz(x) => PitchValue::Hz(r(x)),
        });
        self.range = self.range.map(|v| match v {
            RangeValue::Percent(x) => RangeValue::Percent(r(x)),
            RangeValue::SemitonesDelta(x) => RangeValue::SemitonesDelta(r(x)),
            RangeValue::HzDelta(x) => RangeValue::HzDelta(r(x)),
            RangeValue::Semitones(x) => RangeValue::Semitones(r(x)),
            RangeValue::Hz(x) => RangeValue::Hz(r(x)),
        });
        let dynamics = |d: DynamicsValue| match d {
            DynamicsValue::Percent(x) => DynamicsValue::Percent(r(x)),
            DynamicsValue::HzDelta(x) => DynamicsValue::HzDelta(r(x)),
            DynamicsValue::Semitones(x) => DynamicsValue::Semitones(r(x)),
        };
        self.pitch_dynamics = self.pitch_dynamics.map(dynamics);
        self.range_dynamics = self.range_dynamics.map(dynamics);
        for v in [
            &mut self.accent_prominence,
            &mut self.accent_slope,
            &mut self.rate,
            &mut self.number_of_pauses,
            &mut self.pause_duration,
            &mut self.vowel_duration,
            &mut self.nasal_duration,
            &mut self.liquid_duration,
            &mut self.plosive_duration,
            &mut self.fricative_duration,
            &mut self.glide_duration,
        ] {
            *v = v.map(r);
        }
        self.volume = self.volume.map(|v| match v {
            VolumeValue::Delta(x) => VolumeValue::Delta(r(x)),
            VolumeValue::Absolute(x) => VolumeValue::Absolute(r(x)),
        });
        self
    }

    /// Checks every number against its range ([`PERCENT_RANGE`], [`MAX_SEMITONES`],
    /// [`MAX_HZ`], volume 0-100 or a delta of ±100): what `set`, the SSML reader and the
    /// emotion rules give is checked here, after their unit arithmetic.
    pub fn check(&self) -> Result<(), SettingError> {
        self.check_ranges().map_err(SettingError::Invalid)
    }

    fn check_ranges(&self) -> Result<(), String> {
        if let Some((name, v)) = self.first_non_finite() {
            return Err(format!("`{name}` is {}, not a finite number", compact(v)));
        }
        let pct = |name: &str, x: f64| -> Result<(), String> {
            if (PERCENT_RANGE.0..=PERCENT_RANGE.1).contains(&x) {
                Ok(())
            } else {
                Err(format!(
                    "`{name}` {}% is outside {}% to +{}%",
                    compact(x),
                    PERCENT_RANGE.0,
                    PERCENT_RANGE.1
                ))
            }
        };
        let st = |name: &str, x: f64| -> Result<(), String> {
            if x.abs() <= MAX_SEMITONES {
                Ok(())
            } else {
                Err(format!(
                    "`{name}` {} semitones is more than {MAX_SEMITONES} either way",
                    compact(x)
                ))
            }
        };
        let hz = |name: &str, x: f64| -> Result<(), String> {
            if x.abs() <= MAX_HZ {
                Ok(())
            } else {
                Err(format!(
                    "`{name}` {} Hz is more than {MAX_HZ} Hz either way",
                    compact(x)
                ))
            }
        };
        match self.pitch {
            // An absolute pitch is a frequency a voice can have (and stays one once written
            // with two decimals).
            Some(PitchValue::Hz(x)) if x < 1.0 => {
                return Err(format!("`pitch` {} Hz is below 1 Hz", compact(x)))
            }
            Some(PitchValue::Percent(x)) => pct("pitch", x)?,
            Some(PitchValue::Semitones(x)) => st("pitch", x)?,
            Some(PitchValue::HzDelta(x) | PitchValue::Hz(x)) => hz("pitch", x)?,
            None => {}
        }
        match self.range {
            Some(RangeValue::Percent(x)) => pct("range", x)?,
            Some(RangeValue::SemitonesDelta(x) | RangeValue::Semitones(x)) => st("range", x)?,
            Some(RangeValue::HzDelta(x) | RangeValue::Hz(x)) => hz("range", x)?,
            None => {}
        }
        for (name, d) in [
            ("pitch-dynamics", self.pitch_dynamics),
            ("range-dynamics", self.range_dynamics),
        ] {
            match d {
                Some(DynamicsValue::Percent(x)) => pct(name, x)?,
                Some(DynamicsValue::Semitones(x)) => st(name, x)?,
                Some(DynamicsValue::HzDelta(x)) => hz(name, x)?,
                None => {}
            }
        }
        for (name, v) in [
            ("accent-prominence", self.accent_prominence),
            ("accent-slope", self.accent_slope),
            ("rate", self.rate),
            ("number-of-pauses", self.number_of_pauses),
            ("pause-duration", self.pause_duration),
            ("vowel-duration", self.vowel_duration),
            ("nasal-duration", self.nasal_duration),
            ("liquid-duration", self.liquid_duration),
            ("plosive-duration", self.plosive_duration),
            ("fricative-duration", self.fricative_duration),
            ("glide-duration", self.glide_duration),
        ] {
            if let Some(x) = v {
                pct(name, x)?;
            }
        }
        match self.volume {
            Some(VolumeValue::Delta(x)) if x.abs() > 100.0 => Err(format!(
                "`volume` change {} is more than the whole 0-100 scale",
                compact(x)
            )),
            Some(VolumeValue::Absolute(x)) if !(0.0..=100.0).contains(&x) => {
                Err(format!("`volume` lies in 0-100, got {}", compact(x)))
            }
            _ => Ok(()),
        }
    }

    /// The first number among the attributes that is not finite, with its attribute's name.
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        let emotion = self
            .emotion
            .map(|p| [p.activation, p.evaluation, p.power])
            .unwrap_or_default();
        let pitch = self.pitch.map(|v| match v {
            PitchValue::Percent(x)
            | PitchValue::Semitones(x)
            | PitchValue::HzDelta(x)
            | PitchValue::Hz(x) => x,
        });
        let range = self.range.map(|v| match v {
            RangeValue::Percent(x)
            | RangeValue::SemitonesDelta(x)
            | RangeValue::HzDelta(x)
            | RangeValue::Semitones(x)
            | RangeValue::Hz(x) => x,
        });
        let dynamics = |d: Option<DynamicsValue>| {
            d.map(|d| match d {
                DynamicsValue::Percent(x)
                | DynamicsValue::HzDelta(x)
                | DynamicsValue::Semitones(x) => x,
            })
        };
        let volume = self.volume.map(|v| match v {
            VolumeValue::Delta(x) | VolumeValue::Absolute(x) => x,
        });
        let named = [
            ("emotion", Some(emotion[0])),
            ("emotion", Some(emotion[1])),
            ("emotion", Some(emotion[2])),
            ("pitch", pitch),
            ("range", range),
            ("pitch-dynamics", dynamics(self.pitch_dynamics)),
            ("range-dynamics", dynamics(self.range_dynamics)),
            ("accent-prominence", self.accent_prominence),
            ("accent-slope", self.accent_slope),
            ("rate", self.rate),
            ("number-of-pauses", self.number_of_pauses),
            ("pause-duration", self.pause_duration),
            ("vowel-duration", self.vowel_duration),
            ("nasal-duration", self.nasal_duration),
            ("liquid-duration", self.liquid_duration),
            ("plosive-duration", self.plosive_duration),
            ("fricative-duration", self.fricative_duration),
            ("glide-duration", self.glide_duration),
            ("volume", volume),
        ];
        named
            .into_iter()
            .find_map(|(n, v)| v.filter(|x| !x.is_finite()).map(|x| (n, x)))
    }

    /// Whether no attribute is set.
    pub fn is_empty(&self) -> bool {
        *self == ProsodyAttrs::default()
    }

    /// Sets an attribute from its MaryXML name and value. Unknown names are an error.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), SettingError> {
        self.set_value(name, value)?;
        self.check()
    }

    fn set_value(&mut self, name: &str, value: &str) -> Result<(), SettingError> {
        let v = value.trim();
        match name {
            "emotion" => {
                let spec: crate::emotion::EmotionSpec = v
                    .parse()
                    .map_err(|e: crate::emotion::EmotionError| e.to_string())?;
                match spec {
                    crate::emotion::EmotionSpec::Cartesian(p) => self.emotion = Some(p),
                    _ => {
                        return Err(SettingError::Invalid(format!(
                            "`emotion` takes `a=…,e=…,p=…`, got `{value}`"
                        )))
                    }
                }
            }
            "pitch" => {
                self.pitch = Some(if let Some(n) = v.strip_suffix('%') {
                    if !is_signed(n) {
                        return Err(SettingError::Invalid(format!(
                            "`pitch` percentages are signed (`+15%`), got `{value}`"
                        )));
                    }
                    PitchValue::Percent(parse_num(n)?)
                } else if let Some(n) = v.strip_suffix("st") {
                    PitchValue::Semitones(parse_num(n)?)
                } else if is_signed(v) {
                    PitchValue::HzDelta(parse_num(v.trim_end_matches("Hz"))?)
                } else {
                    let hz = parse_num(v.trim_end_matches("Hz"))?;
                    if hz <= 0.0 {
                        return Err(SettingError::Invalid(format!(
                            "`pitch` must be positive, got `{value}`"
                        )));
                    }
                    PitchValue::Hz(hz)
                })
            }
            "range" => {
                self.range = Some(if let Some(n) = v.strip_suffix('%') {
                    if !is_signed(n) {
                        return Err(SettingError::Invalid(format!(
                            "`range` percentages are signed (`+25%`), got `{value}`"
                        )));
                    }
                    RangeValue::Percent(parse_num(n)?)
                } else if let Some(n) = v.strip_suffix("st") {
                    if is_signed(n) {
                        RangeValue::SemitonesDelta(parse_num(n)?)
                    } else {
                        RangeValue::Semitones(parse_num(n)?)
                    }
                } else if is_signed(v) {
                    RangeValue::HzDelta(parse_num(v.trim_end_matches("Hz"))?)
                } else {
                    RangeValue::Hz(parse_num(v.trim_end_matches("Hz"))?)
                })
            }
            "pitch-dynamics" => self.pitch_dynamics = Some(parse_dynamics(name, v)?),
            "range-dynamics" => self.range_dynamics = Some(parse_dynamics(name, v)?),
            "accent-prominence" => self.accent_prominence = Some(parse_percent_delta(name, v)?),
            "accent-slope" => self.accent_slope = Some(parse_percent_delta(name, v)?),
            "rate" => self.rate = Some(parse_percent_delta(name, v)?),
            "number-of-pauses" => self.number_of_pauses = Some(parse_percent_delta(name, v)?),
            "pause-duration" => self.pause_duration = Some(parse_percent_delta(name, v)?),
            "vowel-duration" => self.vowel_duration = Some(parse_percent_delta(name, v)?),
            "nasal-duration" => self.nasal_duration = Some(parse_percent_delta(name, v)?),
            "liquid-duration" => self.liquid_duration = Some(parse_percent_delta(name, v)?),
            "plosive-duration" => self.plosive_duration = Some(parse_percent_delta(name, v)?),
            "fricative-duration" => self.fricative_duration = Some(parse_percent_delta(name, v)?),
            "glide-duration" => self.glide_duration = Some(parse_percent_delta(name, v)?),
            "preferred-accent-shape" => {
                self.accent_shape = Some(match v {
                    "rising" => AccentShape::Rising,
                    "falling" => AccentShape::Falling,
                    "alternating" => AccentShape::Alternating,
                    _ => {
                        return Err(SettingError::Invalid(format!(
                        "`preferred-accent-shape` is rising, falling or alternating, got `{value}`"
                    )))
                    }
                })
            }
            "preferred-boundary-type" => {
                self.boundary_type = Some(match v {
                    "high" => BoundaryType::High,
                    "low" => BoundaryType::Low,
                    _ => {
                        return Err(SettingError::Invalid(format!(
                            "`preferred-boundary-type` is high or low, got `{value}`"
                        )))
                    }
                })
            }
            "volume" => {
                self.volume = Some(match v {
                    "silent" => VolumeValue::Absolute(0.0),
                    "soft" => VolumeValue::Absolute(25.0),
                    "medium" => VolumeValue::Absolute(50.0),
                    "loud" => VolumeValue::Absolute(75.0),
                    _ => {
                        if let Some(n) = v.strip_suffix('%') {
                            VolumeValue::Delta(parse_num(n)?)
                        } else {
                            let x = parse_num(v)?;
                            if !(0.0..=100.0).contains(&x) {
                                return Err(SettingError::Invalid(format!(
                                    "`volume` lies in 0-100, got `{value}`"
                                )));
                            }
                            VolumeValue::Absolute(x)
                        }
                    }
                })
            }
            other => {
                return Err(SettingError::Unknown {
                    name: other.to_string(),
                })
            }
        }
        Ok(())
    }

    /// The attributes as MaryXML writes them, in a fixed order.
    pub fn to_attributes(&self) -> Vec<(&'static str, String)> {
        let mut out: Vec<(&'static str, String)> = Vec::new();
        if let Some(p) = self.emotion {
            out.push((
                "emotion",
                format!(
                    "a={},e={},p={}",
                    fmt_num(p.activation),
                    fmt_num(p.evaluation),
                    fmt_num(p.power)
                ),
            ));
        }
        if let Some(p) = self.pitch {
            out.push((
                "pitch",
                match p {
                    PitchValue::Percent(x) => format!("{}%", fmt_signed(x)),
                    PitchValue::Semitones(x) => format!("{}st", fmt_signed(x)),
                    PitchValue::HzDelta(x) => fmt_signed(x),
                    PitchValue::Hz(x) => fmt_num(x),
                },
            ));
        }
        let dynamics = |d: DynamicsValue| match d {
            DynamicsValue::Percent(x) => format!("{}%", fmt_signed(x)),
            DynamicsValue::HzDelta(x) => fmt_signed(x),
            DynamicsValue::Semitones(x) => format!("{}st", fmt_signed(x)),
        };
        if let Some(d) = self.pitch_dynamics {
            out.push(("pitch-dynamics", dynamics(d)));
        }
        if let Some(r) = self.range {
            out.push((
                "range",
                match r {
                    RangeValue::Percent(x) => format!("{}%", fmt_signed(x)),
                    RangeValue::SemitonesDelta(x) => format!("{}st", fmt_signed(x)),
                    RangeValue::HzDelta(x) => fmt_signed(x),
                    RangeValue::Semitones(x) => format!("{}st", fmt_num(x)),
                    RangeValue::Hz(x) => fmt_num(x),
                },
            ));
        }
        if let Some(d) = self.range_dynamics {
            out.push(("range-dynamics", dynamics(d)));
        }
        if let Some(s) = self.accent_shape {
            out.push((
                "preferred-accent-shape",
                match s {
                    AccentShape::Rising => "rising",
                    AccentShape::Falling => "falling",
                    AccentShape::Alternating => "alternating",
                }
                .to_string(),
            ));
        }
        let pct = |x: f64| format!("{}%", fmt_signed(x));
        for (name, v) in [
            ("accent-slope", self.accent_slope),
            ("accent-prominence", self.accent_prominence),
        ] {
            if let Some(x) = v {
                out.push((name, pct(x)));
            }
        }
        if let Some(b) = self.boundary_type {
            out.push((
                "preferred-boundary-type",
                match b {
                    BoundaryType::High => "high",
                    BoundaryType::Low => "low",
                }
                .to_string(),
            ));
        }
        for (name, v) in [
            ("rate", self.rate),
            ("number-of-pauses", self.number_of_pauses),
            ("pause-duration", self.pause_duration),
            ("vowel-duration", self.vowel_duration),
            ("nasal-duration", self.nasal_duration),
            ("liquid-duration", self.liquid_duration),
            ("plosive-duration", self.plosive_duration),
            ("fricative-duration", self.fricative_duration),
            ("glide-duration", self.glide_duration),
        ] {
            if let Some(x) = v {
                out.push((name, pct(x)));
            }
        }
        if let Some(v) = self.volume {
            out.push((
                "volume",
                match v {
                    VolumeValue::Delta(x) => format!("{}%", fmt_signed(x)),
                    VolumeValue::Absolute(x) => fmt_num(x),
                },
            ));
        }
        out
    }
}

/// The effective relative settings of a nesting chain of `prosody` elements (100 = neutral),
/// with the innermost accent shape, boundary type and emotion.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Speaking rate, percent.
    pub rate: f64,
    /// Accent prominence, percent.
    pub accent_prominence: f64,
    /// Accent slope, percent.
    pub accent_slope: f64,
    /// Number of pauses, percent.
    pub number_of_pauses: f64,
    /// Pause duration, percent.
    pub pause_duration: f64,
    /// Vowel durations, percent.
    pub vowel_duration: f64,
    /// Nasal durations, percent.
    pub nasal_duration: f64,
    /// Liquid durations, percent.
    pub liquid_duration: f64,
    /// Plosive (and affricate) durations, percent.
    pub plosive_duration: f64,
    /// Fricative durations, percent.
    pub fricative_duration: f64,
    /// Glide durations, percent.
    pub glide_duration: f64,
    /// Volume, 0-100.
    pub volume: f64,
    /// Preferred accent shape.
    pub accent_shape: Option<AccentShape>,
    /// Preferred boundary type.
    pub boundary_type: Option<BoundaryType>,
    /// The emotion in force.
    pub emotion: EmotionPoint,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rate: 100.0,
            accent_prominence: 100.0,
            accent_slope: 100.0,
            number_of_pauses: 100.0,
            pause_duration: 100.0,
            vowel_duration: 100.0,
            nasal_duration: 100.0,
            liquid_duration: 100.0,
            plosive_duration: 100.0,
            fricative_duration: 100.0,
            glide_duration: 100.0,
            volume: 50.0,
            accent_shape: None,
            boundary_type: None,
            emotion: EmotionPoint::NEUTRAL,
        }
    }
}

impl Settings {
    /// The settings of a chain, outermost element first: deltas add up, MARY's way.
    pub fn of(chain: &[ProsodyAttrs]) -> Settings {
        let mut s = Settings::default();
        for a in chain {
            let add = |x: &mut f64, d: Option<f64>| {
                if let Some(d) = d {
                    *x += d;
                }
            };
            add(&mut s.rate, a.rate);
            add(&mut s.accent_prominence, a.accent_prominence);
            add(&mut s.accent_slope, a.accent_slope);
            add(&mut s.number_of_pauses, a.number_of_pauses);
            add(&mut s.pause_duration, a.pause_duration);
            add(&mut s.vowel_duration, a.vowel_duration);
            add(&mut s.nasal_duration, a.nasal_duration);
            add(&mut s.liquid_duration, a.liquid_duration);
            add(&mut s.plosive_duration, a.plosive_duration);
            add(&mut s.fricative_duration, a.fricative_duration);
            add(&mut s.glide_duration, a.glide_duration);
            match a.volume {
                Some(VolumeValue::Delta(d)) => s.volume = (s.volume + d).clamp(0.0, 100.0),
                Some(VolumeValue::Absolute(v)) => s.volume = v.clamp(0.0, 100.0),
                None => {}
            }
            if a.accent_shape.is_some() {
                s.accent_shape = a.accent_shape;
            }
            if a.boundary_type.is_some() {
                s.boundary_type = a.boundary_type;
            }
            if let Some(e) = a.emotion {
                s.emotion = e;
            }
        }
        // A rate of zero or below would make durations infinite; MARY guards the slope the
        // same way.
        s.rate = s.rate.max(1.0);
        s
    }

    /// MARY's tempo: the factor (percent) every Klatt duration is multiplied by, 10000/rate.
    pub fn tempo(&self) -> f64 {
        10000.0 / self.rate
    }

    /// The smallest break index realised as a pause (MARY's `number-of-pauses` rule):
    /// ≤ 50 → 5, ≤ 75 → 4, > 150 → 1, > 125 → 2, else 3; one less when rate < 90.
    pub fn min_break_index(&self) -> u8 {
        let n = self.number_of_pauses;
        let mut bi = if n <= 50.0 {
            5
        } else if n <= 75.0 {
            4
        } else if n > 150.0 {
            1
        } else if n > 125.0 {
            2
        } else {
            3
        };
        if self.rate < 90.0 && bi > 1 {
            bi -= 1;
        }
        bi
    }
}

/// A phrase's topline and baseline: straight lines in Hz between `start_ms` and `end_ms`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchLines {
    /// Topline at the start.
    pub top_start_hz: f64,
    /// Topline at the end.
    pub top_end_hz: f64,
    /// Baseline at the start.
    pub base_start_hz: f64,
    /// Baseline at the end.
    pub base_end_hz: f64,
    /// Start time.
    pub start_ms: f64,
    /// End time.
    pub end_ms: f64,
}

/// MARY's semitone factor.
pub const SEMITONE: f64 = 1.0595;

impl PitchLines {
    /// Level lines (for examples and tests).
    pub fn flat(top_hz: f64, base_hz: f64) -> Self {
        PitchLines {
            top_start_hz: top_hz,
            top_end_hz: top_hz,
            base_start_hz: base_hz,
            base_end_hz: base_hz,
            start_ms: 0.0,
            end_ms: 1.0,
        }
    }

    fn at(&self, a: f64, b: f64, t_ms: f64) -> f64 {
        let span = self.end_ms - self.start_ms;
        if span <= 0.0 {
            return a;
        }
        let x = ((t_ms - self.start_ms) / span).clamp(0.0, 1.0);
        a + (b - a) * x
    }

    /// The topline at a time.
    pub fn top(&self, t_ms: f64) -> f64 {
        self.at(self.top_start_hz, self.top_end_hz, t_ms)
    }

    /// The baseline at a time.
    pub fn base(&self, t_ms: f64) -> f64 {
        self.at(self.base_start_hz, self.base_end_hz, t_ms)
    }

    /// The frequency `per_mille` of the way from baseline (0) to topline (1000) at a time.
    pub fn hz(&self, per_mille: f64, t_ms: f64) -> f64 {
        let b = self.base(t_ms);
        b + per_mille * (self.top(t_ms) - b) / 1000.0
    }

    /// The same lines over another time span.
    pub fn with_times(mut self, start_ms: f64, end_ms: f64) -> Self {
        self.start_ms = start_ms;
        self.end_ms = end_ms;
        self
    }

    /// The lines as modified by one `prosody` element (MARY's order: pitch, range,
    /// pitch-dynamics, range-dynamics; the topline never below the baseline).
    pub fn apply(&self, a: &ProsodyAttrs) -> PitchLines {
        let (mut ts, mut te, mut bs, mut be) = (
            self.top_start_hz,
            self.top_end_hz,
            self.base_start_hz,
            self.base_end_hz,
        );
        match a.pitch {
            Some(PitchValue::Percent(p)) => {
                let f = (100.0 + p) / 100.0;
                bs *= f;
                be *= f;
                ts *= f;
                te *= f;
            }
            Some(PitchValue::Semitones(st)) => {
                let f = SEMITONE.powf(st);
                bs *= f;
                be *= f;
                ts *= f;
                te *= f;
            }
            Some(PitchValue::HzDelta(d)) => {
                bs += d;
                be += d;
                ts += d;
                te += d;
            }
            Some(PitchValue::Hz(hz)) => {
                let base_mean = (bs + be) / 2.0;
                let top_mean = (ts + te) / 2.0;
                let ratio = if base_mean > 0.0 {
                    top_mean / base_mean
                } else {
                    1.0
                };
                let top_spread = (te - ts) / 2.0;
                let base_spread = (be - bs) / 2.0;
                bs = hz - base_spread;
                be = hz + base_spread;
                ts = hz * ratio - top_spread;
                te = hz * ratio + top_spread;
            }
            None => {}
        }
        match a.range {
            Some(RangeValue::Percent(p)) => {
                ts = bs + (ts - bs) * (100.0 + p) / 100.0;
                te = be + (te - be) * (100.0 + p) / 100.0;
            }
            Some(RangeValue::SemitonesDelta(st)) => {
                let f = SEMITONE.powf(st);
                ts = bs + (ts - bs) * f;
                te = be + (te - be) * f;
            }
            Some(RangeValue::HzDelta(d)) => {
                ts += d;
                te += d;
            }
            Some(RangeValue::Semitones(st)) => {
                let f = SEMITONE.powf(st);
                ts = bs * f;
                te = be * f;
            }
            Some(RangeValue::Hz(r)) => {
                let base_mean = (bs + be) / 2.0;
                let top_spread = (te - ts) / 2.0;
                ts = base_mean + r - top_spread;
                te = base_mean + r + top_spread;
            }
            None => {}
        }
        let reshape = |start: f64, end: f64, d: DynamicsValue| -> (f64, f64) {
            let mean = (start + end) / 2.0;
            match d {
                DynamicsValue::Percent(p) => {
                    let s = 200.0 * mean / (200.0 + p);
                    (s, s * (100.0 + p) / 100.0)
                }
                DynamicsValue::HzDelta(d) => (mean + d / 2.0, mean - d / 2.0),
                DynamicsValue::Semitones(st) => {
                    let f = SEMITONE.powf(st);
                    let s = 2.0 * mean / (1.0 + f);
                    (s, f * s)
                }
            }
        };
        if let Some(d) = a.pitch_dynamics {
            (bs, be) = reshape(bs, be, d);
        }
        if let Some(d) = a.range_dynamics {
            // MARY reshapes the mean range, topMean − baseMean, about that mean.
            let mean_range = ((ts + te) - (bs + be)) / 2.0;
            let (rs, re) = reshape(mean_range, mean_range, d);
            ts = bs + rs;
            te = be + re;
        }
        // Within the line range after every element, so a chain of any depth stays finite
        // (a value that came out NaN keeps the line it had).
        let keep = |x: f64, before: f64| {
            if x.is_nan() {
                before.clamp(LINE_HZ.0, LINE_HZ.1)
            } else {
                x.clamp(LINE_HZ.0, LINE_HZ.1)
            }
        };
        let bs = keep(bs, self.base_start_hz);
        let be = keep(be, self.base_end_hz);
        let ts = keep(ts, self.top_start_hz);
        let te = keep(te, self.top_end_hz);
        PitchLines {
            top_start_hz: ts.max(bs),
            top_end_hz: te.max(be),
            base_start_hz: bs,
            base_end_hz: be,
            start_ms: self.start_ms,
            end_ms: self.end_ms,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attrs(pairs: &[(&str, &str)]) -> ProsodyAttrs {
        let mut a = ProsodyAttrs::default();
        for (k, v) in pairs {
            a.set(k, v).expect("valid");
        }
        a
    }

    #[test]
    fn attributes_round_trip_through_text() {
        let a = attrs(&[
            ("emotion", "a=50,e=-12.5,p=0"),
            ("pitch", "+15%"),
            ("pitch-dynamics", "+0%"),
            ("range", "6st"),
            ("range-dynamics", "+20%"),
            ("preferred-accent-shape", "rising"),
            ("accent-slope", "+50%"),
            ("accent-prominence", "+25%"),
            ("preferred-boundary-type", "high"),
            ("rate", "+25%"),
            ("number-of-pauses", "+35%"),
            ("pause-duration", "-10%"),
            ("vowel-duration", "+0%"),
            ("volume", "67"),
        ]);
        let mut b = ProsodyAttrs::default();
        for (k, v) in a.to_attributes() {
            b.set(k, &v).expect("reads back");
        }
        assert_eq!(a, b);
        assert_eq!(a.to_attributes()[0].1, "a=50,e=-12.5,p=0");
    }

    #[test]
    fn bad_values_are_named() {
        let mut a = ProsodyAttrs::default();
        for (k, v, needle) in [
            ("rate", "fast", "signed percentage"),
            ("range", "x", "not a number"),
            ("volume", "150", "0-100"),
            ("preferred-accent-shape", "wavy", "rising"),
            ("tempo", "+1%", "unknown prosody attribute"),
            ("pitch", "-5", ""),
        ] {
            match a.set(k, v) {
                Err(e) => assert!(e.to_string().contains(needle), "{k}={v}: {e}"),
                Ok(()) => assert!(needle.is_empty(), "{k}={v} accepted"),
            }
        }
    }

    #[test]
    fn nesting_adds_deltas() {
        let s = Settings::of(&[
            attrs(&[("rate", "+25%")]),
            attrs(&[("rate", "-5%"), ("volume", "+10%")]),
        ]);
        assert_eq!(s.rate, 120.0);
        assert_eq!(s.volume, 60.0);
        assert!((s.tempo() - 10000.0 / 120.0).abs() < 1e-12);
    }

    #[test]
    fn number_of_pauses_sets_the_smallest_break() {
        let bi = |n: f64, rate: f64| {
            Settings {
                number_of_pauses: n,
                rate,
                ..Settings::default()
            }
            .min_break_index()
        };
        assert_eq!(bi(100.0, 100.0), 3);
        assert_eq!(bi(135.0, 125.0), 2);
        assert_eq!(bi(151.0, 100.0), 1);
        assert_eq!(bi(50.0, 100.0), 5);
        assert_eq!(bi(75.0, 100.0), 4);
        assert_eq!(bi(75.0, 80.0), 3);
    }

    #[test]
    fn lines_follow_mary() {
        let voice = PitchLines {
            top_start_hz: 140.0,
            top_end_hz: 120.0,
            base_start_hz: 100.0,
            base_end_hz: 90.0,
            start_ms: 0.0,
            end_ms: 1000.0,
        };
        // Pitch-dynamics keeps the baseline mean and sets end/start.
        let l = voice.apply(&attrs(&[("pitch-dynamics", "-20%")]));
        assert!(((l.base_start_hz + l.base_end_hz) / 2.0 - 95.0).abs() < 1e-9);
        assert!((l.base_end_hz / l.base_start_hz - 0.8).abs() < 1e-9);
        // Range-dynamics does the same to the range, about the same mean.
        let l = voice.apply(&attrs(&[("range-dynamics", "+50%")]));
        let (rs, re) = (
            l.top_start_hz - l.base_start_hz,
            l.top_end_hz - l.base_end_hz,
        );
        assert!(((rs + re) / 2.0 - 35.0).abs() < 1e-9 && (re / rs - 1.5).abs() < 1e-9);
        assert!((l.hz(500.0, 0.0) - (l.base_start_hz + rs / 2.0)).abs() < 1e-9);
        // Absolute pitch moves the baseline mean.
        let l = voice.apply(&attrs(&[("pitch", "120")]));
        assert!(((l.base_start_hz + l.base_end_hz) / 2.0 - 120.0).abs() < 1e-9);
        assert!(fmt_num(4.0 + 0.04 * 30.0) == "5.2" && fmt_signed(0.0) == "+0");
    }
}
