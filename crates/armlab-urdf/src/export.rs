//! A tree back to URDF (the toolbox's `exportrobot`).
//!
//! Revolute joints with both limits infinite are written `continuous`; a single infinite bound is
//! left out (the importer reads an absent bound as unbounded). Inertia is written about the
//! centre of mass with `rpy = 0` ([`RigidBody::inertia_about_com`]). Numbers use Rust's shortest
//! round-trip formatting, so an import of the export gives back the same `f64`s (rotations up to
//! the rounding of the rpy conversion, ~1e-16).
//!
//! URDF places a child link's frame at its joint frame, so a joint whose `ChildToJoint` is not the
//! identity (a DH-built tree) is written as the moving joint into an extra massless link
//! `<body>_joint_frame`, then a fixed joint `<joint>_child_to_joint` carrying `ChildToJoint` into
//! the body. A home position other than 0 has no URDF form and is reported as a warning.

use armlab::spatial::{rotm2rpy, Pose};
use armlab::{Geometry, JointType, RigidBody, RigidBodyTree, Shape};
use std::fmt::Write;

/// The text of an export and what it could not express.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// The URDF document.
    pub urdf: String,
    /// Things URDF cannot say (home positions, extra links written for `ChildToJoint`).
    pub warnings: Vec<String>,
}

fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            // XML normalises these to spaces inside attribute values unless escaped.
            '\n' => o.push_str("&#10;"),
            '\r' => o.push_str("&#13;"),
            '\t' => o.push_str("&#9;"),
            c => o.push(c),
        }
    }
    o
}

fn nums(v: &[f64]) -> String {
    v.iter()
        .map(|x| {
            if *x == 0.0 {
                "0".to_string()
            } else {
                format!("{x}")
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn origin(out: &mut String, indent: &str, p: &Pose) {
    if *p == Pose::identity() {
        return;
    }
    let t = p.translation.vector;
    let rpy = rotm2rpy(p.rotation.matrix());
    let _ = writeln!(
        out,
        "{indent}<origin xyz=\"{}\" rpy=\"{}\"/>",
        nums(&[t.x, t.y, t.z]),
        nums(&rpy)
    );
}

fn geometry(out: &mut String, tag: &str, g: &Geometry, with_material: bool) {
    match &g.name {
        Some(n) => {
            let _ = writeln!(out, "    <{tag} name=\"{}\">", esc(n));
        }
        None => {
            let _ = writeln!(out, "    <{tag}>");
        }
    }
    origin(out, "      ", &g.origin);
    out.push_str("      <geometry>\n");
    let _ = match &g.shape {
        Shape::Box { size } => writeln!(out, "        <box size=\"{}\"/>", nums(size)),
        Shape::Cylinder { radius, length } => writeln!(
            out,
            "        <cylinder radius=\"{}\" length=\"{}\"/>",
            nums(&[*radius]),
            nums(&[*length])
        ),
        Shape::Sphere { radius } => {
            writeln!(out, "        <sphere radius=\"{}\"/>", nums(&[*radius]))
        }
        Shape::Mesh {
            filename, scale, ..
        } => {
            if *scale == [1.0; 3] {
                writeln!(out, "        <mesh filename=\"{}\"/>", esc(filename))
            } else {
                writeln!(
                    out,
                    "        <mesh filename=\"{}\" scale=\"{}\"/>",
                    esc(filename),
                    nums(scale)
                )
            }
        }
    };
    out.push_str("      </geometry>\n");
    if let (true, Some(m)) = (with_material, &g.material) {
        let _ = writeln!(out, "      <material name=\"{}\">", esc(&m.name));
        if let Some(c) = m.rgba {
            let _ = writeln!(out, "        <color rgba=\"{}\"/>", nums(&c));
        }
        if let Some(t) = &m.texture {
            let _ = writeln!(out, "        <texture filename=\"{}\"/>", esc(t));
        }
        out.push_str("      </material>\n");
    }
    let _ = writeln!(out, "    </{tag}>");
}

/// Writes one `<link>`: `body`'s inertial (none for the base), then `visuals` and `collisions`
/// (a body's own, or the tree's `base_visuals` and `base_collisions` for the root link).
fn link(
    out_doc: &mut String,
    name: &str,
    body: Option<&RigidBody>,
    visuals: &[Geometry],
    collisions: &[Geometry],
) {
    let mut inner = String::new();
    link_inner(&mut inner, body, visuals, collisions);
    if inner.is_empty() {
        let _ = writeln!(out_doc, "  <link name=\"{}\"/>", esc(name));
    } else {
        let _ = writeln!(out_doc, "  <link name=\"{}\">", esc(name));
        out_doc.push_str(&inner);
        out_doc.push_str("  </link>\n");
    }
}

fn link_inner(
    out: &mut String,
    body: Option<&RigidBody>,
    visuals: &[Geometry],
    collisions: &[Geometry],
) {
    if let Some(b) = body {
        let has_inertia = b.mass() != 0.0
            || b.inertia().iter().any(|v| *v != 0.0)
            || b.center_of_mass() != nalgebra::Vector3::zeros();
        if has_inertia {
            let c = b.center_of_mass();
            let [xx, yy, zz, yz, xz, xy] = b.inertia_about_com();
            out.push_str("    <inertial>\n");
            if c != nalgebra::Vector3::zeros() {
                let _ = writeln!(out, "      <origin xyz=\"{}\"/>", nums(&[c.x, c.y, c.z]));
            }
            let _ = writeln!(out, "      <mass value=\"{}\"/>", nums(&[b.mass()]));
            let _ = writeln!(
                out,
                "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
                nums(&[xx]),
                nums(&[xy]),
                nums(&[xz]),
                nums(&[yy]),
                nums(&[yz]),
                nums(&[zz])
            );
            out.push_str("    </inertial>\n");
        }
    }
    for g in visuals {
        geometry(out, "visual", g, true);
    }
    for g in collisions {
        geometry(out, "collision", g, false);
    }
}

/// Writes `tree` as a URDF document named `robot_name`.
pub fn to_urdf_string(tree: &RigidBodyTree, robot_name: &str) -> Exported {
    let mut out = String::new();
    let mut warnings = Vec::new();
    out.push_str("<?xml version=\"1.0\"?>\n");
    let _ = writeln!(out, "<robot name=\"{}\">", esc(robot_name));
    link(
        &mut out,
        tree.base_name(),
        None,
        &tree.base_visuals,
        &tree.base_collisions,
    );
    for (i, b) in tree.bodies().iter().enumerate() {
        let j = b.joint();
        let parent = tree.parent_name(i);
        let split = *j.child_to_joint() != Pose::identity();
        let moved_link = if split {
            let l = format!("{}_joint_frame", b.name());
            warnings.push(format!(
                "joint '{}' has a ChildToJoint transform, which URDF cannot express: written as an extra link '{l}' and a fixed joint '{}_child_to_joint'",
                j.name(),
                j.name()
            ));
            l
        } else {
            b.name().to_string()
        };
        if j.home_position() != 0.0 {
            warnings.push(format!(
                "joint '{}' home position {} has no URDF form and is not written",
                j.name(),
                j.home_position()
            ));
        }
        let [lo, hi] = j.position_limits();
        let ty = match j.joint_type() {
            JointType::Fixed => "fixed",
            JointType::Revolute if lo == f64::NEG_INFINITY && hi == f64::INFINITY => "continuous",
            JointType::Revolute => "revolute",
            JointType::Prismatic => "prismatic",
        };
        if split {
            link(&mut out, &moved_link, None, &[], &[]);
        }
        let _ = writeln!(out, "  <joint name=\"{}\" type=\"{ty}\">", esc(j.name()));
        origin(&mut out, "    ", j.joint_to_parent());
        let _ = writeln!(out, "    <parent link=\"{}\"/>", esc(parent));
        let _ = writeln!(out, "    <child link=\"{}\"/>", esc(&moved_link));
        if let Some(a) = j.axis() {
            let _ = writeln!(out, "    <axis xyz=\"{}\"/>", nums(&[a.x, a.y, a.z]));
        }
        if j.joint_type() != JointType::Fixed {
            let mut attrs = String::new();
            if ty != "continuous" {
                if lo.is_finite() {
                    let _ = write!(attrs, " lower=\"{}\"", nums(&[lo]));
                }
                if hi.is_finite() {
                    let _ = write!(attrs, " upper=\"{}\"", nums(&[hi]));
                }
            }
            if let Some(e) = j.max_effort {
                let _ = write!(attrs, " effort=\"{}\"", nums(&[e]));
            }
            if let Some(v) = j.max_velocity {
                let _ = write!(attrs, " velocity=\"{}\"", nums(&[v]));
            }
            if !attrs.is_empty() {
                let _ = writeln!(out, "    <limit{attrs}/>");
            }
        }
        if let Some(m) = j.mimic() {
            let _ = writeln!(
                out,
                "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>",
                esc(&m.joint),
                nums(&[m.multiplier]),
                nums(&[m.offset])
            );
        }
        out.push_str("  </joint>\n");
        if split {
            let _ = writeln!(
                out,
                "  <joint name=\"{}_child_to_joint\" type=\"fixed\">",
                esc(j.name())
            );
            origin(&mut out, "    ", j.child_to_joint());
            let _ = writeln!(out, "    <parent link=\"{}\"/>", esc(&moved_link));
            let _ = writeln!(out, "    <child link=\"{}\"/>", esc(b.name()));
            out.push_str("  </joint>\n");
        }
        link(&mut out, b.name(), Some(b), &b.visuals, &b.collisions);
    }
    out.push_str("</robot>\n");
    Exported {
        urdf: out,
        warnings,
    }
}
