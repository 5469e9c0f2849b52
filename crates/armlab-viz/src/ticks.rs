//! "Nice" axis ticks: steps of 1, 2 or 5 times a power of ten.

/// A step near `range / target` of the form {1, 2, 5} x 10^k.
pub fn nice_step(range: f64, target: usize) -> f64 {
    let raw = (range / target.max(1) as f64).abs();
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm <= 1.0 {
        1.0
    } else if norm <= 2.0 {
        2.0
    } else if norm <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// The tick values `k * step` inside `[lo, hi]` (with a small tolerance), rounded to the
/// step's decimals so that 0.30000000000000004 prints and compares as 0.3.
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = step * 1e-9;
    let first = ((lo - eps) / step).ceil() as i64;
    let last = ((hi + eps) / step).floor() as i64;
    let d = decimals(step) as i32;
    let p = 10f64.powi(d);
    (first..=last)
        .map(|k| ((k as f64 * step) * p).round() / p)
        .collect()
}

/// Decimals needed to print multiples of `step` exactly.
pub fn decimals(step: f64) -> usize {
    let mut d = 0;
    let mut s = step;
    while d < 10 && (s - s.round()).abs() > 1e-9 * s.abs().max(1.0) {
        s *= 10.0;
        d += 1;
    }
    d
}

/// A tick label: `value` with `decimals` decimals, never `-0`.
pub fn label(value: f64, decimals: usize) -> String {
    let s = format!("{value:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_one_two_five() {
        assert_eq!(nice_step(1.0, 5), 0.2);
        assert_eq!(nice_step(3.0, 5), 1.0);
        assert_eq!(nice_step(0.7, 5), 0.2);
        assert_eq!(nice_step(12.0, 5), 5.0);
        assert_eq!(nice_step(0.0, 5), 1.0);
    }

    #[test]
    fn ticks_cover_the_range_on_multiples() {
        assert_eq!(ticks(-0.25, 0.65, 0.2), vec![-0.2, 0.0, 0.2, 0.4, 0.6]);
        assert_eq!(ticks(0.0, 1.0, 0.5), vec![0.0, 0.5, 1.0]);
        assert_eq!(decimals(0.05), 2);
        assert_eq!(decimals(5.0), 0);
        assert_eq!(label(-0.0001, 2), "0.00");
        assert_eq!(label(-0.25, 2), "-0.25");
    }
}
