//! Closed-form inverse kinematics (in progress).
