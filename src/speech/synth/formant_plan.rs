//! From segments to synthesis parameters: checks the segments, resolves each phone's targets
//! for the speaker and the segment's emotion, places the formant transitions (locus-style
//! coarticulation with undershoot), the source amplitudes (closures, bursts, releases, ramps),
//! the F0 contour and the voice quality, and samples them into one [`Frame`] every 2.5 ms.
//!
//! Main items: [`plan`] and [`Plan`]; [`VoiceQuality`] is the emotion mapping.
//!
//! Formants move on a chain of knots (time, F1-F3 B1-B3 and the nasal zero) joined by smooth
//! (zero-slope) curves: each segment contributes a plateau at its target, each boundary one
//! knot. At a consonant-vowel boundary the knot is `locus + k·(vowel − locus)`; between two
//! vowel-like phones it is their mean; pauses and /hh/ take their neighbours' formants. A
//! vowel leaves the boundary value over the consonant's `transition_ms`; if the segment is
//! too short to reach its plateau, it gets a single knot part of the way there (undershoot).
//! A voiceless stop's boundary knot sits at its burst, so the formants move during the
//! aspiration, as in speech.

use super::dsp::{Frame, PARALLEL};
use super::voice::{db_to_amplitude, FormantVoice, PhoneTarget, VoiceSettings};
use super::SynthError;
use crate::curves::smoothstep;
use crate::emotion::EmotionPoint;
use crate::speech::{Phone, PhoneClass, Segment};

/// Frames per second of the parameter track (one every 2.5 ms).
const FRAMES_PER_S: f64 = 400.0;
/// The longest run of segments synthesized in one call, ms (30 minutes).
pub(crate) const MAX_TOTAL_MS: f64 = 30.0 * 60.0 * 1000.0;
/// F0 targets the input may carry, Hz.
const F0_INPUT_HZ: (f32, f32) = (20.0, 2000.0);
/// F0 range the source realises, Hz.
const F0_SOURCE_HZ: (f64, f64) = (30.0, 1000.0);
/// Onset ramp of a burst, s.
const BURST_RAMP_S: f64 = 0.001;
/// Time constants of the voice-quality and volume smoothing, s.
const QUALITY_TAU_S: f64 = 0.03;
const VOLUME_TAU_S: f64 = 0.01;

/// Parameters that move on knots: F1 F2 F3 B1 B2 B3 and the nasal zero.
const NP: usize = 7;
type Vector = [f64; NP];

/// The voice quality of one emotion point for one speaker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoiceQuality {
    /// Open quotient of the glottal pulse.
    pub open_quotient: f64,
    /// Spectral tilt of the voicing source, dB down at 3 kHz (negative: boosted).
    pub tilt_db: f64,
    /// Aspiration mixed into voicing, dB relative to the voicing.
    pub breathiness_db: f64,
    /// Fraction of each vowel's distance from the neutral vowel that is realised (at most 1).
    pub precision: f64,
    /// Factor on every formant transition time.
    pub transition_scale: f64,
}

impl VoiceQuality {
    /// The quality of `emotion` for a speaker: each setting moves linearly with activation
    /// (clamped to ±100) by the speaker's `[formant.activation]` change at +100, and is kept
    /// within its physical range; precision only falls (on the passive side).
    pub fn of(settings: &VoiceSettings, emotion: &EmotionPoint) -> Self {
        let a = if emotion.activation.is_finite() {
            emotion.activation.clamp(-100.0, 100.0) / 100.0
        } else {
            0.0
        };
        let s = &settings.source;
        let e = &settings.activation;
        Self {
            open_quotient: (s.open_quotient + a * e.open_quotient).clamp(0.1, 0.95),
            tilt_db: (s.tilt_db + a * e.tilt_db).clamp(-20.0, 40.0),
            breathiness_db: (s.breathiness_db + a * e.breathiness_db).clamp(-100.0, 20.0),
            precision: (1.0 + a.min(0.0) * e.precision).clamp(0.5, 1.0),
            transition_scale: (1.0 + a * e.transition_scale).clamp(0.5, 1.5),
        }
    }
}

/// The synthesis parameters of a run of segments.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    /// One frame every `frame_len` samples, the first at sample 0.
    pub frames: Vec<Frame>,
    /// Samples per frame.
    pub frame_len: usize,
    /// Length of the output, samples.
    pub n_samples: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    VowelLike,
    Consonant,
    Transparent,
}

/// Source amplitudes of one phase of a segment (linear).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Amps {
    av: f64,
    ah: f64,
    af: f64,
    parallel: [f64; PARALLEL],
    bypass: f64,
    /// Extra tilt of the voicing (the voice bar of closures), dB.
    extra_tilt_db: f64,
}

impl Amps {
    fn lerp(&self, other: &Amps, w: f64) -> Amps {
        let l = |a: f64, b: f64| a + (b - a) * w;
        let mut parallel = [0.0; PARALLEL];
        for (i, p) in parallel.iter_mut().enumerate() {
            *p = l(self.parallel[i], other.parallel[i]);
        }
        Amps {
            av: l(self.av, other.av),
            ah: l(self.ah, other.ah),
            af: l(self.af, other.af),
            parallel,
            bypass: l(self.bypass, other.bypass),
            extra_tilt_db: l(self.extra_tilt_db, other.extra_tilt_db),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Phase {
    t0: f64,
    t1: f64,
    /// Length of the ramp into this phase, s (centred on `t0`).
    ramp: f64,
    amps: Amps,
}

#[derive(Debug, Clone, Copy)]
struct Knot {
    t: f64,
    v: Vector,
}

/// One segment, checked and resolved.
struct Seg<'a> {
    phone: Phone,
    target: &'a PhoneTarget,
    kind: Kind,
    /// Start and end, s from the first segment's start.
    t0: f64,
    t1: f64,
    gain: f64,
    stress: u8,
    quality: VoiceQuality,
    /// Formant targets at the start and end (differ in diphthongs).
    start: Vector,
    end: Vector,
    /// The locus F1-F3 (consonants).
    locus: [f64; 3],
    /// The locus next to front vowels (velars).
    front_locus: Option<[f64; 3]>,
    /// The speaker's neutral F2, which divides front from back vowels.
    neutral_f2: f64,
    /// A voiceless stop after /s/ (sp, st, sk): released without aspiration.
    unaspirated: bool,
}

fn bad(msg: String) -> SynthError {
    SynthError::BadInput(msg)
}

/// Checks the segments; the message names the segment and the problem.
fn check(segments: &[Segment], fs: f64) -> Result<(), SynthError> {
    let half_sample_ms = 500.0 / fs;
    let mut prev_end: Option<f64> = None;
    for (i, s) in segments.iter().enumerate() {
        let name = format!("segment {i} (`{}`)", s.phone);
        if !s.start_ms.is_finite() {
            return Err(bad(format!("{name}: start_ms is not a finite number")));
        }
        if !s.duration_ms.is_finite() || s.duration_ms < 0.0 {
            return Err(bad(format!(
                "{name}: duration_ms = {} is not a non-negative number",
                s.duration_ms
            )));
        }
        if !s.volume.is_finite() || !(0.0..=100.0).contains(&s.volume) {
            return Err(bad(format!(
                "{name}: volume = {} is outside 0 … 100",
                s.volume
            )));
        }
        if !s.emotion.is_finite() {
            return Err(bad(format!("{name}: the emotion point is not finite")));
        }
        for t in &s.f0 {
            if !t.percent.is_finite() {
                return Err(bad(format!("{name}: an F0 target's percent is not finite")));
            }
            if !t.hz.is_finite() || !(F0_INPUT_HZ.0..=F0_INPUT_HZ.1).contains(&t.hz) {
                return Err(bad(format!(
                    "{name}: F0 target {} Hz is outside {} … {} Hz",
                    t.hz, F0_INPUT_HZ.0, F0_INPUT_HZ.1
                )));
            }
        }
        if let Some(end) = prev_end {
            if s.start_ms < end - half_sample_ms {
                return Err(bad(format!(
                    "{name} starts at {} ms, before the previous segment ends at {end} ms",
                    s.start_ms
                )));
            }
        }
        prev_end = Some(s.end_ms());
    }
    if let (Some(first), Some(last)) = (segments.first(), segments.last()) {
        let total = last.end_ms() - first.start_ms;
        if total > MAX_TOTAL_MS {
            return Err(bad(format!(
                "the segments last {:.0} s; the formant voice synthesizes at most {:.0} s in one call",
                total / 1000.0,
                MAX_TOTAL_MS / 1000.0
            )));
        }
    }
    Ok(())
}

fn kind_of(phone: Phone, target: &PhoneTarget) -> Kind {
    if target.transparent {
        Kind::Transparent
    } else {
        match phone.class() {
            PhoneClass::Vowel | PhoneClass::Liquid | PhoneClass::Glide => Kind::VowelLike,
            _ => Kind::Consonant,
        }
    }
}

fn scaled(f: [f64; 3], scale: &[f64; 3]) -> [f64; 3] {
    [f[0] * scale[0], f[1] * scale[1], f[2] * scale[2]]
}

fn vector(f: [f64; 3], b: [f64; 3], nz: f64) -> Vector {
    [f[0], f[1], f[2], b[0], b[1], b[2], nz]
}

fn lerp_v(a: &Vector, b: &Vector, w: f64) -> Vector {
    let mut v = *a;
    for i in 0..NP {
        v[i] += (b[i] - a[i]) * w;
    }
    v
}

fn mean_v(a: &Vector, b: &Vector) -> Vector {
    lerp_v(a, b, 0.5)
}

/// Builds the frames for `segments` with `voice`.
pub(crate) fn plan(voice: &FormantVoice, segments: &[Segment]) -> Result<Plan, SynthError> {
    let settings = &voice.settings;
    let fs = f64::from(settings.sample_rate_hz);
    check(segments, fs)?;
    let frame_len = ((fs / FRAMES_PER_S).round() as usize).max(1);
    let Some(first) = segments.first() else {
        return Ok(Plan {
            frames: Vec::new(),
            frame_len,
            n_samples: 0,
        });
    };
    let origin_ms = first.start_ms;
    let total_ms = segments.last().map_or(0.0, Segment::end_ms) - origin_ms;
    let n_samples = (total_ms * fs / 1000.0).round().max(0.0) as usize;

    let segs = resolve(voice, segments, origin_ms);
    let knots = knots(&segs);
    let phases = phases(settings, &segs);
    let f0 = f0_points(segments, origin_ms);

    let n_frames = n_samples.div_ceil(frame_len) + 1;
    let mut frames = Vec::with_capacity(n_frames);
    let mut knot_i = 0;
    let mut phase_i = 0;
    let mut seg_i = 0;
    let mut f0_i = 0;
    let dt = frame_len as f64 / fs;
    let quality_alpha = 1.0 - (-dt / QUALITY_TAU_S).exp();
    let volume_alpha = 1.0 - (-dt / VOLUME_TAU_S).exp();
    let mut quality = segs.first().map(|s| s.quality);
    let mut gain = segs.first().map_or(1.0, |s| s.gain);
    let voice_gain = 10f64.powf(settings.gain_db / 20.0);
    let s = &settings.source;
    let [f4, f5, f6, f7, f8] = settings.higher_formants_hz;
    let [b4, b5, b6, b7, b8] = settings.higher_bandwidths_hz;

    for k in 0..n_frames {
        let t = k as f64 * dt;
        while seg_i + 1 < segs.len() && segs[seg_i].t1 <= t {
            seg_i += 1;
        }
        let seg = &segs[seg_i];
        let q = match quality {
            Some(q) => VoiceQuality {
                open_quotient: q.open_quotient
                    + (seg.quality.open_quotient - q.open_quotient) * quality_alpha,
                tilt_db: q.tilt_db + (seg.quality.tilt_db - q.tilt_db) * quality_alpha,
                breathiness_db: q.breathiness_db
                    + (seg.quality.breathiness_db - q.breathiness_db) * quality_alpha,
                precision: seg.quality.precision,
                transition_scale: seg.quality.transition_scale,
            },
            None => seg.quality,
        };
        quality = Some(q);
        gain += (seg.gain - gain) * volume_alpha;

        let v = eval_knots(&knots, &mut knot_i, t);
        let amps = eval_phases(&phases, &mut phase_i, t);
        let f0_hz = eval_f0(&f0, &mut f0_i, t, settings.default_f0_hz);
        let flutter = s.flutter_percent / 100.0
            * ((2.0 * std::f64::consts::PI * 12.7 * t).sin()
                + (2.0 * std::f64::consts::PI * 7.1 * t).sin()
                + (2.0 * std::f64::consts::PI * 4.7 * t).sin())
            / 3.0;
        frames.push(Frame {
            f0_hz: f0_hz * (1.0 + flutter),
            av: amps.av,
            ah: amps.ah,
            af: amps.af,
            parallel: amps.parallel,
            bypass: amps.bypass,
            formants_hz: [v[0], v[1], v[2], f4, f5, f6, f7, f8],
            bandwidths_hz: [v[3], v[4], v[5], b4, b5, b6, b7, b8],
            nasal_pole_hz: settings.nasal_pole_hz,
            nasal_pole_bw_hz: settings.nasal_bandwidth_hz,
            nasal_zero_hz: v[6],
            nasal_zero_bw_hz: settings.nasal_bandwidth_hz,
            open_quotient: q.open_quotient,
            tilt_db: q.tilt_db + amps.extra_tilt_db,
            breathiness: 10f64.powf(q.breathiness_db / 20.0),
            jitter: s.jitter_percent / 100.0,
            shimmer: s.shimmer_percent / 100.0,
            gain: voice_gain * gain,
        });
    }
    Ok(Plan {
        frames,
        frame_len,
        n_samples,
    })
}

/// Resolves every segment's targets; gaps between segments become pauses.
fn resolve<'a>(voice: &'a FormantVoice, segments: &[Segment], origin_ms: f64) -> Vec<Seg<'a>> {
    let settings = &voice.settings;
    let scale = &settings.formant_scale;
    let neutral = scaled(settings.neutral_vowel_hz, scale);
    let pole = settings.nasal_pole_hz;
    let mut segs: Vec<Seg<'a>> = Vec::with_capacity(segments.len());
    let push = |segs: &mut Vec<Seg<'a>>, s: &Segment, phone: Phone, t0: f64, t1: f64| {
        let target = voice.phone(phone);
        let kind = kind_of(phone, target);
        let quality = VoiceQuality::of(settings, &s.emotion);
        let b = target
            .bandwidths_hz
            .unwrap_or([60.0, 90.0, 150.0])
            .map(|b| b * settings.bandwidth_scale);
        // Vowels of unstressed syllables are reduced: their own unstressed targets (/ah/ → schwa)
        // and less precise.
        let unstressed = phone.is_vowel() && s.stress == 0;
        let written = match target.unstressed_formants_hz {
            Some(f) if unstressed => f,
            _ => target.formants_hz.unwrap_or(settings.neutral_vowel_hz),
        };
        let f_start = scaled(written, scale);
        let f_end = match target.end_formants_hz {
            Some(f) if !(unstressed && target.unstressed_formants_hz.is_some()) => scaled(f, scale),
            _ => f_start,
        };
        let precision = if unstressed {
            quality.precision * settings.unstressed_precision
        } else {
            quality.precision
        };
        let precise = |f: [f64; 3]| {
            if kind == Kind::VowelLike {
                [0, 1, 2].map(|i| neutral[i] + (f[i] - neutral[i]) * precision)
            } else {
                f
            }
        };
        let nz = target.nasal_zero_hz.map_or(pole, |z| z * scale[0]);
        segs.push(Seg {
            phone,
            target,
            kind,
            t0,
            t1,
            gain: f64::from(s.volume) / 50.0,
            stress: s.stress,
            quality,
            start: vector(precise(f_start), b, nz),
            end: vector(precise(f_end), b, nz),
            locus: target.locus_hz.map_or(f_start, |f| scaled(f, scale)),
            front_locus: target.front_locus_hz.map(|f| scaled(f, scale)),
            neutral_f2: neutral[1],
            unaspirated: false,
        });
    };
    for s in segments {
        let t0 = (s.start_ms - origin_ms) / 1000.0;
        let t1 = t0 + s.duration_ms / 1000.0;
        if let Some(prev) = segs.last() {
            if t0 > prev.t1 + 1e-9 {
                let gap_start = prev.t1;
                push(&mut segs, s, Phone::Pau, gap_start, t0);
            }
        }
        push(&mut segs, s, s.phone, t0, t1);
    }

    for i in 1..segs.len() {
        if segs[i - 1].phone == Phone::S && !segs[i].phone.is_voiced() {
            segs[i].unaspirated = segs[i].target.stop.is_some();
        }
    }

    // Transparent segments take the formants of the next non-transparent segment (or the
    // previous one at the end), keeping their own bandwidths where they have them.
    let n = segs.len();
    for i in 0..n {
        if segs[i].kind != Kind::Transparent {
            continue;
        }
        let from = (i + 1..n)
            .find(|&j| segs[j].kind != Kind::Transparent)
            .map(|j| segs[j].start)
            .or_else(|| {
                (0..i)
                    .rev()
                    .find(|&j| segs[j].kind != Kind::Transparent)
                    .map(|j| segs[j].end)
            });
        let mut v = from.unwrap_or_else(|| vector(neutral, [60.0, 90.0, 150.0], pole));
        if let Some(b) = segs[i].target.bandwidths_hz {
            for (j, b) in b.iter().enumerate() {
                v[3 + j] = b * settings.bandwidth_scale;
            }
        }
        v[6] = pole;
        segs[i].start = v;
        segs[i].end = v;
    }
    segs
}

/// When the formants of a stop start moving toward the next sound: its burst (stops) or its
/// end (affricates and everything else).
fn release_time(seg: &Seg) -> f64 {
    match &seg.target.stop {
        Some(stop) if stop.release_moves_formants => stop_times(seg).0,
        _ => seg.t1,
    }
}

/// Start and end of a stop segment's burst, s: the closure lasts until the burst, the
/// release from the burst's end to the segment's end.
fn stop_times(seg: &Seg) -> (f64, f64) {
    let dur = seg.t1 - seg.t0;
    match &seg.target.stop {
        Some(stop) => {
            let release_ms = match stop.unaspirated_release_ms {
                Some(ms) if seg.unaspirated => ms,
                _ => stop.release_ms,
            };
            let release = (release_ms / 1000.0).min(0.5 * dur);
            let burst = (stop.burst_ms / 1000.0).min(0.25 * dur);
            let burst_start = seg.t1 - release - burst;
            (burst_start, burst_start + burst)
        }
        None => (seg.t1, seg.t1),
    }
}

/// The formant value at the boundary between `a` (left) and `b` (right).
fn boundary(a: &Seg, b: &Seg) -> Vector {
    let (l, r) = (a.end, b.start);
    match (a.kind, b.kind) {
        (Kind::Transparent, _) => r,
        (_, Kind::Transparent) => l,
        (Kind::Consonant, Kind::VowelLike) => locus_rule(a, &r, &l),
        (Kind::VowelLike, Kind::Consonant) => locus_rule(b, &l, &r),
        _ => mean_v(&l, &r),
    }
}

/// `locus + k·(vowel − locus)` for F1-F3; the mean of the two for bandwidths and nasal zero.
/// Consonants with a second locus for front vowels (velars) use it next to a vowel whose F2
/// lies above the speaker's neutral F2.
fn locus_rule(consonant: &Seg, vowel: &Vector, consonant_edge: &Vector) -> Vector {
    let mut v = mean_v(vowel, consonant_edge);
    let t = consonant.target;
    let (locus, k) = match (consonant.front_locus, t.front_locus_k) {
        (Some(front), Some(k)) if vowel[1] > consonant.neutral_f2 => (front, k),
        _ => (consonant.locus, t.locus_k.unwrap_or([0.5; 3])),
    };
    for i in 0..3 {
        v[i] = locus[i] + k[i] * (vowel[i] - locus[i]);
    }
    v
}

/// How long segment `s` takes to move between its target and the boundary with `nb`, s.
fn transition(s: &Seg, nb: Option<&Seg>) -> f64 {
    let ms = match (s.kind, nb) {
        (_, None) => 0.0,
        (Kind::Consonant, _) => s.target.edge_ms,
        (Kind::Transparent, _) => s.target.transition_ms,
        (Kind::VowelLike, Some(nb)) => match nb.kind {
            Kind::Consonant => nb.target.transition_ms,
            Kind::VowelLike => 0.5 * (s.target.transition_ms + nb.target.transition_ms),
            Kind::Transparent => s.target.transition_ms,
        },
    };
    ms / 1000.0 * s.quality.transition_scale
}

/// The chain of formant knots over the whole run.
fn knots(segs: &[Seg]) -> Vec<Knot> {
    let n = segs.len();
    let bounds: Vec<(f64, Vector)> = (0..n.saturating_sub(1))
        .map(|i| (release_time(&segs[i]), boundary(&segs[i], &segs[i + 1])))
        .collect();
    let mut knots = Vec::with_capacity(3 * n);
    for (i, s) in segs.iter().enumerate() {
        let prev = i.checked_sub(1).map(|j| &segs[j]);
        let next = segs.get(i + 1);
        let (a, b_left) = if i > 0 {
            bounds[i - 1]
        } else {
            (s.t0, s.start)
        };
        let (z, b_right) = if i + 1 < n { bounds[i] } else { (s.t1, s.end) };
        let t_in = transition(s, prev);
        let t_out = transition(s, next);
        let p0 = a + t_in;
        let p1 = z - t_out;
        if p0 <= p1 {
            knots.push(Knot { t: p0, v: s.start });
            knots.push(Knot { t: p1, v: s.end });
        } else {
            // Too short to reach the target: one knot part of the way (undershoot).
            let span = t_in + t_out;
            let r = if span > 0.0 {
                ((z - a) / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let target = mean_v(&s.start, &s.end);
            let edges = mean_v(&b_left, &b_right);
            knots.push(Knot {
                t: a + t_in * r,
                v: lerp_v(&target, &edges, 0.5 * (1.0 - r)),
            });
        }
        if i + 1 < n {
            let (t, v) = bounds[i];
            knots.push(Knot { t, v });
        }
    }
    knots
}

/// The formant vector at time `t`; `cursor` makes a forward sweep linear in the knots.
fn eval_knots(knots: &[Knot], cursor: &mut usize, t: f64) -> Vector {
    let Some(first) = knots.first() else {
        return [500.0, 1500.0, 2500.0, 60.0, 90.0, 150.0, 270.0];
    };
    if t <= first.t {
        return first.v;
    }
    while *cursor + 1 < knots.len() && knots[*cursor + 1].t <= t {
        *cursor += 1;
    }
    let k0 = &knots[*cursor];
    match knots.get(*cursor + 1) {
        None => k0.v,
        Some(k1) => {
            let span = k1.t - k0.t;
            if span <= 0.0 {
                k1.v
            } else {
                lerp_v(&k0.v, &k1.v, smoothstep(0.0, 1.0, (t - k0.t) / span))
            }
        }
    }
}

/// The source phases of every segment, contiguous in time.
fn phases(settings: &VoiceSettings, segs: &[Seg]) -> Vec<Phase> {
    let mut out = Vec::with_capacity(segs.len() * 2);
    for s in segs {
        let t = s.target;
        let stress_db = if s.phone.is_vowel() && s.stress == 0 {
            settings.source.unstressed_db
        } else {
            0.0
        };
        let own = Amps {
            av: db_to_amplitude(t.voicing_db + stress_db),
            ah: db_to_amplitude(t.aspiration_db),
            af: db_to_amplitude(t.frication_db),
            parallel: t.parallel_db.map(db_to_amplitude),
            bypass: db_to_amplitude(t.bypass_db),
            extra_tilt_db: 0.0,
        };
        let ramp = t.ramp_ms / 1000.0;
        let mut add = |t0: f64, t1: f64, ramp: f64, amps: Amps| {
            if t1 > t0 {
                out.push(Phase { t0, t1, ramp, amps });
            }
        };
        match &t.stop {
            None => add(s.t0, s.t1, ramp, own),
            Some(stop) => {
                let (burst_start, burst_end) = stop_times(s);
                let closure_voicing = db_to_amplitude(stop.closure_voicing_db);
                add(
                    s.t0,
                    burst_start,
                    ramp,
                    Amps {
                        av: closure_voicing,
                        extra_tilt_db: settings.source.voice_bar_tilt_db,
                        ..Amps::default()
                    },
                );
                add(
                    burst_start,
                    burst_end,
                    BURST_RAMP_S,
                    Amps {
                        af: db_to_amplitude(stop.burst_db),
                        parallel: stop.burst_parallel_db.map(db_to_amplitude),
                        bypass: db_to_amplitude(stop.burst_bypass_db),
                        ..Amps::default()
                    },
                );
                add(burst_end, s.t1, ramp, own);
            }
        }
    }
    out
}

/// The source amplitudes at time `t`, cross-faded over each phase's onset ramp (centred on
/// the phase boundary); silence before the first phase and after the last.
fn eval_phases(phases: &[Phase], cursor: &mut usize, t: f64) -> Amps {
    let silent = Amps::default();
    while *cursor < phases.len() && phases[*cursor].t1 <= t {
        *cursor += 1;
    }
    let (prev, cur, next) = if *cursor >= phases.len() {
        (phases.last(), None, None)
    } else {
        (
            cursor.checked_sub(1).and_then(|j| phases.get(j)),
            phases.get(*cursor),
            phases.get(*cursor + 1),
        )
    };
    let dur = |p: Option<&Phase>| p.map_or(f64::INFINITY, |p| p.t1 - p.t0);
    let amps = |p: Option<&Phase>| p.map_or(silent, |p| p.amps);
    let Some(c) = cur else {
        // After the last phase: fading out over the last phase's ramp.
        let Some(p) = prev else { return silent };
        let r = p.ramp.min(p.t1 - p.t0);
        if r > 0.0 && t < p.t1 + r / 2.0 {
            let w = smoothstep(0.0, 1.0, (t - (p.t1 - r / 2.0)) / r);
            return p.amps.lerp(&silent, w);
        }
        return silent;
    };
    if t < c.t0 {
        // Before the first phase.
        let r = c.ramp.min(c.t1 - c.t0);
        if r > 0.0 && t > c.t0 - r / 2.0 {
            return silent.lerp(&c.amps, smoothstep(0.0, 1.0, (t - (c.t0 - r / 2.0)) / r));
        }
        return silent;
    }
    let r_in = c.ramp.min(dur(Some(c))).min(dur(prev));
    if r_in > 0.0 && t < c.t0 + r_in / 2.0 {
        let w = smoothstep(0.0, 1.0, (t - (c.t0 - r_in / 2.0)) / r_in);
        return amps(prev).lerp(&c.amps, w);
    }
    let r_out = next
        .map_or(c.ramp, |n| n.ramp.min(dur(Some(n))))
        .min(dur(Some(c)));
    if r_out > 0.0 && t > c.t1 - r_out / 2.0 {
        let w = smoothstep(0.0, 1.0, (t - (c.t1 - r_out / 2.0)) / r_out);
        return c.amps.lerp(&amps(next), w);
    }
    c.amps
}

/// Every segment's F0 targets as (s from the first start, Hz), in time order.
fn f0_points(segments: &[Segment], origin_ms: f64) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = segments
        .iter()
        .flat_map(|s| {
            s.f0.iter().map(move |t| {
                let pct = f64::from(t.percent).clamp(0.0, 100.0);
                let ms = s.start_ms - origin_ms + pct / 100.0 * s.duration_ms;
                (
                    ms / 1000.0,
                    f64::from(t.hz).clamp(F0_SOURCE_HZ.0, F0_SOURCE_HZ.1),
                )
            })
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// F0 at `t`: linear between targets, constant before the first and after the last, the
/// voice's default when there are none.
fn eval_f0(points: &[(f64, f64)], cursor: &mut usize, t: f64, default_hz: f64) -> f64 {
    let Some(&(t_first, f_first)) = points.first() else {
        return default_hz;
    };
    if t <= t_first {
        return f_first;
    }
    while *cursor + 1 < points.len() && points[*cursor + 1].0 <= t {
        *cursor += 1;
    }
    let (t0, f0) = points[*cursor];
    match points.get(*cursor + 1) {
        None => f0,
        Some(&(t1, f1)) if t1 > t0 => f0 + (f1 - f0) * (t - t0) / (t1 - t0),
        Some(&(_, f1)) => f1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speech::F0Target;

    fn voice() -> FormantVoice {
        FormantVoice::builtin("formant-low").expect("voice")
    }

    fn run(phones: &[(Phone, f64)]) -> Vec<Segment> {
        let mut t = 0.0;
        phones
            .iter()
            .map(|&(p, d)| {
                let mut s = Segment::new(p, t, d);
                s.stress = 1;
                t += d;
                s
            })
            .collect()
    }

    #[test]
    fn frame_count_covers_the_samples() {
        let segs = run(&[(Phone::Pau, 100.0), (Phone::Aa, 203.3)]);
        let p = plan(&voice(), &segs).expect("plan");
        assert_eq!(p.n_samples, (303.3f64 * 16.0).round() as usize);
        assert!(p.frames.len() * p.frame_len >= p.n_samples);
    }

    #[test]
    fn a_long_vowel_reaches_its_target_and_a_stop_pulls_it_to_the_locus() {
        let v = voice();
        let segs = run(&[
            (Phone::Pau, 100.0),
            (Phone::D, 80.0),
            (Phone::Aa, 300.0),
            (Phone::Pau, 100.0),
        ]);
        let p = plan(&v, &segs).expect("plan");
        let at = |ms: f64| &p.frames[(ms / 2.5) as usize];
        let aa = v.phone(Phone::Aa).formants_hz.expect("aa");
        // Mid-vowel: on target.
        for (f, want) in at(330.0).formants_hz.iter().zip(aa) {
            assert!((f - want).abs() < 1.0);
        }
        // At the vowel onset F2 is still near the alveolar boundary value (1700 + 0.5·(1090-1700)).
        let f2_onset = at(181.0).formants_hz[1];
        assert!(f2_onset > 1250.0, "F2 at onset {f2_onset}");
    }

    #[test]
    fn short_vowels_undershoot() {
        let v = voice();
        let long = run(&[(Phone::B, 80.0), (Phone::Iy, 200.0), (Phone::B, 80.0)]);
        let short = run(&[(Phone::B, 80.0), (Phone::Iy, 50.0), (Phone::B, 80.0)]);
        let f2_peak = |segs: &[Segment]| {
            let p = plan(&v, segs).expect("plan");
            p.frames
                .iter()
                .map(|f| f.formants_hz[1])
                .fold(0.0f64, f64::max)
        };
        // F2 of /iy/ (2290) lies far above the labial boundary value (≈ 1940): the short
        // vowel peaks lower.
        assert!(f2_peak(&short) < f2_peak(&long) - 50.0);
    }

    #[test]
    fn unstressed_vowels_are_reduced_and_unstressed_ah_is_schwa() {
        let v = voice();
        let mid_f = |stress: u8, phone: Phone| {
            let mut segs = run(&[(Phone::Pau, 100.0), (phone, 300.0), (Phone::Pau, 100.0)]);
            segs[1].stress = stress;
            plan(&v, &segs).expect("plan").frames[100].formants_hz
        };
        let (ah1, ah0) = (mid_f(1, Phone::Ah), mid_f(0, Phone::Ah));
        assert!(
            (ah1[1] - 1190.0).abs() < 1.0,
            "stressed /ah/ is wedge: {ah1:?}"
        );
        assert!(ah0[1] > 1400.0, "unstressed /ah/ is schwa: {ah0:?}");
        let (iy1, iy0) = (mid_f(1, Phone::Iy), mid_f(0, Phone::Iy));
        assert!(
            iy0[1] < iy1[1] - 50.0 && iy0[0] > iy1[0] + 20.0,
            "{iy0:?} vs {iy1:?}"
        );
    }

    #[test]
    fn f0_interpolates_between_targets_of_different_segments() {
        let mut segs = run(&[(Phone::Aa, 100.0), (Phone::Iy, 100.0)]);
        segs[0].f0 = vec![F0Target {
            percent: 0.0,
            hz: 100.0,
        }];
        segs[1].f0 = vec![F0Target {
            percent: 100.0,
            hz: 200.0,
        }];
        let pts = f0_points(&segs, 0.0);
        let mut c = 0;
        assert_eq!(eval_f0(&pts, &mut c, 0.0, 1.0), 100.0);
        assert!((eval_f0(&pts, &mut c, 0.1, 1.0) - 150.0).abs() < 1e-9);
        assert_eq!(eval_f0(&pts, &mut c, 0.5, 1.0), 200.0);
        assert_eq!(eval_f0(&[], &mut 0, 0.5, 111.0), 111.0);
    }

    #[test]
    fn activation_maps_to_voice_quality() {
        let v = voice();
        let q = |a: f64| VoiceQuality::of(&v.settings, &EmotionPoint::new(a, 0.0, 0.0));
        let (lax, neutral, tense) = (q(-100.0), q(0.0), q(100.0));
        assert!(tense.open_quotient < neutral.open_quotient);
        assert!(neutral.open_quotient < lax.open_quotient);
        assert!(tense.tilt_db < neutral.tilt_db && neutral.tilt_db < lax.tilt_db);
        assert!(lax.breathiness_db > neutral.breathiness_db);
        assert!(lax.precision < 1.0);
        assert_eq!(neutral.precision, 1.0);
        assert_eq!(tense.precision, 1.0);
        assert!(tense.transition_scale < 1.0 && lax.transition_scale > 1.0);
        assert_eq!(q(400.0), tense, "clamped to ±100");
    }
}
