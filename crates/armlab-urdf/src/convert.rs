//! The description to armlab's [`RigidBodyTree`].
//!
//! | URDF | armlab |
//! |---|---|
//! | root link | the tree's base (its visuals become `base_visuals`, its collision elements `base_collisions`; its inertial is dropped with a warning, as the base has no mass) |
//! | other link | a [`RigidBody`] named after the link |
//! | joint `origin` | `JointToParent = pose_from_xyz_rpy(xyz, rpy)`, `ChildToJoint = I` |
//! | `revolute` / `prismatic` | the same type; an absent `lower`/`upper` is `-inf`/`+inf` (never 0), with a warning |
//! | `continuous` | revolute with limits `[-inf, inf]` |
//! | `fixed` | fixed |
//! | `floating`, `planar` | refused ([`ErrorKind::UnsupportedJointType`]) |
//! | `axis` | normalised; URDF's default `1 0 0` when absent |
//! | `limit velocity/effort` | `max_velocity` / `max_effort` |
//! | `mimic` | [`armlab::Mimic`] (multiplier 1, offset 0 by default) |
//! | `inertial` | mass, centre of mass and the inertia shifted to the body origin ([`RigidBody::set_inertial_about_com`]); a negative mass is an error, an inertia that is not positive semi-definite a warning ([`armlab::tree::inertia_is_physical`]; kept as written, as Pinocchio does) |
//! | no `inertial` | mass 0, inertia 0 |
//! | `visual`, `collision`, `material` | [`Geometry`], [`Shape`], [`Material`]; named materials resolved; mesh paths resolved through the [`SearchPath`] |

use crate::desc::{GeometryDesc, JointKind, Link, MaterialDesc, Robot, Visual};
use crate::error::{ErrorKind, Result, UrdfError, Warning};
use crate::resolve::SearchPath;
use crate::validate::Topology;
use armlab::spatial::{pose_from_xyz_rpy, rpy2rotm};
use armlab::{Geometry, Joint, JointType, Material, Mimic, RigidBody, RigidBodyTree, Shape};
use std::collections::HashMap;

fn core(file: &str, pos: crate::error::Pos, element: &str, e: armlab::Error) -> UrdfError {
    UrdfError::new(file, pos, element, ErrorKind::Core(e.to_string()))
}

fn geometry(
    v: &Visual,
    materials: &HashMap<&str, &MaterialDesc>,
    search: &SearchPath,
    warnings: &mut Vec<Warning>,
    element: &str,
) -> Geometry {
    let shape = match &v.geometry {
        GeometryDesc::Box { size } => Shape::Box { size: *size },
        GeometryDesc::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        GeometryDesc::Sphere { radius } => Shape::Sphere { radius: *radius },
        GeometryDesc::Mesh { filename, scale } => {
            // The file policy is resolve.rs's; a compiled-in mesh needs no file.
            let resolved = match search.resolve_checked(filename) {
                Ok(p) => Some(p),
                Err(_) if crate::builtin_meshes::builtin_mesh(filename).is_some() => None,
                Err(refusal) => {
                    warnings.push(Warning {
                        file: None,
                        pos: v.pos,
                        element: element.into(),
                        message: refusal.to_string(),
                    });
                    None
                }
            };
            Shape::Mesh {
                filename: filename.clone(),
                resolved,
                scale: scale.unwrap_or([1.0; 3]),
            }
        }
    };
    let material = v.material.as_ref().map(|m| {
        let mut out = Material {
            name: m.name.clone(),
            rgba: m.rgba,
            texture: m.texture.clone(),
        };
        if out.rgba.is_none() && out.texture.is_none() && !m.name.is_empty() {
            match materials.get(m.name.as_str()) {
                Some(g) => {
                    out.rgba = g.rgba;
                    out.texture = g.texture.clone();
                }
                None => warnings.push(Warning {
                    file: None,
                    pos: m.pos,
                    element: "material".into(),
                    message: format!("material '{}' is not defined at the top level", m.name),
                }),
            }
        }
        out
    });
    Geometry {
        name: v.name.clone(),
        shape,
        origin: pose_from_xyz_rpy(v.origin.xyz, v.origin.rpy),
        material,
    }
}

fn add_geometry(
    file: &str,
    link: &Link,
    body: &mut RigidBody,
    materials: &HashMap<&str, &MaterialDesc>,
    search: &SearchPath,
    warnings: &mut Vec<Warning>,
) -> Result<()> {
    for v in &link.visuals {
        let g = geometry(v, materials, search, warnings, "visual");
        body.add_visual(g)
            .map_err(|e| core(file, v.pos, "visual", e))?;
    }
    for v in &link.collisions {
        let g = geometry(v, materials, search, warnings, "collision");
        body.add_collision(g)
            .map_err(|e| core(file, v.pos, "collision", e))?;
    }
    Ok(())
}

/// Converts a validated description into a tree, appending warnings.
pub fn to_tree(
    robot: &Robot,
    topo: &Topology,
    file: &str,
    search: &SearchPath,
    warnings: &mut Vec<Warning>,
) -> Result<RigidBodyTree> {
    let materials: HashMap<&str, &MaterialDesc> = robot
        .materials
        .iter()
        .map(|m| (m.name.as_str(), m))
        .collect();
    let root = &robot.links[topo.root];
    let mut tree =
        RigidBodyTree::new(root.name.clone()).map_err(|e| core(file, root.pos, "link", e))?;
    if let Some(i) = &root.inertial {
        if i.mass != 0.0 || i.inertia.iter().any(|v| *v != 0.0) {
            warnings.push(Warning {
                file: None,
                pos: i.pos,
                element: "inertial".into(),
                message: format!(
                    "the inertial of root link '{}' is not kept: it becomes the base, which has no mass",
                    root.name
                ),
            });
        }
    }
    {
        let mut scratch =
            RigidBody::new(root.name.clone()).map_err(|e| core(file, root.pos, "link", e))?;
        add_geometry(file, root, &mut scratch, &materials, search, warnings)?;
        tree.base_visuals = scratch.visuals;
        tree.base_collisions = scratch.collisions;
    }
    let by_name: HashMap<&str, usize> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    for &ji in &topo.order {
        let jd = &robot.joints[ji];
        let (p, c) = topo.joint_links[ji];
        let link = &robot.links[c];
        let jerr = |e: armlab::Error| core(file, jd.pos, "joint", e);
        let ty = match jd.kind {
            JointKind::Revolute | JointKind::Continuous => JointType::Revolute,
            JointKind::Prismatic => JointType::Prismatic,
            JointKind::Fixed => JointType::Fixed,
            JointKind::Floating | JointKind::Planar => {
                return Err(UrdfError::new(
                    file,
                    jd.pos,
                    "joint",
                    ErrorKind::UnsupportedJointType {
                        joint: jd.name.clone(),
                        kind: jd.kind.name().into(),
                    },
                ))
            }
        };
        let mut j = Joint::new(jd.name.clone(), ty).map_err(jerr)?;
        j.set_transforms(
            pose_from_xyz_rpy(jd.origin.xyz, jd.origin.rpy),
            armlab::spatial::Pose::identity(),
        );
        if ty != JointType::Fixed {
            j.set_axis(jd.axis_or_default()).map_err(jerr)?;
            let (lo, hi) = match (jd.kind, &jd.limit) {
                (JointKind::Continuous, _) => (f64::NEG_INFINITY, f64::INFINITY),
                (_, None) => {
                    warnings.push(Warning {
                        file: None,
                        pos: jd.pos,
                        element: "joint".into(),
                        message: format!(
                            "{} joint '{}' has no <limit>: imported as unbounded",
                            jd.kind.name(),
                            jd.name
                        ),
                    });
                    (f64::NEG_INFINITY, f64::INFINITY)
                }
                (_, Some(l)) => {
                    let missing: Vec<&str> = [("lower", l.lower), ("upper", l.upper)]
                        .iter()
                        .filter(|(_, v)| v.is_none())
                        .map(|(n, _)| *n)
                        .collect();
                    if !missing.is_empty() {
                        warnings.push(Warning {
                            file: None,
                            pos: l.pos,
                            element: "limit".into(),
                            message: format!(
                                "joint '{}' <limit> has no {}: that side is unbounded (not 0)",
                                jd.name,
                                missing.join(" or ")
                            ),
                        });
                    }
                    (
                        l.lower.unwrap_or(f64::NEG_INFINITY),
                        l.upper.unwrap_or(f64::INFINITY),
                    )
                }
            };
            j.set_position_limits(lo, hi).map_err(jerr)?;
            if let Some(l) = &jd.limit {
                j.max_velocity = l.velocity;
                j.max_effort = l.effort;
            }
        }
        if let Some(m) = &jd.mimic {
            let bad = |reason: &'static str| {
                UrdfError::new(
                    file,
                    m.pos,
                    "mimic",
                    ErrorKind::BadMimic {
                        joint: jd.name.clone(),
                        target: m.joint.clone(),
                        reason,
                    },
                )
            };
            let Some(&ti) = by_name.get(m.joint.as_str()) else {
                return Err(bad("is not defined"));
            };
            let t = &robot.joints[ti];
            if ti == ji {
                return Err(bad("is itself"));
            }
            if !matches!(
                t.kind,
                JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
            ) {
                return Err(bad(
                    "does not move (a mimic must follow a revolute, continuous or prismatic joint)",
                ));
            }
            if t.mimic.is_some() {
                return Err(bad(
                    "is itself a mimic joint (chains of mimic joints are not supported)",
                ));
            }
            if ty == JointType::Fixed {
                warnings.push(Warning {
                    file: None,
                    pos: m.pos,
                    element: "mimic".into(),
                    message: format!("fixed joint '{}' has a <mimic>; it is ignored", jd.name),
                });
            } else {
                j.set_mimic(Some(Mimic {
                    joint: m.joint.clone(),
                    multiplier: m.multiplier.unwrap_or(1.0),
                    offset: m.offset.unwrap_or(0.0),
                }))
                .map_err(|e| core(file, m.pos, "mimic", e))?;
            }
        }
        let mut body =
            RigidBody::new(link.name.clone()).map_err(|e| core(file, link.pos, "link", e))?;
        match &link.inertial {
            None => {
                body.set_mass(0.0)
                    .map_err(|e| core(file, link.pos, "link", e))?;
                body.set_inertia([0.0; 6])
                    .map_err(|e| core(file, link.pos, "link", e))?;
            }
            Some(i) => {
                let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
                body.set_inertial_about_com(
                    i.mass,
                    i.origin.xyz,
                    &rpy2rotm(i.origin.rpy),
                    [ixx, iyy, izz, iyz, ixz, ixy],
                )
                .map_err(|e| core(file, i.pos, "inertial", e))?;
                let i_com = [ixx, iyy, izz, iyz, ixz, ixy];
                if !armlab::tree::inertia_is_physical(&i_com) {
                    warnings.push(Warning {
                        file: None,
                        pos: i.pos,
                        element: "inertial".into(),
                        message: format!(
                            "link '{}': the inertia {} is not positive semi-definite (a negative moment, or products larger than the moments allow); kept as written",
                            link.name,
                            armlab::error::ShortList(&[ixx, ixy, ixz, iyy, iyz, izz])
                        ),
                    });
                }
            }
        }
        add_geometry(file, link, &mut body, &materials, search, warnings)?;
        body.set_joint(j);
        let parent = &robot.links[p].name;
        tree.add_body(body, parent)
            .map_err(|e| core(file, jd.pos, "joint", e))?;
    }
    Ok(tree)
}
