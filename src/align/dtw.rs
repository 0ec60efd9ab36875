//! Dynamic time warping of two feature sequences (Sakoe & Chiba 1978), slope-constrained and
//! banded, coarse to fine.
//!
//! The step pattern is Sakoe and Chiba's symmetric one with slope constraint P = 1/2: from
//! `(i-1, j-1)` one diagonal step, or one diagonal step plus at most two steps along one signal
//! (`(i-1, j-2)`, `(i-1, j-3)` and their mirror images), so a stretch of one signal maps onto
//! between a third and three times its length of the other. Each move adds the local distances
//! of the cells it passes, the last one of a diagonal step counted twice, so a path's cost is
//! normalised by `n + m`.
//!
//! [`warp`] works coarse to fine: a long pair is first aligned at a quarter of the frame rate
//! (recursively), and the full-rate path is searched only within [`RADIUS`] frames of the
//! coarse path, which keeps the work proportional to the length; the shortest pairs are aligned
//! with no band at all.

use super::features::{Features, DIM};

/// Frames either side of the projected coarse path searched at the finer scale.
pub const RADIUS: usize = 12;
/// Pairs with at most this many cells are aligned without a band.
const FULL_CELLS: usize = 2_500_000;
/// The time-scale factor between levels.
const FACTOR: usize = 4;

/// Allowed columns `lo[i]..=hi[i]` of every row.
#[derive(Debug, Clone, PartialEq)]
struct Band {
    lo: Vec<usize>,
    hi: Vec<usize>,
}

/// A warping path: cells `(i, j)` from `(0, 0)` to `(n-1, m-1)`, each step moving on by at
/// most one frame in each signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// The cells, in order.
    pub cells: Vec<(u32, u32)>,
    /// Total cost divided by `n + m`.
    pub cost: f64,
}

impl Path {
    /// For every frame `j` of the second signal, the mean frame of the first matched to it.
    pub fn map_columns(&self, m: usize) -> Vec<f64> {
        let mut sum = vec![0.0f64; m];
        let mut count = vec![0u32; m];
        for &(i, j) in &self.cells {
            sum[j as usize] += f64::from(i);
            count[j as usize] += 1;
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &c)| s / f64::from(c.max(1)))
            .collect()
    }

    /// For every frame `i` of the first signal, the mean frame of the second matched to it.
    pub fn map_rows(&self, n: usize) -> Vec<f64> {
        let mut sum = vec![0.0f64; n];
        let mut count = vec![0u32; n];
        for &(i, j) in &self.cells {
            sum[i as usize] += f64::from(j);
            count[i as usize] += 1;
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &c)| s / f64::from(c.max(1)))
            .collect()
    }
}

fn distance(a: &[f32], b: &[f32]) -> f32 {
    let mut s = 0.0f32;
    for k in 0..DIM {
        let d = a[k] - b[k];
        s += d * d;
    }
    s.sqrt()
}

/// `(di, dj)` of each move and the cells it passes after its start, last first, with weights.
const MOVES: [&[(usize, usize, f32)]; 5] = [
    &[(0, 0, 2.0)],
    &[(0, 0, 1.0), (0, 1, 2.0)],
    &[(0, 0, 1.0), (1, 0, 2.0)],
    &[(0, 0, 1.0), (0, 1, 1.0), (0, 2, 2.0)],
    &[(0, 0, 1.0), (1, 0, 1.0), (2, 0, 2.0)],
];
/// Where each move starts, relative to its end.
const STARTS: [(usize, usize); 5] = [(1, 1), (1, 2), (2, 1), (1, 3), (3, 1)];

/// Band-compressed storage of one value per allowed cell.
struct Grid<'b> {
    band: &'b Band,
    offset: Vec<usize>,
}

impl<'b> Grid<'b> {
    fn new(band: &'b Band) -> Self {
        let mut offset = Vec::with_capacity(band.lo.len() + 1);
        let mut total = 0;
        for (lo, hi) in band.lo.iter().zip(&band.hi) {
            offset.push(total);
            total += hi + 1 - lo;
        }
        offset.push(total);
        Grid { band, offset }
    }

    fn cells(&self) -> usize {
        self.offset.last().copied().unwrap_or(0)
    }

    fn index(&self, i: usize, j: usize) -> Option<usize> {
        let (lo, hi) = (*self.band.lo.get(i)?, self.band.hi[i]);
        (lo..=hi).contains(&j).then(|| self.offset[i] + j - lo)
    }
}

/// DTW of `a` (rows) against `b` (columns) inside `band`; `None` when no path fits.
fn dtw_in_band(a: &Features, b: &Features, band: &Band) -> Option<Path> {
    let (n, m) = (a.len(), b.len());
    let grid = Grid::new(band);
    let mut local = vec![0.0f32; grid.cells()];
    for i in 0..n {
        for j in band.lo[i]..=band.hi[i] {
            local[grid.offset[i] + j - band.lo[i]] = distance(a.frame(i), b.frame(j));
        }
    }
    let mut total = vec![f32::INFINITY; grid.cells()];
    let mut from = vec![u8::MAX; grid.cells()];
    let start = grid.index(0, 0)?;
    total[start] = 2.0 * local[start];
    for i in 0..n {
        for j in band.lo[i]..=band.hi[i] {
            let here = grid.offset[i] + j - band.lo[i];
            if i == 0 && j == 0 {
                continue;
            }
            let mut best = f32::INFINITY;
            let mut best_move = u8::MAX;
            'moves: for (k, (&(si, sj), cells)) in STARTS.iter().zip(MOVES.iter()).enumerate() {
                if i < si || j < sj {
                    continue;
                }
                let Some(s) = grid.index(i - si, j - sj) else {
                    continue;
                };
                let mut cost = total[s];
                if !cost.is_finite() {
                    continue;
                }
                for &(di, dj, w) in cells.iter() {
                    let Some(c) = grid.index(i - di, j - dj) else {
                        continue 'moves;
                    };
                    cost += w * local[c];
                }
                if cost < best {
                    best = cost;
                    best_move = k as u8;
                }
            }
            total[here] = best;
            from[here] = best_move;
        }
    }
    let end = grid.index(n - 1, m - 1)?;
    if !total[end].is_finite() {
        return None;
    }
    let mut cells = Vec::with_capacity(n + m);
    let (mut i, mut j) = (n - 1, m - 1);
    loop {
        cells.push((i as u32, j as u32));
        if i == 0 && j == 0 {
            break;
        }
        let k = from[grid.index(i, j)?] as usize;
        let (si, sj) = *STARTS.get(k)?;
        // The cells the move passed on its way, nearest first.
        for &(di, dj, _) in MOVES[k].iter().skip(1) {
            cells.push(((i - di) as u32, (j - dj) as u32));
        }
        i -= si;
        j -= sj;
    }
    cells.reverse();
    Some(Path {
        cells,
        cost: f64::from(total[end]) / (n + m) as f64,
    })
}

/// Every cell the slope constraint can reach, within `width` frames of the diagonal.
fn diagonal_band(n: usize, m: usize, width: usize) -> Band {
    let mut lo = Vec::with_capacity(n);
    let mut hi = Vec::with_capacity(n);
    for i in 0..n {
        let centre = if n > 1 {
            i as f64 * (m - 1) as f64 / (n - 1) as f64
        } else {
            0.0
        };
        let l = (centre - width as f64).floor().max(0.0) as usize;
        let h = ((centre + width as f64).ceil() as usize).min(m - 1);
        lo.push(l);
        hi.push(h);
    }
    lo[0] = 0;
    hi[n - 1] = m - 1;
    Band { lo, hi }
}

/// The band at the finer scale around a coarse path, widened by `radius` frames.
fn project(coarse: &Path, factor: usize, radius: usize, n: usize, m: usize) -> Band {
    let mut lo = vec![usize::MAX; n];
    let mut hi = vec![0usize; n];
    for &(ci, cj) in &coarse.cells {
        let (ci, cj) = (ci as usize, cj as usize);
        for i in ci * factor..((ci + 1) * factor).min(n) {
            lo[i] = lo[i].min(cj * factor);
            hi[i] = hi[i].max(((cj + 1) * factor - 1).min(m - 1));
        }
    }
    // Rows the coarse path did not cover take their neighbours' range.
    for i in 1..n {
        if lo[i] == usize::MAX {
            lo[i] = lo[i - 1];
            hi[i] = hi[i - 1];
        }
    }
    let mut out_lo = vec![0usize; n];
    let mut out_hi = vec![0usize; n];
    for i in 0..n {
        let a = i.saturating_sub(radius);
        let b = (i + radius).min(n - 1);
        let l = (a..=b).map(|k| lo[k]).min().unwrap_or(0);
        let h = (a..=b).map(|k| hi[k]).max().unwrap_or(m - 1);
        out_lo[i] = l.saturating_sub(radius);
        out_hi[i] = (h + radius).min(m - 1);
    }
    monotone(Band {
        lo: out_lo,
        hi: out_hi,
    })
}

/// Lower bounds never fall and upper bounds never rise when read backwards and forwards.
fn monotone(mut band: Band) -> Band {
    let n = band.lo.len();
    for i in (0..n.saturating_sub(1)).rev() {
        band.lo[i] = band.lo[i].min(band.lo[i + 1]);
    }
    for i in 1..n {
        band.hi[i] = band.hi[i].max(band.hi[i - 1]);
    }
    if n > 0 {
        band.lo[0] = 0;
    }
    band
}

/// Aligns `a` to `b`: the cheapest slope-constrained path, searched coarse to fine. `None`
/// when either is empty or their lengths differ by more than the slope constraint allows.
pub fn warp(a: &Features, b: &Features) -> Option<Path> {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 || n > 3 * m + 2 || m > 3 * n + 2 {
        return None;
    }
    if n * m <= FULL_CELLS || n < 8 * FACTOR || m < 8 * FACTOR {
        return dtw_in_band(a, b, &diagonal_band(n, m, n.max(m)));
    }
    let coarse = warp(&a.downsample(FACTOR), &b.downsample(FACTOR))?;
    let mut radius = RADIUS;
    loop {
        let band = project(&coarse, FACTOR, radius, n, m);
        if let Some(p) = dtw_in_band(a, b, &band) {
            return Some(p);
        }
        if radius > n.max(m) {
            return None;
        }
        radius *= 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Features whose frames are one-hot in dimension `labels[k]`.
    fn labelled(labels: &[usize]) -> Features {
        let mut values = vec![0.0f32; labels.len() * DIM];
        for (k, &l) in labels.iter().enumerate() {
            values[k * DIM + l] = 3.0;
        }
        Features {
            hop_ms: 5.0,
            values,
            energy_db: vec![0.0; labels.len()],
        }
    }

    fn runs(spec: &[(usize, usize)]) -> Vec<usize> {
        spec.iter()
            .flat_map(|&(label, len)| std::iter::repeat_n(label, len))
            .collect()
    }

    #[test]
    fn a_path_maps_runs_onto_runs_within_the_slope_limits() {
        let a = labelled(&runs(&[(0, 20), (1, 40), (2, 10), (3, 30)]));
        let b = labelled(&runs(&[(0, 10), (1, 20), (2, 25), (3, 15)]));
        let p = warp(&a, &b).expect("path");
        assert_eq!(p.cells.first(), Some(&(0, 0)));
        assert_eq!(p.cells.last(), Some(&(99, 69)));
        for w in p.cells.windows(2) {
            let (di, dj) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            assert!(di <= 1 && dj <= 1 && di + dj >= 1, "{w:?}");
        }
        let rows = p.map_columns(b.len());
        // The boundary between runs 1 and 2 (b frame 30) maps to a frame near 60.
        assert!((rows[30] - 60.0).abs() <= 2.0, "{}", rows[30]);
        assert!((rows[55] - 70.0).abs() <= 2.0, "{}", rows[55]);
    }

    #[test]
    fn long_pairs_go_coarse_to_fine_and_agree_with_the_labels() {
        let mut spec_a = Vec::new();
        let mut spec_b = Vec::new();
        for k in 0..200 {
            spec_a.push((k % DIM, 30 + (k * 7) % 20));
            spec_b.push((k % DIM, 25 + (k * 11) % 30));
        }
        let a = labelled(&runs(&spec_a));
        let b = labelled(&runs(&spec_b));
        assert!(a.len() * b.len() > FULL_CELLS);
        let p = warp(&a, &b).expect("path");
        let rows = p.map_columns(b.len());
        let (mut ta, mut tb) = (0usize, 0usize);
        for k in 0..199 {
            ta += spec_a[k].1;
            tb += spec_b[k].1;
            assert!(
                (rows[tb] - ta as f64).abs() <= 3.0,
                "run {k}: {} vs {ta}",
                rows[tb]
            );
        }
    }

    #[test]
    fn impossible_pairs_have_no_path() {
        assert!(warp(&labelled(&[0; 100]), &labelled(&[0; 20])).is_none());
        assert!(warp(&labelled(&[]), &labelled(&[0; 20])).is_none());
    }
}
