//! Float seconds to [`Duration`], checked: the one conversion every front end (CLI options,
//! Python keywords, viewer and ROS messages, library callers) uses for a time given as an
//! `f64`. `Duration::from_secs_f64` panics on a negative, non-finite or too large value (past
//! about `1.8e19` s); [`duration_from_secs`] refuses anything outside the caller's documented
//! range with one line instead.

use crate::error::Short;
use std::ops::RangeInclusive;
use std::time::Duration;

/// A time refused by [`duration_from_secs`]: outside its range (NaN never is inside).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what}: {} s is outside {}..={} s", Short(*.value), Short(*.lo), Short(*.hi))]
pub struct SecondsError {
    /// What the time is for (an option or keyword name).
    pub what: String,
    /// The value given, seconds.
    pub value: f64,
    /// The smallest value accepted, seconds.
    pub lo: f64,
    /// The largest value accepted, seconds.
    pub hi: f64,
}

/// `secs` as a [`Duration`] if it lies in `range` (seconds; a range within `0..=1e18`, so
/// that every accepted value converts). The conversion is `Duration::try_from_secs_f64`, so
/// no value, not even one inside a range the caller got wrong, can panic.
pub fn duration_from_secs(
    what: &str,
    secs: f64,
    range: RangeInclusive<f64>,
) -> Result<Duration, SecondsError> {
    let err = || SecondsError {
        what: what.to_string(),
        value: secs,
        lo: *range.start(),
        hi: *range.end(),
    };
    if !range.contains(&secs) {
        return Err(err());
    }
    Duration::try_from_secs_f64(secs).map_err(|_| err())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The class of float-seconds inputs: every hostile value is refused or converted, never a
    /// panic, and what converts is the value given.
    #[test]
    fn every_float_is_refused_or_converted_exactly() {
        let range = 0.0..=3600.0;
        for x in [
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            -1.0,
            -0.0,
            1.9e19,
            1e308,
            3600.000001,
            f64::MAX,
        ] {
            match duration_from_secs("max_time", x, range.clone()) {
                Ok(d) => assert_eq!(d.as_secs_f64(), x.abs()),
                Err(e) => assert!(e.to_string().starts_with("max_time: "), "{e}"),
            }
        }
        assert_eq!(
            duration_from_secs("t", 1.5, range.clone()).unwrap(),
            Duration::from_millis(1500)
        );
        let e = duration_from_secs("max_time", 1.9e19, 0.0..=1e6).unwrap_err();
        assert_eq!(e.to_string(), "max_time: 1.9e19 s is outside 0..=1000000 s");
        let e = duration_from_secs("max_time", 1e308, 0.0..=1e6).unwrap_err();
        assert_eq!(e.to_string(), "max_time: 1e308 s is outside 0..=1000000 s");
        // A range the caller got wrong (past what a Duration holds) still cannot panic.
        assert!(duration_from_secs("t", 1e300, 0.0..=f64::MAX).is_err());
    }
}
