//! Radians <-> encoder ticks, per joint.

use crate::error::{Result, RobotError};
use std::f64::consts::TAU;

/// A joint's scaling: `ticks = rad * gear / (2 pi) * ticks_per_rev + offset`, rounded to the
/// nearest tick. A negative gear means the motor turns against the model's joint axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointScaling {
    /// Gear ratio (signed).
    pub gear: f64,
    /// Encoder ticks per motor revolution.
    pub ticks_per_rev: f64,
    /// Ticks at zero radians.
    pub offset: i32,
}

/// The Mover6's scaling, joint1..joint6, from CPR's driver.
///
/// | joint | gear | ticks/rev | offset |
/// |---|---|---|---|
/// | 1 | 528.2 | 1440 | 0 |
/// | 2 | -528.2 | 1440 | 0 |
/// | 3 | 528.2 | 1440 | 0 |
/// | 4 | -499.1 | 1440 | 0 |
/// | 5 | 1.0 | 1024 | +500 |
/// | 6 | 1.0 | 1024 | +509 |
pub const MOVER6_SCALING: [JointScaling; 6] = [
    JointScaling::new(528.2, 1440.0, 0),
    JointScaling::new(-528.2, 1440.0, 0),
    JointScaling::new(528.2, 1440.0, 0),
    JointScaling::new(-499.1, 1440.0, 0),
    JointScaling::new(1.0, 1024.0, 500),
    JointScaling::new(1.0, 1024.0, 509),
];

impl JointScaling {
    /// A scaling.
    pub const fn new(gear: f64, ticks_per_rev: f64, offset: i32) -> Self {
        JointScaling {
            gear,
            ticks_per_rev,
            offset,
        }
    }

    /// Ticks per radian (signed): `gear * ticks_per_rev / (2 pi)`.
    pub fn ticks_per_rad(&self) -> f64 {
        self.gear * self.ticks_per_rev / TAU
    }

    /// One tick in radians (positive): the resolution of this joint.
    pub fn resolution_rad(&self) -> f64 {
        1.0 / self.ticks_per_rad().abs()
    }

    /// Radians to ticks (offset included), rounded to the nearest tick; fails on a value that
    /// is not finite or does not fit in an int32.
    pub fn to_ticks(&self, rad: f64) -> Result<i32> {
        let t = (rad * self.ticks_per_rad()).round() + f64::from(self.offset);
        if !t.is_finite() || t < f64::from(i32::MIN) || t > f64::from(i32::MAX) {
            return Err(RobotError::InvalidRequest(format!(
                "{rad} rad does not fit the joint's int32 tick range"
            )));
        }
        Ok(t as i32)
    }

    /// Ticks (offset included) to radians.
    pub fn to_rad(&self, ticks: i32) -> f64 {
        (f64::from(ticks) - f64::from(self.offset)) / self.ticks_per_rad()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn quarter_turns_by_hand() {
        // A quarter turn is gear * ticks_per_rev / 4 ticks: 528.2 * 1440 / 4 = 190152,
        // 499.1 * 1440 / 4 = 179676, 1024 / 4 = 256.
        let s = MOVER6_SCALING;
        assert_eq!(s[0].to_ticks(FRAC_PI_2).unwrap(), 190152);
        assert_eq!(s[1].to_ticks(FRAC_PI_2).unwrap(), -190152);
        assert_eq!(s[2].to_ticks(-FRAC_PI_2).unwrap(), -190152);
        assert_eq!(s[3].to_ticks(-FRAC_PI_2).unwrap(), 179676);
        assert_eq!(s[4].to_ticks(FRAC_PI_2).unwrap(), 256 + 500);
        assert_eq!(s[5].to_ticks(-PI).unwrap(), -512 + 509);
        assert_eq!(s[4].to_ticks(0.0).unwrap(), 500);
        // And back.
        assert!((s[0].to_rad(190152) - FRAC_PI_2).abs() < 1e-12);
        assert!((s[5].to_rad(-3) + PI).abs() < 1e-12);
        assert!((s[3].to_rad(179676) + FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn rounding_and_resolution() {
        let s = MOVER6_SCALING[4];
        // One tick of joint 5 is 2 pi / 1024 rad; 0.4 tick rounds down, 0.6 up.
        assert!((s.resolution_rad() - TAU / 1024.0).abs() < 1e-15);
        assert_eq!(s.to_ticks(0.4 * TAU / 1024.0).unwrap(), 500);
        assert_eq!(s.to_ticks(0.6 * TAU / 1024.0).unwrap(), 501);
        assert!(s.to_ticks(f64::NAN).is_err());
        assert!(MOVER6_SCALING[0].to_ticks(1e6).is_err());
    }
}
