//! `armlab::batch`: every row equals the one-row call, on any number of threads; errors name
//! their row; shapes are checked.

use armlab::batch::{self, IkBatchError, IkJob, RowReport};
use armlab::ik::{Algorithm, IkParams, IkStatus, Weights};
use armlab::{robots, FrameId, Model};
use std::sync::Arc;

fn mover6() -> Model {
    robots::mover6().unwrap().compile().unwrap()
}

fn configs(model: &Model, rows: u64) -> Vec<f64> {
    (0..rows)
        .flat_map(|s| model.random_configuration_seeded(s))
        .collect()
}

fn on_threads<R: Send>(n: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn fk_rows_equal_one_by_one_on_any_thread_count() {
    let model = mover6();
    let (link6, link2) = (model.frame("link6").unwrap(), model.frame("link2").unwrap());
    let qs = configs(&model, 1000);
    let mut ws = model.workspace();
    let mut outs = Vec::new();
    for threads in [1, 2, 3] {
        let mut out = vec![0.0; 1000 * 16];
        on_threads(threads, || {
            batch::fk_rows(&model, &qs, link6, link2, &mut out)
        })
        .unwrap();
        outs.push(out);
    }
    assert_eq!(outs[0], outs[1]);
    assert_eq!(outs[0], outs[2]);
    for (i, q) in qs.chunks(6).enumerate() {
        let t = model
            .get_transform(&mut ws, q, "link6", Some("link2"))
            .unwrap();
        for r in 0..4 {
            for c in 0..4 {
                assert_eq!(outs[0][i * 16 + r * 4 + c], t[(r, c)], "row {i}");
            }
        }
    }
}

#[test]
fn jacobian_rows_equal_one_by_one_and_move_the_pose_as_fk_does() {
    let model = mover6();
    let link6 = model.frame("link6").unwrap();
    let qs = configs(&model, 300);
    let mut out = vec![0.0; 300 * 36];
    on_threads(2, || batch::jacobian_rows(&model, &qs, link6, &mut out)).unwrap();
    let mut ws = model.workspace();
    for (i, q) in qs.chunks(6).enumerate() {
        let j = model.geometric_jacobian(&mut ws, q, "link6").unwrap();
        for r in 0..6 {
            for c in 0..6 {
                assert_eq!(out[i * 36 + r * 6 + c], j[(r, c)], "row {i}");
            }
        }
    }
    // The identity v = J_v dq against a central difference of FK, on row 0.
    let (q, h) = (&qs[..6], 1e-6);
    for c in 0..6 {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[c] += h;
        qm[c] -= h;
        let tp = model.get_transform(&mut ws, &qp, "link6", None).unwrap();
        let tm = model.get_transform(&mut ws, &qm, "link6", None).unwrap();
        for r in 0..3 {
            let fd = (tp[(r, 3)] - tm[(r, 3)]) / (2.0 * h);
            assert!(
                (fd - out[(3 + r) * 6 + c]).abs() < 1e-8,
                "joint {c} row {r}"
            );
        }
    }
}

#[test]
fn ik_rows_equal_single_solves_and_reach_their_targets() {
    let model = Arc::new(mover6());
    let link6 = model.frame("link6").unwrap();
    let qs = configs(&model, 200);
    let mut ws = model.workspace();
    let targets: Vec<_> = qs
        .chunks(6)
        .map(|q| *model.forward_kinematics(&mut ws, q).unwrap().pose(link6))
        .collect();
    let params = IkParams::for_algorithm(Algorithm::Bfgs);
    let home = model.home_configuration();
    let job = IkJob {
        algorithm: Algorithm::Bfgs,
        params: &params,
        body: link6,
        weights: &Weights::ONES,
        targets: &targets,
        guesses: &home,
    };
    let mut runs = Vec::new();
    for threads in [1, 2] {
        let mut out = vec![0.0; 200 * 6];
        let mut reports = vec![RowReport::default(); 200];
        on_threads(threads, || {
            batch::ik_rows(&model, &job, &mut out, &mut reports)
        })
        .unwrap();
        runs.push((out, reports));
    }
    assert_eq!(runs[0].0, runs[1].0);
    let mut single =
        armlab::ik::new_solver(model.clone(), Algorithm::Bfgs, params.clone(), link6).unwrap();
    let (out, reports) = &runs[0];
    let mut solved = 0;
    for (i, t) in targets.iter().enumerate() {
        let one = single.solve(link6, t, &Weights::ONES, &home).unwrap();
        assert_eq!(&out[i * 6..i * 6 + 6], one.config.as_slice(), "row {i}");
        assert_eq!(reports[i].status, one.report.status);
        assert_eq!(reports[i].iterations, one.report.iterations);
        if reports[i].status == IkStatus::Success {
            solved += 1;
            let miss =
                armlab::ik::pose_miss(&model, &mut ws, link6, t, &out[i * 6..i * 6 + 6]).unwrap();
            assert!(miss.within(1e-5, 1e-5), "row {i}: {miss:?}");
        }
    }
    assert!(solved >= 195, "{solved} of 200");
}

#[test]
fn errors_name_their_row_and_shapes_are_checked() {
    let model = Arc::new(mover6());
    let link6 = model.frame("link6").unwrap();
    let mut qs = configs(&model, 20);
    qs[5 * 6 + 2] = f64::NAN;
    let mut out = vec![0.0; 20 * 16];
    let e = batch::fk_rows(&model, &qs, link6, FrameId::BASE, &mut out).unwrap_err();
    assert_eq!(e.row, 5, "{e}");
    assert!(e.to_string().starts_with("row 5: "), "{e}");
    let mut short = vec![0.0; 19 * 16 + 3];
    let e = batch::fk_rows(&model, &qs, link6, FrameId::BASE, &mut short).unwrap_err();
    assert!(e.to_string().contains("expected 19 rows of 16"), "{e}");
    let mut jac = vec![0.0; 10];
    let e = batch::jacobian_rows(&model, &qs, link6, &mut jac).unwrap_err();
    assert!(
        e.to_string()
            .contains("out: 10 values, expected 20 rows of 36"),
        "{e}"
    );
    // IK: a guess of the wrong length.
    let params = IkParams::for_algorithm(Algorithm::LevenbergMarquardt);
    let targets = vec![armlab::spatial::Pose::identity(); 3];
    let job = IkJob {
        algorithm: Algorithm::LevenbergMarquardt,
        params: &params,
        body: link6,
        weights: &Weights::ONES,
        targets: &targets,
        guesses: &[0.0; 4],
    };
    let mut q = vec![0.0; 18];
    let mut rep = vec![RowReport::default(); 3];
    match batch::ik_rows(&model, &job, &mut q, &mut rep) {
        Err(IkBatchError::Row(e)) => assert!(e.to_string().contains("guesses"), "{e}"),
        other => panic!("{other:?}"),
    }
}
