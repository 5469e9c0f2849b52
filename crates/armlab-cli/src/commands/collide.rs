//! `armlab collide ROBOT [--srdf FILE] [--scene FILE] --q ... [--exhaustive] [--json]`: MATLAB's
//! `checkCollision` at one configuration.

use crate::common;
use anyhow::{Context, Result};
use armlab_collision::{CollisionOptions, GeometryModel, UrdfMeshes, World};

/// Arguments of `armlab collide`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A URDF or xacro file (its `<collision>` elements), or a built-in robot name.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// An SRDF whose `disable_collisions` pairs are never checked.
    #[arg(long)]
    pub srdf: Option<std::path::PathBuf>,
    /// A MoveIt PlanningScene YAML file: its `world.collision_objects` are the world.
    #[arg(long)]
    pub scene: Option<std::path::PathBuf>,
    /// Joint values q1,...,qn (radians unless --degrees), or `home` (the default).
    #[arg(long, visible_alias = "config", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Read --q in degrees.
    #[arg(long)]
    pub degrees: bool,
    /// Check every pair (MATLAB's `Exhaustive`); by default the check stops at the first
    /// collision and later pairs stay unchecked.
    #[arg(long)]
    pub exhaustive: bool,
    /// Check only against the world (MATLAB's `IgnoreSelfCollision`).
    #[arg(long)]
    pub ignore_self: bool,
    /// Print JSON: `{"robot", "config", "self_colliding", "world_colliding", "names": [bodies,
    /// world objects, base], "pairs": [{"a", "b", "distance" (null when colliding),
    /// "colliding", "point_a", "point_b"}]}` over the checked pairs (indices into `names`).
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.robot, &a.desc)?;
    let q = common::parse_config_as(
        &model,
        a.q.as_deref(),
        a.degrees,
        common::option_used(&["--q", "--config"]),
    )?;
    let mut gm = GeometryModel::new(&model, &UrdfMeshes)?;
    if let Some(p) = &a.srdf {
        let s = armlab_urdf::srdf::read_srdf(p)?;
        for w in &s.warnings {
            eprintln!("warning: {}:{w}", s.file);
        }
        gm.apply_srdf(&s)?;
    }
    let objects = match &a.scene {
        Some(p) => {
            let (objs, notes) = armlab_collision::load_scene(p, model.base_name())?;
            for w in notes {
                eprintln!("warning: {w}");
            }
            objs
        }
        None => Vec::new(),
    };
    let world = World::new(&objects)?;
    let mut gd = gm.data();
    let opts = CollisionOptions {
        ignore_self: a.ignore_self,
        exhaustive: a.exhaustive,
        margin: 0.0,
    };
    let st = gm
        .check_collision(&mut gd, &q, &world, &opts)
        .context("collision check")?;
    let nb = model.num_bodies();
    let mut names: Vec<String> = gm.frame_names()[1..].to_vec();
    names.extend((0..world.len()).map(|k| world.name(k).to_string()));
    names.push(model.base_name().to_string());
    let n = gd.size();
    let mut pairs = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let d = gd.separation(i, j);
            if d == f64::INFINITY {
                continue;
            }
            let [pa, pb] = gd.witness(i, j);
            pairs.push((i, j, d, pa, pb));
        }
    }
    if a.json {
        let pj: Vec<serde_json::Value> = pairs
            .iter()
            .map(|(i, j, d, pa, pb)| {
                let pt = |p: &nalgebra::Vector3<f64>| {
                    if p.x.is_nan() {
                        serde_json::Value::Null
                    } else {
                        serde_json::json!([p.x, p.y, p.z])
                    }
                };
                serde_json::json!({
                    "a": i, "b": j,
                    "distance": if d.is_nan() { None } else { Some(d) },
                    "colliding": d.is_nan(),
                    "point_a": pt(pa), "point_b": pt(pb),
                })
            })
            .collect();
        return common::print_json(&serde_json::json!({
            "robot": a.robot,
            "config": q,
            "self_colliding": st.self_colliding,
            "world_colliding": st.world_colliding,
            "names": names,
            "pairs": pj,
        }));
    }
    let yes = |b: bool| if b { "yes" } else { "no" };
    outln!(
        "self collision: {}   world collision: {}{}",
        yes(st.self_colliding),
        yes(st.world_colliding),
        if a.exhaustive || !(st.self_colliding || st.world_colliding) {
            ""
        } else {
            "   (stopped at the first collision; --exhaustive checks every pair)"
        }
    );
    outln!(
        "{} bodies, {} world objects, {} pairs checked",
        nb,
        world.len(),
        pairs.len()
    );
    for (i, j, d, _, _) in pairs.iter().filter(|p| p.2.is_nan()) {
        outln!("  colliding: {} - {}", names[*i], names[*j]);
        let _ = d;
    }
    let mut near: Vec<_> = pairs.iter().filter(|p| !p.2.is_nan()).collect();
    near.sort_by(|x, y| x.2.total_cmp(&y.2));
    for (i, j, d, _, _) in near.iter().take(5) {
        outln!("  {:.4} m: {} - {}", d, names[*i], names[*j]);
    }
    Ok(())
}
