//! Errors of scene building and figure output.

use std::path::PathBuf;

/// What can go wrong when drawing or writing a figure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VizError {
    /// A kinematics error (a configuration of the wrong length, a non-finite value, ...).
    #[error(transparent)]
    Model(#[from] armlab::Error),
    /// A configuration's length does not match the robot.
    #[error("configuration {index} has {got} values but the robot has {expected} moving joints")]
    ConfigLength {
        /// Which configuration (1-based, as given).
        index: usize,
        /// Joints the robot has.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// Nothing to draw.
    #[error("no configuration to draw")]
    NoConfiguration,
    /// More configurations than a scene draws ([`crate::scene::MAX_CONFIGURATIONS`]).
    #[error("{got} configurations to draw: a figure shows at most {max}")]
    TooManyConfigurations {
        /// Configurations given.
        got: usize,
        /// The most a scene takes.
        max: usize,
    },
    /// More side-by-side panels than a picture may have ([`crate::svg::MAX_PANELS`]).
    #[error("{got} side-by-side panels: a figure has at most {max}")]
    TooManyPanels {
        /// Panels asked for.
        got: usize,
        /// The most a figure has.
        max: usize,
    },
    /// A picture larger than [`crate::png::MAX_PICTURE_SIDE`] pixels a side or
    /// [`crate::png::MAX_PICTURE_PIXELS`] pixels in all.
    #[error("a {width} x {height} pixel picture is too large: at most {max_side} pixels a side and {max_pixels} pixels in all")]
    PictureTooLarge {
        /// Width asked for, pixels.
        width: u64,
        /// Height asked for, pixels.
        height: u64,
        /// The longest side.
        max_side: u32,
        /// The most pixels.
        max_pixels: u64,
    },
    /// A view name that is not one of `3d`, `xy`, `xz`, `yz`.
    #[error("unknown view '{0}' (views: 3d, xy, xz, yz)")]
    UnknownView(String),
    /// `--azimuth`/`--elevation` given with a plane view, whose direction is fixed.
    #[error(
        "view '{0}' has a fixed direction: --azimuth and --elevation apply to the 3d view only"
    )]
    AnglesWithPlaneView(String),
    /// A non-finite azimuth or elevation.
    #[error("{what} must be a finite number of degrees, got {value}")]
    BadAngle {
        /// `azimuth` or `elevation`.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The output file's extension names no format this crate writes.
    #[error("cannot tell the format of '{0}': the file name must end in .svg or .png")]
    UnknownFormat(PathBuf),
    /// The SVG could not be rasterised.
    #[error("cannot rasterise the figure: {0}")]
    Raster(String),
    /// Writing the output failed (`cannot write 'FILE': why`; nothing was replaced).
    #[error(transparent)]
    Write(#[from] armlab_io::Error),
}

/// Result with [`VizError`].
pub type Result<T> = std::result::Result<T, VizError>;
