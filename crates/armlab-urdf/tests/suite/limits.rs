//! Input size and shape attacks on the importer (issue 18): each one is refused promptly with
//! one line naming the limit, instead of hanging, overflowing the stack or taking gigabytes.

use armlab_urdf::parse::{
    MAX_DEPTH, MAX_ENTITY_EXPANSION, MAX_NODES, MAX_SAME_WARNINGS, MAX_URDF_BYTES,
};
use armlab_urdf::{import_file, import_str, ErrorKind, ImportOptions};

fn opts() -> ImportOptions {
    ImportOptions::default()
}

fn limit_of(e: &armlab_urdf::UrdfError) -> u64 {
    match e.kind() {
        ErrorKind::Limit { limit, .. } => *limit,
        other => panic!("expected a limit error, got {other:?} ({e})"),
    }
}

#[test]
fn a_device_is_refused_without_reading_it() {
    let e = import_file("/dev/zero", &opts()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("not a regular file"), "{msg}");
    assert!(!msg.contains('\n'));
}

#[test]
fn an_oversize_file_is_refused_by_its_size() {
    let dir = std::env::temp_dir().join(format!("armlab-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.urdf");
    let f = std::fs::File::create(&path).unwrap();
    // Sparse: no disk is used, and the importer must not read it anyway.
    f.set_len(MAX_URDF_BYTES + 1).unwrap();
    drop(f);
    let e = import_file(&path, &opts()).unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(limit_of(&e), 64 * 1024 * 1024);
    assert!(
        e.to_string()
            .contains(&format!("{} bytes", MAX_URDF_BYTES + 1)),
        "{e}"
    );
}

#[test]
fn deep_nesting_is_refused_before_the_parser_recurses() {
    let head = "<robot name=\"r\">";
    let text = format!("{head}{}", "<a>".repeat(20_000));
    let e = import_str(&text, &opts()).unwrap_err();
    assert_eq!(limit_of(&e), 256);
    // <robot> is level 1, so the first <a> over the limit is the 256th: it starts after the
    // head and 255 earlier "<a>" (3 characters each); columns count from 1.
    assert_eq!(
        (e.line(), e.column() as usize),
        (1, head.len() + 255 * 3 + 1)
    );
    // Exactly at the limit the depth is fine (the file is refused later, for other reasons).
    let ok = format!(
        "{head}<gazebo>{}{}</gazebo><link name=\"l\"/></robot>",
        "<a>".repeat(MAX_DEPTH - 2),
        "</a>".repeat(MAX_DEPTH - 2)
    );
    import_str(&ok, &opts()).unwrap();
}

fn with_entity(value_len: usize, refs: usize) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [\n<!ENTITY big \"{}\">\n]>\n<robot name=\"r\"><link name=\"l\"/><gazebo>{}</gazebo></robot>",
        "x".repeat(value_len),
        "&big;".repeat(refs)
    )
}

#[test]
fn entity_expansion_is_bounded() {
    let e = import_str(&with_entity(100 * 1024, 6_000), &opts()).unwrap_err();
    assert_eq!(limit_of(&e), MAX_ENTITY_EXPANSION);
    // 100 KiB times 6,000.
    assert!(e.to_string().contains("614400000 bytes"), "{e}");
    assert_eq!(e.line(), 2, "reported at the DOCTYPE: {e}");
    // A small entity used a few times is fine and expands.
    let imp = import_str(
        "<!DOCTYPE robot [<!ENTITY n \"base\">]><robot name=\"r\"><link name=\"&n;\"/></robot>",
        &opts(),
    )
    .unwrap();
    assert_eq!(imp.robot.links[0].name, "base");
}

#[test]
fn billion_laughs_and_markup_in_entities_are_refused() {
    let mut dtd = String::from("<!ENTITY l0 \"lol\">");
    for i in 1..10 {
        dtd.push_str(&format!(
            "<!ENTITY l{i} \"{}\">",
            format!("&l{};", i - 1).repeat(10)
        ));
    }
    let text = format!("<!DOCTYPE robot [{dtd}]><robot name=\"r\"><link name=\"&l9;\"/></robot>");
    let e = import_str(&text, &opts()).unwrap_err();
    // 3 * 10^9 bytes.
    assert!(e.to_string().contains("3000000000 bytes"), "{e}");
    let text = "<!DOCTYPE robot [<!ENTITY e \"<a><a>\">]><robot name=\"r\">&e;</robot>";
    let e = import_str(text, &opts()).unwrap_err();
    assert!(e.to_string().contains("holds markup"), "{e}");
}

#[test]
fn too_many_nodes_are_refused() {
    // 3.4 million unknown elements: over the node limit long before they are all built.
    let text = format!(
        "<robot name=\"r\"><link name=\"l\"/>{}</robot>",
        "<x/>".repeat(3_400_000)
    );
    let e = import_str(&text, &opts()).unwrap_err();
    assert_eq!(limit_of(&e), u64::from(MAX_NODES));
}

#[test]
fn unknown_element_warnings_are_capped() {
    let text = format!(
        "<robot name=\"r\"><link name=\"l\"/>{}</robot>",
        "<x/>".repeat(150)
    );
    let imp = import_str(&text, &opts()).unwrap();
    assert_eq!(imp.warnings.len(), MAX_SAME_WARNINGS + 1);
    let last = imp.warnings.last().unwrap().to_string();
    assert!(last.contains("50 more unknown elements"), "{last}");
}

#[test]
fn truncated_xml_is_reported_where_it_ends() {
    // Cut inside a tag: line 3, after "  <jo" (5 characters).
    let e = import_str("<robot name=\"r\">\n  <link name=\"a\"/>\n  <jo", &opts()).unwrap_err();
    assert_eq!(e.line(), 3, "{e}");
    // Root never closed: the end of the text, line 3 column 1.
    let e = import_str("<robot name=\"r\">\n  <link name=\"a\"/>\n", &opts()).unwrap_err();
    assert_eq!((e.line(), e.column()), (3, 1), "{e}");
}

#[test]
fn non_utf8_files_give_the_byte_position() {
    let dir = std::env::temp_dir().join(format!("armlab-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.urdf");
    let mut bytes = b"<robot name=\"r\">\n  <link name=\"".to_vec();
    let at = bytes.len();
    bytes.extend_from_slice(b"\xff\"/>\n</robot>\n");
    std::fs::write(&path, &bytes).unwrap();
    let e = import_file(&path, &opts()).unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(e.kind(), &ErrorKind::NotUtf8(at));
    // Line 2; the invalid byte follows `  <link name="` (14 characters).
    assert_eq!((e.line(), e.column()), (2, 15));
    assert!(e.to_string().contains(&format!("byte offset {at}")), "{e}");
}
