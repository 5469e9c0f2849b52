//! A fast, accurate `sin_cos` for joint angles.
//!
//! Forward kinematics takes one `sin_cos` per revolute joint. This version reduces the argument
//! by multiples of pi/2, Cody-Waite style: `x - k P1` exactly (`P1` the first 33 bits of pi/2,
//! each product exact for |k| < 2^20), then `k` times the rest of pi/2 (66 more bits) with one
//! rounding; it evaluates Taylor polynomials on [-pi/4, pi/4], where their truncation error is
//! below 5e-17, the cosine carrying the rounding of `1 - r^2/2`. The result is within 1 ulp of
//! the library's `sin_cos` over |x| < 1e5 (unit test); arguments beyond 1e5 rad fall back to
//! the standard library. It is written over `N` lanes (`sin_cos_lanes`), each lane on its own
//! and bit for bit the one-lane result, so that forward kinematics takes its joints' sines and
//! cosines two (SSE2) or four (AVX2) to a vector register.

#[allow(clippy::excessive_precision)]
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00; // first 33 bits of pi/2
#[allow(clippy::excessive_precision)]
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11; // next 33 bits
#[allow(clippy::excessive_precision)]
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21; // next 33 bits
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;

/// `sin r` and `cos r` for `|r| <= pi/4`: `sin r = r + r z P(z)` and `cos r = 1 - z/2 + z^2 Q(z)`
/// with `z = r^2` and `P`, `Q` the Taylor polynomials of degree 6 in `z` (through `r^15` and
/// `r^16`; truncation below 5e-17 on the interval).
///
/// `P` and `Q` are evaluated by Estrin's scheme, pairs of terms combined with `z^2` and `z^4`:
/// three multiply-add levels deep where Horner's rule is seven. Forward kinematics of a chain
/// waits on these polynomials (their latency, not their operation count, bounds it), so the
/// shorter dependency chain is what makes it fast.
#[inline(always)]
fn kernel(r: f64) -> (f64, f64) {
    const P: [f64; 7] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
    ];
    const Q: [f64; 7] = [
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let estrin = |c: &[f64; 7]| {
        let lo = (c[0] + c[1] * z) + (c[2] + c[3] * z) * z2;
        let hi = (c[4] + c[5] * z) + c[6] * z2;
        lo + hi * z4
    };
    let s = r + r * z * estrin(&P);
    // cos r = w + (the rounding of w = 1 - z/2, recovered exactly: `(1 - w) - z/2`) + z^2 Q:
    // the one rounding of `1 - z/2` no longer reaches the result (it had made 1 value in 20,000
    // 2 ulps from the library's).
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z2 * estrin(&Q));
    (s, c)
}

/// `(sin x, cos x)`, within one unit in the last place of `f64::sin_cos`: [`sin_cos_lanes`]
/// on one lane (what the tests measure; every lane of a wider call is bit for bit the same).
#[cfg(test)]
fn sin_cos(x: f64) -> (f64, f64) {
    let ([s], [c]) = sin_cos_lanes([x]);
    (s, c)
}

/// `sin` and `cos` of each of `N` arguments: lane `i` of the result is bit for bit what
/// `sin_cos` gives for `x[i]` (the same operations in the same order, each lane on its own;
/// the unit tests check it). Written lane-wise without branches so that LLVM maps the lanes to
/// vector registers (two lanes to an SSE2 register on baseline x86_64, four to an AVX2 one):
/// forward kinematics takes its joints' sines and cosines two or four at a time, before the
/// chain of products that waits on them.
#[inline(always)]
pub(crate) fn sin_cos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    // Round to nearest with the 1.5 * 2^52 trick (exact for |x * 2/pi| < 2^51): `t` lies in
    // [2^52, 2^53), where the spacing of doubles is 1, so `t = SHIFTER + k` exactly and the low
    // bits of its mantissa, `2^51 + k`, are those of `k` (two's complement: 2^51 is a multiple
    // of 4). `f64::round` is a library call on baseline x86_64.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    let mut slow = false;
    for i in 0..N {
        let x = x[i];
        // Not `|x| >= 1e5`: a NaN must take the slow path too.
        let fast = x.abs() < 1e5;
        slow |= !fast;
        let t = x * TWO_OVER_PI + SHIFTER;
        let k = t - SHIFTER;
        // `x - k PIO2_1` is exact (both terms within a factor of 2); the tail
        // `k (PIO2_2 + PIO2_3)` is below 1e-5, so its own rounding is far below r's, and r
        // takes one rounding instead of two (the second had put about 1 value in 10^5 at
        // |x| > 3000 two ulps from the library's).
        let r = (x - k * PIO2_1) - k * (PIO2_2 + PIO2_3);
        let (s, c) = kernel(r);
        // The quadrant `k mod 4` picks (s, c), (c, -s), (-s, -c) or (-c, s). On random joint
        // angles a `match` on it is a branch mispredicted about 3 times in 4, so the choice is
        // made with bit masks: swap when k is odd, negate sin when bit 1 of k is set and cos
        // when bit 1 of k + 1 is.
        let q = t.to_bits();
        let swap = (q & 1).wrapping_neg();
        let (sb, cb) = (s.to_bits(), c.to_bits());
        let sn = (sb & !swap) | (cb & swap);
        let cs = (cb & !swap) | (sb & swap);
        let sin_sign = (q & 2) << 62;
        let cos_sign = (q.wrapping_add(1) & 2) << 62;
        sin[i] = f64::from_bits(sn ^ sin_sign);
        cos[i] = f64::from_bits(cs ^ cos_sign);
    }
    // Arguments beyond 1e5 rad (and NaN) take the standard library; never for joint angles in
    // practice, so one well-predicted branch for all lanes.
    if slow {
        for i in 0..N {
            let fast = x[i].abs() < 1e5;
            if !fast {
                (sin[i], cos[i]) = x[i].sin_cos();
            }
        }
    }
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Every lane of [`sin_cos_lanes`] is bit for bit the one-lane result, whatever its
    /// neighbours (slow-path arguments and NaN included).
    #[test]
    fn lanes_agree_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let special = [f64::NAN, 1e5, -2e6, 0.0, -0.0, f64::INFINITY];
        for round in 0..20_000 {
            let mut x = [0.0; 8];
            for (i, v) in x.iter_mut().enumerate() {
                *v = if round % 7 == 0 && i == round % 8 {
                    special[round % special.len()]
                } else {
                    rng.random_range(-10.0..10.0)
                };
            }
            let (s, c) = sin_cos_lanes(x);
            let (s2, c2) = sin_cos_lanes([x[0], x[1]]);
            for i in 0..8 {
                let ([s1], [c1]) = sin_cos_lanes([x[i]]);
                assert_eq!(s[i].to_bits(), s1.to_bits(), "{}", x[i]);
                assert_eq!(c[i].to_bits(), c1.to_bits(), "{}", x[i]);
            }
            for i in 0..2 {
                assert_eq!(
                    (s2[i].to_bits(), c2[i].to_bits()),
                    (s[i].to_bits(), c[i].to_bits())
                );
            }
        }
    }

    #[test]
    fn agrees_with_the_standard_library() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        };
        for _ in 0..200_000 {
            check(rng.random_range(-7.0..7.0));
        }
        for _ in 0..20_000 {
            check(rng.random_range(-1e5..1e5));
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::PI,
            1e5,
            1e9,
        ] {
            check(x);
        }
        assert!(worst < 4e-16, "worst |error| {worst:e}");
        // Every quadrant, both signs, exactly as the identities say.
        for k in -8..=8 {
            let x = f64::from(k) * std::f64::consts::FRAC_PI_2 + 0.3;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() < 4e-16 && (c - c0).abs() < 4e-16,
                "{k}: {s} {c}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
    }

    /// Units in the last place from the standard library's `sin_cos`, over angles a joint
    /// takes and far beyond, to the fast path's end (|x| < 1e5; beyond it the library answers
    /// itself): at most 1 (values under 1e-6 in magnitude are left to the absolute bound
    /// above: near a multiple of pi an ulp is no longer a meaningful unit).
    #[test]
    fn within_one_ulp_of_the_standard_library() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64).abs_diff(b.to_bits() as i64);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let (mut at_one, mut count) = (0u64, 0u64);
        for i in 0..600_000 {
            let x: f64 = match i % 3 {
                0 => rng.random_range(-7.0..7.0),
                1 => rng.random_range(-1e4..1e4),
                _ => rng.random_range(-1e5..1e5),
            };
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            for (v, v0) in [(s, s0), (c, c0)] {
                if v0.abs() > 1e-6 {
                    let u = ulps(v, v0);
                    assert!(u <= 1, "x = {x:e}: {v:e} vs {v0:e}, {u} ulps");
                    at_one += u64::from(u == 1);
                    count += 1;
                }
            }
        }
        // Most values are the library's to the bit (measured, seed 2: 189,629 of 1,199,998
        // one ulp away, none further).
        assert!(at_one * 4 < count, "{at_one} of {count} one ulp away");
    }
}
