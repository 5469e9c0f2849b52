//! The report's numbers, parsed back and compared with the library (and, where the lab gives
//! them, with values worked out by hand); determinism; failed runs; bad output folders.

use armlab::ik::analytic::AnalyticSolver;
use armlab::ik::{pose_error_norm, Algorithm, IkSolution, Weights};
use armlab::ik::{IkSolver, NumericSolver};
use armlab::spatial::{tform_to_pose, trvec2tform, Tform};
use armlab::Model;
use armlab_lab::doc::parse_values;
use armlab_lab::mover6_urdf::mover6_urdf_tree;
use armlab_lab::posture::{config_distance, distinct, inside_driver_limits, posture};
use armlab_lab::seeds::{task4_guess, task4_random, task4_restart_seed};
use armlab_lab::steps::task4::{task4_params, GUESSES, LAB_WEIGHTS, REPEATS};
use armlab_lab::{run_lab, LabOptions, LabOutput};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-lab-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(name: &str, seed: u64) -> (LabOutput, String) {
    let out = run_lab(
        &LabOptions {
            out_dir: tmp(name),
            seed,
        },
        &mut |_| {},
    )
    .unwrap();
    let md = std::fs::read_to_string(&out.markdown).unwrap();
    (out, md)
}

fn rows(t: &Tform) -> Vec<Vec<f64>> {
    (0..4)
        .map(|r| (0..4).map(|c| t[(r, c)]).collect())
        .collect()
}

/// Checks printed values (6 decimals) against expected ones.
fn close(id: &str, got: &[Vec<f64>], want: &[Vec<f64>]) {
    assert_eq!(got.len(), want.len(), "{id}: rows");
    for (r, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.len(), w.len(), "{id}: row {r} length");
        for (c, (a, b)) in g.iter().zip(w).enumerate() {
            assert!(
                (a - b).abs() <= 5.000001e-7,
                "{id}[{r}][{c}]: report {a}, library {b}"
            );
        }
    }
}

/// Checks values printed in scientific notation with three significant digits.
fn close_sci(id: &str, got: &[Vec<f64>], want: &[Vec<f64>]) {
    assert_eq!(got.len(), want.len(), "{id}: rows");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.len(), w.len(), "{id}");
        for (a, b) in g.iter().zip(w) {
            assert!(
                (a - b).abs() <= 5e-3 * b.abs(),
                "{id}: report {a}, library {b}"
            );
        }
    }
}

fn deg(q: &[f64]) -> Vec<f64> {
    q.iter().map(|v| v.to_degrees()).collect()
}

fn solve(model: &Model, target: &armlab::spatial::Pose, q0: &[f64], seed: u64) -> IkSolution {
    let mut ik = NumericSolver::new(model.clone(), Algorithm::Bfgs, task4_params(seed)).unwrap();
    let body = model.frame("link6").unwrap();
    ik.solve(body, target, &Weights::new(LAB_WEIGHTS).unwrap(), q0)
        .unwrap()
}

#[test]
fn every_number_in_the_report_is_the_librarys() {
    let seed = 7;
    let (out, md) = run("numbers", seed);
    let values: Vec<(String, Vec<Vec<f64>>)> = parse_values(&md);
    let mut v: BTreeMap<String, Vec<Vec<f64>>> = BTreeMap::new();
    for (id, r) in values {
        assert!(v.insert(id.clone(), r).is_none(), "duplicate id {id}");
    }
    let mut take = |id: &str| v.remove(id).unwrap_or_else(|| panic!("report has no {id}"));

    // Steps 1-2: the toolbox's defaults and the lab's numbers.
    // The toolbox's defaults and the lab's joint, in the property tables.
    for row in [
        "| Mass (kg) | 1.000000 |",
        "| CenterOfMass (m) | [0.000000, 0.000000, 0.000000] |",
        "| Inertia [Ixx Iyy Izz Iyz Ixz Ixy] | [1.000000, 1.000000, 1.000000, 0.000000, 0.000000, 0.000000] |",
        "| JointAxis | [0.000000, 0.000000, 1.000000] |",
        "| PositionLimits (rad) | [-3.141593, 3.141593] |",
        "| HomePosition (rad, deg) | [0.785398, 45.000000] |",
    ] {
        assert!(md.contains(row), "{row}");
    }
    assert!(md.contains("(gravity [0.000000, 0.000000, 0.000000])"));
    close(
        "jtp",
        &take("step1.joint.joint-to-parent"),
        &rows(&trvec2tform([0.25, 0.25, 0.0])),
    );
    close(
        "ctj",
        &take("step1.joint.child-to-joint"),
        &rows(&Tform::identity()),
    );
    let h = std::f64::consts::FRAC_1_SQRT_2;
    close(
        "body1 pose",
        &take("step2.body1-pose"),
        &[
            vec![h, -h, 0.0, 0.25],
            vec![h, h, 0.0, 0.25],
            vec![0.0, 0.0, 1.0, 0.0],
            vec![0.0, 0.0, 0.0, 1.0],
        ],
    );

    // Task 1.
    let t1 = armlab::robots::lab_task1().unwrap().compile().unwrap();
    let q1 = t1.home_configuration();
    let home_deg = [45.0, 30.0, 0.0, 45.0];
    close(
        "t1 home",
        &take("task1.home"),
        &[home_deg.iter().map(|d: &f64| d.to_radians()).collect()],
    );
    close("t1 home deg", &take("task1.home-deg"), &[home_deg.to_vec()]);
    let mut ws = t1.workspace();
    let origins: Vec<Vec<f64>> = t1
        .forward_kinematics(&mut ws, &q1)
        .unwrap()
        .poses()
        .iter()
        .map(|p| p.translation.vector.iter().copied().collect())
        .collect();
    close("t1 origins", &take("task1.origins"), &origins);

    // Task 2. (a) by hand in the plane: p = (0.25, 0.25) + R(45)(1, 0) + R(75)(0.6, -0.1)
    // + R(-15)(1, 0); angle 45 + 30 + 0 + 45 - 90 = 30 deg.
    let r = |a: f64, x: f64, y: f64| {
        let (s, c) = a.to_radians().sin_cos();
        (c * x - s * y, s * x + c * y)
    };
    let (ax, ay) = {
        let a = r(45.0, 1.0, 0.0);
        let b = r(75.0, 0.6, -0.1);
        let c = r(-15.0, 1.0, 0.0);
        (0.25 + a.0 + b.0 + c.0, 0.25 + a.1 + b.1 + c.1)
    };
    let (s30, c30) = 30f64.to_radians().sin_cos();
    let hand_a = vec![
        vec![c30, -s30, 0.0, ax],
        vec![s30, c30, 0.0, ay],
        vec![0.0, 0.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.0, 1.0],
    ];
    let a = t1.get_transform(&mut ws, &q1, "endeffector", None).unwrap();
    close("lib a vs hand", &rows(&a), &hand_a);
    let ta = take("task2.a");
    close("task2.a", &ta, &hand_a);
    let b = t1
        .get_transform(&mut ws, &q1, "endeffector", Some("body1"))
        .unwrap();
    close("task2.b", &take("task2.b"), &rows(&b));
    close(
        "task2.c",
        &take("task2.c"),
        &[vec![ax, ay, 30.0], vec![b[(0, 3)], b[(1, 3)], -15.0]],
    );
    let chain = ["base", "body1", "body2", "body3", "body4", "endeffector"];
    for k in 0..5 {
        let f = t1
            .get_transform(&mut ws, &q1, chain[k + 1], Some(chain[k]))
            .unwrap();
        close(
            "fwd",
            &take(&format!("task2.d.forward-{}", k + 1)),
            &rows(&f),
        );
        let rv = t1
            .get_transform(&mut ws, &q1, chain[5 - k - 1], Some(chain[5 - k]))
            .unwrap();
        close(
            "rev",
            &take(&format!("task2.d.reverse-{}", k + 1)),
            &rows(&rv),
        );
    }
    close("fwd product", &take("task2.d.forward-product"), &hand_a);
    let inv = a.try_inverse().unwrap();
    close("rev product", &take("task2.d.reverse-product"), &rows(&inv));
    close("ee to base", &take("task2.d.ee-to-base"), &rows(&inv));
    for id in ["task2.d.forward-residual", "task2.d.reverse-residual"] {
        for x in take(id).concat() {
            assert!((0.0..1e-12).contains(&x), "{id} = {x}");
        }
    }

    // Task 3: the URDF table of docs/lab.md, and the home points by hand.
    let urdf = [
        [0.0, 0.0, 0.130, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
        [0.0, 0.0, 0.0625, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.190, 0.0, PI / 2.0, 0.0, 0.0, 1.0, 0.0],
        [-0.06, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.290, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.055, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ];
    close("urdf", &take("task3.urdf"), &urdf.map(|r| r.to_vec()));
    let points = [
        [0.0, 0.0, 0.13],
        [0.0, 0.0, 0.1925],
        [0.0, 0.0, 0.3825],
        [0.0, 0.0, 0.4425],
        [0.29, 0.0, 0.4425],
        [0.345, 0.0, 0.4425],
    ];
    close("points", &take("task3.points"), &points.map(|r| r.to_vec()));
    // At home the flange frame is pitched 90 deg about y: x -> -z, z -> +x.
    let hand_home = vec![
        vec![0.0, 0.0, 1.0, 0.345],
        vec![0.0, 1.0, 0.0, 0.0],
        vec![-1.0, 0.0, 0.0, 0.4425],
        vec![0.0, 0.0, 0.0, 1.0],
    ];
    close("derived", &take("task3.derived"), &hand_home);
    close("model", &take("task3.model"), &hand_home);
    assert!(take("task3.residual")[0][0] < 1e-9);

    // Task 4.
    let m = mover6_urdf_tree().unwrap().compile().unwrap();
    let q_rand = task4_random(&m, seed);
    assert_eq!(q_rand, m.random_configuration_seeded(seed));
    close(
        "random",
        &take("task4.random"),
        std::slice::from_ref(&q_rand),
    );
    close("random deg", &take("task4.random-deg"), &[deg(&q_rand)]);
    let mut ws = m.workspace();
    let t = m.get_transform(&mut ws, &q_rand, "link6", None).unwrap();
    close("target", &take("task4.target"), &rows(&t));
    let target = tform_to_pose(&t, "t").unwrap();
    let home = m.home_configuration();
    let sol = solve(&m, &target, &home, task4_restart_seed(seed, 0));
    close(
        "solution",
        &take("task4.solution"),
        std::slice::from_ref(&sol.config),
    );
    close(
        "solution deg",
        &take("task4.solution-deg"),
        &[deg(&sol.config)],
    );
    let rep = &sol.report;
    close(
        "report",
        &take("task4.report"),
        &[vec![
            rep.iterations as f64,
            rep.num_random_restarts as f64,
            rep.pose_error_norm,
            rep.exit_flag.code() as f64,
        ]],
    );
    assert!(md.contains(&format!("| Iterations | {} |", rep.iterations)));
    assert!(md.contains(&format!("| Status | {} |", rep.status)));
    let reached = *m
        .forward_kinematics(&mut ws, &sol.config)
        .unwrap()
        .pose(m.frame("link6").unwrap());
    close(
        "solution pose",
        &take("task4.solution-pose"),
        &rows(&armlab::spatial::pose_to_tform(&reached)),
    );
    let err = pose_error_norm(&target, &reached, &Weights::new(LAB_WEIGHTS).unwrap());
    assert!(err < 1e-6, "the solve succeeded: {err}");
    close_sci(
        "check",
        &take("task4.check"),
        &[vec![err, config_distance(&sol.config, &q_rand)]],
    );
    let sols_a: Vec<IkSolution> = (0..REPEATS)
        .map(|k| solve(&m, &target, &home, task4_restart_seed(seed, k)))
        .collect();
    let rep_a: Vec<Vec<f64>> = sols_a.iter().map(|s| s.config.clone()).collect();
    let (dist_a, which_a) = distinct(&rep_a);
    close("4a", &take("task4a.distinct"), &dist_a);
    assert!(md.contains(&format!("Distinct configurations found: {} ", dist_a.len())));
    for (k, s) in sols_a.iter().enumerate() {
        let row = format!(
            "| {} | {} | {} | {} | {} | {} |",
            k + 1,
            s.report.status,
            s.report.iterations,
            s.report.num_random_restarts,
            which_a[k] + 1,
            if inside_driver_limits(&s.config) {
                "yes"
            } else {
                "no"
            }
        );
        assert!(md.contains(&row), "4a table row {row}");
    }
    let guesses: Vec<Vec<f64>> = (0..GUESSES).map(|k| task4_guess(&m, seed, k)).collect();
    close("4b guesses", &take("task4b.guesses"), &guesses);
    let full: Vec<IkSolution> = guesses
        .iter()
        .map(|g| solve(&m, &target, g, task4_restart_seed(seed, 0)))
        .collect();
    let sols: Vec<Vec<f64>> = full.iter().map(|s| s.config.clone()).collect();
    close("4b solutions", &take("task4b.solutions"), &sols);
    let (dist_b, which_b) = distinct(&sols);
    close("4b distinct", &take("task4b.distinct"), &dist_b);
    assert!(md.contains(&format!("Distinct configurations: {} ", dist_b.len())));
    for (k, s) in full.iter().enumerate() {
        let w = posture(&m, &s.config).unwrap().words();
        let row = format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            k + 1,
            s.report.status,
            s.report.iterations,
            which_b[k] + 1,
            w[0],
            w[1],
            w[2],
            if inside_driver_limits(&s.config) {
                "yes"
            } else {
                "no"
            }
        );
        assert!(md.contains(&row), "4b table row {row}");
    }

    // Every closed-form branch, from the analytic solver itself.
    let an = AnalyticSolver::new(m.clone(), "link6").unwrap();
    let sols = an.solve_all(&mut ws, &target, &home).unwrap();
    let idx = an.q_indices();
    let want: Vec<Vec<f64>> = sols
        .as_slice()
        .iter()
        .map(|s| {
            let mut q = home.clone();
            for (k, &i) in idx.iter().enumerate() {
                q[i] = s.q[k];
            }
            q
        })
        .collect();
    assert!(!want.is_empty() && want.len() <= 8);
    close("branches", &take("task4.branches"), &want);
    let errs = take("task4.branch-errors");
    assert_eq!(errs[0].len(), want.len());
    for (q, e) in want.iter().zip(&errs[0]) {
        let p = *m
            .forward_kinematics(&mut ws, q)
            .unwrap()
            .pose(m.frame("link6").unwrap());
        let x = pose_error_norm(&target, &p, &Weights::new(LAB_WEIGHTS).unwrap());
        assert!(x < 1e-9 && (e - x).abs() <= 5e-3 * x + 1e-300, "{e} vs {x}");
    }
    // The solver's names and the posture from the frames: both in the table, and they agree.
    for (k, s) in sols.as_slice().iter().enumerate() {
        let w = posture(&m, &want[k]).unwrap().words();
        let mut name = s.branch.to_string();
        if s.singular.any() {
            name.push_str(&format!(" (singular: {})", s.singular));
        }
        let row = format!(
            "| {} | {} | {} | {} | {} | {} |",
            k + 1,
            name,
            w[0],
            w[1],
            w[2],
            if inside_driver_limits(&want[k]) {
                "yes"
            } else {
                "no"
            }
        );
        assert!(md.contains(&row), "branch table row {row}");
    }
    assert!(md.contains("agree with the posture read from the frames on every branch"));

    // Nothing left unchecked.
    assert!(
        v.is_empty(),
        "ids not checked: {:?}",
        v.keys().collect::<Vec<_>>()
    );
    std::fs::remove_dir_all(&out.dir).unwrap();
}

#[test]
fn same_seed_same_bytes_other_seed_other_task4() {
    let (a, md_a) = run("det-a", 3);
    let (b, md_b) = run("det-b", 3);
    assert_eq!(md_a, md_b);
    assert_eq!(
        std::fs::read(&a.html).unwrap(),
        std::fs::read(&b.html).unwrap()
    );
    assert_eq!(a.figures.len(), b.figures.len());
    for (fa, fb) in a.figures.iter().zip(&b.figures) {
        assert_eq!(fa.file_name(), fb.file_name());
        assert_eq!(
            std::fs::read(fa).unwrap(),
            std::fs::read(fb).unwrap(),
            "{fa:?}"
        );
    }
    let (c, md_c) = run("det-c", 4);
    let get = |md: &str| {
        parse_values(md)
            .into_iter()
            .find(|(id, _)| id == "task4.random")
            .unwrap()
            .1
    };
    assert_ne!(get(&md_a), get(&md_c));
    // Steps 1-3 do not depend on the seed.
    let upto = |md: &str| md[..md.find("id=\"task-4\"").unwrap()].to_string();
    assert_eq!(upto(&md_a), upto(&md_c).replace("--seed 4", "--seed 3"));
    for d in [a.dir, b.dir, c.dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn html_carries_the_same_values_and_figures() {
    let (out, md) = run("html", 2);
    let html = std::fs::read_to_string(&out.html).unwrap();
    let md_ids: Vec<String> = parse_values(&md).into_iter().map(|(id, _)| id).collect();
    let html_ids: Vec<String> = html
        .split("data-values=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].to_string())
        .collect();
    assert_eq!(md_ids, html_ids);
    for f in &out.figures {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        assert!(f.exists());
        let href = format!("figures/{name}");
        if name.ends_with(".svg") {
            assert!(html.contains(&href), "{name} in html");
        } else {
            assert!(md.contains(&href), "{name} in md");
        }
    }
    // No temporary files left behind.
    for e in std::fs::read_dir(out.dir.join("figures")).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.starts_with('.'), "left {n}");
    }
    std::fs::remove_dir_all(&out.dir).unwrap();
}

/// A run that fails half way stops with the error and leaves no report behind, not even the
/// one an earlier run wrote: here a folder sits where Task 4b's figure goes, so the rename onto
/// it fails after steps 1-3 and the Task 4 solves have run.
#[test]
fn a_failed_run_leaves_no_report() {
    let (out, _) = run("broken", 1);
    assert!(out.markdown.exists());
    let blocker = out.dir.join("figures/task4b-distinct.svg");
    std::fs::remove_file(&blocker).unwrap();
    std::fs::create_dir_all(blocker.join("occupied")).unwrap();
    let e = run_lab(
        &LabOptions {
            out_dir: out.dir.clone(),
            seed: 1,
        },
        &mut |_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("task4b-distinct.svg"), "{e}");
    assert!(!out.markdown.exists() && !out.html.exists());
    std::fs::remove_dir_all(&out.dir).unwrap();
}

#[test]
fn an_output_folder_that_cannot_be_made_is_one_clear_error() {
    let file = tmp("file");
    std::fs::write(&file, "not a folder").unwrap();
    let e = run_lab(
        &LabOptions {
            out_dir: file.clone(),
            seed: 1,
        },
        &mut |_| {},
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("cannot create the output folder"), "{msg}");
    assert!(!msg.contains('\n'));
    std::fs::remove_file(&file).unwrap();
}

/// The branch section checked against the geometry rather than the solver: the target's own
/// configuration and its wrist flip `(q4 + pi, -q5, q6 + pi)` reach the same flange pose on the
/// Mover6 (`Rz(pi) Ry(-a) Rz(pi) = Ry(a)`, and the flange offset lies on axis 6), so both are
/// among the branches (angles wrapped), and every branch gets a row, a check and a picture.
#[test]
fn closed_form_branches_include_the_target_and_its_wrist_flip() {
    let (out, md) = run("branches", 11);
    let v: BTreeMap<String, Vec<Vec<f64>>> = parse_values(&md).into_iter().collect();
    let m = mover6_urdf_tree().unwrap().compile().unwrap();
    let q = task4_random(&m, 11);
    let mut f = q.clone();
    f[3] += PI;
    f[4] = -f[4];
    f[5] += PI;
    let b = &v["task4.branches"];
    // Printed with 6 decimals: each entry within 5e-7 of the solver's, which is exact to ~1e-12.
    let find = |c: &[f64]| b.iter().position(|x| config_distance(x, c) <= 1e-6);
    let own = find(&q).expect("the target's configuration is a branch");
    let flip = find(&f).expect("its wrist flip is a branch");
    assert_ne!(own, flip);
    // Both reach the target, and so does every other branch: the recomputed errors are tiny.
    let errs = &v["task4.branch-errors"][0];
    assert_eq!(errs.len(), b.len());
    for e in errs {
        assert!(*e < 1e-9, "{e}");
    }
    // Opposite signs of q5: one wrist flipped, one not; the same shoulder and elbow.
    let p1 = posture(&m, &b[own]).unwrap();
    let p2 = posture(&m, &b[flip]).unwrap();
    assert_ne!(p1.wrist_positive, p2.wrist_positive);
    assert_eq!(
        (p1.shoulder_front, p1.elbow_up),
        (p2.shoulder_front, p2.elbow_up)
    );
    for k in 1..=b.len() {
        assert!(out
            .dir
            .join(format!("figures/task4-branch-{k}.png"))
            .exists());
        assert!(md.contains(&format!("figures/task4-branch-{k}.png")));
        assert!(md.contains(&format!("| {k} | shoulder ")), "row {k}");
    }
    assert!(!out
        .dir
        .join(format!("figures/task4-branch-{}.png", b.len() + 1))
        .exists());
    assert!(md.contains("**Wrist or flipped wrist.**"));
    std::fs::remove_dir_all(&out.dir).unwrap();
}

#[test]
fn the_mover6_figures_draw_cprs_meshes() {
    let (out, md) = run("meshes", 1);
    assert!(md.contains("drawn with CPR's own visual meshes"));
    let svg =
        |stem: &str| std::fs::read_to_string(out.dir.join(format!("figures/{stem}.svg"))).unwrap();
    // Every Mover6 figure has a filled mesh surface on every link of every configuration
    // drawn; the planar arm's figures (no visuals in its description) have none.
    for stem in [
        "mover6-home",
        "task4-compare",
        "task4b-distinct",
        "task4-branch-1",
    ] {
        let s = svg(stem);
        for link in [
            "base_link",
            "link1",
            "link2",
            "link3",
            "link4",
            "link5",
            "link6",
        ] {
            let tag = format!(r#"class="visual mesh" data-config="0" data-body="{link}""#);
            assert!(s.contains(&tag), "{stem}: no mesh on {link}");
        }
    }
    let compare = svg("task4-compare");
    assert!(compare.contains(r#"class="visual mesh" data-config="1" data-body="link6""#));
    for stem in ["step2-tree", "task1-3d", "task1-xy"] {
        assert!(!svg(stem).contains("visual mesh"), "{stem}");
    }
    std::fs::remove_dir_all(&out.dir).unwrap();
}
