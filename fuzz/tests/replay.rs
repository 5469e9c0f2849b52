//! Replays every fuzz target's seeds and stored corpus through its check, plus truncations
//! and byte flips of each input (a cheap deterministic mutation, no libFuzzer needed): the CI
//! fuzz smoke (`scripts/fuzz-smoke.sh`). Each target gets a budget of `FUZZ_SMOKE_SECONDS`
//! (default 20) of mutations after all its stored inputs have run.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

type Check = fn(&[u8]);

const TARGETS: &[(&str, &[&str], Check)] = &[
    ("import", &["seeds"], armlab_fuzz::import::check),
    ("xacro", &["seeds-xacro"], armlab_fuzz::xacro::check),
    (
        "xacro_expr",
        &["seeds-xacro-expr"],
        armlab_fuzz::xacro_expr::check,
    ),
    ("yaml", &["seeds-yaml"], armlab_fuzz::yaml::check),
    (
        "socketcand",
        &["seeds-socketcand"],
        armlab_fuzz::socketcand::check,
    ),
    ("can_reply", &["seeds-can"], armlab_fuzz::can_reply::check),
    #[cfg(feature = "ros")]
    ("ros1", &["seeds-ros1"], armlab_fuzz::ros1::check),
    #[cfg(feature = "ros")]
    ("ros2", &["seeds-ros2"], armlab_fuzz::ros2::check),
    #[cfg(feature = "view")]
    (
        "view_message",
        &["seeds-view"],
        armlab_fuzz::view_message::check,
    ),
];

fn inputs(dirs: &[PathBuf]) -> Vec<Vec<u8>> {
    let mut files: Vec<PathBuf> = dirs
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

/// xorshift64: the mutations are the same on every run.
fn next(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

fn budget() -> Duration {
    let s = std::env::var("FUZZ_SMOKE_SECONDS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0 && *v <= 3600.0)
        .unwrap_or(20.0);
    Duration::from_secs_f64(s)
}

fn replay(name: &str, dirs: &[&str], check: Check) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all: Vec<PathBuf> = dirs.iter().map(|d| root.join(d)).collect();
    // corpus-min/: the committed, minimised corpus of the 10-minute runs (docs/fuzz.md);
    // corpus/: a local run's corpus, if any (not committed).
    all.push(root.join("corpus-min").join(name));
    all.push(root.join("corpus").join(name));
    let stored = inputs(&all);
    assert!(!stored.is_empty(), "{name}: no seeds");
    for inp in &stored {
        check(inp);
    }
    let deadline = Instant::now() + budget();
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut runs = 0u64;
    while Instant::now() < deadline {
        let base = &stored[(next(&mut seed) as usize) % stored.len()];
        let mut m = base.clone();
        match next(&mut seed) % 3 {
            0 if !m.is_empty() => m.truncate((next(&mut seed) as usize) % m.len()),
            1 if !m.is_empty() => {
                for _ in 0..1 + next(&mut seed) % 4 {
                    let k = (next(&mut seed) as usize) % m.len();
                    m[k] ^= 1 << (next(&mut seed) % 8);
                }
            }
            _ => {
                let k = (next(&mut seed) as usize) % (m.len() + 1);
                let other = &stored[(next(&mut seed) as usize) % stored.len()];
                let take = other.len().min(64);
                m.splice(k..k, other[..take].iter().copied());
            }
        }
        check(&m);
        runs += 1;
    }
    eprintln!(
        "{name}: {} stored inputs, {runs} mutations, no finding",
        stored.len()
    );
}

#[test]
fn every_target_replays_its_corpus() {
    for (name, dirs, check) in TARGETS {
        replay(name, dirs, *check);
    }
}
