//! Import speed: armlab's parse + validate + convert + compile against urdf-rs's plain parse of the
//! same text, for the Mover6 and for the largest URDF of example-robot-data.
//!
//! The text is read once, outside the timing. armlab runs with an empty search path (urdf-rs
//! resolves no mesh either). The example-robot-data file is read from `conformance/.venv` (made by
//! `conformance/run.sh`) when it exists; otherwise that pair is skipped, and the bench says so.

// criterion_group! generates undocumented items.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The largest `.urdf` file (by size) under the venv's example-robot-data, if installed.
fn largest_example_robot() -> Option<PathBuf> {
    let lib = repo().join("conformance/.venv/lib");
    let py = std::fs::read_dir(&lib)
        .ok()?
        .filter_map(|e| e.ok())
        .next()?
        .path();
    let robots = py.join("site-packages/cmeel.prefix/share/example-robot-data/robots");
    let mut best: Option<(u64, PathBuf)> = None;
    let mut stack = vec![robots];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).ok()?.filter_map(|e| e.ok()) {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "urdf") {
                let len = e.metadata().map(|m| m.len()).unwrap_or(0);
                if best.as_ref().is_none_or(|(l, _)| len > *l) {
                    best = Some((len, p));
                }
            }
        }
    }
    best.map(|(_, p)| p)
}

fn pair(c: &mut Criterion, label: &str, text: &str) {
    let opts = armlab_urdf::ImportOptions::default();
    // Both must accept the file, or the comparison means nothing.
    let imp = armlab_urdf::import_str(text, &opts).expect("armlab imports it");
    let model = imp.tree.compile().expect("compiles");
    urdf_rs::read_from_string(text).expect("urdf-rs parses it");
    eprintln!(
        "{label}: {} bytes, {} bodies, {} joint variables",
        text.len(),
        model.num_bodies(),
        model.nq()
    );
    let mut g = c.benchmark_group(label);
    g.bench_function("armlab import+validate+compile", |b| {
        b.iter(|| {
            let imp = armlab_urdf::import_str(black_box(text), &opts).unwrap();
            black_box(imp.tree.compile().unwrap())
        })
    });
    g.bench_function("urdf-rs parse", |b| {
        b.iter(|| black_box(urdf_rs::read_from_string(black_box(text)).unwrap()))
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    let mover6 = std::fs::read_to_string(repo().join("robots/mover6.urdf")).expect("mover6.urdf");
    pair(c, "mover6", &mover6);
    match largest_example_robot() {
        Some(p) => {
            let text = std::fs::read_to_string(&p).expect("readable");
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            pair(c, &format!("example-robot-data {name}"), &text);
        }
        None => eprintln!(
            "skipping the example-robot-data pair: conformance/.venv is not there (run conformance/run.sh)"
        ),
    }
}

/// A serial chain of `n` revolute joints (`n + 1` links), as a URDF.
fn chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n  <link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!(
            "  <link name=\"l{i}\"/>\n  <joint name=\"j{i}\" type=\"revolute\">\n    <parent link=\"l{}\"/><child link=\"l{i}\"/>\n    <origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>\n    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n  </joint>\n",
            i - 1
        ));
    }
    s.push_str("</robot>\n");
    s
}

/// Import time against chain length: linear means the time per link stays the same from 1,000
/// to 16,000 links (issue 18 measured 10k links 0.6 s, 40k 15 s before the tree's name index).
fn chains(c: &mut Criterion) {
    let mut g = c.benchmark_group("chain import (parse+validate+convert)");
    g.sample_size(10);
    for n in [1_000usize, 4_000, 16_000] {
        let text = chain(n);
        g.throughput(criterion::Throughput::Elements(n as u64));
        g.bench_function(format!("{n} links"), |b| {
            b.iter(|| {
                black_box(armlab_urdf::import_str(black_box(&text), &Default::default()).unwrap())
            })
        });
    }
    g.finish();
}

/// The same chains written on one line (issue 30: a 30,000-link chain on one line took 32 s,
/// 89 % of it counting characters from the line's start for every position), as URDF and as
/// xacro text: linear means the time per link stays the same, and about what it is with line
/// breaks.
fn one_line_chains(c: &mut Criterion) {
    let mut g = c.benchmark_group("one-line chain import");
    g.sample_size(10);
    for n in [1_000usize, 10_000, 30_000] {
        let text = chain(n).replace('\n', " ");
        g.throughput(criterion::Throughput::Elements(n as u64));
        g.bench_function(format!("urdf {n} links"), |b| {
            b.iter(|| {
                black_box(armlab_urdf::import_str(black_box(&text), &Default::default()).unwrap())
            })
        });
        let xacro = text.replace(
            "<robot name=\"chain\">",
            "<robot name=\"chain\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">",
        );
        g.bench_function(format!("xacro {n} links"), |b| {
            b.iter(|| {
                black_box(
                    armlab_urdf::import_xacro_str(
                        black_box(&xacro),
                        &Default::default(),
                        &Default::default(),
                    )
                    .unwrap(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, chains, one_line_chains);
criterion_main!(benches);
