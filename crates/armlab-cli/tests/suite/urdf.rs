//! The CLI with URDF files: ROBOT as a path, `import`, `export`.

use crate::common;
use common::{armlab, json};

fn repo(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn robot_can_be_a_urdf_path() {
    let urdf = repo("robots/mover6.urdf");
    let q = "0.1,-0.2,0.3,0.4,-0.5,0.6";
    let a = json(&["fk", &urdf, "--config", q, "--json"]);
    let b = json(&["fk", "mover6", "--config", q, "--json"]);
    let (ta, tb) = (
        a["tform"].as_array().unwrap(),
        b["tform"].as_array().unwrap(),
    );
    for (ra, rb) in ta.iter().zip(tb) {
        for (x, y) in ra.as_array().unwrap().iter().zip(rb.as_array().unwrap()) {
            assert!((x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-15);
        }
    }
}

#[test]
fn import_prints_details_and_limits() {
    let v = json(&["import", &repo("robots/mover6.urdf"), "--json"]);
    assert_eq!(v["robot"], "CPRMover6");
    assert_eq!(v["base"], "base_link");
    assert_eq!(v["nq"], 6);
    // Continuous joints: both bounds infinite, written as null.
    assert!(v["lower"].as_array().unwrap().iter().all(|x| x.is_null()));
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
}

#[test]
fn import_error_is_one_line_with_file_line_column() {
    let dir = std::env::temp_dir().join(format!("armlab-cli-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(
        &bad,
        "<robot name=\"r\">\n  <link name=\"a\"/>\n  <link name=\"a\"/>\n</robot>\n",
    )
    .unwrap();
    let out = armlab()
        .arg("import")
        .arg(&bad)
        .assert()
        .failure()
        .code(1)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err,
        format!(
            "error: {}:3:3: <link>: duplicate link name 'a' (first defined at line 2)\n",
            bad.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_then_import_gives_the_same_fk() {
    let dir = std::env::temp_dir().join(format!("armlab-cli-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("m6.urdf");
    let out_s = out.display().to_string();
    let v = json(&["export", "mover6", "--out", &out_s, "--json"]);
    assert_eq!(v["links"], 7);
    assert_eq!(v["joints"], 6);
    let q = "0.3,0.2,-0.1,1.0,0.5,-0.7";
    let a = json(&["fk", &out_s, "--config", q, "--json"]);
    let b = json(&["fk", "mover6", "--config", q, "--json"]);
    assert_eq!(a["position"], b["position"]);
    // The driver limits survive: a value outside joint 1's +-130 degrees warns on both.
    let imported = json(&["import", &out_s, "--json"]);
    let up = imported["upper"][0].as_f64().unwrap();
    assert!((up - 130f64.to_radians()).abs() < 1e-15);
    std::fs::remove_dir_all(&dir).unwrap();
}
