//! The lab's Mover6 URDF, compiled into the program so that the report does not depend on the
//! working directory, and its import.

use crate::Result;
use armlab::RigidBodyTree;

/// Where the report's Mover6 comes from (the report prints this).
pub(crate) const MOVER6_SOURCE: &str =
    "the project's `robots/mover6.urdf` (compiled into the program), \
     imported with `armlab_urdf::import_str`";

/// The lab's URDF (`robots/mover6.urdf`), embedded.
pub const MOVER6_URDF: &str = include_str!("../../../robots/mover6.urdf");

/// The Mover6 imported from [`MOVER6_URDF`] (base `base_link`, bodies `link1`..`link6`, every
/// joint continuous), carrying CPR's visual meshes on every link
/// ([`armlab::robots::add_mover6_visuals`], compiled into the program), so that the report's
/// Mover6 figures draw the arm as MATLAB's `show(robot, 'Visuals', 'on')` does. The visuals
/// change no kinematics. An error would be a bug: the text is fixed at compile time.
pub fn mover6_urdf_tree() -> Result<RigidBodyTree> {
    let opts = armlab_urdf::ImportOptions {
        source_name: Some("robots/mover6.urdf".into()),
        ..Default::default()
    };
    let mut tree = armlab_urdf::import_str(MOVER6_URDF, &opts)
        .map_err(Box::new)?
        .tree;
    armlab::robots::add_mover6_visuals(&mut tree)?;
    Ok(tree)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lab sheet's description: six bodies `link1`..`link6` under `base_link`.
    #[test]
    fn the_embedded_urdf_is_the_labs_mover6() {
        let tree = mover6_urdf_tree().unwrap();
        assert_eq!(tree.base_name(), "base_link");
        let names: Vec<&str> = tree.bodies().iter().map(|b| b.name()).collect();
        assert_eq!(
            names,
            ["link1", "link2", "link3", "link4", "link5", "link6"]
        );
    }

    /// One CPR mesh per link (`JointN.dae` on the N-th link, millimetres), drawable from the
    /// compiled-in copy; the kinematics are the URDF's alone (the same FK as without them).
    #[test]
    fn every_link_carries_cprs_mesh_and_the_kinematics_are_unchanged() {
        use armlab::tree::Shape;
        let tree = mover6_urdf_tree().unwrap();
        let uri = |g: &armlab::tree::Geometry| match &g.shape {
            Shape::Mesh {
                filename, scale, ..
            } => {
                assert_eq!(*scale, [0.001; 3]);
                filename.clone()
            }
            other => panic!("not a mesh: {other:?}"),
        };
        assert_eq!(tree.base_visuals.len(), 1);
        assert!(uri(&tree.base_visuals[0]).ends_with("/Joint0.dae"));
        for (k, b) in tree.bodies().iter().enumerate() {
            assert_eq!(b.visuals.len(), 1, "{}", b.name());
            assert!(uri(&b.visuals[0]).ends_with(&format!("/Joint{}.dae", k + 1)));
            assert!(armlab_urdf::load_shape(&b.visuals[0].shape)
                .unwrap()
                .is_ok());
        }
        let bare = armlab_urdf::import_str(MOVER6_URDF, &Default::default())
            .unwrap()
            .tree
            .compile()
            .unwrap();
        let with = tree.compile().unwrap();
        let q = [0.3, -0.4, 0.5, 0.6, -0.7, 0.8];
        let (mut wa, mut wb) = (bare.workspace(), with.workspace());
        let a = *bare
            .forward_kinematics(&mut wa, &q)
            .unwrap()
            .pose(bare.frame("link6").unwrap());
        let b = *with
            .forward_kinematics(&mut wb, &q)
            .unwrap()
            .pose(with.frame("link6").unwrap());
        assert_eq!(a, b);
    }
}
