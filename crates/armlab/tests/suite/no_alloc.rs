//! Forward kinematics and the Jacobian make no heap allocation once the workspace exists.

use crate::alloc::allocations;

#[test]
fn fk_and_jacobian_do_not_allocate() {
    for tree in [
        armlab::robots::mover6().unwrap(),
        armlab::robots::lab_task1().unwrap(),
    ] {
        let model = tree.compile().unwrap();
        let mut ws = model.workspace();
        let body = model.last_body().unwrap();
        let qs: Vec<Vec<f64>> = (0..100)
            .map(|s| model.random_configuration_seeded(s))
            .collect();
        let before = allocations();
        let mut sum = 0.0;
        for q in &qs {
            let mut kin = model.forward_kinematics(&mut ws, q).unwrap();
            sum += kin.pose(body).translation.x;
            sum += kin.jacobian(body, armlab::JacobianFrame::Base)[(3, 0)];
            sum += kin.jacobian(body, armlab::JacobianFrame::Body)[(3, 0)];
            sum += kin.transform(body, armlab::FrameId::BASE).translation.y;
        }
        assert_eq!(allocations() - before, 0, "allocations in the loop");
        assert!(sum.is_finite());
        // The counter does count: building a workspace allocates.
        let before = allocations();
        let _ws2 = model.workspace();
        assert!(allocations() > before);
    }
}
