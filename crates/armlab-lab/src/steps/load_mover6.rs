//! Step 5 of the lab sheet: the Mover6 loaded from its URDF (the embedded
//! `robots/mover6.urdf`), its details and a picture at home with its frames. It opens the
//! report's Mover6 section, which Task 3 continues.

use crate::doc::Block;
use crate::mover6_urdf::{mover6_urdf_tree, MOVER6_SOURCE};
use crate::report::Report;
use crate::Result;
use armlab::{Model, RigidBodyTree};
use armlab_viz::{Layout, View};
use std::sync::Arc;

/// The Mover6 as the lab loads it, for Tasks 3 and 4.
#[derive(Debug, Clone)]
pub struct Mover6 {
    /// The description imported from the URDF (base `base_link`, `link1`..`link6`, every joint
    /// continuous).
    pub tree: RigidBodyTree,
    /// `tree`, compiled (shared with the IK solvers of Task 4).
    pub model: Arc<Model>,
}

/// Step 5: loads the Mover6 from the embedded URDF and shows it at home.
pub fn run(r: &mut Report) -> Result<Mover6> {
    r.heading(2, "The Mover6 and Task 3: forward kinematics", "task-3");
    let tree = mover6_urdf_tree()?;
    r.para(&format!(
        "The Mover6 as its URDF (`CPRMover6.urdf`) describes it: {}. {} bodies under `{}`; every \
         joint continuous (unbounded). Details:",
        MOVER6_SOURCE,
        tree.num_bodies(),
        tree.base_name()
    ));
    r.block(Block::Pre(tree.details().to_string()));
    let model = tree.compile()?;
    let home = model.home_configuration();
    r.figure(
        "mover6-home",
        "The Mover6 at home with its frames (3-D view)",
        &model,
        std::slice::from_ref(&home),
        &["Mover6 at home".into()],
        View::default(),
        Layout::Overlay,
        true,
    )?;
    Ok(Mover6 {
        tree,
        model: Arc::new(model),
    })
}
