//! Whole-robot checks on the description: unique names, known links, one parent per link, no
//! cycle, exactly one root. The result is the tree's topology.

use crate::desc::Robot;
use crate::error::{ErrorKind, Result, UrdfError};
use std::collections::HashMap;

/// The tree structure of a valid robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Index (into [`Robot::links`]) of the root link.
    pub root: usize,
    /// For each link, the index of the joint whose child it is (`None` for the root).
    pub parent_joint: Vec<Option<usize>>,
    /// For each joint, the indices of its parent and child links.
    pub joint_links: Vec<(usize, usize)>,
    /// Joint indices depth-first from the root, children in file order: every joint comes after
    /// the joint of its parent link.
    pub order: Vec<usize>,
}

/// Checks `robot` as a tree. Errors, in the order they are looked for: duplicate link names,
/// duplicate joint names, unknown parent or child links, a link with two parents, a cycle,
/// several roots, no links.
pub fn validate(robot: &Robot, file: &str) -> Result<Topology> {
    let mut links: HashMap<&str, usize> = HashMap::with_capacity(robot.links.len());
    for (i, l) in robot.links.iter().enumerate() {
        if let Some(&first) = links.get(l.name.as_str()) {
            return Err(UrdfError::new(
                file,
                l.pos,
                "link",
                ErrorKind::Duplicate {
                    what: "link",
                    name: l.name.clone(),
                    first_line: robot.links[first].pos.line,
                },
            ));
        }
        links.insert(&l.name, i);
    }
    let mut joints: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    for (i, j) in robot.joints.iter().enumerate() {
        if let Some(&first) = joints.get(j.name.as_str()) {
            return Err(UrdfError::new(
                file,
                j.pos,
                "joint",
                ErrorKind::Duplicate {
                    what: "joint",
                    name: j.name.clone(),
                    first_line: robot.joints[first].pos.line,
                },
            ));
        }
        joints.insert(&j.name, i);
    }
    if robot.links.is_empty() {
        return Err(UrdfError::new(file, robot.pos, "robot", ErrorKind::NoLinks));
    }
    let mut joint_links = Vec::with_capacity(robot.joints.len());
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let find = |name: &str, role: &'static str, pos| {
            links.get(name).copied().ok_or_else(|| {
                UrdfError::new(
                    file,
                    pos,
                    role,
                    ErrorKind::UnknownLink {
                        joint: j.name.clone(),
                        role,
                        link: name.to_string(),
                    },
                )
            })
        };
        let p = find(&j.parent, "parent", j.parent_pos)?;
        let c = find(&j.child, "child", j.child_pos)?;
        if let Some(first) = parent_joint[c] {
            let f = &robot.joints[first];
            return Err(UrdfError::new(
                file,
                j.child_pos,
                "child",
                ErrorKind::TwoParents {
                    link: j.child.clone(),
                    first: f.name.clone(),
                    first_line: f.pos.line,
                    second: j.name.clone(),
                },
            ));
        }
        parent_joint[c] = Some(ji);
        joint_links.push((p, c));
    }
    // Cycles: with at most one parent per link, walking up from any link either reaches a root
    // or comes back to a link already on the walk.
    let n = robot.links.len();
    let mut state = vec![0u8; n]; // 0 unseen, 1 on the current walk, 2 reaches a root
    for start in 0..n {
        let mut walk: Vec<usize> = Vec::new();
        let mut l = start;
        loop {
            match state[l] {
                2 => break,
                1 => {
                    // `l` is on this walk: the cycle is the walk from `l` on.
                    let k = walk.iter().position(|&x| x == l).expect("on walk");
                    let cyc = &walk[k..];
                    // Report at the joint of the cycle that comes first in the file.
                    let ji = cyc
                        .iter()
                        .filter_map(|&x| parent_joint[x])
                        .min()
                        .expect("every link of a cycle has a parent");
                    let names: Vec<String> = cyc
                        .iter()
                        .rev()
                        .map(|&x| format!("'{}'", robot.links[x].name))
                        .collect();
                    return Err(UrdfError::new(
                        file,
                        robot.joints[ji].pos,
                        "joint",
                        ErrorKind::Cycle(names.join(" -> ")),
                    ));
                }
                _ => {}
            }
            state[l] = 1;
            walk.push(l);
            match parent_joint[l] {
                None => break,
                Some(j) => l = joint_links[j].0,
            }
        }
        for x in walk {
            state[x] = 2;
        }
    }
    let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.len() > 1 {
        let names: Vec<String> = roots
            .iter()
            .map(|&r| {
                format!(
                    "'{}' (line {})",
                    robot.links[r].name, robot.links[r].pos.line
                )
            })
            .collect();
        return Err(UrdfError::new(
            file,
            robot.links[roots[1]].pos,
            "link",
            ErrorKind::SeveralRoots(names.join(", ")),
        ));
    }
    let root = roots[0];
    // Children of each link in joint file order, then an explicit-stack depth-first walk.
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (ji, &(p, _)) in joint_links.iter().enumerate() {
        kids[p].push(ji);
    }
    let mut order = Vec::with_capacity(robot.joints.len());
    let mut stack: Vec<usize> = kids[root].iter().rev().copied().collect();
    while let Some(j) = stack.pop() {
        order.push(j);
        stack.extend(kids[joint_links[j].1].iter().rev().copied());
    }
    debug_assert_eq!(order.len(), robot.joints.len());
    Ok(Topology {
        root,
        parent_joint,
        joint_links,
        order,
    })
}
