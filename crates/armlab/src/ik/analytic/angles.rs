//! Angle helpers of the solve: joint values moved by `2 pi` into the limits without a library
//! call, and the rotation angle from a Frobenius distance.

use std::f64::consts::TAU;

/// References beyond `+-REF_BOUND` radians are taken at the bound, and joint limits beyond
/// `+-LIMIT_BOUND` (infinite ones included) at theirs: the fit to the limits then rounds
/// its multiples of `2 pi` exactly ([`fit_limits`]), and every angle the solver can return
/// is within the bounds.
pub(super) const REF_BOUND: f64 = 1e15;
pub(super) const LIMIT_BOUND: f64 = 2e15;

/// The angle `theta` of `R_a R_b^T`, the norm of the orientation part of
/// [`pose_error`](crate::ik::pose_error): `|R_a - R_b|_F = 2 sqrt(2) sin(theta / 2)` for
/// rotations, which is exact and cheaper than the axis-angle conversion. For the small
/// angles a check meets (`x = sin(theta / 2) < 1e-3`), `asin x = x + x^3/6 + 3 x^5/40` to a
/// relative `5e-20`.
#[cfg(test)]
pub(super) fn rotation_angle_between(
    a: &nalgebra::Matrix3<f64>,
    b: &nalgebra::Matrix3<f64>,
) -> f64 {
    rotation_angle_from_frobenius((a - b).norm())
}

/// [`rotation_angle_between`] from `f = |R_a - R_b|_F`.
#[inline(always)]
pub(super) fn rotation_angle_from_frobenius(f: f64) -> f64 {
    // 1 / (2 sqrt 2) = sqrt(2) / 4, a multiplication instead of a division.
    let x = f * (std::f64::consts::SQRT_2 / 4.0);
    if x < 1e-3 {
        let x2 = x * x;
        2.0 * x * (1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0)))
    } else {
        // Rounding may put x a little above 1 (and NaN goes to 1, as before: pi).
        2.0 * x.min(1.0).asin()
    }
}

/// `x` rounded to an integer (ties either way), without the library call `f64::round` is on
/// baseline x86_64: adding and subtracting `1.5 * 2^52` rounds, exactly for `|x| < 2^51`
/// (the callers keep their arguments below `1e15`, see [`fit_limits`]; no clamp, which
/// keeps NaN and costs more than the rounding).
#[inline(always)]
pub(crate) fn round_small(x: f64) -> f64 {
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    (x + SHIFTER) - SHIFTER
}

/// `ceil(x)` for `0 <= x < 2^51`, from [`round_small`].
#[inline(always)]
pub(crate) fn ceil_fast(x: f64) -> f64 {
    let r = round_small(x);
    if r < x {
        r + 1.0
    } else {
        r
    }
}

/// The `2 pi` equivalent of `q` nearest `reference` (within `pi` of it, to rounding), for
/// `|q - reference| < 1e15` ([`fit_limits`]).
#[inline(always)]
pub(crate) fn nearest_turn(q: f64, reference: f64) -> f64 {
    q - TAU * round_small((q - reference) * (1.0 / TAU))
}

/// Whether `[lo, hi]` holds every angle within `pi` of `reference`, with a margin for the
/// rounding of [`nearest_turn`] (`1e-12`, and `1e-15 |reference|` for its multiple of
/// `2 pi`): then [`fit_limits`] is [`nearest_turn`], inside.
#[inline(always)]
pub(crate) fn holds_a_turn(lo: f64, hi: f64, reference: f64) -> bool {
    let half = std::f64::consts::PI + 1e-12 + 1e-15 * reference.abs();
    lo <= reference - half && reference + half <= hi
}

/// The `2 pi` equivalent of `q` inside `[lo, hi]` nearest `reference`, and whether there is
/// one; if none, the equivalent nearest `reference`. For `|q - reference| < 1e15` and
/// finite limits within `+-2e15` (the solver's angles are within a few `pi` of zero, its
/// references within [`REF_BOUND`] and its limits within [`LIMIT_BOUND`]), so that the
/// multiples of `2 pi` round exactly without a clamp.
///
/// `base`, the equivalent nearest the reference (within `pi` of it), is the answer when it is
/// inside. When it is below `lo`, the equivalents above it are `base + 2 pi k`, `k >= 1`, each
/// farther from the reference than the last: the answer is the first that reaches `lo`,
/// `k = ceil((lo - base) / 2 pi)`, if that is not above `hi`; likewise downwards.
#[inline(always)]
pub(crate) fn fit_limits(q: f64, lo: f64, hi: f64, reference: f64) -> (f64, bool) {
    let base = nearest_turn(q, reference);
    if base < lo {
        let v = base + TAU * ceil_fast((lo - base) * (1.0 / TAU));
        if v >= lo && v <= hi {
            return (v, true);
        }
        (base, false)
    } else if base > hi {
        let v = base - TAU * ceil_fast((base - hi) * (1.0 / TAU));
        if v >= lo && v <= hi {
            return (v, true);
        }
        (base, false)
    } else {
        (base, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn rotation_angle_matches_pose_error() {
        use crate::spatial::{pose_from_xyz_rpy, rpy2rotm};
        let a = pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -1.2, 2.0]);
        for rpy in [
            [0.0, 0.0, 1e-7],
            [1e-4, 2e-4, 0.0],
            [0.0, 2.1e-3, 0.0],
            [0.4, 0.5, -0.6],
            [3.0, 0.1, 0.2],
        ] {
            let mut b = a;
            b.rotation = nalgebra::Rotation3::from_matrix_unchecked(rpy2rotm(rpy)) * a.rotation;
            let e = crate::ik::pose_error(&a, &b);
            let theta = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            let ours = rotation_angle_between(a.rotation.matrix(), b.rotation.matrix());
            assert!((ours - theta).abs() < 1e-12, "{rpy:?}");
        }
    }

    #[test]
    fn small_angle_series_matches_asin() {
        // The series branch (x < 1e-3) against the library's asin, relative to 1e-15.
        let k = nalgebra::Vector3::new(0.3, -0.5, 0.8).normalize();
        for i in 0..400 {
            let theta = 1e-12 * 1.06f64.powi(i);
            if theta > 0.01 {
                break;
            }
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(k), theta);
            let x = (r.matrix() - Matrix3::identity()).norm() / (2.0 * std::f64::consts::SQRT_2);
            let ours = rotation_angle_between(r.matrix(), &Matrix3::identity());
            let lib = 2.0 * x.asin();
            assert!((ours - lib).abs() <= 1e-15 * lib, "{theta}: {ours} {lib}");
            assert!(
                (ours - theta).abs() <= 1e-15 + 1e-12 * theta,
                "{theta}: {ours}"
            );
        }
    }

    #[test]
    fn fast_rounding_is_rounding() {
        for x in [
            0.0,
            0.49,
            0.51,
            -0.51,
            2.4999,
            -7.6,
            1234567.3,
            -1e14 - 0.7,
            4.8e14 + 0.4,
        ] {
            let r = round_small(x);
            assert!((r - x).abs() <= 0.5 && r == r.trunc(), "{x} -> {r}");
        }
        for x in [0.0, 0.2, 1.0, 1.5, 2.0000001, 17.9] {
            assert_eq!(ceil_fast(x), x.ceil(), "{x}");
        }
    }

    /// Where the limits hold a turn around the reference, `fit_limits` is `nearest_turn`,
    /// inside (the solve's shortcut), to the bit; from references near 0 to 1e14.
    #[test]
    // The kit's URDF writes its limits as 3.1416, which is not pi.
    #[allow(clippy::approx_constant)]
    fn a_turn_within_the_limits_is_the_nearest_equivalent() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut held = 0;
        for i in 0..200_000 {
            let scale = [1.0, 10.0, 1e6, 1e14][i % 4];
            let reference = rng.random_range(-1.0..1.0) * scale;
            let q = rng.random_range(-7.0..7.0);
            let lo = reference - std::f64::consts::PI - rng.random_range(0.0..0.01) * scale;
            let hi = reference + std::f64::consts::PI + rng.random_range(0.0..0.01) * scale;
            if holds_a_turn(lo, hi, reference) {
                held += 1;
                let (v, inside) = fit_limits(q, lo, hi, reference);
                assert!(inside, "{q} {lo} {hi} {reference}");
                assert_eq!(v.to_bits(), nearest_turn(q, reference).to_bits());
            }
        }
        assert!(held > 100_000, "{held}");
        // The kit's +-3.1416 hold a turn around 0; +-pi itself does not (no margin).
        assert!(holds_a_turn(-3.1416, 3.1416, 0.0));
        assert!(!holds_a_turn(
            -std::f64::consts::PI,
            std::f64::consts::PI,
            0.0
        ));
    }

    #[test]
    fn fit_limits_brings_angles_inside() {
        use std::f64::consts::PI;
        // 3.0 rad with limits [-pi/2, pi/2]: no equivalent inside.
        let (v, ok) = fit_limits(3.0, -PI / 2.0, PI / 2.0, 0.0);
        assert!(!ok && (v - 3.0).abs() < 1e-15);
        // 3.0 - 2 pi = -3.283 is inside [-4, 0]: the reference 0 would pick 3.0 first.
        let (v, ok) = fit_limits(3.0, -4.0, 0.0, 0.0);
        assert!(ok && (v - (3.0 - TAU)).abs() < 1e-12);
        // Unbounded: nearest the reference, 6.0 is 2 pi away from -0.283.
        let (v, ok) = fit_limits(-0.283, f64::NEG_INFINITY, f64::INFINITY, 6.0);
        assert!(ok && (v - (-0.283 + TAU)).abs() < 1e-12);
        // Limits two turns away: the nearest equivalent inside, 2 turns up or 3 turns down.
        let (v, ok) = fit_limits(0.5, 13.0, 14.0, 0.0);
        assert!(ok && (v - (0.5 + 2.0 * TAU)).abs() < 1e-12, "{v}");
        let (v, ok) = fit_limits(0.5, -19.0, -18.0, 0.0);
        assert!(ok && (v - (0.5 - 3.0 * TAU)).abs() < 1e-12, "{v}");
        // Half-bounded: above 10, nearest 10.
        let (v, ok) = fit_limits(0.5, 10.0, f64::INFINITY, 0.0);
        assert!(ok && (v - (0.5 + 2.0 * TAU)).abs() < 1e-12, "{v}");
        let (v, ok) = fit_limits(0.5, f64::NEG_INFINITY, -10.0, 0.0);
        assert!(ok && (v - (0.5 - 2.0 * TAU)).abs() < 1e-12, "{v}");
    }
}
