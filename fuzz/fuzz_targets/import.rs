//! Fuzz target: the URDF importer must never panic or hang on any input. When an input imports
//! and compiles, its export must import and compile again with the same joint variables.
#![no_main]

use armlab_urdf::{import_str, to_urdf_string, ImportOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let opts = ImportOptions::default();
    let Ok(imp) = import_str(text, &opts) else {
        return;
    };
    // Display of warnings must not panic either.
    for w in &imp.warnings {
        let _ = w.to_string();
    }
    let Ok(model) = imp.tree.compile() else {
        return;
    };
    let mut ws = model.workspace();
    let q = model.home_configuration();
    let _ = model.forward_kinematics(&mut ws, &q).expect("home is a valid configuration");
    let ex = to_urdf_string(&imp.tree, "fuzz");
    let back = import_str(&ex.urdf, &opts)
        .unwrap_or_else(|e| panic!("export does not re-import: {e}\n{}", ex.urdf));
    let model2 = back.tree.compile().expect("re-imported export compiles");
    assert_eq!(model.config_joint_names(), model2.config_joint_names());
});
