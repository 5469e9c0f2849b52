//! The toolbox's `rigidBodyTree`.

use super::body::{Geometry, RigidBody};
use crate::error::{join_names, Error, Result};
use nalgebra::Vector3;
use std::fmt;

/// A tree of rigid bodies under a base (the toolbox's `rigidBodyTree`).
///
/// Bodies are kept in insertion order, which is always parents before children; the body index
/// of the toolbox (`1..=N`, base 0) is that order. Body and joint names are unique.
///
/// ```
/// use armlab::{Joint, JointType, RigidBody, RigidBodyTree};
/// use armlab::spatial::trvec2tform;
/// let mut tree = RigidBodyTree::new("base").unwrap();
/// let mut body = RigidBody::new("body1").unwrap();
/// let mut jnt = Joint::new("jnt1", JointType::Revolute).unwrap();
/// jnt.set_home_position(45f64.to_radians()).unwrap();
/// jnt.set_fixed_transform(&trvec2tform([0.25, 0.25, 0.0])).unwrap();
/// body.set_joint(jnt);
/// tree.add_body(body, "base").unwrap();
/// assert_eq!(tree.num_bodies(), 1);
/// println!("{}", tree.details());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBodyTree {
    base_name: String,
    /// Visual geometry attached to the base.
    pub base_visuals: Vec<Geometry>,
    /// Collision geometry attached to the base (the toolbox's `Base` carries collision
    /// geometry too; an imported URDF's root link puts its `<collision>` elements here).
    pub base_collisions: Vec<Geometry>,
    bodies: Vec<RigidBody>,
    /// Parent of each body: `None` is the base.
    parents: Vec<Option<usize>>,
    gravity: Vector3<f64>,
    /// Body and joint names to body indices, kept in step with `bodies` so that adding a body
    /// and finding one by name take constant time (building an n-body tree is linear in n).
    index: NameIndex,
}

/// Name lookups of a [`RigidBodyTree`].
#[derive(Debug, Clone, Default, PartialEq)]
struct NameIndex {
    bodies: std::collections::HashMap<String, usize>,
    joints: std::collections::HashMap<String, usize>,
}

impl NameIndex {
    fn insert(&mut self, i: usize, body: &RigidBody) {
        self.bodies.insert(body.name().to_string(), i);
        self.joints.insert(body.joint().name().to_string(), i);
    }

    fn remove(&mut self, body: &RigidBody) {
        self.bodies.remove(body.name());
        self.joints.remove(body.joint().name());
    }

    fn of(bodies: &[RigidBody]) -> Self {
        let mut ix = NameIndex::default();
        for (i, b) in bodies.iter().enumerate() {
            ix.insert(i, b);
        }
        ix
    }
}

/// One row of [`RigidBodyTree::details`] (the toolbox's `showdetails`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DetailsRow {
    /// Body index, 1-based as in the toolbox.
    pub index: usize,
    /// Body name.
    pub body: String,
    /// Joint name.
    pub joint: String,
    /// Joint type name.
    pub joint_type: String,
    /// Parent body name (the base name for a root body).
    pub parent: String,
    /// Parent index (0 = base).
    pub parent_index: usize,
    /// Child body names with their indices.
    pub children: Vec<(String, usize)>,
}

/// The toolbox's `showdetails` table of a tree, from [`RigidBodyTree::details`]: one
/// [`DetailsRow`] per body in body order (index, body, joint, joint type, parent, children),
/// printable with `Display` in the toolbox's layout, and serialisable (the CLI's
/// `armlab details --json`).
///
/// ```
/// use armlab::tree::Details;
/// let tree = armlab::robots::mover6().unwrap();
/// let d: Details = tree.details();
/// assert_eq!(d.num_bodies, 6);
/// assert_eq!(d.rows[0].body, "link1");
/// assert_eq!(d.rows[0].parent_index, 0);
/// assert!(d.to_string().starts_with("Robot: (6 bodies)"));
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Details {
    /// Number of bodies (base excluded).
    pub num_bodies: usize,
    /// The rows, in body order.
    pub rows: Vec<DetailsRow>,
}

impl RigidBodyTree {
    /// An empty tree whose base is named `base_name` (the toolbox default is `"base"`),
    /// gravity `[0 0 0]`.
    pub fn new(base_name: impl Into<String>) -> Result<Self> {
        let base_name = base_name.into();
        if base_name.is_empty() {
            return Err(Error::EmptyName { what: "base" });
        }
        Ok(RigidBodyTree {
            base_name,
            base_visuals: Vec::new(),
            base_collisions: Vec::new(),
            bodies: Vec::new(),
            parents: Vec::new(),
            gravity: Vector3::zeros(),
            index: NameIndex::default(),
        })
    }

    /// The base's name.
    pub fn base_name(&self) -> &str {
        &self.base_name
    }

    /// Renames the base; the name must not collide with a body.
    pub fn set_base_name(&mut self, name: impl Into<String>) -> Result<()> {
        let name = name.into();
        if name.is_empty() {
            return Err(Error::EmptyName { what: "base" });
        }
        if self.index_of(&name).is_some() {
            return Err(Error::DuplicateBody(name));
        }
        self.base_name = name;
        Ok(())
    }

    /// Gravity in the base frame (m/s^2).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sets gravity.
    pub fn set_gravity(&mut self, g: [f64; 3]) -> Result<()> {
        if !g.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                what: "gravity".into(),
                value: g
                    .iter()
                    .copied()
                    .find(|v| !v.is_finite())
                    .unwrap_or(f64::NAN),
            });
        }
        self.gravity = Vector3::from(g);
        Ok(())
    }

    /// `NumBodies`: the number of bodies, base excluded.
    pub fn num_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// The bodies in order (parents before children).
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }

    /// The parent index of body `i` (`None` = base).
    pub fn parent_index(&self, i: usize) -> Option<usize> {
        self.parents[i]
    }

    /// The parent's name of body `i`.
    pub fn parent_name(&self, i: usize) -> &str {
        match self.parents[i] {
            None => &self.base_name,
            Some(p) => self.bodies[p].name(),
        }
    }

    /// `BodyNames`.
    pub fn body_names(&self) -> Vec<&str> {
        self.bodies.iter().map(|b| b.name()).collect()
    }

    /// The joint names, in body order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.bodies.iter().map(|b| b.joint().name()).collect()
    }

    /// The index of the body named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.index.bodies.get(name).copied()
    }

    fn unknown(&self, name: &str) -> Error {
        Error::UnknownBody {
            name: name.to_string(),
            known: join_names(
                std::iter::once(self.base_name.as_str())
                    .chain(self.bodies.iter().map(|b| b.name())),
            ),
        }
    }

    fn body_index(&self, name: &str) -> Result<usize> {
        if name == self.base_name {
            return Err(Error::BaseNotABody(
                name.to_string(),
                "it has no joint or properties",
            ));
        }
        self.index_of(name).ok_or_else(|| self.unknown(name))
    }

    /// Resolves a parent name: `None` for the base.
    fn parent_slot(&self, parent: &str) -> Result<Option<usize>> {
        if parent == self.base_name {
            Ok(None)
        } else {
            self.index_of(parent)
                .map(Some)
                .ok_or_else(|| self.unknown(parent))
        }
    }

    fn check_new_names(&self, body: &RigidBody, ignore: Option<usize>) -> Result<()> {
        if body.name() == self.base_name {
            return Err(Error::DuplicateBody(body.name().to_string()));
        }
        // The first body in order that clashes, by body name or by joint name.
        let clash = |i: Option<&usize>| i.copied().filter(|&i| Some(i) != ignore);
        let by_body = clash(self.index.bodies.get(body.name()));
        let by_joint = clash(self.index.joints.get(body.joint().name()));
        match (by_body, by_joint) {
            (Some(b), j) if j.is_none_or(|j| b <= j) => {
                Err(Error::DuplicateBody(body.name().to_string()))
            }
            (_, Some(j)) => Err(Error::DuplicateJoint {
                joint: body.joint().name().to_string(),
                body: self.bodies[j].name().to_string(),
            }),
            _ => Ok(()),
        }
    }

    /// `addBody(tree, body, parent)`: adds `body` under the body (or base) named `parent`.
    pub fn add_body(&mut self, body: RigidBody, parent: &str) -> Result<()> {
        let p = self.parent_slot(parent)?;
        self.check_new_names(&body, None)?;
        self.push(body, p);
        Ok(())
    }

    /// Appends a body whose names were checked, keeping the name index in step.
    fn push(&mut self, body: RigidBody, parent: Option<usize>) {
        self.index.insert(self.bodies.len(), &body);
        self.bodies.push(body);
        self.parents.push(parent);
    }

    /// `getBody`: the body named `name` (the base is not a body).
    pub fn body(&self, name: &str) -> Result<&RigidBody> {
        Ok(&self.bodies[self.body_index(name)?])
    }

    /// Mutable access to a body's physical properties and geometry. Its name and joint change
    /// only through [`replace_body`](Self::replace_body) and [`replace_joint`](Self::replace_joint),
    /// which keep names unique.
    pub fn body_mut(&mut self, name: &str) -> Result<BodyMut<'_>> {
        let i = self.body_index(name)?;
        Ok(BodyMut(&mut self.bodies[i]))
    }

    /// The children of body `i` (`None` = the base's children), as indices.
    pub fn children_of(&self, i: Option<usize>) -> Vec<usize> {
        (0..self.bodies.len())
            .filter(|&c| self.parents[c] == i)
            .collect()
    }

    /// Body `i` and all its descendants, in order.
    fn subtree_indices(&self, i: usize) -> Vec<usize> {
        let mut inside = vec![false; self.bodies.len()];
        inside[i] = true;
        // Parents come before children, so one forward pass finds every descendant.
        for c in i + 1..self.bodies.len() {
            if let Some(p) = self.parents[c] {
                if inside[p] {
                    inside[c] = true;
                }
            }
        }
        (0..self.bodies.len()).filter(|&c| inside[c]).collect()
    }

    /// Copies the subtree rooted at `idx` into a new tree whose base is named `base`.
    fn extract(&self, idxs: &[usize], base: &str) -> RigidBodyTree {
        let mut t = RigidBodyTree {
            base_name: base.to_string(),
            base_visuals: Vec::new(),
            base_collisions: Vec::new(),
            bodies: Vec::new(),
            parents: Vec::new(),
            gravity: self.gravity,
            index: NameIndex::default(),
        };
        for &i in idxs {
            let p = self.parents[i].and_then(|p| idxs.iter().position(|&x| x == p));
            t.push(self.bodies[i].clone(), p);
        }
        t
    }

    /// `subtree(tree, name)`: a copy of the body `name` and its descendants, in a new tree whose
    /// base is named after the body's parent. The tree is unchanged.
    pub fn subtree(&self, name: &str) -> Result<RigidBodyTree> {
        let i = self.body_index(name)?;
        let idxs = self.subtree_indices(i);
        Ok(self.extract(&idxs, self.parent_name(i)))
    }

    /// `removeBody(tree, name)`: removes the body and its descendants and returns them as a tree
    /// whose base is named after the removed body's parent.
    pub fn remove_body(&mut self, name: &str) -> Result<RigidBodyTree> {
        let i = self.body_index(name)?;
        let idxs = self.subtree_indices(i);
        let removed = self.extract(&idxs, self.parent_name(i));
        let mut keep_map = vec![None; self.bodies.len()];
        let mut bodies = Vec::new();
        let mut parents = Vec::new();
        for (j, b) in self.bodies.iter().enumerate() {
            if idxs.contains(&j) {
                continue;
            }
            keep_map[j] = Some(bodies.len());
            bodies.push(b.clone());
            parents.push(self.parents[j].map(|p| keep_map[p].expect("parent kept before child")));
        }
        self.index = NameIndex::of(&bodies);
        self.bodies = bodies;
        self.parents = parents;
        Ok(removed)
    }

    /// `replaceBody(tree, name, body)`: puts `body` in place of the body `name`, keeping its
    /// parent and children.
    pub fn replace_body(&mut self, name: &str, body: RigidBody) -> Result<()> {
        let i = self.body_index(name)?;
        self.check_new_names(&body, Some(i))?;
        self.index.remove(&self.bodies[i]);
        self.index.insert(i, &body);
        self.bodies[i] = body;
        Ok(())
    }

    /// `replaceJoint(tree, bodyname, joint)`: gives the body a new joint.
    pub fn replace_joint(&mut self, body: &str, joint: super::joint::Joint) -> Result<()> {
        let i = self.body_index(body)?;
        if let Some(&other) = self.index.joints.get(joint.name()).filter(|&&j| j != i) {
            return Err(Error::DuplicateJoint {
                joint: joint.name().to_string(),
                body: self.bodies[other].name().to_string(),
            });
        }
        self.index.remove(&self.bodies[i]);
        self.bodies[i].set_joint(joint);
        self.index.insert(i, &self.bodies[i]);
        Ok(())
    }

    /// `addSubtree(tree, parent, subtree)`: attaches a copy of `sub`'s bodies; the bodies that hang
    /// from `sub`'s base hang from `parent`. All names must be new to this tree.
    pub fn add_subtree(&mut self, parent: &str, sub: &RigidBodyTree) -> Result<()> {
        let p = self.parent_slot(parent)?;
        // Check every name before changing anything.
        let mut probe = self.clone();
        let offset = probe.bodies.len();
        for (j, b) in sub.bodies.iter().enumerate() {
            probe.check_new_names(b, None)?;
            let parent = match sub.parents[j] {
                None => p,
                Some(q) => Some(offset + q),
            };
            probe.push(b.clone(), parent);
        }
        *self = probe;
        Ok(())
    }

    /// The toolbox's `showdetails` table.
    pub fn details(&self) -> Details {
        let rows = self
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| DetailsRow {
                index: i + 1,
                body: b.name().to_string(),
                joint: b.joint().name().to_string(),
                joint_type: b.joint().joint_type().name().to_string(),
                parent: self.parent_name(i).to_string(),
                parent_index: self.parents[i].map_or(0, |p| p + 1),
                children: self
                    .children_of(Some(i))
                    .into_iter()
                    .map(|c| (self.bodies[c].name().to_string(), c + 1))
                    .collect(),
            })
            .collect();
        Details {
            num_bodies: self.bodies.len(),
            rows,
        }
    }

    /// Validates and compiles the tree into an immutable [`Model`](crate::Model).
    pub fn compile(&self) -> Result<crate::Model> {
        crate::Model::new(self)
    }
}

/// Restricted mutable access to a body in a tree, from [`RigidBodyTree::body_mut`]: its
/// physical properties (mass, centre of mass, inertia) and geometry (visuals, collisions), each
/// validated as [`RigidBody`]'s own setters validate it. Its name and joint are not reachable
/// here, because changing them could break the tree's unique names; use
/// [`RigidBodyTree::replace_body`] and [`RigidBodyTree::replace_joint`]. (The toolbox edits a
/// body through the handle `getBody` returns; armlab keeps the tree's invariants instead.)
///
/// ```
/// use armlab::tree::BodyMut;
/// let mut tree = armlab::robots::mover6().unwrap();
/// let mut b: BodyMut<'_> = tree.body_mut("link2").unwrap();
/// b.set_mass(1.5).unwrap();
/// assert!(b.set_mass(-1.0).is_err());
/// assert_eq!(tree.body("link2").unwrap().mass(), 1.5);
/// ```
#[derive(Debug)]
pub struct BodyMut<'a>(&'a mut RigidBody);

impl BodyMut<'_> {
    /// The body (read-only view).
    pub fn get(&self) -> &RigidBody {
        self.0
    }
    /// See [`RigidBody::set_mass`].
    pub fn set_mass(&mut self, m: f64) -> Result<()> {
        self.0.set_mass(m)
    }
    /// See [`RigidBody::set_center_of_mass`].
    pub fn set_center_of_mass(&mut self, c: [f64; 3]) -> Result<()> {
        self.0.set_center_of_mass(c)
    }
    /// See [`RigidBody::set_inertia`].
    pub fn set_inertia(&mut self, i: [f64; 6]) -> Result<()> {
        self.0.set_inertia(i)
    }
    /// See [`RigidBody::add_visual`].
    pub fn add_visual(&mut self, g: Geometry) -> Result<()> {
        self.0.add_visual(g)
    }
    /// See [`RigidBody::add_collision`].
    pub fn add_collision(&mut self, g: Geometry) -> Result<()> {
        self.0.add_collision(g)
    }
}

impl fmt::Display for Details {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "Robot: ({} bodies)", self.num_bodies)?;
        writeln!(f)?;
        let parent_col = |r: &DetailsRow| format!("{}({})", r.parent, r.parent_index);
        let child_col = |r: &DetailsRow| {
            r.children
                .iter()
                .map(|(n, i)| format!("{n}({i})"))
                .collect::<Vec<_>>()
                .join("  ")
        };
        let w = |h: &str, vals: Vec<String>| {
            vals.iter().map(|s| s.len()).max().unwrap_or(0).max(h.len())
        };
        let wb = w(
            "Body Name",
            self.rows.iter().map(|r| r.body.clone()).collect(),
        );
        let wj = w(
            "Joint Name",
            self.rows.iter().map(|r| r.joint.clone()).collect(),
        );
        let wt = w(
            "Joint Type",
            self.rows.iter().map(|r| r.joint_type.clone()).collect(),
        );
        let wp = w(
            "Parent Name(Idx)",
            self.rows.iter().map(parent_col).collect(),
        );
        writeln!(
            f,
            " Idx  {:wb$}  {:wj$}  {:wt$}  {:wp$}  Children Name(s)",
            "Body Name", "Joint Name", "Joint Type", "Parent Name(Idx)"
        )?;
        writeln!(
            f,
            " ---  {}  {}  {}  {}  ----------------",
            "-".repeat(wb),
            "-".repeat(wj),
            "-".repeat(wt),
            "-".repeat(wp)
        )?;
        for r in &self.rows {
            writeln!(
                f,
                " {:>3}  {:wb$}  {:wj$}  {:wt$}  {:wp$}  {}",
                r.index,
                r.body,
                r.joint,
                r.joint_type,
                parent_col(r),
                child_col(r)
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{Joint, JointType};

    fn chain() -> RigidBodyTree {
        let mut t = RigidBodyTree::new("base").unwrap();
        for (i, parent) in [(1, "base"), (2, "b1"), (3, "b2"), (4, "b1")] {
            let mut b = RigidBody::new(format!("b{i}")).unwrap();
            b.set_joint(Joint::new(format!("j{i}"), JointType::Revolute).unwrap());
            t.add_body(b, parent).unwrap();
        }
        t
    }

    /// The name index agrees with a scan of the bodies after every kind of edit.
    fn index_matches_a_scan(t: &RigidBodyTree) {
        assert_eq!(t.index, NameIndex::of(&t.bodies));
        for (i, b) in t.bodies().iter().enumerate() {
            assert_eq!(t.index_of(b.name()), Some(i));
        }
    }

    #[test]
    fn the_name_index_follows_every_edit() {
        let mut t = chain();
        index_matches_a_scan(&t);
        // b2 and its child b3 go; their names are free again.
        let removed = t.remove_body("b2").unwrap();
        index_matches_a_scan(&t);
        index_matches_a_scan(&removed);
        assert_eq!(t.index_of("b3"), None);
        let mut b = RigidBody::new("b3").unwrap();
        b.set_joint(Joint::new("j3", JointType::Revolute).unwrap());
        t.add_body(b, "b4").unwrap();
        index_matches_a_scan(&t);
        let mut r = RigidBody::new("b9").unwrap();
        r.set_joint(Joint::new("j9", JointType::Prismatic).unwrap());
        t.replace_body("b4", r).unwrap();
        index_matches_a_scan(&t);
        assert_eq!(t.index_of("b4"), None);
        t.replace_joint("b9", Joint::fixed("j4").unwrap()).unwrap();
        index_matches_a_scan(&t);
        assert!(matches!(
            t.replace_joint("b9", Joint::fixed("j1").unwrap()),
            Err(Error::DuplicateJoint { .. })
        ));
        t.add_subtree("b1", &removed).unwrap_err(); // b3 / j3 exist again
        let mut sub = RigidBodyTree::new("s").unwrap();
        let mut b = RigidBody::new("c1").unwrap();
        b.set_joint(Joint::new("k1", JointType::Revolute).unwrap());
        sub.add_body(b, "s").unwrap();
        t.add_subtree("b1", &sub).unwrap();
        index_matches_a_scan(&t);
        assert_eq!(t.parent_name(t.index_of("c1").unwrap()), "b1");
    }

    #[test]
    fn names_are_unique() {
        let mut t = chain();
        let b = RigidBody::new("b1").unwrap();
        assert_eq!(
            t.add_body(b, "base"),
            Err(Error::DuplicateBody("b1".into()))
        );
        let mut b = RigidBody::new("new").unwrap();
        b.set_joint(Joint::fixed("j2").unwrap());
        assert!(matches!(
            t.add_body(b.clone(), "base"),
            Err(Error::DuplicateJoint { .. })
        ));
        assert!(matches!(
            t.add_body(b, "nowhere"),
            Err(Error::UnknownBody { .. })
        ));
        assert!(matches!(t.body("base"), Err(Error::BaseNotABody(..))));
    }

    #[test]
    fn remove_returns_subtree_based_at_parent() {
        let mut t = chain();
        let removed = t.remove_body("b2").unwrap();
        assert_eq!(removed.base_name(), "b1");
        assert_eq!(removed.body_names(), vec!["b2", "b3"]);
        assert_eq!(t.body_names(), vec!["b1", "b4"]);
        assert_eq!(t.parent_name(1), "b1");
        // Re-attach: the tree is whole again.
        t.add_subtree("b1", &removed).unwrap();
        assert_eq!(t.num_bodies(), 4);
        assert_eq!(t.parent_name(t.index_of("b3").unwrap()), "b2");
    }

    #[test]
    fn subtree_copies_and_add_subtree_checks_names() {
        let mut t = chain();
        let s = t.subtree("b1").unwrap();
        assert_eq!(s.base_name(), "base");
        assert_eq!(s.num_bodies(), 4);
        let before = t.clone();
        assert!(t.add_subtree("b4", &s).is_err());
        assert_eq!(t, before, "a failed add_subtree leaves the tree unchanged");
    }

    #[test]
    fn replace_joint_and_body() {
        let mut t = chain();
        t.replace_joint("b3", Joint::fixed("j3f").unwrap()).unwrap();
        assert_eq!(t.body("b3").unwrap().joint().joint_type(), JointType::Fixed);
        assert!(t.replace_joint("b3", Joint::fixed("j1").unwrap()).is_err());
        let mut nb = RigidBody::new("b2new").unwrap();
        nb.set_joint(Joint::fixed("j2new").unwrap());
        t.replace_body("b2", nb).unwrap();
        assert_eq!(t.parent_name(t.index_of("b3").unwrap()), "b2new");
    }

    #[test]
    fn details_table() {
        let t = chain();
        let d = t.details();
        assert_eq!(
            d.rows[0].children,
            vec![("b2".to_string(), 2), ("b4".to_string(), 4)]
        );
        assert_eq!(d.rows[2].parent_index, 2);
        let s = d.to_string();
        assert!(s.starts_with("Robot: (4 bodies)"));
        assert!(s.contains("b1(1)"));
    }
}
