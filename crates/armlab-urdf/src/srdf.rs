//! SRDF (MoveIt's Semantic Robot Description Format): the faithful description of a `.srdf`
//! file, with positions.
//!
//! Read and kept: `<group>` (its `<joint>`, `<link>`, `<chain>` and nested `<group>` members),
//! `<group_state>`, `<end_effector>`, `<virtual_joint>`, `<disable_collisions>` and
//! `<enable_collisions>`. Other elements (`<passive_joint>`, `<link_sphere_approximation>`, ...)
//! are skipped with a [`Warning`](crate::Warning)-style note in [`Srdf::warnings`].
//!
//! Nothing is converted here: [`Srdf::check_links`] only checks that every link named by a
//! collision entry exists in a robot; `armlab-collision` turns `disable_collisions` into its
//! allowed-collision bitset.
//!
//! | limit | value | where |
//! |---|---|---|
//! | file size | [`MAX_SRDF_BYTES`] (16 MiB) | [`read_srdf`], regular files only ([`crate::read_bounded`]) |
//! | XML nodes | [`MAX_SRDF_NODES`] (1,000,000) | by the XML parser |
//! | DTDs | refused | by the XML parser |
//!
//! ```
//! let s = armlab_urdf::srdf::parse_srdf(r#"<robot name="r">
//!   <group name="arm"><chain base_link="a" tip_link="c"/></group>
//!   <disable_collisions link1="a" link2="b" reason="Adjacent"/>
//! </robot>"#, "<string>").unwrap();
//! assert_eq!(s.disable_collisions[0].link2, "b");
//! assert_eq!(s.groups[0].chains, vec![("a".to_string(), "c".to_string())]);
//! ```

use crate::error::Pos;
use roxmltree::{Document, Node, ParsingOptions};
use std::path::Path;

/// The largest SRDF file [`read_srdf`] reads: 16 MiB.
pub const MAX_SRDF_BYTES: u64 = 16 << 20;
/// The most XML nodes an SRDF document may have.
pub const MAX_SRDF_NODES: u32 = 1_000_000;

/// An SRDF that could not be read, naming the file and (where there is one) the line and
/// column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{pos}: {message}")]
pub struct SrdfError {
    /// The file (or `<string>`).
    pub file: String,
    /// Line and column (1-based; 0:0 when the error concerns the whole file).
    pub pos: Pos,
    /// What is wrong.
    pub message: String,
}

/// A `<disable_collisions>` or `<enable_collisions>` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionPair {
    /// `link1`.
    pub link1: String,
    /// `link2`.
    pub link2: String,
    /// `reason` (for example `Adjacent`, `Never`, `Default`), empty when absent.
    pub reason: String,
    /// Position of the element.
    pub pos: Pos,
}

/// A `<group>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Group {
    /// Name.
    pub name: String,
    /// `<joint name>` members.
    pub joints: Vec<String>,
    /// `<link name>` members.
    pub links: Vec<String>,
    /// `<chain base_link tip_link>` members as `(base, tip)`.
    pub chains: Vec<(String, String)>,
    /// Nested `<group name>` references.
    pub subgroups: Vec<String>,
    /// Position of the element.
    pub pos: Pos,
}

/// A `<group_state>`: named joint values for a group.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroupState {
    /// Name.
    pub name: String,
    /// The group.
    pub group: String,
    /// `(joint, value)` pairs as written.
    pub values: Vec<(String, f64)>,
    /// Position of the element.
    pub pos: Pos,
}

/// An `<end_effector>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EndEffector {
    /// Name.
    pub name: String,
    /// `parent_link`.
    pub parent_link: String,
    /// `group`.
    pub group: String,
    /// `parent_group`, if given.
    pub parent_group: Option<String>,
    /// Position of the element.
    pub pos: Pos,
}

/// A `<virtual_joint>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VirtualJoint {
    /// Name.
    pub name: String,
    /// `type` (`fixed`, `floating`, `planar`).
    pub kind: String,
    /// `parent_frame`.
    pub parent_frame: String,
    /// `child_link`.
    pub child_link: String,
    /// Position of the element.
    pub pos: Pos,
}

/// A whole SRDF document, as written.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Srdf {
    /// The file it came from (or `<string>`).
    pub file: String,
    /// The `<robot name>`.
    pub robot_name: String,
    /// Groups in file order.
    pub groups: Vec<Group>,
    /// Group states in file order.
    pub group_states: Vec<GroupState>,
    /// End effectors in file order.
    pub end_effectors: Vec<EndEffector>,
    /// Virtual joints in file order.
    pub virtual_joints: Vec<VirtualJoint>,
    /// `<disable_collisions>` entries in file order: pairs never checked.
    pub disable_collisions: Vec<CollisionPair>,
    /// `<enable_collisions>` entries in file order (they re-enable a pair a
    /// `disable_collisions` entry named).
    pub enable_collisions: Vec<CollisionPair>,
    /// Notes about skipped elements, each `LINE:COLUMN: text`.
    pub warnings: Vec<String>,
}

impl Srdf {
    /// The `disable_collisions` pairs less those an `enable_collisions` entry re-enables
    /// (either order of the two names), in file order.
    pub fn allowed_collision_pairs(&self) -> Vec<(&str, &str)> {
        let enabled = |a: &str, b: &str| {
            self.enable_collisions
                .iter()
                .any(|e| (e.link1 == a && e.link2 == b) || (e.link1 == b && e.link2 == a))
        };
        self.disable_collisions
            .iter()
            .filter(|p| !enabled(&p.link1, &p.link2))
            .map(|p| (p.link1.as_str(), p.link2.as_str()))
            .collect()
    }

    /// Checks that every link a collision entry names is one of `links`; the error names the
    /// first unknown link and its entry's line and column.
    pub fn check_links<'a>(
        &self,
        links: impl IntoIterator<Item = &'a str>,
    ) -> Result<(), SrdfError> {
        let known: std::collections::HashSet<&str> = links.into_iter().collect();
        for (what, list) in [
            ("disable_collisions", &self.disable_collisions),
            ("enable_collisions", &self.enable_collisions),
        ] {
            for p in list {
                for l in [&p.link1, &p.link2] {
                    if !known.contains(l.as_str()) {
                        return Err(SrdfError {
                            file: self.file.clone(),
                            pos: p.pos,
                            message: format!(
                                "<{what}> names link '{l}', which the robot does not have"
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

/// Reads an SRDF file (at most [`MAX_SRDF_BYTES`], regular files only).
pub fn read_srdf(path: &Path) -> Result<Srdf, SrdfError> {
    let file = path.display().to_string();
    let whole = |message: String| SrdfError {
        file: file.clone(),
        pos: Pos::default(),
        message,
    };
    // The one bounded reader (regular files only, size first, UTF-8 checked).
    let text =
        armlab_io::read_bounded_text(path, MAX_SRDF_BYTES).map_err(|e| whole(e.to_string()))?;
    parse_srdf(&text, &file)
}

/// Parses SRDF text; `file` names it in errors.
pub fn parse_srdf(text: &str, file: &str) -> Result<Srdf, SrdfError> {
    let opts = ParsingOptions {
        allow_dtd: false,
        nodes_limit: MAX_SRDF_NODES,
    };
    let doc = Document::parse_with_options(text, opts).map_err(|e| {
        let p = e.pos();
        SrdfError {
            file: file.into(),
            pos: Pos {
                line: p.row,
                column: p.col,
            },
            message: format!("not well-formed XML: {e}"),
        }
    })?;
    let pos = |n: Node| {
        let p = doc.text_pos_at(n.range().start);
        Pos {
            line: p.row,
            column: p.col,
        }
    };
    let err = |n: Node, message: String| SrdfError {
        file: file.into(),
        pos: pos(n),
        message,
    };
    let attr = |n: Node, a: &str| -> Result<String, SrdfError> {
        n.attribute(a).map(str::to_string).ok_or_else(|| {
            err(
                n,
                format!(
                    "<{}>: missing required attribute '{a}'",
                    n.tag_name().name()
                ),
            )
        })
    };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(err(
            root,
            format!(
                "the root element is <{}>, expected <robot>",
                root.tag_name().name()
            ),
        ));
    }
    let mut out = Srdf {
        file: file.into(),
        robot_name: root.attribute("name").unwrap_or_default().to_string(),
        ..Srdf::default()
    };
    for n in root.children().filter(Node::is_element) {
        match n.tag_name().name() {
            "group" => {
                let mut g = Group {
                    name: attr(n, "name")?,
                    pos: pos(n),
                    ..Group::default()
                };
                for m in n.children().filter(Node::is_element) {
                    match m.tag_name().name() {
                        "joint" => g.joints.push(attr(m, "name")?),
                        "link" => g.links.push(attr(m, "name")?),
                        "group" => g.subgroups.push(attr(m, "name")?),
                        "chain" => g.chains.push((attr(m, "base_link")?, attr(m, "tip_link")?)),
                        other => out.warnings.push(format!(
                            "{}: <{other}> inside <group> is not an SRDF group member; skipped",
                            pos(m)
                        )),
                    }
                }
                out.groups.push(g);
            }
            "group_state" => {
                let mut s = GroupState {
                    name: attr(n, "name")?,
                    group: attr(n, "group")?,
                    pos: pos(n),
                    ..GroupState::default()
                };
                for m in n.children().filter(|m| m.has_tag_name("joint")) {
                    let text = attr(m, "value")?;
                    let v: f64 = text
                        .split_whitespace()
                        .next()
                        .and_then(|t| t.parse().ok())
                        .filter(|v: &f64| v.is_finite())
                        .ok_or_else(|| {
                            err(
                                m,
                                format!("<joint>: attribute 'value' = \"{text}\" is not a finite number"),
                            )
                        })?;
                    s.values.push((attr(m, "name")?, v));
                }
                out.group_states.push(s);
            }
            "end_effector" => out.end_effectors.push(EndEffector {
                name: attr(n, "name")?,
                parent_link: attr(n, "parent_link")?,
                group: attr(n, "group")?,
                parent_group: n.attribute("parent_group").map(str::to_string),
                pos: pos(n),
            }),
            "virtual_joint" => out.virtual_joints.push(VirtualJoint {
                name: attr(n, "name")?,
                kind: attr(n, "type")?,
                parent_frame: attr(n, "parent_frame")?,
                child_link: attr(n, "child_link")?,
                pos: pos(n),
            }),
            tag @ ("disable_collisions" | "enable_collisions") => {
                let p = CollisionPair {
                    link1: attr(n, "link1")?,
                    link2: attr(n, "link2")?,
                    reason: n.attribute("reason").unwrap_or_default().to_string(),
                    pos: pos(n),
                };
                if tag == "disable_collisions" {
                    out.disable_collisions.push(p);
                } else {
                    out.enable_collisions.push(p);
                }
            }
            other => out.warnings.push(format!(
                "{}: <{other}> is not read (armlab keeps groups, group states, end effectors, virtual joints and collision entries)",
                pos(n)
            )),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_every_kept_element() {
        let s = parse_srdf(
            r#"<?xml version="1.0"?>
<robot name="r">
  <virtual_joint name="v" type="fixed" parent_frame="world" child_link="a"/>
  <group name="arm"><joint name="j1"/><link name="b"/><group name="g"/></group>
  <group_state name="home" group="arm"><joint name="j1" value="0.5"/></group_state>
  <end_effector name="ee" parent_link="c" group="hand" parent_group="arm"/>
  <disable_collisions link1="a" link2="b" reason="Adjacent"/>
  <disable_collisions link1="b" link2="c"/>
  <enable_collisions link1="c" link2="b"/>
  <passive_joint name="p"/>
</robot>"#,
            "x.srdf",
        )
        .unwrap();
        assert_eq!(s.robot_name, "r");
        assert_eq!(s.virtual_joints[0].child_link, "a");
        assert_eq!(s.groups[0].joints, ["j1"]);
        assert_eq!(s.groups[0].links, ["b"]);
        assert_eq!(s.groups[0].subgroups, ["g"]);
        assert_eq!(s.group_states[0].values, [("j1".to_string(), 0.5)]);
        assert_eq!(s.end_effectors[0].parent_group.as_deref(), Some("arm"));
        assert_eq!(s.disable_collisions[0].reason, "Adjacent");
        assert_eq!(s.disable_collisions[0].pos, Pos { line: 7, column: 3 });
        // The b-c pair is re-enabled (names in the other order).
        assert_eq!(s.allowed_collision_pairs(), [("a", "b")]);
        assert_eq!(s.warnings.len(), 1);
        assert!(s.warnings[0].starts_with("10:3:"));
    }

    #[test]
    fn errors_name_file_line_and_what() {
        let e = parse_srdf(
            "<robot name=\"r\">\n  <disable_collisions link1=\"a\"/>\n</robot>",
            "x.srdf",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.srdf:2:3: <disable_collisions>: missing required attribute 'link2'"
        );
        let e = parse_srdf("<robot><a></robot>", "x.srdf").unwrap_err();
        assert!(e.message.starts_with("not well-formed XML"), "{e}");
        let e = parse_srdf("<model/>", "x.srdf").unwrap_err();
        assert!(e.message.contains("expected <robot>"), "{e}");
        let s = parse_srdf(
            "<robot>\n<disable_collisions link1=\"a\" link2=\"zz\"/></robot>",
            "y.srdf",
        )
        .unwrap();
        let e = s.check_links(["a", "b"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "y.srdf:2:1: <disable_collisions> names link 'zz', which the robot does not have"
        );
        assert!(s.check_links(["a", "zz"]).is_ok());
        // A DTD is refused (no entity expansion).
        assert!(parse_srdf("<!DOCTYPE r [<!ENTITY x \"y\">]><robot/>", "z").is_err());
    }

    #[test]
    fn file_policy() {
        let dir = std::env::temp_dir().join(format!("armlab-srdf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A directory is not a regular file.
        let e = read_srdf(&dir).unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e}");
        let f = dir.join("a.srdf");
        std::fs::write(&f, "<robot name=\"q\"/>").unwrap();
        assert_eq!(read_srdf(&f).unwrap().robot_name, "q");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
