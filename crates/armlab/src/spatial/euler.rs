//! Intrinsic Euler sequences.

use super::rot_axis;
use crate::error::{Error, Result};
use nalgebra::Matrix3;
use std::fmt;
use std::str::FromStr;

/// One of the 12 intrinsic Euler sequences. `ZYX` with angles `[a, b, c]` is
/// `R = Rz(a) * Ry(b) * Rx(c)`: rotate about Z, then about the new Y, then about the newest X.
///
/// The toolbox's name for a sequence is its string (`"ZYX"`), which [`FromStr`] accepts in any
/// case.
#[allow(clippy::upper_case_acronyms, missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum EulerSequence {
    #[default]
    ZYX,
    ZYZ,
    ZXY,
    ZXZ,
    YXY,
    YZX,
    YXZ,
    YZY,
    XYX,
    XYZ,
    XZX,
    XZY,
}

impl EulerSequence {
    /// All 12 sequences.
    pub const ALL: [EulerSequence; 12] = [
        Self::ZYX,
        Self::ZYZ,
        Self::ZXY,
        Self::ZXZ,
        Self::YXY,
        Self::YZX,
        Self::YXZ,
        Self::YZY,
        Self::XYX,
        Self::XYZ,
        Self::XZX,
        Self::XZY,
    ];

    /// The three axes, 0 = X, 1 = Y, 2 = Z.
    pub fn axes(self) -> [usize; 3] {
        let s = self.name().as_bytes();
        let ax = |c: u8| (c - b'X') as usize;
        [ax(s[0]), ax(s[1]), ax(s[2])]
    }

    /// The toolbox's name, e.g. `"ZYX"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::ZYX => "ZYX",
            Self::ZYZ => "ZYZ",
            Self::ZXY => "ZXY",
            Self::ZXZ => "ZXZ",
            Self::YXY => "YXY",
            Self::YZX => "YZX",
            Self::YXZ => "YXZ",
            Self::YZY => "YZY",
            Self::XYX => "XYX",
            Self::XYZ => "XYZ",
            Self::XZX => "XZX",
            Self::XZY => "XZY",
        }
    }

    /// `R = R_a0(angles[0]) * R_a1(angles[1]) * R_a2(angles[2])`.
    pub fn to_rotm(self, angles: [f64; 3]) -> Matrix3<f64> {
        let [i, j, k] = self.axes();
        rot_axis(i, angles[0]) * rot_axis(j, angles[1]) * rot_axis(k, angles[2])
    }

    /// Angles of a rotation matrix. The middle angle is in `[-pi/2, pi/2]` for Tait-Bryan
    /// sequences (all axes distinct) and in `[0, pi]` for proper Euler sequences (first axis =
    /// last). At gimbal lock the third angle is 0 and the first carries the whole rotation.
    pub fn from_rotm(self, r: &Matrix3<f64>) -> [f64; 3] {
        let [i, j, k0] = self.axes();
        // The axis that is neither i nor j, and the parity of (i, j, k).
        let k = 3 - i - j;
        let eps = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
        let (a, b, c);
        if i != k0 {
            // Tait-Bryan: R[i][k] = eps*sin(b).
            let cb = r[(i, i)].hypot(r[(i, j)]);
            b = (eps * r[(i, k)]).atan2(cb);
            if cb > 1e-12 {
                a = (-eps * r[(j, k)]).atan2(r[(k, k)]);
                c = (-eps * r[(i, j)]).atan2(r[(i, i)]);
            } else {
                c = 0.0;
                a = angle_about(i, &(r * rot_axis(j, b).transpose()));
            }
        } else {
            // Proper Euler: R[i][i] = cos(b).
            let sb = r[(j, i)].hypot(r[(k, i)]);
            b = sb.atan2(r[(i, i)]);
            if sb > 1e-12 {
                a = r[(j, i)].atan2(-eps * r[(k, i)]);
                c = r[(i, j)].atan2(eps * r[(i, k)]);
            } else {
                c = 0.0;
                a = angle_about(i, &(r * rot_axis(j, b).transpose()));
            }
        }
        [a, b, c]
    }
}

/// The angle of a rotation matrix that is (close to) a pure rotation about axis `i`.
fn angle_about(i: usize, m: &Matrix3<f64>) -> f64 {
    let u = (i + 1) % 3;
    let v = (i + 2) % 3;
    m[(v, u)].atan2(m[(u, u)])
}

impl fmt::Display for EulerSequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for EulerSequence {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let up = s.to_ascii_uppercase();
        Self::ALL
            .iter()
            .copied()
            .find(|q| q.name() == up)
            .ok_or_else(|| Error::UnknownEulerSequence(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{rotx, roty, rotz};
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn zyx_is_rz_ry_rx() {
        let m = EulerSequence::ZYX.to_rotm([0.3, -0.2, 1.1]);
        let hand = rotz(0.3) * roty(-0.2) * rotx(1.1);
        assert!((m - hand).abs().max() < 1e-15);
    }

    #[test]
    fn round_trip_all_sequences_generic_and_gimbal() {
        let mut angles = vec![
            [0.3, -0.2, 1.1],
            [-2.9, 1.2, 3.0],
            [1.0, 0.0, 0.0],
            [PI, 0.5, -PI],
        ];
        // Gimbal lock: middle angle +-pi/2 (Tait-Bryan) or 0 / pi (proper).
        angles.push([0.4, FRAC_PI_2, 0.3]);
        angles.push([0.4, -FRAC_PI_2, -0.3]);
        angles.push([0.4, 0.0, 0.3]);
        angles.push([0.4, PI, 0.3]);
        for seq in EulerSequence::ALL {
            for a in &angles {
                let r = seq.to_rotm(*a);
                let back = seq.from_rotm(&r);
                let r2 = seq.to_rotm(back);
                assert!(
                    (r - r2).abs().max() < 1e-9,
                    "{seq} {a:?} -> {back:?}: {}",
                    (r - r2).abs().max()
                );
            }
        }
    }

    #[test]
    fn parse_names() {
        assert_eq!("zyz".parse::<EulerSequence>().unwrap(), EulerSequence::ZYZ);
        assert!("ABC".parse::<EulerSequence>().is_err());
    }
}
