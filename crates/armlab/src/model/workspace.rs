//! Per-thread buffers.

use super::Model;
use crate::error::{Error, Result};
use crate::spatial::Pose;
use nalgebra::Matrix6xX;

/// Everything forward kinematics and the Jacobian write, sized once for one [`Model`].
///
/// A workspace belongs to the model that made it; using it with another model is an error.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) model_id: u64,
    /// World pose of every frame (`x_base_frame`). `poses[0]`, the base, is the identity and
    /// is never written.
    pub(crate) poses: Vec<Pose>,
    /// Jacobian buffer, 6 x nq.
    pub(crate) jac: Matrix6xX<f64>,
    /// The buffers of the dynamics algorithms ([`crate::dynamics`]).
    pub(crate) dynamics: crate::dynamics::Buffers,
}

impl Workspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.num_frames();
        Workspace {
            model_id: model.id,
            poses: vec![Pose::identity(); n],
            jac: Matrix6xX::zeros(model.nq()),
            dynamics: crate::dynamics::Buffers::new(model),
        }
    }

    pub(crate) fn check(&self, model: &Model) -> Result<()> {
        if self.model_id != model.id {
            return Err(Error::ForeignWorkspace);
        }
        Ok(())
    }
}
