//! The two smooth ramps the layers share: [`smoothstep`], the cubic step with zero slope at
//! both ends (skin regions and muscle influence, the painted skin, cross-fades of faces and
//! formant frames), and [`raised_cosine`], the falling half of a Hann window (muscle influence
//! across a fibre, lip closure ramps, nonverbal pulses, the diphone voice's pitch-mark windows
//! and pause fades). Both are written once for `f32` and `f64`.
//!
//! ```
//! use talking_head::curves::{raised_cosine, smoothstep};
//! assert_eq!(smoothstep(0.0, 2.0, 1.0), 0.5);
//! assert_eq!(smoothstep(2.0, 0.0, 0.5_f64), 0.84375);
//! assert_eq!(raised_cosine(0.0, 4.0), 1.0);
//! assert_eq!(raised_cosine(2.0_f64, 4.0), 0.5);
//! assert_eq!(raised_cosine(4.0, 4.0), 0.0);
//! ```

use std::ops::{Add, Div, Mul, Sub};

/// The float types the ramps are written for: `f32` and `f64`.
pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1/2.
    const HALF: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 3.
    const THREE: Self;
    /// π.
    const PI: Self;
    /// The cosine of `self` (radians).
    fn cosine(self) -> Self;
    /// `self` clamped to [0, 1] (NaN stays NaN).
    fn clamp_unit(self) -> Self;
}

macro_rules! real {
    ($t:ident) => {
        impl Real for $t {
            const ZERO: $t = 0.0;
            const HALF: $t = 0.5;
            const ONE: $t = 1.0;
            const TWO: $t = 2.0;
            const THREE: $t = 3.0;
            const PI: $t = std::$t::consts::PI;
            fn cosine(self) -> $t {
                self.cos()
            }
            fn clamp_unit(self) -> $t {
                self.clamp(0.0, 1.0)
            }
        }
    };
}
real!(f32);
real!(f64);

/// The cubic step `3t² − 2t³` of `t = (x − e0) / (e1 − e0)` clamped to [0, 1]: 0 at `e0`, 1 at
/// `e1`, zero slope at both. Either order of the edges (`e1 < e0` falls from 1 to 0); equal
/// edges give a hard step at `e0` (0 below it, 1 from it on).
pub fn smoothstep<T: Real>(e0: T, e1: T, x: T) -> T {
    if e0 == e1 {
        return if x < e0 { T::ZERO } else { T::ONE };
    }
    let t = ((x - e0) / (e1 - e0)).clamp_unit();
    t * t * (T::THREE - T::TWO * t)
}

/// The raised-cosine fall over `width`: `0.5·(1 + cos(π·d / width))`, 1 at `d ≤ 0`, 0 from
/// `d ≥ width` on (so a width of zero or less gives 0 from `d = width`). `1 − raised_cosine(x,
/// 1)` is the matching rise from 0 at `x = 0` to 1 at `x = 1`.
pub fn raised_cosine<T: Real>(d: T, width: T) -> T {
    if d >= width {
        T::ZERO
    } else if d <= T::ZERO {
        T::ONE
    } else {
        T::HALF * (T::ONE + (T::PI * d / width).cosine())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_meets_its_edges_with_zero_slope() {
        assert_eq!(smoothstep(1.0_f32, 3.0, 0.0), 0.0);
        assert_eq!(smoothstep(1.0_f32, 3.0, 1.0), 0.0);
        assert_eq!(smoothstep(1.0_f32, 3.0, 2.0), 0.5);
        assert_eq!(smoothstep(1.0_f32, 3.0, 3.0), 1.0);
        assert_eq!(smoothstep(1.0_f32, 3.0, 9.0), 1.0);
        let h = 1e-4_f64;
        assert!(smoothstep(0.0, 1.0, h) < 1e-7);
        assert!(1.0 - smoothstep(0.0, 1.0, 1.0 - h) < 1e-7);
    }

    #[test]
    fn smoothstep_reversed_falls_and_equal_edges_step() {
        for x in [-1.0_f64, 0.2, 0.5, 0.9, 2.0] {
            let up = smoothstep(0.0, 1.0, x);
            let down = smoothstep(1.0, 0.0, x);
            assert!((up + down - 1.0).abs() < 1e-12, "{x}: {up} + {down}");
        }
        assert_eq!(smoothstep(0.5_f32, 0.5, 0.49), 0.0);
        assert_eq!(smoothstep(0.5_f32, 0.5, 0.5), 1.0);
    }

    #[test]
    fn raised_cosine_falls_from_one_to_zero() {
        assert_eq!(raised_cosine(-1.0_f32, 2.0), 1.0);
        assert_eq!(raised_cosine(0.0_f32, 2.0), 1.0);
        assert!(
            (raised_cosine(0.5_f64, 2.0) - 0.5 * (1.0 + (std::f64::consts::PI / 4.0).cos())).abs()
                < 1e-15
        );
        assert_eq!(raised_cosine(2.0_f32, 2.0), 0.0);
        assert_eq!(raised_cosine(5.0_f32, 2.0), 0.0);
        assert_eq!(raised_cosine(0.0_f32, 0.0), 0.0);
        let mut last = 1.0_f64;
        for i in 0..=100 {
            let v = raised_cosine(i as f64 / 100.0, 1.0);
            assert!(v <= last && (0.0..=1.0).contains(&v));
            last = v;
        }
    }
}
