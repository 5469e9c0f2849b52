//! A fast `atan2` for the closed form, which takes about twenty of them per pose (the
//! library's costs about 140 instructions; this one about 40).
//!
//! `atan2(y, x)` reduces to `t = min(|x|, |y|) / max(|x|, |y|)` in `[0, 1]`, then to
//! `u = (t - c) / (1 + t c)` with `c = j / 16` the nearest sixteenth, so
//! `atan t = atan c + atan u` with `|u| <= 1/32`, where the Taylor series
//! `u - u^3/3 + ... + u^9/9` is exact to a relative `u^10 / 11 <= 2^-50 / 11` (below half a
//! unit in the last place of `atan u`, and `2^-55 / 11` of the result for `c > 0`; the term
//! `u^11/11` it had measured 3 % of the closed form's time, its latency on every angle's
//! path). The octant and signs
//! come back with `pi/2 - r`, `pi - r` and the sign of `y`. The error is a few units in the
//! last place of the result (the unit test bounds it against `f64::atan2`); zeros,
//! infinities and NaN go to the library.

/// `atan(j / 16)` for `j = 0..=16`, rounded to `f64` (the unit test checks each against
/// `f64::atan`).
#[allow(clippy::excessive_precision)]
const ATAN_SIXTEENTHS: [f64; 17] = [
    0.0,
    0.06241880999595735,
    0.12435499454676144,
    0.18534794999569476,
    0.24497866312686414,
    0.3028848683749714,
    0.35877067027057225,
    0.4124104415973873,
    0.4636476090008061,
    0.5123894603107377,
    0.5585993153435624,
    0.6022873461349642,
    0.6435011087932844,
    0.6823165548747481,
    0.7188299996216245,
    0.7531512809621944,
    std::f64::consts::FRAC_PI_4,
];

/// `atan2(y, x)` in `[-pi, pi]`, as `f64::atan2` (same quadrants and signed zeros) to a few
/// units in the last place.
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    // Selections by arithmetic, not branches: on the solver's angles each of these would be
    // a branch mispredicted about half the time.
    let swap = f64::from(u8::from(ay > ax));
    let (num, den) = (ax.min(ay), ax.max(ay));
    let t = num / den;
    // 0/0, inf/inf and NaN give NaN here (`min` and `max` drop a NaN operand, the sum keeps
    // it): the library's conventions then. (Otherwise t is in [0, 1].)
    if (t + x + y).is_nan() {
        return y.atan2(x);
    }
    // 16 t rounded: the shifted sum holds the integer in its low mantissa bits.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let shifted = t * 16.0 + SHIFTER;
    let j = (shifted.to_bits() & 0x1f) as usize;
    let c = (shifted - SHIFTER) * (1.0 / 16.0);
    // Octant, then half plane: r, pi/2 - r; then r or pi - r (the sign is y's), with
    // r = atan c + atan u. The part from the table, `offset`, and the sign of `atan u` are
    // known before the series: computed beside it, they leave one multiply-add after it
    // (the series' latency is on the path of every angle).
    let west = f64::from(u8::from(x < 0.0));
    let (o2, s2) = (west * PI, 1.0 - 2.0 * west);
    let flip = 1.0 - 2.0 * swap;
    let offset = o2 + s2 * (swap * FRAC_PI_2 + flip * ATAN_SIXTEENTHS[j.min(16)]);
    let sign = s2 * flip;
    let u = (t - c) / (1.0 + t * c);
    let z = u * u;
    // u - u^3/3 + u^5/5 - u^7/7 + u^9/9, the polynomial in z by Estrin's scheme.
    let z2 = z * z;
    let p = (-1.0 / 3.0 + z * (1.0 / 5.0)) + z2 * (-1.0 / 7.0 + z * (1.0 / 9.0));
    let series = u + u * z * p;
    (offset + sign * series).copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn ulp(x: f64) -> f64 {
        let a = x.abs().max(f64::MIN_POSITIVE);
        f64::from_bits(a.to_bits() + 1) - a
    }

    #[test]
    fn table_is_atan_of_sixteenths() {
        for (j, &v) in ATAN_SIXTEENTHS.iter().enumerate() {
            let lib = (j as f64 / 16.0).atan();
            assert!((v - lib).abs() <= ulp(lib), "{j}: {v} {lib}");
        }
    }

    #[test]
    fn matches_the_library() {
        // Random directions over all quadrants and magnitudes, the axes, the diagonals, and
        // the breakpoints t = j/16 and between them.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut worst_ulps = 0.0f64;
        let mut check = |y: f64, x: f64| {
            let (ours, lib) = (atan2(y, x), y.atan2(x));
            let e = (ours - lib).abs();
            assert!(
                e <= 4.0 * ulp(lib),
                "atan2({y:e}, {x:e}) = {ours:e}, library {lib:e}"
            );
            worst_ulps = worst_ulps.max(e / ulp(lib));
        };
        for _ in 0..1_000_000 {
            let t: f64 = rng.random_range(-3.2..3.2);
            let r = 10f64.powf(rng.random_range(-8.0..8.0));
            check(r * t.sin(), r * t.cos());
            check(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        }
        for j in 0..=64 {
            let t = j as f64 / 64.0;
            for (y, x) in [
                (t, 1.0),
                (1.0, t),
                (-t, 1.0),
                (t, -1.0),
                (-1.0, -t),
                (1e-300 * t, 1e-300),
            ] {
                check(y, x);
            }
        }
        for (y, x) in [
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, -0.0),
        ] {
            check(y, x);
        }
        assert!(worst_ulps <= 4.0, "{worst_ulps}");
    }

    #[test]
    fn signed_zeros_and_special_values_follow_the_library() {
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (-0.0, -2.0),
            (-0.0, 2.0),
            (f64::INFINITY, 1.0),
            (1.0, f64::NEG_INFINITY),
            (f64::NAN, 1.0),
        ] {
            let (ours, lib) = (atan2(y, x), y.atan2(x));
            assert!(
                ours.to_bits() == lib.to_bits() || (ours.is_nan() && lib.is_nan()),
                "atan2({y}, {x}) = {ours}, library {lib}"
            );
        }
    }
}
