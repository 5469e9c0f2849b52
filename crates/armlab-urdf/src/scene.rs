//! MoveIt PlanningScene YAML (the `moveit_msgs/PlanningScene` message as YAML, as
//! `ros2 topic echo` or a saved scene writes it): the faithful description of its
//! `world.collision_objects`.
//!
//! Read per collision object: `id`, `header.frame_id`, the object's `pose` (absent: identity;
//! MoveIt since Humble places `primitive_poses` and `mesh_poses` relative to it), and its
//! `primitives` (`type` as the number or the name: 1 `BOX` `[x y z]`, 2 `SPHERE` `[r]`,
//! 3 `CYLINDER` `[height radius]` along z centred, 4 `CONE` `[height radius]`) with their
//! `primitive_poses`, and `meshes` (`vertices: [{x, y, z}]`, `triangles: [{vertex_indices}]`)
//! with their `mesh_poses`. An object whose `operation` is `REMOVE` (1) is skipped with a note
//! in [`Scene::warnings`]. Quaternions are `{x, y, z, w}` as written; nothing is converted here
//! (`armlab-collision` makes world objects of it).
//!
//! Errors name the file and the path of the value in the document, e.g.
//! `scene.yaml: world.collision_objects[2].primitives[0].dimensions: expected 3 numbers`.
//!
//! | limit | value | where |
//! |---|---|---|
//! | file size | [`MAX_SCENE_BYTES`] (64 MiB) | [`read_scene`], regular files only |
//! | flow-collection nesting (`[[[`) | [`MAX_SCENE_DEPTH`] (64) | a scan before the YAML parser |
//! | collection nesting | [`MAX_SCENE_DEPTH`] | while converting |
//!
//! ```
//! let s = armlab_urdf::scene::parse_scene(r#"
//! world:
//!   collision_objects:
//!     - id: table
//!       header: {frame_id: world}
//!       primitives: [{type: 1, dimensions: [1.0, 0.8, 0.05]}]
//!       primitive_poses: [{position: {x: 0.5, y: 0, z: -0.03}, orientation: {w: 1}}]
//! "#, "s.yaml").unwrap();
//! assert_eq!(s.objects[0].id, "table");
//! assert_eq!(s.objects[0].primitives[0].0, armlab_urdf::scene::Primitive::Box([1.0, 0.8, 0.05]));
//! ```

use saphyr::{LoadableYamlNode, Scalar, Yaml};
use std::path::Path;

/// The largest scene file [`read_scene`] reads: 64 MiB.
pub const MAX_SCENE_BYTES: u64 = 64 << 20;
/// The deepest nesting of collections.
pub const MAX_SCENE_DEPTH: usize = 64;

/// A scene file that could not be read: the file and the path of the value concerned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {path}{}{message}", if path.is_empty() { "" } else { ": " })]
pub struct SceneError {
    /// The file (or `<string>`).
    pub file: String,
    /// Where in the document, e.g. `world.collision_objects[2].pose` (empty: the whole file).
    pub path: String,
    /// What is wrong.
    pub message: String,
}

/// A pose as a ROS `geometry_msgs/Pose` writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenePose {
    /// `position` `[x y z]` (missing entries 0).
    pub position: [f64; 3],
    /// `orientation` `[x y z w]` as written (missing entries 0; an absent orientation is
    /// `[0 0 0 1]`).
    pub orientation: [f64; 4],
}

impl Default for ScenePose {
    fn default() -> Self {
        ScenePose {
            position: [0.0; 3],
            orientation: [0.0, 0.0, 0.0, 1.0],
        }
    }
}

/// A `shape_msgs/SolidPrimitive`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// `BOX` (1): side lengths `[x y z]`.
    Box([f64; 3]),
    /// `SPHERE` (2): radius.
    Sphere(f64),
    /// `CYLINDER` (3): along z, centred.
    Cylinder {
        /// Length along z.
        height: f64,
        /// Radius.
        radius: f64,
    },
    /// `CONE` (4): along z, centred.
    Cone {
        /// Length along z.
        height: f64,
        /// Base radius.
        radius: f64,
    },
}

/// A `shape_msgs/Mesh`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneMesh {
    /// Vertices.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A `moveit_msgs/CollisionObject`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneObject {
    /// `id`.
    pub id: String,
    /// `header.frame_id` (empty when absent).
    pub frame_id: String,
    /// `pose` (identity when absent).
    pub pose: ScenePose,
    /// Primitives with their poses (relative to `pose`).
    pub primitives: Vec<(Primitive, ScenePose)>,
    /// Meshes with their poses (relative to `pose`).
    pub meshes: Vec<(SceneMesh, ScenePose)>,
    /// Where it is in the file, e.g. `world.collision_objects[2]`.
    pub path: String,
}

/// The collision objects of a PlanningScene file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The file (or `<string>`).
    pub file: String,
    /// The scene's `name` (empty when absent).
    pub name: String,
    /// `world.collision_objects`, in file order (removed objects left out).
    pub objects: Vec<SceneObject>,
    /// Notes about what was skipped.
    pub warnings: Vec<String>,
}

/// A YAML value reduced to what a scene needs.
#[derive(Debug, Clone, PartialEq)]
enum Y {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Seq(Vec<Y>),
    Map(Vec<(String, Y)>),
}

fn reduce(y: &Yaml, depth: usize) -> Result<Y, String> {
    if depth > MAX_SCENE_DEPTH {
        return Err(format!("collections nested deeper than {MAX_SCENE_DEPTH}"));
    }
    Ok(match y {
        Yaml::Value(s) => match s {
            Scalar::Null => Y::Null,
            Scalar::Boolean(b) => Y::Bool(*b),
            Scalar::Integer(i) => Y::Num(*i as f64),
            Scalar::FloatingPoint(f) => Y::Num(f.0),
            Scalar::String(s) => Y::Str(s.to_string()),
        },
        Yaml::Representation(s, _, _) => match s.trim().parse::<f64>() {
            Ok(v) => Y::Num(v),
            Err(_) => Y::Str(s.to_string()),
        },
        Yaml::Sequence(v) => Y::Seq(
            v.iter()
                .map(|x| reduce(x, depth + 1))
                .collect::<Result<_, _>>()?,
        ),
        Yaml::Mapping(m) => {
            let mut out = Vec::with_capacity(m.len());
            for (k, v) in m.iter() {
                let key = match reduce(k, depth + 1)? {
                    Y::Str(s) => s,
                    Y::Num(n) => n.to_string(),
                    Y::Bool(b) => b.to_string(),
                    _ => return Err("a mapping key that is not a scalar".into()),
                };
                out.push((key, reduce(v, depth + 1)?));
            }
            Y::Map(out)
        }
        Yaml::Tagged(_, node) => reduce(node, depth + 1)?,
        Yaml::Alias(_) => return Err("unresolved YAML alias".into()),
        Yaml::BadValue => return Err("a value that does not match its YAML tag".into()),
    })
}

impl Y {
    fn get(&self, key: &str) -> Option<&Y> {
        match self {
            Y::Map(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err(&self, path: &str, message: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file.into(),
            path: path.into(),
            message: message.into(),
        }
    }

    fn num(&self, y: &Y, path: &str) -> Result<f64, SceneError> {
        match y {
            Y::Num(v) if v.is_finite() => Ok(*v),
            Y::Num(v) => Err(self.err(path, format!("{v} is not finite"))),
            _ => Err(self.err(path, "expected a number")),
        }
    }

    fn opt_num(&self, y: &Y, key: &str, path: &str, default: f64) -> Result<f64, SceneError> {
        match y.get(key) {
            None | Some(Y::Null) => Ok(default),
            Some(v) => self.num(v, &format!("{path}.{key}")),
        }
    }

    fn seq<'y>(&self, y: Option<&'y Y>, path: &str) -> Result<&'y [Y], SceneError> {
        match y {
            None | Some(Y::Null) => Ok(&[]),
            Some(Y::Seq(v)) => Ok(v),
            Some(_) => Err(self.err(path, "expected a list")),
        }
    }

    fn pose(&self, y: Option<&Y>, path: &str) -> Result<ScenePose, SceneError> {
        let Some(y) = y else {
            return Ok(ScenePose::default());
        };
        if !matches!(y, Y::Map(_)) {
            return Err(self.err(path, "expected a pose {position, orientation}"));
        }
        let mut p = ScenePose::default();
        if let Some(t) = y.get("position") {
            let tp = format!("{path}.position");
            for (k, c) in ["x", "y", "z"].iter().enumerate() {
                p.position[k] = self.opt_num(t, c, &tp, 0.0)?;
            }
        }
        if let Some(o) = y.get("orientation") {
            let op = format!("{path}.orientation");
            for (k, c) in ["x", "y", "z", "w"].iter().enumerate() {
                p.orientation[k] = self.opt_num(o, c, &op, 0.0)?;
            }
        }
        Ok(p)
    }

    fn numbers(&self, y: Option<&Y>, path: &str) -> Result<Vec<f64>, SceneError> {
        self.seq(y, path)?
            .iter()
            .enumerate()
            .map(|(i, v)| self.num(v, &format!("{path}[{i}]")))
            .collect()
    }

    fn primitive(&self, y: &Y, path: &str) -> Result<Primitive, SceneError> {
        let tp = format!("{path}.type");
        let ty = match y.get("type") {
            Some(Y::Num(v)) => *v as i64,
            Some(Y::Str(s)) => match s.to_ascii_uppercase().as_str() {
                "BOX" => 1,
                "SPHERE" => 2,
                "CYLINDER" => 3,
                "CONE" => 4,
                _ => return Err(self.err(&tp, format!("unknown primitive type '{s}'"))),
            },
            _ => return Err(self.err(&tp, "missing or not a number or name")),
        };
        let dp = format!("{path}.dimensions");
        let d = self.numbers(y.get("dimensions"), &dp)?;
        let need = |n: usize| -> Result<(), SceneError> {
            if d.len() < n {
                Err(self.err(&dp, format!("expected {n} numbers, found {}", d.len())))
            } else {
                Ok(())
            }
        };
        Ok(match ty {
            1 => {
                need(3)?;
                Primitive::Box([d[0], d[1], d[2]])
            }
            2 => {
                need(1)?;
                Primitive::Sphere(d[0])
            }
            3 => {
                need(2)?;
                Primitive::Cylinder {
                    height: d[0],
                    radius: d[1],
                }
            }
            4 => {
                need(2)?;
                Primitive::Cone {
                    height: d[0],
                    radius: d[1],
                }
            }
            t => return Err(self.err(&tp, format!("unknown primitive type {t}"))),
        })
    }

    fn mesh(&self, y: &Y, path: &str) -> Result<SceneMesh, SceneError> {
        let mut m = SceneMesh::default();
        let vp = format!("{path}.vertices");
        for (i, v) in self.seq(y.get("vertices"), &vp)?.iter().enumerate() {
            let p = format!("{vp}[{i}]");
            if let Y::Seq(_) = v {
                let n = self.numbers(Some(v), &p)?;
                if n.len() != 3 {
                    return Err(self.err(&p, "expected 3 numbers"));
                }
                m.vertices.push([n[0], n[1], n[2]]);
            } else {
                m.vertices.push([
                    self.opt_num(v, "x", &p, 0.0)?,
                    self.opt_num(v, "y", &p, 0.0)?,
                    self.opt_num(v, "z", &p, 0.0)?,
                ]);
            }
        }
        let tp = format!("{path}.triangles");
        for (i, t) in self.seq(y.get("triangles"), &tp)?.iter().enumerate() {
            let p = format!("{tp}[{i}]");
            let ix = self.numbers(
                t.get("vertex_indices").or(Some(t)),
                &format!("{p}.vertex_indices"),
            )?;
            if ix.len() != 3
                || ix
                    .iter()
                    .any(|&k| k < 0.0 || k.fract() != 0.0 || k as usize >= m.vertices.len())
            {
                return Err(self.err(
                    &p,
                    format!(
                        "expected 3 vertex indices below the vertex count {}",
                        m.vertices.len()
                    ),
                ));
            }
            m.triangles.push([ix[0] as u32, ix[1] as u32, ix[2] as u32]);
        }
        Ok(m)
    }
}

/// The deepest nesting of flow collections (`[` and `{` outside quotes and comments), a scan
/// before the parser.
fn flow_depth(text: &str) -> usize {
    let (mut depth, mut max) = (0usize, 0usize);
    let (mut quote, mut comment) = (None::<char>, false);
    for c in text.chars() {
        if comment {
            comment = c != '\n';
            continue;
        }
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '#') => comment = true,
            (None, '[' | '{') => {
                depth += 1;
                max = max.max(depth);
            }
            (None, ']' | '}') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    max
}

/// Reads a scene file (at most [`MAX_SCENE_BYTES`], regular files only).
pub fn read_scene(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let whole = |message: String| SceneError {
        file: file.clone(),
        path: String::new(),
        message,
    };
    // The one bounded reader (regular files only, size first, UTF-8 checked).
    let text =
        armlab_io::read_bounded_text(path, MAX_SCENE_BYTES).map_err(|e| whole(e.to_string()))?;
    parse_scene(&text, &file)
}

/// Parses PlanningScene YAML text; `file` names it in errors.
pub fn parse_scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    let cx = Ctx { file };
    if flow_depth(text) > MAX_SCENE_DEPTH {
        return Err(cx.err(
            "",
            format!("collections nested deeper than {MAX_SCENE_DEPTH}"),
        ));
    }
    let docs = Yaml::load_from_str(text).map_err(|e| cx.err("", format!("not YAML: {e}")))?;
    let Some(doc) = docs.first() else {
        return Ok(Scene {
            file: file.into(),
            ..Scene::default()
        });
    };
    let doc = reduce(doc, 0).map_err(|e| cx.err("", e))?;
    let mut scene = Scene {
        file: file.into(),
        name: match doc.get("name") {
            Some(Y::Str(s)) => s.clone(),
            _ => String::new(),
        },
        ..Scene::default()
    };
    let Some(world) = doc.get("world") else {
        return Err(cx.err(
            "world",
            "missing: a PlanningScene keeps its objects in world.collision_objects",
        ));
    };
    let objs = cx.seq(world.get("collision_objects"), "world.collision_objects")?;
    for (i, o) in objs.iter().enumerate() {
        let path = format!("world.collision_objects[{i}]");
        if !matches!(o, Y::Map(_)) {
            return Err(cx.err(&path, "expected a collision object (a mapping)"));
        }
        let id = match o.get("id") {
            Some(Y::Str(s)) => s.clone(),
            Some(Y::Num(n)) => n.to_string(),
            _ => format!("object {i}"),
        };
        let remove = match o.get("operation") {
            Some(Y::Num(n)) => *n == 1.0,
            Some(Y::Str(s)) => s.eq_ignore_ascii_case("remove"),
            _ => false,
        };
        if remove {
            scene
                .warnings
                .push(format!("{path} ('{id}'): operation REMOVE; skipped"));
            continue;
        }
        let frame_id = match o.get("header").and_then(|h| h.get("frame_id")) {
            Some(Y::Str(s)) => s.clone(),
            _ => String::new(),
        };
        let pose = cx.pose(o.get("pose"), &format!("{path}.pose"))?;
        let mut obj = SceneObject {
            id,
            frame_id,
            pose,
            path: path.clone(),
            ..SceneObject::default()
        };
        for (kind, poses_key) in [("primitives", "primitive_poses"), ("meshes", "mesh_poses")] {
            let items = cx.seq(o.get(kind), &format!("{path}.{kind}"))?;
            let poses = cx.seq(o.get(poses_key), &format!("{path}.{poses_key}"))?;
            if poses.len() != items.len() && !(poses.is_empty() && items.len() <= 1) {
                return Err(cx.err(
                    &format!("{path}.{poses_key}"),
                    format!("{} poses for {} {kind}", poses.len(), items.len()),
                ));
            }
            for (k, it) in items.iter().enumerate() {
                let ip = format!("{path}.{kind}[{k}]");
                let p = cx.pose(poses.get(k), &format!("{path}.{poses_key}[{k}]"))?;
                if kind == "primitives" {
                    obj.primitives.push((cx.primitive(it, &ip)?, p));
                } else {
                    obj.meshes.push((cx.mesh(it, &ip)?, p));
                }
            }
        }
        scene.objects.push(obj);
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"
name: bench
robot_state: {is_diff: true}
world:
  collision_objects:
    - header:
        frame_id: panda_link0
      id: shelf
      pose:
        position: {x: 0.5, y: 0.0, z: 0.2}
        orientation: {x: 0, y: 0, z: 0.6, w: 0.8}
      primitives:
        - type: 1
          dimensions: [0.3, 0.6, 0.02]
        - type: cylinder
          dimensions: [0.4, 0.05]
      primitive_poses:
        - position: {x: 0, y: 0, z: 0.1}
          orientation: {w: 1}
        - position: {x: 0.1, y: 0.2, z: 0}
      operation: 0
    - id: cup
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 1, y: 0, z: 0}, {x: 0, y: 1, z: 0}, [0, 0, 1]]
          triangles: [{vertex_indices: [0, 1, 2]}, {vertex_indices: [0, 1, 3]}]
    - id: gone
      operation: 1
"#;

    #[test]
    fn reads_primitives_meshes_and_poses() {
        let s = parse_scene(SCENE, "s.yaml").unwrap();
        assert_eq!(s.name, "bench");
        assert_eq!(s.objects.len(), 2);
        let o = &s.objects[0];
        assert_eq!(
            (o.id.as_str(), o.frame_id.as_str()),
            ("shelf", "panda_link0")
        );
        assert_eq!(o.pose.position, [0.5, 0.0, 0.2]);
        assert_eq!(o.pose.orientation, [0.0, 0.0, 0.6, 0.8]);
        assert_eq!(o.primitives[0].0, Primitive::Box([0.3, 0.6, 0.02]));
        assert_eq!(o.primitives[0].1.position, [0.0, 0.0, 0.1]);
        assert_eq!(
            o.primitives[1].0,
            Primitive::Cylinder {
                height: 0.4,
                radius: 0.05
            }
        );
        // No orientation: identity.
        assert_eq!(o.primitives[1].1.orientation, [0.0, 0.0, 0.0, 1.0]);
        let m = &s.objects[1].meshes[0].0;
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.vertices[3], [0.0, 0.0, 1.0]);
        assert_eq!(m.triangles[1], [0, 1, 3]);
        assert_eq!(s.warnings.len(), 1);
        assert!(s.warnings[0].contains("'gone'"));
    }

    #[test]
    fn errors_name_the_file_and_the_value() {
        let bad = SCENE.replace("[0.3, 0.6, 0.02]", "[0.3, 0.6]");
        let e = parse_scene(&bad, "s.yaml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.yaml: world.collision_objects[0].primitives[0].dimensions: expected 3 numbers, found 2"
        );
        let bad = SCENE.replace("vertex_indices: [0, 1, 3]", "vertex_indices: [0, 1, 9]");
        let e = parse_scene(&bad, "s.yaml").unwrap_err();
        assert!(e.to_string().contains("triangles[1]"), "{e}");
        let bad = SCENE.replace("z: 0.2}", "z: .nan}");
        let e = parse_scene(&bad, "s.yaml").unwrap_err();
        assert!(e.to_string().contains("pose.position.z"), "{e}");
        let e = parse_scene("name: x\n", "s.yaml").unwrap_err();
        assert!(e.to_string().contains("world"), "{e}");
        let deep = format!("world: {}{}", "[".repeat(100), "]".repeat(100));
        let e = parse_scene(&deep, "s.yaml").unwrap_err();
        assert!(e.message.contains("nested deeper"), "{e}");
        let e = parse_scene("world: [a, b", "s.yaml").unwrap_err();
        assert!(e.message.starts_with("not YAML"), "{e}");
    }
}
