//! Views: orthographic projections of the world onto the page.
//!
//! A view is given by azimuth `az` and elevation `el` in degrees, as MATLAB's `view(az, el)`.
//! The projection matrix is MATLAB's `viewmtx(az, el)`:
//!
//! ```text
//!     [  cos az          sin az          0      ]   row 0: page x (right)
//! T = [ -sin el sin az   sin el cos az   cos el ]   row 1: page y (up)
//!     [  cos el sin az  -cos el cos az   sin el ]   row 2: depth (towards the viewer)
//! ```
//!
//! so `view(0, 90)` looks down on the X-Y plane (x right, y up), `view(0, 0)` at the X-Z plane
//! from -Y (x right, z up) and `view(90, 0)` at the Y-Z plane from +X (y right, z up).
//! The 3-D default is MATLAB's `view(3)`: azimuth -37.5, elevation 30.

use crate::error::{Result, VizError};
use nalgebra::{Matrix3, Vector3};

/// The kind of view: a 3-D perspective box or a plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewKind {
    /// 3-D axes box with grids on the back walls.
    ThreeD,
    /// The X-Y plane seen from +Z.
    Xy,
    /// The X-Z plane seen from -Y.
    Xz,
    /// The Y-Z plane seen from +X.
    Yz,
}

/// An orthographic view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Which kind of axes to draw.
    pub kind: ViewKind,
    /// Azimuth in degrees.
    pub azimuth: f64,
    /// Elevation in degrees.
    pub elevation: f64,
}

impl Default for View {
    fn default() -> Self {
        View::three_d(-37.5, 30.0)
    }
}

impl View {
    /// A 3-D view from azimuth `az` and elevation `el` (degrees).
    pub fn three_d(az: f64, el: f64) -> Self {
        View {
            kind: ViewKind::ThreeD,
            azimuth: az,
            elevation: el,
        }
    }

    /// A plane view (`Xy`, `Xz` or `Yz`; `ThreeD` gives the default 3-D view).
    pub fn plane(kind: ViewKind) -> Self {
        let (az, el) = match kind {
            ViewKind::ThreeD => return View::default(),
            ViewKind::Xy => (0.0, 90.0),
            ViewKind::Xz => (0.0, 0.0),
            ViewKind::Yz => (90.0, 0.0),
        };
        View {
            kind,
            azimuth: az,
            elevation: el,
        }
    }

    /// Parses a view name (`3d`, `xy`, `xz`, `yz`) with an optional azimuth and elevation for
    /// `3d` (defaults -37.5 and 30). Angles with a plane view are an error: a plane view has
    /// a fixed direction.
    pub fn parse(name: &str, azimuth: Option<f64>, elevation: Option<f64>) -> Result<Self> {
        for (what, v) in [("azimuth", azimuth), ("elevation", elevation)] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(VizError::BadAngle { what, value: v });
                }
            }
        }
        let kind = match name.to_ascii_lowercase().as_str() {
            "3d" => ViewKind::ThreeD,
            "xy" => ViewKind::Xy,
            "xz" => ViewKind::Xz,
            "yz" => ViewKind::Yz,
            _ => return Err(VizError::UnknownView(name.to_string())),
        };
        if kind == ViewKind::ThreeD {
            let d = View::default();
            Ok(View::three_d(
                azimuth.unwrap_or(d.azimuth),
                elevation.unwrap_or(d.elevation),
            ))
        } else if azimuth.is_some() || elevation.is_some() {
            Err(VizError::AnglesWithPlaneView(name.to_string()))
        } else {
            Ok(View::plane(kind))
        }
    }

    /// MATLAB's `viewmtx(az, el)`: rows page-x, page-y, depth towards the viewer.
    pub fn matrix(&self) -> Matrix3<f64> {
        let (sa, ca) = self.azimuth.to_radians().sin_cos();
        let (se, ce) = self.elevation.to_radians().sin_cos();
        Matrix3::new(ca, sa, 0.0, -se * sa, se * ca, ce, ce * sa, -ce * ca, se)
    }

    /// Projects a world point: `(page x, page y, depth)`, depth growing towards the viewer.
    pub fn project(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.matrix() * p
    }

    /// The unit vector from the scene towards the viewer, in world coordinates.
    pub fn towards_viewer(&self) -> Vector3<f64> {
        self.matrix().row(2).transpose()
    }

    /// A short name for titles: `3-D (az -37.5, el 30)`, `X-Y plane`, ...
    pub fn describe(&self) -> String {
        match self.kind {
            ViewKind::ThreeD => format!("3-D view (az {}, el {})", self.azimuth, self.elevation),
            ViewKind::Xy => "X-Y plane".into(),
            ViewKind::Xz => "X-Z plane".into(),
            ViewKind::Yz => "Y-Z plane".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
        (a - Vector3::from(b)).norm() < 1e-12
    }

    #[test]
    fn plane_views_map_the_axes_as_the_toolbox_does() {
        let xy = View::plane(ViewKind::Xy);
        assert!(close(xy.project(&Vector3::x()), [1.0, 0.0, 0.0]));
        assert!(close(xy.project(&Vector3::y()), [0.0, 1.0, 0.0]));
        assert!(close(xy.project(&Vector3::z()), [0.0, 0.0, 1.0]));
        let xz = View::plane(ViewKind::Xz);
        assert!(close(xz.project(&Vector3::z()), [0.0, 1.0, 0.0]));
        // Looking from -Y: +Y points away from the viewer.
        assert!(close(xz.project(&Vector3::y()), [0.0, 0.0, -1.0]));
        let yz = View::plane(ViewKind::Yz);
        assert!(close(yz.project(&Vector3::y()), [1.0, 0.0, 0.0]));
        assert!(close(yz.project(&Vector3::x()), [0.0, 0.0, 1.0]));
    }

    #[test]
    fn view_matrix_is_a_rotation() {
        let m = View::three_d(-37.5, 30.0).matrix();
        assert!((m * m.transpose() - Matrix3::identity()).norm() < 1e-12);
        assert!((m.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn parse_rejects_unknown_views_and_bad_angles() {
        assert!(matches!(
            View::parse("top", None, None),
            Err(VizError::UnknownView(_))
        ));
        assert!(View::parse("xy", Some(10.0), None).is_err());
        assert!(View::parse("3d", Some(f64::NAN), None).is_err());
        let v = View::parse("3D", Some(45.0), None).unwrap();
        assert_eq!((v.azimuth, v.elevation), (45.0, 30.0));
    }
}
