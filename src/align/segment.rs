//! Boundaries found again with phone models made from the recording itself.
//!
//! The warping path compares the recording with another speaker, so where two sounds of one
//! class meet (a vowel gliding into a vowel or a liquid) it can only guess. Once the path has
//! placed every phone, though, the recording's own frames of each phone are known well enough to
//! describe it: each phone is given `states` models (the mean frame, features and level, of the
//! first, middle and last part of every stretch of the recording the path put that phone at,
//! pooled over all of them), and a forced alignment (a left-to-right Viterbi search through the
//! transcript's phones, each a chain of those states) finds the segmentation of the recording
//! that these models explain best, each boundary within `reach_ms` of where the path put it.
//! The models are made again from the new segmentation and the search repeated, `iterations`
//! rounds, in the manner of an HMM aligner's embedded re-estimation but on the one recording,
//! with no training data. Each boundary then goes `blend` of the way from the path's place to
//! the one found here: the two estimates err differently, and their mean errs least.
//!
//! The silence before the first phone and after the last is modelled as a pause, so the first
//! and last boundaries move too.

use super::features::{Features, DIM};
use super::layout::Layout;
use crate::speech::Phone;
use std::collections::HashMap;

/// Settings of the re-estimation.
#[derive(Debug, Clone, PartialEq)]
pub struct Reestimation {
    /// Rounds of models made and boundaries found again; 0 turns it off.
    pub iterations: usize,
    /// How far a boundary may move from where the warping put it, ms.
    pub reach_ms: f64,
    /// States of each phone's model.
    pub states: usize,
    /// Weight of the frames' level (per 10 dB) beside their features.
    pub energy_weight: f32,
    /// How far each boundary goes from the path's towards the one found here (0-1).
    pub blend: f64,
}

impl Default for Reestimation {
    fn default() -> Self {
        Self {
            iterations: 2,
            reach_ms: 60.0,
            states: 3,
            blend: 0.5,
            energy_weight: 1.0,
        }
    }
}

/// Values a frame is described by: its features and its level.
const D: usize = DIM + 1;

/// Every frame's features with its level (tens of dB, times `energy_weight`) after them.
fn frames(rec: &Features, energy_weight: f32) -> Vec<[f32; D]> {
    (0..rec.len())
        .map(|f| {
            let mut v = [0.0f32; D];
            v[..DIM].copy_from_slice(rec.frame(f));
            v[DIM] = energy_weight * rec.energy_db[f] / 10.0;
            v
        })
        .collect()
}

/// The phones in order with the frames where each starts; `starts[k]..starts[k + 1]` is phone
/// `k`'s, the last entry the end.
struct Segmentation {
    phones: Vec<Phone>,
    starts: Vec<usize>,
}

/// The models of a run of phones: the mean frame of every state of every phone, in order
/// (phone `k`'s state `q` at `k · states + q`), each phone's pooled over all its stretches.
struct Models {
    states: usize,
    chain: Vec<[f32; D]>,
}

impl Models {
    fn train(seg: &Segmentation, rec: &[[f32; D]], states: usize) -> Models {
        let mut sums: HashMap<Phone, Vec<([f64; D], usize)>> = HashMap::new();
        for (k, &p) in seg.phones.iter().enumerate() {
            let (a, b) = (seg.starts[k], seg.starts[k + 1]);
            let len = b - a;
            let acc = sums.entry(p).or_insert_with(|| vec![([0.0; D], 0); states]);
            for (f, frame) in rec[a..b].iter().enumerate() {
                let q = (f * states / len.max(1)).min(states - 1);
                let (sum, count) = &mut acc[q];
                for (s, &v) in sum.iter_mut().zip(frame) {
                    *s += f64::from(v);
                }
                *count += 1;
            }
        }
        let mut means = HashMap::new();
        for (p, acc) in sums {
            // A state with no frames takes the phone's mean over all its states.
            let mut whole = [0.0f64; D];
            let mut total = 0;
            for (sum, count) in &acc {
                for (w, s) in whole.iter_mut().zip(sum) {
                    *w += s;
                }
                total += count;
            }
            if total == 0 {
                // Every stretch of it is empty: the frame where it would be stands for it.
                let at = seg
                    .phones
                    .iter()
                    .position(|&q| q == p)
                    .map_or(0, |k| seg.starts[k]);
                if let Some(frame) = rec.get(at.min(rec.len().saturating_sub(1))) {
                    means.insert(p, vec![*frame; states]);
                }
                continue;
            }
            let mean_of = |sum: &[f64; D], count: usize| {
                let mut m = [0.0f32; D];
                for (m, s) in m.iter_mut().zip(sum) {
                    *m = (s / count as f64) as f32;
                }
                m
            };
            let states_means = acc
                .iter()
                .map(|(sum, count)| {
                    if *count > 0 {
                        mean_of(sum, *count)
                    } else {
                        mean_of(&whole, total)
                    }
                })
                .collect();
            means.insert(p, states_means);
        }
        // (A phone has no model only when the recording has no frames at all.)
        let chain = seg
            .phones
            .iter()
            .flat_map(|p| match means.get(p) {
                Some(m) => m.clone(),
                None => vec![[0.0; D]; states],
            })
            .collect();
        Models { states, chain }
    }

    /// Squared distance of `frame` to state `g` of the chain.
    fn cost(&self, g: usize, frame: &[f32; D]) -> f32 {
        frame
            .iter()
            .zip(&self.chain[g])
            .map(|(x, y)| (x - y) * (x - y))
            .sum()
    }
}

/// Finds the boundaries again (`bounds[k]` is the start of slot `k` on the recording, ms, and
/// the last entry the end of the last slot); leaves them as they are when no segmentation fits.
pub fn reestimate(bounds: &mut [f64], layout: &Layout, rec: &Features, config: &Reestimation) {
    let n = layout.slots.len();
    if config.iterations == 0 || n == 0 || bounds.len() != n + 1 || rec.is_empty() {
        return;
    }
    let states = config.states.max(1);
    let hop = rec.hop_ms;
    let reach = ((config.reach_ms / hop).round() as usize).max(1);
    let to_frame = |t: f64| ((t / hop).round().max(0.0) as usize).min(rec.len());
    // The path's segmentation, with the silence either side as pauses of its own where there
    // is room for them.
    let outer = 2 * reach + states;
    let first = to_frame(bounds[0]);
    let last = to_frame(bounds[n]);
    let lead = first >= states;
    let tail = rec.len() >= last + states;
    let mut phones = Vec::with_capacity(n + 2);
    let mut starts = Vec::with_capacity(n + 3);
    if lead {
        phones.push(Phone::Pau);
        starts.push(first.saturating_sub(outer));
    }
    for (k, slot) in layout.slots.iter().enumerate() {
        phones.push(slot.phone);
        starts.push(to_frame(bounds[k]));
    }
    starts.push(last);
    if tail {
        phones.push(Phone::Pau);
        starts.push((last + outer).min(rec.len()));
    }
    // Boundaries inside the region must keep their order for the first models to be made.
    for k in 1..starts.len() {
        starts[k] = starts[k].max(starts[k - 1]);
    }
    let path = Segmentation {
        phones,
        starts: starts.clone(),
    };
    let mut seg = Segmentation {
        phones: path.phones.clone(),
        starts,
    };
    let rec = frames(rec, config.energy_weight);
    for _ in 0..config.iterations {
        let models = Models::train(&seg, &rec, states);
        match viterbi(&path, &models, &rec, reach) {
            Some(found) if found == seg.starts => break,
            Some(found) => seg.starts = found,
            None => return,
        }
    }
    let offset = usize::from(lead);
    let w = config.blend.clamp(0.0, 1.0);
    for (k, b) in bounds.iter_mut().enumerate() {
        *b += w * (seg.starts[k + offset] as f64 * hop - *b);
    }
}

/// The best segmentation of the frames `path.starts[0]..path.starts[last]` into `path.phones`
/// in order, each phone a chain of the models' states and each boundary within `reach` frames
/// of the path's (the first and last fixed); `None` when none fits.
fn viterbi(
    path: &Segmentation,
    models: &Models,
    rec: &[[f32; D]],
    reach: usize,
) -> Option<Vec<usize>> {
    let phones = path.phones.len();
    let s = models.states;
    let begin = path.starts[0];
    let end = path.starts[phones];
    if end <= begin || end - begin < phones * s {
        return None;
    }
    // Phone k may be under way at frames lo[k]..hi[k].
    let lo: Vec<usize> = (0..phones)
        .map(|k| {
            if k == 0 {
                begin
            } else {
                path.starts[k].saturating_sub(reach).max(begin + 1)
            }
        })
        .collect();
    let hi: Vec<usize> = (0..phones)
        .map(|k| {
            if k + 1 == phones {
                end
            } else {
                (path.starts[k + 1] + reach).min(end - 1)
            }
        })
        .collect();
    let states = phones * s;
    let mut prev = vec![f32::INFINITY; states];
    let mut cur = vec![f32::INFINITY; states];
    // For each frame, the first state it may be in and where its row of `entered` starts:
    // whether each state it may be in was entered from the one before (true) or stayed.
    let mut first_state = Vec::with_capacity(end - begin);
    let mut row_start = Vec::with_capacity(end - begin);
    let mut entered: Vec<bool> = Vec::new();
    let mut k_lo = 0;
    let mut k_hi = 0;
    // The states the previous frame may be in; `prev` holds nothing valid outside them.
    let mut live = (0, 0);
    for (i, frame) in rec.iter().enumerate().take(end).skip(begin) {
        while k_lo < phones && hi[k_lo] <= i {
            k_lo += 1;
        }
        while k_hi < phones && lo[k_hi] <= i {
            k_hi += 1;
        }
        if k_lo >= k_hi {
            return None;
        }
        let (g_lo, g_hi) = (k_lo * s, k_hi * s);
        first_state.push(g_lo);
        row_start.push(entered.len());
        let was = |g: usize| {
            if (live.0..live.1).contains(&g) {
                prev[g]
            } else {
                f32::INFINITY
            }
        };
        for (g, c) in cur.iter_mut().enumerate().take(g_hi).skip(g_lo) {
            let (best, from_before) = if i == begin {
                // Everything starts in the first state.
                (if g == 0 { 0.0 } else { f32::INFINITY }, false)
            } else {
                let stay = was(g);
                let enter = if g == 0 { f32::INFINITY } else { was(g - 1) };
                if enter < stay {
                    (enter, true)
                } else {
                    (stay, false)
                }
            };
            *c = best + models.cost(g, frame);
            entered.push(from_before);
        }
        live = (g_lo, g_hi);
        std::mem::swap(&mut prev, &mut cur);
    }
    if live.1 != states || !prev[states - 1].is_finite() {
        return None;
    }
    // Back from the last state at the last frame.
    let mut starts = vec![0usize; phones + 1];
    starts[phones] = end;
    let mut g = states - 1;
    for i in (begin..end).rev() {
        let row = i - begin;
        let local = g.checked_sub(first_state[row])?;
        if *entered.get(row_start[row] + local)? {
            if g % s == 0 {
                starts[g / s] = i;
            }
            g -= 1;
        }
    }
    (g == 0).then_some(starts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn features(frames: &[[f32; 2]]) -> Vec<[f32; D]> {
        super::frames(&features_of(frames), 0.0)
    }

    fn features_of(frames: &[[f32; 2]]) -> Features {
        let mut values = vec![0.0f32; frames.len() * DIM];
        for (row, f) in values.chunks_exact_mut(DIM).zip(frames) {
            row[0] = f[0];
            row[1] = f[1];
        }
        Features {
            hop_ms: 5.0,
            values,
            energy_db: vec![0.0; frames.len()],
        }
    }

    /// `n` frames of one sound with another at frames `other`.
    fn two_sounds(n: usize, other: std::ops::Range<usize>) -> Vec<[f32; D]> {
        let frames: Vec<[f32; 2]> = (0..n)
            .map(|i| {
                if other.contains(&i) {
                    [0.0, 2.0]
                } else {
                    [2.0, 0.0]
                }
            })
            .collect();
        features(&frames)
    }

    /// The segmentation of `rec` into `phones` found with models made from the path's `starts`.
    fn resegment(
        rec: &[[f32; D]],
        phones: &[Phone],
        starts: &[usize],
        states: usize,
        reach: usize,
    ) -> Option<Vec<usize>> {
        let seg = Segmentation {
            phones: phones.to_vec(),
            starts: starts.to_vec(),
        };
        let models = Models::train(&seg, rec, states);
        viterbi(&seg, &models, rec, reach)
    }

    #[test]
    fn a_boundary_moves_to_where_the_recording_changes() {
        // Forty frames of one sound, then forty of another; the path put the change at frame
        // 34, six frames early.
        let rec = two_sounds(80, 40..80);
        let phones = [Phone::Aa, Phone::Iy];
        let found = resegment(&rec, &phones, &[0, 34, 80], 1, 8);
        assert_eq!(found, Some(vec![0, 40, 80]));
        // Out of reach, the boundary stops at the reach.
        let found = resegment(&rec, &phones, &[0, 34, 80], 1, 3);
        assert_eq!(found, Some(vec![0, 37, 80]));
    }

    #[test]
    fn a_phone_that_comes_twice_is_modelled_once_and_both_are_placed() {
        // a b a, the path's boundaries off by four frames each way.
        let rec = two_sounds(90, 30..60);
        let phones = [Phone::Aa, Phone::M, Phone::Aa];
        let found = resegment(&rec, &phones, &[0, 26, 64, 90], 3, 8);
        assert_eq!(found, Some(vec![0, 30, 60, 90]));
    }

    #[test]
    fn a_phone_the_path_gave_no_frames_is_found_where_it_is() {
        // The path left "m" empty at frame 30; it is spoken at 30-45.
        let rec = two_sounds(90, 30..45);
        let phones = [Phone::Aa, Phone::M, Phone::Iy];
        let found = resegment(&rec, &phones, &[0, 30, 30, 90], 3, 20).expect("a segmentation");
        // (The next phone's first state, made from frames that were partly "m", may take its
        // last frame.)
        assert_eq!(found[1], 30, "{found:?}");
        assert!((44..=45).contains(&found[2]), "{found:?}");
    }

    #[test]
    fn too_little_room_leaves_no_segmentation() {
        let rec = features(&[[0.0, 0.0]; 4]);
        let phones = [Phone::Aa, Phone::M, Phone::Aa];
        assert_eq!(resegment(&rec, &phones, &[0, 1, 2, 4], 3, 8), None);
    }
}
