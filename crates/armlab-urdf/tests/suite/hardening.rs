//! Regression tests for the hostile xacro and URDF inputs of issue 30 ("Hardening 2"), one
//! test per class of input rather than per literal case: every recursive walk is bounded by a
//! documented depth (no stack overflow), every expression operation is charged by its size
//! before it allocates (no unbounded memory or time), reading is linear in the input, files
//! outside the allowed folders are refused alike whether they exist or not.
//!
//! Each refusal is checked to be one error line. Expected values are Python's (the PyPI xacro
//! evaluates `${..}` with Python's `eval`), worked out by hand in each test's comment.

use armlab_urdf::xacro::{expand_str, Limits, XacroErrorKind, XacroOptions, MAX_NESTING};
use armlab_urdf::{import_str, import_xacro_file, ErrorKind, ImportOptions, SearchPath};
use std::path::PathBuf;

const HEAD: &str = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">"#;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-hardening-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Expands `body` inside a robot element, from a thread with a 256 KiB stack (smaller than
/// any caller's: Python's threads, a 2 MiB Rust thread): the expansion must not depend on it.
fn expand_on_small_stack(body: String) -> Result<String, String> {
    std::thread::Builder::new()
        .stack_size(256 << 10)
        .spawn(move || {
            let text = format!("{HEAD}{body}</robot>");
            expand_str(
                &text,
                "t.urdf.xacro",
                &SearchPath::new(),
                &XacroOptions::default(),
            )
            .map(|e| e.urdf)
            .map_err(|e| e.to_string())
        })
        .unwrap()
        .join()
        .unwrap()
}

/// The expansion of `body` fails with one line containing `want`.
fn refused(body: String, want: &str) {
    let e = expand_on_small_stack(body).expect_err("refused");
    assert!(!e.contains('\n'), "not one line: {e}");
    assert!(e.len() < 2_000, "a long message: {} bytes: {e}", e.len());
    assert!(e.contains(want), "{want:?} not in: {e}");
}

/// The value of `${expr}` as the expansion prints it into an attribute.
fn value_of(expr: &str) -> Result<String, String> {
    let out = expand_on_small_stack(format!("<link name=\"${{{expr}}}\"/>"))?;
    let link = out.find("<link").expect("a link");
    let start = link + out[link..].find("name=\"").expect("an attribute") + 6;
    let end = start + out[start..].find('"').unwrap();
    Ok(out[start..end].to_string())
}

/// Every kind of expression chain or nesting, 20,000 long (each overflowed the stack before:
/// the parser counted brackets but not the operators of a chain, and the evaluator and the
/// syntax tree's drop recursed once per link). Each is refused with the depth limit.
#[test]
fn every_kind_of_deep_expression_is_refused_not_overflowed() {
    let n = 20_000;
    let cases: Vec<(&str, String)> = vec![
        ("sum chain", vec!["1"; n].join("+")),
        ("or chain", vec!["0"; n].join(" or ")),
        ("and chain", vec!["1"; n].join(" and ")),
        ("product chain", format!("'a'{}", "*1".repeat(n))),
        ("bit chain", vec!["1"; n].join("|")),
        ("power chain", vec!["2"; n].join("**")),
        ("attribute chain", format!("math{}", ".pi".repeat(n))),
        ("subscript chain", format!("[1]{}", "[0]".repeat(n))),
        ("call chain", format!("abs{}", "(1)".repeat(n))),
        ("unary minus", format!("{}1", "-".repeat(n))),
        ("not", format!("{}1", "not ".repeat(n))),
        ("brackets", format!("{}1{}", "(".repeat(n), ")".repeat(n))),
        ("lists", format!("{}1{}", "[".repeat(n), "]".repeat(n))),
        ("conditionals", format!("{}1", "1 if 1 else ".repeat(n))),
        ("lambdas", format!("{}1", "lambda: ".repeat(n))),
    ];
    for (what, expr) in cases {
        let e = value_of(&expr).expect_err(what);
        assert!(!e.contains('\n'), "{what}: {e}");
        assert!(
            e.contains("nested deeper than") || e.contains("exceeds the limit"),
            "{what}: {e}"
        );
        // The message quotes a short excerpt of the expression, not all of it.
        assert!(e.len() < 2_000, "{what}: {} bytes", e.len());
    }
    // Nested `${..}` texts recurse in the text evaluator.
    refused(
        format!(
            "<link name=\"{}1{}\"/>",
            "${".repeat(2_000),
            "}".repeat(2_000)
        ),
        "",
    );
}

/// Element nesting of every kind, 20,000 to 50,000 deep: plain elements, `xacro:if`, macro
/// calls with blocks. The xacro reader converted its tree recursively before any depth check;
/// now the scan of the URDF importer runs first and refuses more than 256 levels per file.
#[test]
fn deep_element_nesting_of_every_kind_is_refused() {
    let plain = format!("{}{}", "<a>".repeat(20_000), "</a>".repeat(20_000));
    refused(plain, "element nesting depth");
    let ifs = format!(
        "{}<link name=\"x\"/>{}",
        "<xacro:if value=\"1\">".repeat(50_000),
        "</xacro:if>".repeat(50_000)
    );
    refused(ifs, "element nesting depth");
    let calls = format!(
        "<xacro:macro name=\"m\" params=\"*b\"><xacro:insert_block name=\"b\"/></xacro:macro>{}<link name=\"x\"/>{}",
        "<xacro:m>".repeat(5_000),
        "</xacro:m>".repeat(5_000)
    );
    refused(calls, "element nesting depth");
}

/// Nesting that no single file shows: a macro whose body is 50 elements deep calling itself
/// 99 times nests 4,950 levels, within the 256 of each file and the 100 macro calls. The
/// shared count of open levels ([`MAX_NESTING`]) refuses it.
#[test]
fn nesting_across_macro_calls_is_bounded_in_all() {
    let body = format!(
        "{}<xacro:if value=\"${{n > 0}}\"><xacro:m n=\"${{n - 1}}\"/></xacro:if>{}",
        "<a>".repeat(50),
        "</a>".repeat(50)
    );
    let text =
        format!("<xacro:macro name=\"m\" params=\"n\">{body}</xacro:macro><xacro:m n=\"99\"/>");
    refused(text, &format!("exceeds the limit of {MAX_NESTING}"));
    // The same macro 15 calls deep (15 * 52 = 780 levels) is expanded.
    let body = format!(
        "{}<xacro:if value=\"${{n > 0}}\"><xacro:m n=\"${{n - 1}}\"/></xacro:if>{}",
        "<a>".repeat(50),
        "</a>".repeat(50)
    );
    let text =
        format!("<xacro:macro name=\"m\" params=\"n\">{body}</xacro:macro><xacro:m n=\"14\"/>");
    let out = expand_on_small_stack(text).unwrap();
    assert_eq!(out.matches("<a").count(), 50 * 15);
}

/// Values nested by a chain of properties, each wrapping the last (`${[p0]}`, `${[p1]}`, ..):
/// printing, comparing and dropping recurse once per level, so a value a property may hold
/// nests at most 100 levels. Evaluating the chain eagerly would otherwise build one as deep as
/// the file is long.
#[test]
fn values_nested_by_property_chains_are_bounded() {
    let mut body =
        String::from("<xacro:property name=\"p0\" value=\"${[0]}\" lazy_eval=\"false\"/>");
    for i in 1..3_000 {
        body.push_str(&format!(
            "<xacro:property name=\"p{i}\" value=\"${{[p{}]}}\" lazy_eval=\"false\"/>",
            i - 1
        ));
    }
    body.push_str("<link name=\"${len(str(p2999))}\"/>");
    refused(body, "the nesting of a value");
    // 50 levels are fine: str() of [[...[0]...]] nested 50 times is 50 + 1 + 50 characters.
    let mut body =
        String::from("<xacro:property name=\"p0\" value=\"${[0]}\" lazy_eval=\"false\"/>");
    for i in 1..50 {
        body.push_str(&format!(
            "<xacro:property name=\"p{i}\" value=\"${{[p{}]}}\" lazy_eval=\"false\"/>",
            i - 1
        ));
    }
    body.push_str("<link name=\"${len(str(p49))}\"/>");
    let out = expand_on_small_stack(body).unwrap();
    assert!(out.contains("name=\"101\""), "{out}");
}

/// The deepest expansion the bounds allow runs on the expansion's own stack, whatever the
/// caller's: expressions nested 20 brackets (60 of the parser's 64 levels: a bracket is a
/// factor, an atom and a test) inside property
/// evaluations nested 90 deep inside elements; either it expands or it is refused with a
/// limit, never a crash.
#[test]
fn the_deepest_expansion_fits_its_stack() {
    let deep_expr = format!("{}p{{k}}{}", "(".repeat(20), ")".repeat(20));
    let mut body = String::from("<xacro:property name=\"p0\" value=\"1\"/>");
    for k in 1..90 {
        body.push_str(&format!(
            "<xacro:property name=\"p{k}\" value=\"${{{}}}\"/>",
            deep_expr.replace("{k}", &(k - 1).to_string())
        ));
    }
    let inner = "<xacro:if value=\"1\"><a>".repeat(120);
    let close = "</a></xacro:if>".repeat(120);
    body.push_str(&format!("{inner}<link name=\"${{p89}}\"/>{close}"));
    match expand_on_small_stack(body) {
        Ok(out) => assert!(out.contains("name=\"1\"")),
        Err(e) => assert!(e.contains("exceeds the limit"), "{e}"),
    }
}

/// Operations whose result is far larger than their text: each is charged by the size it
/// would build before building it, and refused (these asked for 1 TB, 2 GB and 100 GB).
#[test]
fn every_growing_operation_is_charged_before_it_allocates() {
    let cases = [
        "('x'*1000000).join(['a']*1000000)",
        "('a'*1000000).replace('a','b'*1000000)",
        "len(str([('x'*1000000)]*100000))",
        "len(repr([('x'*1000000)]*100000))",
        "len('%s' % ([('x'*1000000)]*100000,))",
        "len(('x'*1000000)*100)",
        "len([0]*100000*100000)",
        "len(('x'*1000000).zfill(100000000))",
        "len(('x'*1000000).center(100000000))",
        "[('x'*16000000).upper() for i in range(1000)]",
        "[('y'*16000000).count('y') for i in range(100000)]",
        "[len(('x'*16000000).split('x')) for i in range(1000)]",
        "[('x'*16000000) == ('x'*16000000) for i in range(1000)]",
        "[('a'*16000000)[5] for i in range(1000)]",
        "len(list(range(100000000)))",
    ];
    for expr in cases {
        let e = value_of(expr).expect_err(expr);
        assert!(!e.contains('\n'), "{expr}: {e}");
        assert!(
            e.contains("exceeds the limit") || e.contains("longer than the limit"),
            "{expr}: {e}"
        );
    }
    // str.format prints its arguments (the format string comes from a property: a `}` ends
    // the `${..}`).
    refused(
        "<xacro:property name=\"f\" value=\"{}\"/><link name=\"${len(f.format([('x'*1000000)]*100000))}\"/>".into(),
        "longer than the limit",
    );
    // A comparison chain is flat (one node): 20,000 comparisons evaluate, to Python's False
    // (1 < 1 is false).
    assert_eq!(
        value_of(&vec!["1"; 20_000].join(" &lt; ")).unwrap(),
        "False"
    );
    // A printed value larger than a string may be is refused where it is used as text.
    refused(
        "<link name=\"${[('x'*1000000)]*100}\"/>".into(),
        "exceeds the limit",
    );
}

/// Quadratic algorithms made linear: a set or dict of 200,000 items (the set took 40 s when
/// every item was compared with all kept before) gives Python's answer within the budget.
#[test]
fn sets_and_dicts_are_linear() {
    // range(200000) has 200,000 distinct items.
    assert_eq!(value_of("len(set(range(200000)))").unwrap(), "200000");
    // 1, 1.0 and True are one key in Python; 2 and 2.0 another: {1, 2}.
    assert_eq!(value_of("len(set([1, 1.0, True, 2, 2.0]))").unwrap(), "2");
    // dict(zip(k, v)) with 100,000 pairs, then a later duplicate key replaces the value.
    assert_eq!(
        value_of("len(dict(zip(range(100000), range(100000))))").unwrap(),
        "100000"
    );
    assert_eq!(value_of("dict([(1, 'a'), (1.0, 'b')])[1]").unwrap(), "b");
    assert_eq!(value_of("dict([(1, 'a'), (True, 'c')])[1]").unwrap(), "c");
    // Python refuses unhashable keys and set items.
    assert!(value_of("set([[1]])")
        .unwrap_err()
        .contains("unhashable type: 'list'"));
}

/// The details of item 14: Python's answers, or a clear refusal instead of a wrong answer.
#[test]
fn integer_overflow_format_widths_and_round() {
    // -2**63 // -1 is 2**63, past 64 bits: an overflow, not "unsupported operand types".
    let e = value_of("(-9223372036854775807-1)//-1").unwrap_err();
    assert!(e.contains("integer overflow"), "{e}");
    // The remainder is 0 (Python: (-2**63) % -1 == 0).
    assert_eq!(value_of("(-9223372036854775807-1) % -1").unwrap(), "0");
    assert_eq!(value_of("7 // -1").unwrap(), "-7");
    // A width past the limit is refused, never read as 0.
    let e = value_of("'%99999999999999999999999d' % 1").unwrap_err();
    assert!(e.contains("format width"), "{e}");
    // (A `}` would end the `${..}`: format strings come from a property.)
    let fmt = |f: &str, expr: &str| {
        expand_on_small_stack(format!(
            "<xacro:property name=\"f\" value=\"{f}\"/><link name=\"${{{expr}}}\"/>"
        ))
    };
    let e = fmt("{:99999999999999999999999}", "f.format(1)").unwrap_err();
    assert!(e.contains("format width"), "{e}");
    assert!(fmt("{:>20000}", "len(f.format(1))")
        .unwrap()
        .contains("name=\"20000\""));
    let e = value_of("'%.99999d' % 1").unwrap_err();
    assert!(e.contains("format precision"), "{e}");
    // A width within it is honoured: '%20000d' % 1 is 19,999 spaces and a 1.
    assert_eq!(value_of("len('%20000d' % 1)").unwrap(), "20000");
    // round() with many digits left of the point: Python gives a zero of the sign.
    assert_eq!(value_of("round(1e308, -400)").unwrap(), "0.0");
    assert_eq!(value_of("round(-5.0, -400)").unwrap(), "-0.0");
    // 1234.5 rounded to hundreds is 1200.0.
    assert_eq!(value_of("round(1234.5, -2)").unwrap(), "1200.0");
}

/// YAML: an integer past 64 bits is refused (it became a float silently), a file of several
/// documents is refused (only the first was used), one document of an integer that fits is
/// read exactly.
#[test]
fn yaml_big_integers_and_several_documents_are_refused() {
    let dir = temp_dir("yaml");
    std::fs::write(dir.join("big.yaml"), "a: 18446744073709551616\n").unwrap();
    std::fs::write(dir.join("neg.yaml"), "a: -9223372036854775809\n").unwrap();
    std::fs::write(dir.join("two.yaml"), "a: 1\n---\na: 2\n").unwrap();
    std::fs::write(
        dir.join("ok.yaml"),
        "a: 9223372036854775807\nb: '18446744073709551616'\nc: 1.5e300\n",
    )
    .unwrap();
    let run = |file: &str, expr: &str| {
        let text = format!(
            "{HEAD}<xacro:property name=\"y\" value=\"${{load_yaml('{file}')}}\"/><link name=\"${{{expr}}}\"/></robot>"
        );
        let mut sp = SearchPath::new();
        sp.base_dir = Some(dir.clone());
        expand_str(&text, "t.xacro", &sp, &XacroOptions::default())
            .map(|e| e.urdf)
            .map_err(|e| e.to_string())
    };
    let e = run("big.yaml", "y.a").unwrap_err();
    assert!(e.contains("does not fit in 64 bits"), "{e}");
    let e = run("neg.yaml", "y.a").unwrap_err();
    assert!(e.contains("does not fit in 64 bits"), "{e}");
    let e = run("two.yaml", "y.a").unwrap_err();
    assert!(e.contains("more than one YAML document"), "{e}");
    assert!(run("ok.yaml", "y.a")
        .unwrap()
        .contains("9223372036854775807"));
    // A quoted number is a string: the 20 digits come back as written.
    assert!(run("ok.yaml", "y.b")
        .unwrap()
        .contains("\"18446744073709551616\""));
    assert!(run("ok.yaml", "y.c").unwrap().contains("1.5e+300"));
    // Collections nested far deeper than the reader's 64 (flow and block style): refused, not
    // a stack overflow in the YAML parser or in dropping its tree.
    let n = 200_000;
    std::fs::write(
        dir.join("deep.yaml"),
        format!("{}1{}", "[".repeat(n), "]".repeat(n)),
    )
    .unwrap();
    std::fs::write(dir.join("deepmap.yaml"), "{a: ".repeat(n) + &"}".repeat(n)).unwrap();
    std::fs::write(dir.join("deepblock.yaml"), "- ".repeat(n) + "1\n").unwrap();
    for f in ["deep.yaml", "deepmap.yaml", "deepblock.yaml"] {
        let e = run(f, "y").unwrap_err();
        assert!(!e.contains('\n'), "{f}: {e}");
        // saphyr's own limit (255 levels) or the reader's (64).
        assert!(
            e.contains("nested deeper than") || e.contains("recursion limit exceeded"),
            "{f}: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Including one file many times counts its bytes each time against the total read budget
/// (1,000 includes of a 16 MiB file read 16 GB, uncounted).
#[test]
fn repeated_includes_count_against_the_total_read() {
    let dir = temp_dir("reinclude");
    let part = format!(
        "{HEAD}<!-- {} --><link name=\"a\"/></robot>",
        "x".repeat(10_000)
    );
    std::fs::write(dir.join("part.xacro"), &part).unwrap();
    let includes = "<xacro:include filename=\"part.xacro\"/>".repeat(20);
    let top = format!("{HEAD}{includes}</robot>");
    std::fs::write(dir.join("top.xacro"), &top).unwrap();
    // 20 includes of ~10 kB are ~200 kB: refused under a budget of 100 kB, expanded above it.
    let mut x = XacroOptions {
        limits: Limits {
            max_total_bytes: 100_000,
            ..Limits::default()
        },
        ..XacroOptions::default()
    };
    let e = armlab_urdf::xacro::expand_file(dir.join("top.xacro"), &SearchPath::new(), &x)
        .unwrap_err()
        .to_string();
    assert!(e.contains("total size of the files read"), "{e}");
    x.limits.max_total_bytes = 400_000;
    let out =
        armlab_urdf::xacro::expand_file(dir.join("top.xacro"), &SearchPath::new(), &x).unwrap();
    assert_eq!(out.urdf.matches("<link").count(), 20);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Files outside the allowed folders: refused with the same line whether they exist or not,
/// optional or not; a glob include does not list a folder outside, and nothing found there is
/// named.
#[test]
fn files_outside_are_refused_alike_and_never_listed() {
    let root = temp_dir("outside");
    let inside = root.join("pkg");
    let outside = root.join("elsewhere");
    std::fs::create_dir_all(&inside).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::write(outside.join("secret-name.xacro"), format!("{HEAD}</robot>")).unwrap();
    let run = |body: String| {
        let top = inside.join("top.xacro");
        std::fs::write(&top, format!("{HEAD}{body}</robot>")).unwrap();
        armlab_urdf::xacro::expand_file(&top, &SearchPath::new(), &XacroOptions::default())
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    let exists = outside.join("secret-name.xacro").display().to_string();
    let missing = outside.join("nonexistent.xacro").display().to_string();
    let words = |e: String, name: &str| e.replace(name, "NAME");
    for optional in ["", " optional=\"true\""] {
        let a = run(format!("<xacro:include filename=\"{exists}\"{optional}/>")).unwrap_err();
        let b = run(format!("<xacro:include filename=\"{missing}\"{optional}/>")).unwrap_err();
        assert!(a.contains("outside the directories"), "{a}");
        assert_eq!(words(a, &exists), words(b, &missing));
    }
    // An optional include of a missing file inside is skipped.
    run("<xacro:include filename=\"gone.xacro\" optional=\"true\"/>".into()).unwrap();
    // A glob in a folder outside: refused, and no file found there is named.
    let glob = format!("{}/*.xacro", outside.display());
    let e = run(format!("<xacro:include filename=\"{glob}\"/>")).unwrap_err();
    assert!(e.contains("outside the directories"), "{e}");
    assert!(!e.contains("secret-name"), "{e}");
    // load_yaml alike.
    std::fs::write(outside.join("s.yaml"), "a: 1\n").unwrap();
    let y = outside.join("s.yaml").display().to_string();
    let n = outside.join("n.yaml").display().to_string();
    let a = run(format!("<link name=\"${{load_yaml('{y}')}}\"/>")).unwrap_err();
    let b = run(format!("<link name=\"${{load_yaml('{n}')}}\"/>")).unwrap_err();
    assert!(a.contains("outside the directories"), "{a}");
    assert_eq!(words(a, &y), words(b, &n));
    let _ = std::fs::remove_dir_all(&root);
}

/// The usual xacro mesh forms, `$(find pkg)/meshes/x.stl` and `file://$(find pkg)/..`, resolve
/// inside the package named with `--package` (they were refused as not on the search path, so
/// the mesh was silently not drawn); a mesh outside every allowed folder is still refused.
#[test]
fn find_and_file_mesh_names_resolve_inside_allowed_packages() {
    let root = temp_dir("meshes");
    let pkg = root.join("my_arm");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    let other = root.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(pkg.join("meshes/x.stl"), "solid x\nendsolid x\n").unwrap();
    std::fs::write(other.join("y.stl"), "solid y\nendsolid y\n").unwrap();
    let link = |name: &str, mesh: &str| {
        format!("<link name=\"{name}\"><visual><geometry><mesh filename=\"{mesh}\"/></geometry></visual></link>")
    };
    let body = [
        link("a", "$(find my_arm)/meshes/x.stl"),
        link("b", "file://$(find my_arm)/meshes/x.stl"),
        link("c", &format!("{}/y.stl", other.display())),
    ]
    .join("");
    let joints = "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"j2\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>";
    let file = pkg.join("urdf/arm.urdf.xacro");
    std::fs::write(&file, format!("{HEAD}{body}{joints}</robot>")).unwrap();
    let mut search_path = SearchPath::new();
    search_path.add_package("my_arm", &pkg);
    let opts = ImportOptions {
        search_path,
        ..ImportOptions::default()
    };
    let imp = import_xacro_file(&file, &opts, &XacroOptions::default()).unwrap();
    let not_found: Vec<String> = imp
        .warnings
        .iter()
        .map(|w| w.message.clone())
        .filter(|m| m.contains("not found on the search path"))
        .collect();
    // Only the mesh outside (link c) is refused.
    assert_eq!(not_found.len(), 1, "{not_found:?}");
    assert!(not_found[0].contains("y.stl"), "{not_found:?}");
    let _ = std::fs::remove_dir_all(&root);
}

/// Text split by comments is merged once: 40,000 lines of `xxx<!---->` (42 s when every piece
/// re-copied the text before it) give one text of 120,000 x's and 40,000 line breaks.
#[test]
fn text_split_by_comments_is_merged_once() {
    let body = format!("<link name=\"l\"/><a>{}</a>", "xxx<!---->\n".repeat(40_000));
    let out = expand_on_small_stack(body).unwrap();
    assert_eq!(out.matches('x').count(), 120_000);
}

/// A URDF of 20,000 nested elements is refused by the importer's depth scan, as the same file
/// as xacro is (the xacro reader converted it recursively before the check).
#[test]
fn deep_urdf_and_deep_xacro_are_refused_alike() {
    let deep = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(20_000),
        "</a>".repeat(20_000)
    );
    let e = import_str(&deep, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e.kind(), ErrorKind::Limit { .. }), "{e}");
    let e = expand_on_small_stack(format!("{}{}", "<a>".repeat(20_000), "</a>".repeat(20_000)))
        .unwrap_err();
    assert!(e.contains("element nesting depth"), "{e}");
    let _ = XacroErrorKind::Invalid(String::new());
}

/// A 30,000-link chain on one line imports as URDF and as xacro (32 s before, counting
/// characters from the line's start for every position; the work per position is now bounded,
/// see `pos.rs`'s counting test, and the time is in `benches/import.rs`, `one-line`), with every
/// joint and positions still right: the last joint's column is its byte offset plus one (ASCII).
#[test]
fn a_one_line_chain_of_30000_links_imports() {
    let n = 30_000;
    let mut s = String::from(
        "<robot name=\"c\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><link name=\"l0\"/>",
    );
    for i in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1
        ));
    }
    s.push_str("</robot>");
    let urdf = import_str(&s, &ImportOptions::default()).unwrap();
    assert_eq!(urdf.tree.compile().unwrap().config_joint_names().len(), n);
    let xacro =
        armlab_urdf::import_xacro_str(&s, &ImportOptions::default(), &XacroOptions::default())
            .unwrap();
    assert_eq!(xacro.tree.compile().unwrap().config_joint_names().len(), n);
    // An error at the end of the line is placed by its column (at the attribute concerned).
    let bad = s.replace("</robot>", "<joint name=\"bad\" type=\"nope\"/></robot>");
    let e = import_str(&bad, &ImportOptions::default()).unwrap_err();
    assert_eq!(e.line(), 1);
    assert_eq!(e.column() as usize, bad.find("type=\"nope\"").unwrap() + 1);
}
