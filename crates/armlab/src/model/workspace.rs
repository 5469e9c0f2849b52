//! Per-thread buffers.

use super::Model;
use crate::error::{Error, Result};
use crate::spatial::Pose;
use nalgebra::{Matrix6xX, Vector3};

/// Everything forward kinematics and the Jacobian write, sized once for one [`Model`].
///
/// A workspace belongs to the model that made it; using it with another model is an error.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) model_id: u64,
    /// World pose of every frame (`x_base_frame`).
    pub(crate) poses: Vec<Pose>,
    /// Joint axis and joint frame origin of every frame's joint, in the base frame.
    pub(crate) joint_w: Vec<[Vector3<f64>; 2]>,
    /// Jacobian buffer, 6 x nq.
    pub(crate) jac: Matrix6xX<f64>,
}

impl Workspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.num_frames();
        Workspace {
            model_id: model.id,
            poses: vec![Pose::identity(); n],
            joint_w: vec![[Vector3::zeros(); 2]; n],
            jac: Matrix6xX::zeros(model.nq()),
        }
    }

    pub(crate) fn check(&self, model: &Model) -> Result<()> {
        if self.model_id != model.id {
            return Err(Error::Invalid(
                "this workspace was made for another model; use model.workspace()".into(),
            ));
        }
        Ok(())
    }
}
