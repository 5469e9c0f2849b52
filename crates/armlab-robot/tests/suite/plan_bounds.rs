//! Plans are bounded and never panic (issue #18): an arm at its encoder's extreme, motions
//! that would last past [`Plan::MAX_DURATION_S`], trajectories past their bounds.

use armlab_robot::driver::{DriverConfig, Plan, TrajectoryPoint};
use armlab_robot::protocol::{JointScaling, MOVER6_SCALING};
use armlab_robot::RobotError;
use std::time::Duration;

fn invalid(r: Result<Plan, RobotError>) -> String {
    match r {
        Err(RobotError::InvalidRequest(m)) => m,
        other => panic!("expected an invalid request, got {other:?}"),
    }
}

#[test]
fn an_arm_at_the_encoders_extreme_gets_an_error_not_a_panic() {
    let c = DriverConfig::mover6();
    for i in 0..6 {
        for ticks in [i32::MIN, i32::MAX] {
            let mut start = [0.0; 6];
            start[i] = c.scaling[i].to_rad(ticks);
            // Far outside the limits: moving back would take hours at any allowed speed.
            let m = invalid(Plan::move_to(&c, &start, &[0.0; 6]));
            assert!(m.contains("3600 s"), "{m}");
        }
    }
}

#[test]
fn steps_next_to_the_tick_range_saturate() {
    // Joint 1's zero 100 ticks below i32::MAX: a move of 0.01 rad (1211 ticks at 121054.3
    // ticks/rad) passes the top of the i32 range within one rated step (1267 ticks), where
    // `prev + max_step` used to overflow and the clamp had min > max.
    let mut c = DriverConfig::mover6();
    c.speed_fraction = 1.0;
    c.scaling[0] = JointScaling::new(
        MOVER6_SCALING[0].gear,
        MOVER6_SCALING[0].ticks_per_rev,
        i32::MAX - 2000,
    );
    let p = Plan::move_to(&c, &[0.0; 6], &[0.01, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    p.validate(&c).unwrap();
    let last = p.setpoints.last().unwrap()[0];
    assert!((c.scaling[0].to_rad(last) - 0.01).abs() <= c.scaling[0].resolution_rad());
}

#[test]
fn motions_longer_than_an_hour_are_refused_before_planning() {
    // 1 rad at a speed fraction of 1e-7 of 30 deg/s: about 1.9e7 s.
    let c = DriverConfig {
        speed_fraction: 1e-7,
        ..DriverConfig::mover6()
    };
    let m = invalid(Plan::move_to(
        &c,
        &[0.0; 6],
        &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    assert!(m.starts_with("the move would last 190985"), "{m}");
    assert!(m.contains("at most 3600 s and 360000 cycles"), "{m}");
    // At 1 ms cycles an hour is 3.6 million cycles: the cycle bound refuses it.
    let fast = DriverConfig {
        cycle: Duration::from_millis(1),
        ..DriverConfig::mover6()
    };
    let m = invalid(Plan::jog(
        &fast,
        &[0.0; 6],
        &[0.0; 6],
        Duration::from_secs(3000),
    ));
    assert!(m.contains("3000000 cycles"), "{m}");
    // Jogs past the hour, as the CLI's `--duration 2e19` once reached.
    let m = invalid(Plan::jog(
        &c,
        &[0.0; 6],
        &[0.0; 6],
        Duration::from_secs(u64::MAX / 2),
    ));
    assert!(m.contains("must be in (0, 3600]"), "{m}");
}

#[test]
fn trajectories_past_their_bounds_are_refused() {
    let c = DriverConfig::mover6();
    let pt = |t: f64| TrajectoryPoint::new(t, [0.0; 6]);
    for t in [1e308, 1e7, 3600.5] {
        let m = invalid(Plan::follow(&c, &[0.0; 6], &[pt(t)]));
        assert!(
            m.contains("is past the 3600 s a motion may last"),
            "{t}: {m}"
        );
        assert!(!m.contains("0000000000"), "short numbers: {m}");
    }
    Plan::follow(&c, &[0.0; 6], &[pt(3600.0)]).unwrap();
    let many: Vec<TrajectoryPoint> = (1..=Plan::MAX_POINTS + 1)
        .map(|k| pt(k as f64 * 1e-3))
        .collect();
    let m = invalid(Plan::follow(&c, &[0.0; 6], &many));
    assert!(m.contains("at most 100000 points"), "{m}");
}
