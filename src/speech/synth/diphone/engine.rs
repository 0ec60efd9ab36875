//! Pitch-synchronous residual-excited LPC resynthesis of a chosen diphone sequence.
//!
//! 1. **Time map.** Each unit (phone) is realised by the second half of one diphone and the
//!    first half of the next. Its target duration is shared between the two halves in
//!    proportion to their recorded lengths, and each half is warped onto its share: when a
//!    half must shrink, its silent stretches (stop closures, leading pause) give up their
//!    length first, down to 15 %, so bursts and transitions survive; otherwise the map is
//!    linear. Phone boundaries therefore land exactly on the segments' boundaries.
//! 2. **Pitch marks.** Output pitch marks are laid from time 0: in voiced units one period of
//!    the F0 contour apart (the contour interpolates the segments' targets linearly in time
//!    and holds the first and last value beyond them), elsewhere as far apart as the recorded
//!    marks. Each output mark takes the recorded frame nearest to its mapped source time.
//! 3. **Excitation.** Around each output mark the recorded residual around its frame's mark is
//!    cut with a raised-cosine window whose halves are the shorter of the recorded and the
//!    output period on each side, and overlap-added. In voiced units emotion colours it:
//!    noise replaces part of it at low activation (breathiness), and a first-order shelf
//!    `x + g·(x - x₋₁)/2` raises (activation > 0) or lowers (< 0) its high frequencies.
//!    It is scaled by the segment's volume (`volume / 50`).
//! 4. **Filter.** Each output mark's all-pole filter (its frame's predictor) applies from
//!    half-way after the previous mark to half-way before the next. At each join between
//!    diphones the two filters' difference, in reflection coefficients, is spread linearly
//!    over up to 10 ms either side, so the filter does not jump at the join (25 ms windows
//!    blurred the formant transitions of short phones and recognised no better).
//! 5. **Pauses** are silent: the output is zero inside pause units, faded over 5 ms at their
//!    edges; a soft limiter keeps the result inside [-1, 1].
//!
//! ```
//! use talking_head::speech::synth::diphone::engine::raised_cosine;
//! assert_eq!(raised_cosine(0.0), 1.0);
//! assert!(raised_cosine(1.0) < 1e-6);
//! ```

use super::config::VoiceConfig;
use super::group::{Diphone, DiphoneDb};
use super::lpc;
use super::select::{Choice, Unit};
use crate::speech::Segment;

/// Shortest share a silent stretch keeps when a diphone half is compressed.
const MIN_SILENT_SHARE: f64 = 0.15;
/// Frames this far (in dB) below the diphone's loudest frame count as silent.
const SILENT_BELOW_DB: f32 = 35.0;
/// Longest half-width of the filter smoothing at a join, in seconds.
const JOIN_SMOOTH_S: f64 = 0.010;
/// Fade at pause edges, in seconds.
const PAUSE_FADE_S: f64 = 0.005;
/// Pitch range realised, in Hz.
const F0_RANGE_HZ: (f64, f64) = (30.0, 800.0);

/// `0.5·(1 + cos(π·x))` for `x` in [0, 1]: the falling half of a Hann window.
pub fn raised_cosine(x: f32) -> f32 {
    0.5 * (1.0 + (std::f32::consts::PI * x.clamp(0.0, 1.0)).cos())
}

/// Steps of the tabulated raised cosine.
const COS_STEPS: usize = 1024;

/// [`raised_cosine`] at `COS_STEPS + 2` points from 0 to 1 (one spare for interpolation).
static RAISED_COSINE: std::sync::LazyLock<Vec<f32>> = std::sync::LazyLock::new(|| {
    (0..COS_STEPS + 2)
        .map(|i| raised_cosine(i as f32 / COS_STEPS as f32))
        .collect()
});

/// The asymmetric raised-cosine window of an output mark at offset `tau` samples (tabulated).
fn window(tau: i64, left: i64, right: i64) -> f32 {
    let x = if tau < 0 {
        -tau as f32 / left as f32
    } else {
        tau as f32 / right as f32
    };
    let pos = x.clamp(0.0, 1.0) * COS_STEPS as f32;
    let k = pos as usize;
    let table = &*RAISED_COSINE;
    table[k] + (table[k + 1] - table[k]) * (pos - k as f32)
}

/// One half-diphone placed on the output time-line.
#[derive(Debug, Clone)]
struct Piece {
    /// Target end, seconds from the output start (pieces are contiguous from 0).
    t1: f64,
    /// The diphone.
    diphone: usize,
    /// Frames allowed (inclusive).
    frame_lo: usize,
    frame_hi: usize,
    /// Warp breakpoints: target times (absolute) and source times (within the diphone).
    warp_t: Vec<f64>,
    warp_s: Vec<f64>,
    /// The unit it belongs to.
    unit: usize,
}

impl Piece {
    fn source_time(&self, t: f64) -> f64 {
        let n = self.warp_t.len();
        if t <= self.warp_t[0] {
            return self.warp_s[0];
        }
        for k in 1..n {
            if t <= self.warp_t[k] {
                let (a, b) = (self.warp_t[k - 1], self.warp_t[k]);
                let f = if b > a { (t - a) / (b - a) } else { 1.0 };
                return self.warp_s[k - 1] + f * (self.warp_s[k] - self.warp_s[k - 1]);
            }
        }
        self.warp_s[n - 1]
    }
}

/// A join between two diphones in the middle of a unit.
#[derive(Debug, Clone)]
struct Join {
    t: f64,
    half_width: f64,
    /// Right filter minus left filter, reflection coefficients.
    delta: Vec<f32>,
}

/// An output pitch mark.
#[derive(Debug, Clone, Copy)]
struct Mark {
    t: f64,
    piece: usize,
    frame: usize,
    voiced: bool,
}

/// Builds the warp of a half-diphone: source `[s0, s1]` onto target `[t0, t1]`.
fn warp(
    d: &Diphone,
    lo: usize,
    hi: usize,
    s0: f64,
    s1: f64,
    t0: f64,
    t1: f64,
) -> (Vec<f64>, Vec<f64>) {
    let target = (t1 - t0).max(0.0);
    let source = (s1 - s0).max(0.0);
    if source <= 1e-9 || target <= 1e-9 {
        return (vec![t0, t1.max(t0)], vec![s0, s1.max(s0)]);
    }
    // Breakpoints at the marks inside (s0, s1).
    let mut pts = vec![s0];
    for f in lo..=hi {
        let m = f64::from(d.marks_s[f]);
        if m > s0 + 1e-6 && m < s1 - 1e-6 {
            pts.push(m);
        }
    }
    pts.push(s1);
    let loudest = d.energy.iter().copied().fold(0.0f32, f32::max);
    let floor = loudest * 10f32.powf(-SILENT_BELOW_DB / 10.0);
    let frame_at = |s: f64| -> usize { nearest_frame(d, lo, hi, s) };
    let silent: Vec<bool> = pts
        .windows(2)
        .map(|w| {
            let a = frame_at(w[0]);
            let b = frame_at(w[1]);
            d.energy[a] <= floor && d.energy[b] <= floor
        })
        .collect();
    let lens: Vec<f64> = pts.windows(2).map(|w| w[1] - w[0]).collect();
    let silent_len: f64 = lens
        .iter()
        .zip(&silent)
        .filter(|(_, &s)| s)
        .map(|(l, _)| l)
        .sum();
    let active_len = source - silent_len;
    let (f_silent, f_active) = if target >= source || silent_len <= 0.0 {
        (target / source, target / source)
    } else {
        let shrink = source - target;
        let capacity = silent_len * (1.0 - MIN_SILENT_SHARE);
        if shrink <= capacity {
            (1.0 - shrink / silent_len, 1.0)
        } else if active_len > 1e-9 {
            (
                MIN_SILENT_SHARE,
                (target - silent_len * MIN_SILENT_SHARE) / active_len,
            )
        } else {
            (target / source, target / source)
        }
    };
    let mut wt = Vec::with_capacity(pts.len());
    let mut t = t0;
    wt.push(t);
    for (l, s) in lens.iter().zip(&silent) {
        t += l * if *s { f_silent } else { f_active };
        wt.push(t);
    }
    // Land exactly on the end despite rounding.
    if let Some(last) = wt.last_mut() {
        *last = t1;
    }
    (wt, pts)
}

/// Where a diphone is cut into its two phones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundary {
    /// Time of the phone boundary, seconds from the start of the diphone's signal.
    pub time_s: f32,
    /// Last frame of the first phone.
    pub left_last: usize,
    /// First frame of the second phone.
    pub right_first: usize,
}

/// The boundaries of a database's diphones (see [`boundary`]), each found the first time it
/// is asked for and kept (finding them all up front would take a good part of a second).
#[derive(Debug, Clone)]
pub struct Boundaries {
    cells: Vec<std::sync::OnceLock<Boundary>>,
}

impl Boundaries {
    /// An empty cache for a database.
    pub fn new(db: &DiphoneDb) -> Self {
        Self {
            cells: (0..db.diphones().len())
                .map(|_| std::sync::OnceLock::new())
                .collect(),
        }
    }

    /// The boundary of diphone `index` (its position in [`DiphoneDb::diphones`]).
    pub fn get(&self, db: &DiphoneDb, cfg: &VoiceConfig, index: usize) -> Boundary {
        let d = &db.diphones()[index];
        match self.cells.get(index) {
            Some(cell) => *cell.get_or_init(|| boundary(d, cfg)),
            None => boundary(d, cfg),
        }
    }
}

/// The boundary of one diphone: the index's middle frame moved by the voice's
/// `boundary_shift_frames`; next to a pause, where the sound starts or ends instead: where the
/// frame energy crosses `pause_edge_db` below the median frame of the speech half, or half-way
/// (in dB) from the pause half's median to it if that is higher (the first such frame after a
/// pause, the last before one), searched within four frames of the index's and placed
/// half-way between the two frames that straddle it.
pub fn boundary(d: &Diphone, cfg: &VoiceConfig) -> Boundary {
    let n = d.frames();
    let last = n - 1;
    let phone = |name: &str| -> Option<crate::speech::Phone> {
        name.trim_matches(|c| c == '_' || c == '$').parse().ok()
    };
    let onset = matches!(
        (phone(d.left()), phone(d.right())),
        (Some(l), Some(r)) if !l.is_voiced() && l != crate::speech::Phone::Pau && r.is_voiced()
    );
    let shift = if onset {
        cfg.voicing_onset_shift_frames
    } else {
        cfg.boundary_shift_frames
    };
    let shifted = || {
        let pos = (d.middle_frame as f32 + shift).clamp(0.0, last as f32);
        Boundary {
            time_s: d.boundary_s(shift),
            left_last: pos.floor() as usize,
            right_first: (pos.ceil() as usize).min(last),
        }
    };
    let (from_pause, to_pause) = (d.left() == "pau", d.right() == "pau");
    if n < 3 || from_pause == to_pause || cfg.pause_edge_db <= 0.0 {
        return shifted();
    }
    let between = |a: usize| Boundary {
        time_s: 0.5 * (d.marks_s[a] + d.marks_s[a + 1]),
        left_last: a,
        right_first: a + 1,
    };
    let lo = d.middle_frame.saturating_sub(4).max(1);
    let hi = (d.middle_frame + 4).min(last);
    let level: Vec<f32> = d
        .energy
        .iter()
        .map(|e| 10.0 * e.max(1e-6).log10())
        .collect();
    // The typical levels of the speech and the pause sides: the median frame of each half.
    let median = |frames: &[f32]| {
        let mut v = frames.to_vec();
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    };
    let (first, second) = (
        median(&level[..=d.middle_frame]),
        median(&level[d.middle_frame..]),
    );
    let (speech, floor) = if from_pause {
        (second, first)
    } else {
        (first, second)
    };
    // Within `pause_edge_db` of the speech, and above half-way from a noisy pause's floor.
    let threshold = (speech - cfg.pause_edge_db).max(0.5 * (speech + floor));
    if from_pause {
        (lo..=hi)
            .find(|&f| level[f] >= threshold)
            .map_or_else(shifted, |f| between(f - 1))
    } else {
        (lo - 1..hi)
            .rev()
            .find(|&f| level[f] >= threshold)
            .map_or_else(shifted, between)
    }
}

fn nearest_frame(d: &Diphone, lo: usize, hi: usize, s: f64) -> usize {
    let marks = &d.marks_s[lo..=hi];
    // Marks are sorted: binary search for the insertion point, then compare neighbours.
    let idx = marks.partition_point(|&m| f64::from(m) < s);
    let best = if idx == 0 {
        0
    } else if idx >= marks.len() {
        marks.len() - 1
    } else if (f64::from(marks[idx]) - s).abs() < (s - f64::from(marks[idx - 1])).abs() {
        idx
    } else {
        idx - 1
    };
    lo + best
}

/// Linear interpolation of `(time_s, hz)` points (sorted), held beyond both ends.
#[derive(Debug, Clone)]
pub(crate) struct Contour {
    points: Vec<(f64, f64)>,
    default_hz: f64,
}

impl Contour {
    pub(crate) fn new(mut points: Vec<(f64, f64)>, default_hz: f64) -> Self {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { points, default_hz }
    }

    pub(crate) fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        let hz = match p.len() {
            0 => self.default_hz,
            _ if t <= p[0].0 => p[0].1,
            _ if t >= p[p.len() - 1].0 => p[p.len() - 1].1,
            _ => {
                let k = p.partition_point(|q| q.0 <= t);
                let (a, b) = (p[k - 1], p[k]);
                if b.0 > a.0 {
                    a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
                } else {
                    b.1
                }
            }
        };
        hz.clamp(F0_RANGE_HZ.0, F0_RANGE_HZ.1)
    }
}

/// Small deterministic noise source (xorshift), unit variance.
struct Noise(u32);

impl Noise {
    fn next(&mut self) -> f32 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.0 = x;
        // Uniform in [-√3, √3]: unit variance.
        (x as f32 / u32::MAX as f32 - 0.5) * 2.0 * 1.732_050_8
    }
}

/// What one rendering reads: the voice and its data, the units with their chosen diphones,
/// and the F0 contour.
pub(crate) struct RenderInput<'a> {
    /// The voice's diphone database.
    pub db: &'a DiphoneDb,
    /// The voice's configuration.
    pub cfg: &'a VoiceConfig,
    /// The database's diphone boundaries.
    pub bounds: &'a Boundaries,
    /// The segments the units realise (volume, emotion).
    pub segments: &'a [Segment],
    /// The units, one per phone.
    pub units: &'a [Unit],
    /// The diphone chosen between each two units (one more than the units).
    pub choices: &'a [Choice],
    /// The F0 contour over the output.
    pub contour: &'a Contour,
}

/// Renders units with their chosen diphones into `n_out` samples at the database's rate:
/// the stages of the module's documentation in order.
pub(crate) fn render(input: &RenderInput, n_out: usize) -> Vec<f32> {
    let mut out = vec![0.0f32; n_out];
    if n_out == 0 || input.units.is_empty() {
        return out;
    }
    // Diphone of each choice (choices are validated to exist).
    let index: Vec<usize> = input
        .choices
        .iter()
        .map(|c| input.db.index_of(&c.used).unwrap_or(0))
        .collect();
    let (pieces, joins) = lay_pieces(input, &index);
    let total_s = n_out as f64 / f64::from(input.db.sample_rate);
    let marks = pitch_marks(input, &pieces, total_s);
    let coefs = mark_filters(input, &marks, &pieces, &joins);
    let positions: Vec<i64> = marks
        .iter()
        .map(|m| (m.t * f64::from(input.db.sample_rate)).round() as i64)
        .collect();
    excite(input, &marks, &pieces, &positions, &mut out);
    filter_marks(&mut out, &positions, &coefs, input.db.order);
    gain_gate_limit(input, &mut out);
    out
}

/// Stage 1: every unit's two half-diphones placed on the output time-line (the unit's time
/// shared in proportion to their recorded lengths), and the join between them.
fn lay_pieces(input: &RenderInput, index: &[usize]) -> (Vec<Piece>, Vec<Join>) {
    let (db, cfg, bounds) = (input.db, input.cfg, input.bounds);
    let all = db.diphones();
    let order = db.order;
    let mut pieces: Vec<Piece> = Vec::with_capacity(input.units.len() * 2);
    let mut joins: Vec<Join> = Vec::with_capacity(input.units.len());
    for (u, unit) in input.units.iter().enumerate() {
        let da = &all[index[u]];
        let db_ = &all[index[u + 1]];
        let (ba, bb) = (
            bounds.get(db, cfg, index[u]),
            bounds.get(db, cfg, index[u + 1]),
        );
        let (a0, a1) = (f64::from(ba.time_s), f64::from(da.end_s()));
        let (b0, b1) = (0.0, f64::from(bb.time_s));
        let a_lo = ba.right_first;
        let b_hi = bb.left_last;
        let (la, lb) = ((a1 - a0).max(0.0), (b1 - b0).max(0.0));
        let (t0, t1) = (unit.start_s, unit.end_s.max(unit.start_s));
        let split = if la + lb > 1e-9 {
            t0 + (t1 - t0) * la / (la + lb)
        } else {
            0.5 * (t0 + t1)
        };
        let (wt, ws) = warp(da, a_lo, da.frames() - 1, a0, a1, t0, split);
        pieces.push(Piece {
            t1: split,
            diphone: index[u],
            frame_lo: a_lo,
            frame_hi: da.frames() - 1,
            warp_t: wt,
            warp_s: ws,
            unit: u,
        });
        let (wt, ws) = warp(db_, 0, b_hi, b0, b1, split, t1);
        pieces.push(Piece {
            t1,
            diphone: index[u + 1],
            frame_lo: 0,
            frame_hi: b_hi,
            warp_t: wt,
            warp_s: ws,
            unit: u,
        });
        let mut kl = vec![0.0f32; order];
        let mut kr = vec![0.0f32; order];
        db.reflection_into(da, da.frames() - 1, &mut kl);
        db.reflection_into(db_, 0, &mut kr);
        joins.push(Join {
            t: split,
            half_width: (0.5 * (t1 - t0)).clamp(0.005, JOIN_SMOOTH_S),
            delta: kr.iter().zip(&kl).map(|(r, l)| r - l).collect(),
        });
    }
    (pieces, joins)
}

/// Stage 2: output pitch marks from time 0 to `total_s`: one period of the contour apart in
/// voiced units, as far apart as the recorded marks elsewhere.
fn pitch_marks(input: &RenderInput, pieces: &[Piece], total_s: f64) -> Vec<Mark> {
    let all = input.db.diphones();
    let mut marks: Vec<Mark> = Vec::with_capacity((total_s * 150.0) as usize + 8);
    let mut t = 0.0f64;
    let mut p = 0usize;
    while t < total_s {
        while p + 1 < pieces.len() && t >= pieces[p].t1 {
            p += 1;
        }
        let piece = &pieces[p];
        let d = &all[piece.diphone];
        let s = piece.source_time(t);
        let frame = nearest_frame(d, piece.frame_lo, piece.frame_hi, s);
        let unit = &input.units[piece.unit];
        let voiced = unit.phone.is_voiced() && !unit.is_pause();
        let period = if voiced {
            let first = 1.0 / input.contour.at(t);
            1.0 / input.contour.at(t + 0.5 * first)
        } else {
            let m = &d.marks_s;
            let gap = if frame + 1 < m.len() {
                m[frame + 1] - m[frame]
            } else if frame > 0 {
                m[frame] - m[frame - 1]
            } else {
                0.01
            };
            f64::from(gap).clamp(0.0025, 0.02)
        };
        marks.push(Mark {
            t,
            piece: p,
            frame,
            voiced,
        });
        t += period;
    }
    marks
}

/// Stage 3: each mark's predictor (from its frame's reflection coefficients, with the
/// filter difference at nearby joins spread over their half-widths), `order` values a mark.
fn mark_filters(input: &RenderInput, marks: &[Mark], pieces: &[Piece], joins: &[Join]) -> Vec<f32> {
    let db = input.db;
    let all = db.diphones();
    let order = db.order;
    let mut coefs = vec![0.0f32; marks.len() * order];
    let mut k = vec![0.0f32; order];
    let mut jp = 0usize;
    for (j, m) in marks.iter().enumerate() {
        let d = &all[pieces[m.piece].diphone];
        db.reflection_into(d, m.frame, &mut k);
        while jp < joins.len() && joins[jp].t + joins[jp].half_width < m.t {
            jp += 1;
        }
        let mut q = jp;
        while q < joins.len() && joins[q].t - joins[q].half_width <= m.t {
            let join = &joins[q];
            let dist = m.t - join.t;
            let w = 0.5 * (1.0 - dist.abs() / join.half_width).max(0.0);
            let sign = if dist < 0.0 { 1.0 } else { -1.0 };
            for (kk, dk) in k.iter_mut().zip(&join.delta) {
                *kk += (sign * w) as f32 * dk;
            }
            q += 1;
        }
        for kk in k.iter_mut() {
            *kk = kk.clamp(-lpc::MAX_REFLECTION, lpc::MAX_REFLECTION);
        }
        lpc::reflection_to_predictor_into(&k, &mut coefs[j * order..(j + 1) * order]);
    }
    coefs
}

/// The mean power of the window of a mark (halves `left` and `right` samples).
fn windowed_power(left: i64, right: i64, len: usize) -> f32 {
    (-left..right)
        .map(|tau| window(tau, left, right).powi(2))
        .sum::<f32>()
        / len.max(1) as f32
}

/// A stretched unvoiced frame: repeating its noise would make it periodic (a buzz at the
/// frame rate), so the windowed residual in `scratch` becomes fresh noise of the same level,
/// shaped by the same window.
fn refresh_noise(scratch: &mut [f32], energy: f32, left: i64, right: i64, noise: &mut Noise) {
    let rms = (energy / scratch.len().max(1) as f32).sqrt();
    let sigma = rms / windowed_power(left, right, scratch.len()).max(1e-6).sqrt();
    for (i, v) in scratch.iter_mut().enumerate() {
        *v = sigma * window(i as i64 - left, left, right) * noise.next();
    }
}

/// The emotion's colour on a voiced excitation: breath noise at low activation (of the
/// residual's level, windowed so it stays pitch-synchronous) and a first-order shelf that
/// tilts the spectrum with activation.
fn colour_voiced(
    scratch: &mut [f32],
    energy: f32,
    (left, right): (i64, i64),
    activation: f32,
    quality: &super::config::Quality,
    noise: &mut Noise,
) {
    let breath = quality.breathiness_at_full_passivity * (-activation / 100.0).max(0.0);
    if breath > 0.0 {
        let sigma = (energy
            / scratch.len().max(1) as f32
            / windowed_power(left, right, scratch.len()).max(1e-6))
        .sqrt();
        let keep = (1.0 - breath * breath).sqrt();
        for (i, v) in scratch.iter_mut().enumerate() {
            let w = window(i as i64 - left, left, right);
            *v = keep * *v + breath * sigma * w * noise.next();
        }
    }
    let tilt_db = quality.tilt_db_at_full_activation * activation / 100.0;
    if tilt_db != 0.0 {
        let g = 10f32.powf(tilt_db / 20.0) - 1.0;
        let mut prev = 0.0f32;
        for v in scratch.iter_mut() {
            let x = *v;
            *v = x + 0.5 * g * (x - prev);
            prev = x;
        }
    }
}

/// The recorded sample positions of a diphone frame's mark and its neighbours (the
/// residual's ends beyond the first and last frame).
fn recorded_marks(d: &Diphone, frame: usize, rate: f64, residual_len: usize) -> (i64, i64, i64) {
    let at = |f: usize| (f64::from(d.marks_s[f]) * rate).round() as i64;
    let q = at(frame);
    let q_prev = if frame > 0 { at(frame - 1) } else { 0 };
    let q_next = if frame + 1 < d.frames() {
        at(frame + 1)
    } else {
        residual_len as i64
    };
    (q_prev, q, q_next)
}

/// Stage 4: the excitation by overlap-add: around each output mark its frame's recorded
/// residual, windowed by the shorter of the recorded and output periods on each side,
/// coloured by the emotion and scaled by the segment's volume.
fn excite(
    input: &RenderInput,
    marks: &[Mark],
    pieces: &[Piece],
    positions: &[i64],
    out: &mut [f32],
) {
    let db = input.db;
    let all = db.diphones();
    let rate = f64::from(db.sample_rate);
    let n_out = out.len();
    let mut noise = Noise(0x2545_f491);
    let mut scratch: Vec<f32> = Vec::with_capacity(1024);
    for (j, m) in marks.iter().enumerate() {
        let piece = &pieces[m.piece];
        let d = &all[piece.diphone];
        let unit = &input.units[piece.unit];
        let seg = unit.segment.and_then(|s| input.segments.get(s));
        let volume = seg.map_or(50.0, |s| s.volume.clamp(0.0, 100.0)) / 50.0;
        if volume <= 0.0 {
            continue;
        }
        let residual = db.residual(d);
        // Residuals share the database rate.
        let (q_prev, q, q_next) = recorded_marks(d, m.frame, rate, residual.len());
        let pj = positions[j];
        let p_prev = if j > 0 {
            positions[j - 1]
        } else {
            pj - (q - q_prev)
        };
        let p_next = if j + 1 < positions.len() {
            positions[j + 1]
        } else {
            pj + (q_next - q)
        };
        let left = (pj - p_prev).min(q - q_prev).max(1);
        let right = (p_next - pj).min(q_next - q).max(1);
        scratch.clear();
        let mut energy = 0.0f32;
        for tau in -left..right {
            let x = residual.get(q + tau);
            let v = x * window(tau, left, right);
            energy += v * v;
            scratch.push(v);
        }
        let repeated = j > 0 && {
            let prev = &marks[j - 1];
            prev.frame == m.frame && pieces[prev.piece].diphone == piece.diphone
        };
        if !m.voiced && repeated {
            refresh_noise(&mut scratch, energy, left, right, &mut noise);
        }
        if m.voiced {
            let activation = seg
                .map_or(0.0, |s| s.emotion.activation)
                .clamp(-100.0, 100.0) as f32;
            let window_halves = (left, right);
            colour_voiced(
                &mut scratch,
                energy,
                window_halves,
                activation,
                &input.cfg.quality,
                &mut noise,
            );
        }
        let start = pj - left;
        for (i, v) in scratch.iter().enumerate() {
            let n = start + i as i64;
            if n >= 0 && (n as usize) < n_out {
                out[n as usize] += volume * v;
            }
        }
    }
}

/// Stage 5: the all-pole filter, each mark's predictor from half-way after the previous
/// mark to half-way before the next.
fn filter_marks(out: &mut [f32], positions: &[i64], coefs: &[f32], order: usize) {
    let n_out = out.len();
    let n = positions.len();
    for j in 0..n {
        let from = if j == 0 {
            0
        } else {
            ((positions[j - 1] + positions[j]) / 2).clamp(0, n_out as i64) as usize
        };
        let to = if j + 1 == n {
            n_out
        } else {
            ((positions[j] + positions[j + 1]) / 2).clamp(0, n_out as i64) as usize
        };
        if to > from {
            lpc::filter_in_place(out, from..to, &coefs[j * order..(j + 1) * order]);
        }
    }
}

/// Stage 6: the voice's gain, silence inside pauses (faded over 5 ms at their edges next to
/// speech), and a soft limiter above 0.9.
fn gain_gate_limit(input: &RenderInput, out: &mut [f32]) {
    let rate = f64::from(input.db.sample_rate);
    let n_out = out.len();
    let scale = input.cfg.gain / 32768.0;
    for v in out.iter_mut() {
        *v *= scale;
    }
    let units = input.units;
    for (u, unit) in units.iter().enumerate() {
        if !unit.is_pause() {
            continue;
        }
        let a = (unit.start_s * rate).round() as usize;
        let b = ((unit.end_s * rate).round() as usize).min(n_out);
        if b <= a {
            continue;
        }
        let len = b - a;
        let fade = ((PAUSE_FADE_S * rate) as usize).min(len / 2);
        let after_speech = u > 0 && !units[u - 1].is_pause();
        let before_speech = u + 1 < units.len() && !units[u + 1].is_pause();
        for (i, v) in out[a..b].iter_mut().enumerate() {
            let g = if after_speech && i < fade {
                raised_cosine(i as f32 / fade as f32)
            } else if before_speech && i >= len - fade {
                raised_cosine((len - i) as f32 / fade as f32)
            } else {
                0.0
            };
            *v *= g;
        }
    }
    for v in out.iter_mut() {
        let a = v.abs();
        if a > 0.9 {
            *v = v.signum() * (0.9 + 0.1 * ((a - 0.9) / 0.1).tanh());
        }
    }
}
