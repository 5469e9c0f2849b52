//! A straight-line move of the flange on the simulated arm over TCP (socketcand on 127.0.0.1,
//! the sim in a thread on the real clock): the flange, by FK of the joints the sim reports at
//! every cycle and of every commanded setpoint, stays within 1 mm of the line.

use armlab_robot::clock::RealClock;
use armlab_robot::driver::{Driver, DriverConfig};
use armlab_robot::linear::{LineTarget, LinearOptions, LinearPlanner, LinearRefusal};
use armlab_robot::sim::{self, SimArm, SimConfig};
use armlab_robot::transport::socketcand::{SocketcandClient, SocketcandServer};
use armlab_robot::RobotError;
use nalgebra::Vector3;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const QA: [f64; 6] = [0.4, 0.3, -0.5, 0.6, 0.5, -0.3];

fn flange(q: &[f64; 6]) -> Vector3<f64> {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let t = model
        .get_transform(&mut model.workspace(), q, "link6", None)
        .unwrap();
    Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

/// Distance of `p` from the segment `a`-`b`.
fn off_line(p: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let d = b - a;
    let u = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p - a - d * u).norm()
}

#[test]
fn the_flange_stays_within_a_millimetre_of_the_line_over_tcp() {
    // As in driver_sim.rs: the 50 ms watchdog is tested on a virtual clock; over loopback on a
    // loaded machine the sim gets 250 ms.
    let config = SimConfig {
        watchdog: Duration::from_millis(250),
        ..SimConfig::mover6()
    };
    let server = SocketcandServer::bind("127.0.0.1:0", "can0").unwrap();
    let addr = server.local_addr().unwrap().to_string();
    let arm = Arc::new(Mutex::new(SimArm::referenced_with(QA, config)));
    let stop = Arc::new(AtomicBool::new(false));
    let t = {
        let (arm, stop) = (arm.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut conn = server.accept(Duration::from_secs(20)).unwrap();
            sim::serve(&arm, &mut conn, &RealClock::new(), &stop).unwrap()
        })
    };
    let link = SocketcandClient::connect(&addr, "can0", Duration::from_secs(5)).unwrap();
    let c = DriverConfig {
        speed_fraction: 1.0,
        ..DriverConfig::mover6()
    };
    let mut d = Driver::connect(link, RealClock::new(), c).unwrap();
    d.reset_and_enable().unwrap();
    let mut planner = LinearPlanner::mover6().unwrap();

    // Refused before moving: a line through the wrist singularity (to the pose with q5
    // mirrored) sends nothing.
    let mut mirrored = QA;
    mirrored[4] = -QA[4];
    let pose = planner.flange_pose(&mirrored).unwrap();
    let e = d
        .plan_linear(
            &mut planner,
            &LineTarget::Pose(pose),
            &LinearOptions::default(),
        )
        .unwrap_err();
    assert!(
        matches!(e, RobotError::Linear(LinearRefusal::Singular { .. })),
        "{e}"
    );

    let a = flange(&QA);
    let b = a + Vector3::new(-0.03, 0.05, -0.06);
    let lp = d
        .plan_linear(
            &mut planner,
            &LineTarget::Position([b.x, b.y, b.z]),
            &LinearOptions::default(),
        )
        .unwrap();
    let r = d.execute(&lp.plan, &mut |_| {}).unwrap();
    let mut worst_measured = 0.0f64;
    let mut worst_commanded = 0.0f64;
    for s in &r.samples {
        worst_measured = worst_measured.max(off_line(flange(&s.measured), a, b));
        worst_commanded = worst_commanded.max(off_line(flange(&s.commanded), a, b));
    }
    assert!(
        worst_measured < 1e-3,
        "measured {worst_measured} m off the line"
    );
    assert!(
        worst_commanded < 1e-3,
        "commanded {worst_commanded} m off the line"
    );
    let end = (flange(&r.final_position) - b).norm();
    assert!(end < 1e-3, "ends {end} m from the target");
    assert!(r.samples.len() > 20, "{} cycles", r.samples.len());
    eprintln!(
        "line of {:.3} m in {:.2} s ({} cycles): flange at most {:.3} mm (measured) / {:.3} mm (commanded) off the line, {:.3} mm from the target",
        (b - a).norm(),
        lp.duration_s,
        r.samples.len(),
        worst_measured * 1e3,
        worst_commanded * 1e3,
        end * 1e3
    );
    stop.store(true, Ordering::Relaxed);
    t.join().unwrap();
}
