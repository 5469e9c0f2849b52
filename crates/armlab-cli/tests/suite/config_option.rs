//! The configuration errors of the commands whose option is `--q` (with `--config` as an alias:
//! `collide`, `dynamics`) name the spelling the user typed.

use crate::common::fails;

const COMMANDS_WITH_Q: [&str; 2] = ["collide", "dynamics"];

#[test]
fn config_errors_name_the_option_used() {
    for cmd in COMMANDS_WITH_Q {
        for (used, other) in [("--q", "--config"), ("--config", "--q")] {
            // The Mover6 has 6 moving joints: 2 values is the length error, 'x' the parse error.
            for (value, expect) in [("1,2", "has 2 values"), ("1,x", "'x' is not a number")] {
                for args in [
                    vec![cmd, "mover6", used, value],
                    vec![cmd, "mover6", &*format!("{used}={value}")],
                ] {
                    let err = fails(&args);
                    assert!(err.contains(&format!("{used}:")), "{args:?}: {err}");
                    assert!(!err.contains(&format!("{other}:")), "{args:?}: {err}");
                    assert!(err.contains(expect), "{args:?}: {err}");
                }
            }
        }
    }
}
