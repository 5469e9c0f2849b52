//! Numeric inverse kinematics (in progress).
