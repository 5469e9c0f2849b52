//! The Mover6 built with the `k` crate (openrr), from the same URDF table as
//! `armlab::robots::mover6`, for side-by-side benchmarks.

use k::nalgebra as kna;

/// `(name, axis, xyz, rpy)` of one joint.
type Row = (&'static str, [f64; 3], [f64; 3], [f64; 3]);

/// The joints as lab.md tabulates them.
#[allow(clippy::approx_constant)]
const ROWS: [Row; 6] = [
    ("joint1", [0.0, 0.0, -1.0], [0.0, 0.0, 0.130], [0.0; 3]),
    ("joint2", [0.0, 1.0, 0.0], [0.0, 0.0, 0.0625], [0.0; 3]),
    (
        "joint3",
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.190],
        [0.0, 1.57079632679, 0.0],
    ),
    ("joint4", [0.0, 0.0, 1.0], [-0.06, 0.0, 0.0], [0.0; 3]),
    ("joint5", [0.0, 1.0, 0.0], [0.0, 0.0, 0.290], [0.0; 3]),
    ("joint6", [0.0, 0.0, 1.0], [0.0, 0.0, 0.055], [0.0; 3]),
];

/// The Mover6 as a `k::SerialChain` (base -> joint6), limits of the driver table.
pub fn k_mover6() -> k::SerialChain<f64> {
    let lim = armlab::robots::MOVER6_LIMITS_DEG;
    let nodes: Vec<k::Node<f64>> = ROWS
        .iter()
        .enumerate()
        .map(|(i, (name, axis, xyz, rpy))| {
            k::NodeBuilder::new()
                .name(name)
                .joint_type(k::JointType::Rotational {
                    axis: kna::Unit::new_normalize(kna::Vector3::new(axis[0], axis[1], axis[2])),
                })
                .translation(kna::Translation3::new(xyz[0], xyz[1], xyz[2]))
                .rotation(kna::UnitQuaternion::from_euler_angles(
                    rpy[0], rpy[1], rpy[2],
                ))
                .limits(Some(k::joint::Range::new(
                    lim[i][0].to_radians(),
                    lim[i][1].to_radians(),
                )))
                .into_node()
        })
        .collect();
    for w in nodes.windows(2) {
        w[1].set_parent(&w[0]);
    }
    k::SerialChain::new_unchecked(k::Chain::from_root(nodes[0].clone()))
}
