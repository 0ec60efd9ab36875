//! The audio-visual sync measure, shared by the tests that judge lip sync end to end (REFERENCE
//! §13): the mouth's opening, measured on the simulated skin or counted in rendered pixels,
//! against the RMS envelope of the sound (20 ms windows every 5 ms), cross-correlated; the lag
//! of the best correlation is the offset, positive when the mouth comes after the sound.
//!
//! - [`rms_envelope`]: the sound's envelope on the 5 ms grid.
//! - [`on_grid`]: a mouth track (values at their own times: a simulated state's time, a video
//!   frame's time stamp) linearly interpolated onto it.
//! - [`best_lag`]: the lag and the correlation.
//! - [`MouthRegion`]: where the mouth is in a rendered frame, from the head's landmarks
//!   projected by the camera, and how many of its pixels show the open mouth, its dark
//!   inside and the teeth ([`MouthRegion::open_pixels`]).
//! - [`pixel_track`]: a recorded folder (numbered PNG frames and `audio.wav`, as
//!   `talking-head record` writes it) measured: the open-mouth pixels of every frame at its
//!   time, and the audio.

#![allow(dead_code)]

use std::path::Path;
use talking_head::face::HeadModel;
use talking_head::render::{face_adapter, Camera, CameraPreset, Look};

/// Skin and lips have less green than this share of their red (the lit skin about 0.75, the
/// lips less); the enamel of the teeth has more.
pub const SKIN_GREEN_OF_RED: f64 = 0.85;

/// Hop of the envelope and of every track compared with it, ms.
pub const HOP_MS: f64 = 5.0;
/// RMS window, ms.
pub const WINDOW_MS: f64 = 20.0;
/// Lags searched, ± ms.
pub const MAX_LAG_MS: f64 = 200.0;

/// RMS of the samples in a `WINDOW_MS` window centred on every multiple of `HOP_MS` from 0
/// (index k at k · 5 ms) up to the end of the audio.
pub fn rms_envelope(samples: &[f32], sample_rate: u32) -> Vec<f64> {
    let rate = f64::from(sample_rate);
    let hop = rate * HOP_MS / 1000.0;
    let half = (rate * WINDOW_MS / 2000.0).round() as usize;
    let n = (samples.len() as f64 / hop).floor() as usize;
    (0..n)
        .map(|k| {
            let c = (k as f64 * hop).round() as usize;
            let lo = c.saturating_sub(half);
            let hi = (c + half).min(samples.len());
            let s = &samples[lo..hi];
            (s.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>() / s.len().max(1) as f64).sqrt()
        })
        .collect()
}

/// A track given at `times_ms` (increasing) sampled at k · `HOP_MS` for k < `n`, linearly
/// interpolated (held before the first time and after the last), as the renderer, too,
/// interpolates between simulation states.
pub fn on_grid(times_ms: &[f64], values: &[f64], n: usize) -> Vec<f64> {
    assert_eq!(times_ms.len(), values.len());
    assert!(!values.is_empty(), "an empty track");
    (0..n)
        .map(|k| {
            let t = k as f64 * HOP_MS;
            let i = times_ms.partition_point(|x| *x <= t);
            if i == 0 {
                values[0]
            } else if i >= times_ms.len() {
                values[values.len() - 1]
            } else {
                let (t0, t1) = (times_ms[i - 1], times_ms[i]);
                let a = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
                values[i - 1] * (1.0 - a) + values[i] * a
            }
        })
        .collect()
}

/// The best alignment of a mouth track with the envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sync {
    /// The lag of the best correlation, ms: positive when the mouth comes after the sound,
    /// negative when it leads.
    pub lag_ms: f64,
    /// The correlation there (Pearson, over the overlap).
    pub r: f64,
}

fn standardised(v: &[f64]) -> Vec<f64> {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n)
        .sqrt()
        .max(1e-12);
    v.iter().map(|x| (x - mean) / sd).collect()
}

/// Cross-correlates `mouth` with `envelope` (both on the `HOP_MS` grid from the audio's start)
/// over lags of ±`MAX_LAG_MS`: r(lag) = mean over k of env(k) · mouth(k + lag), standardised.
pub fn best_lag(envelope: &[f64], mouth: &[f64]) -> Sync {
    let n = envelope.len().min(mouth.len());
    assert!(n > 100, "too short to measure ({n} hops)");
    let e = standardised(&envelope[..n]);
    let m = standardised(&mouth[..n]);
    let max = (MAX_LAG_MS / HOP_MS) as i64;
    let mut best = Sync {
        lag_ms: 0.0,
        r: f64::MIN,
    };
    for lag in -max..=max {
        let (mut sum, mut count) = (0.0, 0.0f64);
        for (k, x) in e.iter().enumerate() {
            let j = k as i64 + lag;
            if j >= 0 && (j as usize) < n {
                sum += x * m[j as usize];
                count += 1.0;
            }
        }
        let r = sum / count.max(1.0);
        if r > best.r {
            best = Sync {
                lag_ms: lag as f64 * HOP_MS,
                r,
            };
        }
    }
    best
}

/// The mouth's place in a rendered frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouthRegion {
    /// Left, top, right, bottom, pixels (right and bottom exclusive).
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

/// The landmarks whose projections bound the mouth: the lip corners, the lips' midlines and
/// margins, the fold between lower lip and chin (the lower lip drops toward it).
const MOUTH_BOUNDS: &[&str] = &[
    "mouth_corner_l",
    "mouth_corner_r",
    "upper_lip_mid",
    "upper_lip_margin",
    "lower_lip_mid",
    "lower_lip_margin",
    "chin_lip_fold",
];

impl MouthRegion {
    /// The mouth region of a `width`×`height` frame from `preset`, as `talking-head record`
    /// frames the head: the rest landmarks around the mouth projected by the camera, widened
    /// by a quarter of the mouth's width on either side and downward by the lip-to-fold
    /// distance (an open jaw carries the lower lip down), so the open mouth stays inside
    /// while the cheeks and the chin's shadow stay out.
    pub fn of_head(head: &HeadModel, preset: CameraPreset, width: u32, height: u32) -> Self {
        let look = Look::builtin().expect("the built-in look");
        let mesh = face_adapter::head_mesh(head);
        let camera = Camera::framing(&mesh, preset, &look.cameras);
        let vp = camera.view_projection(width as f32 / height as f32);
        let project = |name: &str| {
            let p = head
                .landmark(name)
                .unwrap_or_else(|| panic!("landmark {name}"));
            let c = vp * p.extend(1.0);
            let ndc = c.truncate() / c.w;
            (
                (f64::from(ndc.x) + 1.0) * 0.5 * f64::from(width),
                (1.0 - f64::from(ndc.y)) * 0.5 * f64::from(height),
            )
        };
        let pts: Vec<(f64, f64)> = MOUTH_BOUNDS.iter().map(|n| project(n)).collect();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for (x, y) in &pts {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        let (lip, fold) = (project("lower_lip_mid"), project("chin_lip_fold"));
        let drop = (fold.1 - lip.1).abs();
        let margin = 0.25 * (x1 - x0);
        let clamp_x = |v: f64| v.clamp(0.0, f64::from(width)) as u32;
        let clamp_y = |v: f64| v.clamp(0.0, f64::from(height)) as u32;
        MouthRegion {
            x0: clamp_x((x0 - margin).floor()),
            y0: clamp_y(y0.floor()),
            x1: clamp_x((x1 + margin).ceil()),
            y1: clamp_y((y1 + drop).ceil()),
        }
    }

    /// Pixels in the region.
    pub fn area(&self) -> u32 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }

    /// How many pixels of the region show the open mouth, what a viewer sees between the lips:
    /// its dark inside, darker than a third of the region's bright skin (its 80th percentile
    /// of luma, so the measure does not depend on the lighting's level), and the teeth, which
    /// are about as green as they are red where skin and lips are clearly redder (green below
    /// `SKIN_GREEN_OF_RED` of red). Only what the lips enclose counts: such pixels joined to
    /// the region's left, right or bottom edge through others lie outside the face (the
    /// backdrop beside the chin, the shadow under it). `rgba` is the frame, row by row.
    pub fn open_pixels(&self, rgba: &[u8], width: u32) -> usize {
        let (w, h) = ((self.x1 - self.x0) as usize, (self.y1 - self.y0) as usize);
        let mut luma = Vec::with_capacity(w * h);
        let mut pale = Vec::with_capacity(w * h);
        for y in self.y0..self.y1 {
            for x in self.x0..self.x1 {
                let i = ((y * width + x) * 4) as usize;
                let (r, g, b) = (
                    f64::from(rgba[i]),
                    f64::from(rgba[i + 1]),
                    f64::from(rgba[i + 2]),
                );
                luma.push(0.2126 * r + 0.7152 * g + 0.0722 * b);
                pale.push(g >= SKIN_GREEN_OF_RED * r);
            }
        }
        let mut sorted = luma.clone();
        sorted.sort_by(f64::total_cmp);
        let skin = sorted[(sorted.len() * 8 / 10).min(sorted.len() - 1)];
        let dark: Vec<bool> = luma
            .iter()
            .zip(&pale)
            .map(|(l, p)| *l < skin / 3.0 || *p)
            .collect();
        // Flood the dark pixels that touch the left, right or bottom edge.
        let mut outside = vec![false; w * h];
        let mut stack: Vec<(usize, usize)> = Vec::new();
        for y in 0..h {
            stack.push((0, y));
            stack.push((w - 1, y));
        }
        for x in 0..w {
            stack.push((x, h - 1));
        }
        while let Some((x, y)) = stack.pop() {
            let k = y * w + x;
            if !dark[k] || outside[k] {
                continue;
            }
            outside[k] = true;
            if x > 0 {
                stack.push((x - 1, y));
            }
            if x + 1 < w {
                stack.push((x + 1, y));
            }
            if y > 0 {
                stack.push((x, y - 1));
            }
            if y + 1 < h {
                stack.push((x, y + 1));
            }
        }
        dark.iter()
            .zip(&outside)
            .filter(|(d, o)| **d && !**o)
            .count()
    }
}

/// A recording measured: open-mouth pixels per frame and the sound.
pub struct PixelTrack {
    /// Open-mouth pixels of frame i (at i / fps).
    pub open: Vec<f64>,
    /// The frame rate.
    pub fps: f64,
    /// The audio.
    pub samples: Vec<f32>,
    /// Its rate.
    pub sample_rate: u32,
}

impl PixelTrack {
    /// The mouth's best alignment with the sound.
    pub fn sync(&self) -> Sync {
        let env = rms_envelope(&self.samples, self.sample_rate);
        // Frame i is the face at i / fps, its time stamp (shown until the next frame, as any
        // video is; the hold is not counted as a delay).
        let times: Vec<f64> = (0..self.open.len())
            .map(|i| i as f64 * 1000.0 / self.fps)
            .collect();
        let mouth = on_grid(&times, &self.open, env.len());
        best_lag(&env, &mouth)
    }
}

/// Measures a folder written by `talking-head record` (numbered `frame_*.png` and
/// `audio.wav`, or the recording it was given): every frame's open-mouth pixels inside
/// `region`.
pub fn pixel_track(folder: &Path, fps: f64, region: &MouthRegion) -> PixelTrack {
    let mut frames: Vec<std::path::PathBuf> = std::fs::read_dir(folder)
        .expect("the recording's folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    frames.sort();
    assert!(!frames.is_empty(), "no frames in {}", folder.display());
    let open = frames
        .iter()
        .map(|p| {
            let img = image::open(p).expect("a PNG frame").to_rgba8();
            region.open_pixels(img.as_raw(), img.width()) as f64
        })
        .collect();
    // `audio.wav` for our own voice; a recording the face speaks (`record --audio`) is kept
    // as it came, `audio.flac`, `audio.mp3`, ...
    let audio = std::fs::read_dir(folder)
        .expect("the recording's folder")
        .flatten()
        .map(|e| e.path())
        .find(|p| p.file_stem().is_some_and(|s| s == "audio"))
        .expect("the recording's sound");
    let pcm = talking_head::audio::decode::read_audio(&audio)
        .expect("the recording's sound decodes")
        .mono();
    PixelTrack {
        open,
        fps,
        samples: pcm.samples,
        sample_rate: pcm.sample_rate,
    }
}
