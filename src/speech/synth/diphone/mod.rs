//! Our diphone synthesizer over the free Festvox databases (`kal`, `ked`): recorded diphones,
//! concatenated, with the segments' durations and pitch imposed by pitch-synchronous
//! residual-excited LPC resynthesis, as the paper's MBROLA voice does with its own method.
//!
//! - [`group`] reads Festival's grouped database files (format documented there);
//! - [`config`] holds the voice descriptions (`assets/voices/diphone/*.toml`) and finds the
//!   data on disk ([`config::VoiceLocator`]);
//! - [`select`] maps our phones onto the database's and chooses the diphones, with fallbacks;
//! - [`engine`] resynthesises them (time map, pitch marks, excitation, filters, pauses);
//! - [`lpc`] holds the filter helpers.
//!
//! [`DiphoneVoice`] ties them together and implements [`Synthesizer`]. Output is mono at the
//! database's 16 kHz and exactly as long as the segments.
//!
//! Emotion realised in the voice (where LPC resynthesis allows; pitch, timing and loudness come
//! from the segments themselves): a **spectral tilt** of the voiced excitation, tenser (more
//! high-frequency energy) with activation and laxer below 0, and **breathiness**, noise mixed
//! into the voiced excitation at low activation. Both scale with the voice's `[quality]`
//! settings. Not realised: creak, jitter/shimmer, formant shifts (the recorded filters are
//! kept).
//!
//! ```
//! use talking_head::speech::synth::{diphone::DiphoneVoice, Synthesizer};
//! use talking_head::speech::{F0Target, Phone, Segment};
//! let voice = DiphoneVoice::load("kal")?;
//! let mut t = 0.0;
//! let segments: Vec<Segment> = [(Phone::Pau, 100.0), (Phone::Hh, 60.0), (Phone::Ay, 200.0), (Phone::Pau, 100.0)]
//!     .into_iter()
//!     .map(|(p, d)| {
//!         let s = Segment::new(p, t, d).with_f0(vec![F0Target { percent: 50.0, hz: 110.0 }]);
//!         t += d;
//!         s
//!     })
//!     .collect();
//! let pcm = voice.synthesize(&segments)?;
//! assert_eq!(pcm.samples.len(), 7_360);
//! # Ok::<(), talking_head::speech::synth::SynthError>(())
//! ```

pub mod config;
pub mod engine;
pub mod group;
pub mod lpc;
pub mod select;

use super::{Pcm, SynthError, Synthesizer};
use crate::speech::Segment;
use config::{VoiceConfig, VoiceLocator};
use group::DiphoneDb;
use select::{Choice, Unit};
use std::path::{Path, PathBuf};

/// A loaded diphone voice.
#[derive(Debug, Clone)]
pub struct DiphoneVoice {
    config: VoiceConfig,
    db: DiphoneDb,
    bounds: engine::Boundaries,
    path: PathBuf,
}

/// What the synthesizer will do with a run of segments: its units and diphones.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The database phones in time.
    pub units: Vec<Unit>,
    /// The `units.len() + 1` diphones, with how each was found.
    pub choices: Vec<Choice>,
}

impl Plan {
    /// The choices that needed a fallback other than a context variant.
    pub fn substitutions(&self) -> impl Iterator<Item = &Choice> {
        self.choices.iter().filter(|c| {
            matches!(
                c.fallback,
                select::Fallback::Similar | select::Fallback::Default
            )
        })
    }
}

impl DiphoneVoice {
    /// Loads a built-in voice (`kal`, `ked`) from wherever [`VoiceLocator::standard`] finds it.
    pub fn load(name: &str) -> Result<DiphoneVoice, SynthError> {
        let cfg = VoiceConfig::builtin(name)?;
        let locator = VoiceLocator::standard()?;
        Self::load_with(cfg, &locator)
    }

    /// Loads a voice through a given locator.
    pub fn load_with(
        config: VoiceConfig,
        locator: &VoiceLocator,
    ) -> Result<DiphoneVoice, SynthError> {
        let path = locator.find(&config)?;
        Self::from_file(config, &path)
    }

    /// Loads a voice from its group file.
    pub fn from_file(config: VoiceConfig, path: &Path) -> Result<DiphoneVoice, SynthError> {
        let bytes = std::fs::read(path).map_err(|e| SynthError::VoiceCorrupt {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_bytes(config, bytes, path)
    }

    /// Loads a voice from the bytes of its group file; `path` names it in errors.
    pub fn from_bytes(
        config: VoiceConfig,
        bytes: Vec<u8>,
        path: &Path,
    ) -> Result<DiphoneVoice, SynthError> {
        let corrupt = |message: String| SynthError::VoiceCorrupt {
            path: path.display().to_string(),
            message,
        };
        let db = DiphoneDb::parse_owned(bytes).map_err(|e| corrupt(e.0))?;
        if !db.contains(&config.default_diphone) {
            return Err(corrupt(format!(
                "it lacks the voice's default diphone `{}`",
                config.default_diphone
            )));
        }
        if db.order > 32 {
            return Err(corrupt(format!(
                "LPC order {} is above the supported 32",
                db.order
            )));
        }
        let bounds = engine::Boundaries::new(&db);
        Ok(DiphoneVoice {
            config,
            db,
            bounds,
            path: path.to_path_buf(),
        })
    }

    /// The voice's description.
    pub fn config(&self) -> &VoiceConfig {
        &self.config
    }

    /// The database.
    pub fn db(&self) -> &DiphoneDb {
        &self.db
    }

    /// Where diphone `index` (its position in the database) is cut into its two phones.
    pub fn boundary(&self, index: usize) -> engine::Boundary {
        self.bounds.get(&self.db, &self.config, index)
    }

    /// Where the data was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Oddities found while loading (to show the user once).
    pub fn warnings(&self) -> &[String] {
        &self.db.warnings
    }

    /// The units and diphones for a run of segments, after checking it.
    pub fn plan(&self, segments: &[Segment]) -> Result<Plan, SynthError> {
        check_segments(segments)?;
        let units = select::units(segments, &self.config);
        let choices = select::choose(&units, &self.db, &self.config);
        Ok(Plan { units, choices })
    }
}

/// Checks that a run of segments can be synthesized: finite, non-negative durations, starts
/// that do not go back in time, and pitch targets with finite positions and plausible
/// frequencies (20-2000 Hz). The error names the segment.
pub fn check_segments(segments: &[Segment]) -> Result<(), SynthError> {
    let mut prev_end = f64::NEG_INFINITY;
    for (i, s) in segments.iter().enumerate() {
        let name = || format!("segment {} (`{}`)", i + 1, s.phone);
        if !s.start_ms.is_finite() || !s.duration_ms.is_finite() || s.duration_ms < 0.0 {
            return Err(SynthError::BadInput(format!(
                "{} has start {} ms and duration {} ms; both must be finite and the duration not negative",
                name(),
                s.start_ms,
                s.duration_ms
            )));
        }
        if s.start_ms < prev_end - 0.5 {
            return Err(SynthError::BadInput(format!(
                "{} starts at {} ms, before the previous segment ends at {prev_end} ms",
                name(),
                s.start_ms
            )));
        }
        if s.duration_ms > 600_000.0 {
            return Err(SynthError::BadInput(format!(
                "{} lasts {} ms; segments longer than ten minutes are not synthesized",
                name(),
                s.duration_ms
            )));
        }
        for t in &s.f0 {
            if !t.percent.is_finite() || !t.hz.is_finite() || !(20.0..=2000.0).contains(&t.hz) {
                return Err(SynthError::BadInput(format!(
                    "{} has the pitch target ({}, {} Hz); positions must be finite and pitch 20-2000 Hz",
                    name(),
                    t.percent,
                    t.hz
                )));
            }
        }
        if !s.volume.is_finite() {
            return Err(SynthError::BadInput(format!(
                "{} has volume {}",
                name(),
                s.volume
            )));
        }
        prev_end = prev_end.max(s.end_ms());
    }
    Ok(())
}

/// Number of samples at `rate` that a run of segments lasts (first start to last end).
pub fn sample_count(segments: &[Segment], rate: u32) -> usize {
    let Some(first) = segments.first() else {
        return 0;
    };
    let end = segments
        .iter()
        .map(Segment::end_ms)
        .fold(first.start_ms, f64::max);
    ((end - first.start_ms) * f64::from(rate) / 1000.0)
        .round()
        .max(0.0) as usize
}

impl Synthesizer for DiphoneVoice {
    fn name(&self) -> &str {
        &self.config.name
    }

    fn sample_rate(&self) -> u32 {
        self.db.sample_rate
    }

    fn synthesize(&self, segments: &[Segment]) -> Result<Pcm, SynthError> {
        let plan = self.plan(segments)?;
        let rate = self.db.sample_rate;
        let n = sample_count(segments, rate);
        let origin = segments.first().map_or(0.0, |s| s.start_ms);
        let points: Vec<(f64, f64)> = segments
            .iter()
            .flat_map(|s| {
                s.f0.iter().map(move |t| {
                    (
                        (s.start_ms - origin
                            + f64::from(t.percent.clamp(0.0, 100.0)) / 100.0 * s.duration_ms)
                            / 1000.0,
                        f64::from(t.hz),
                    )
                })
            })
            .collect();
        let contour = engine::Contour::new(points, f64::from(self.config.f0_default_hz));
        let input = engine::RenderInput {
            db: &self.db,
            cfg: &self.config,
            bounds: &self.bounds,
            segments,
            units: &plan.units,
            choices: &plan.choices,
            contour: &contour,
        };
        let samples = engine::render(&input, n);
        Ok(Pcm {
            sample_rate: rate,
            samples,
        })
    }
}
