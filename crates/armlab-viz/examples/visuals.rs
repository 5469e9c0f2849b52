//! Draws a two-link arm with a box, a cylinder and a sphere as visuals:
//! `cargo run -p armlab-viz --example visuals -- OUT.png [VIEW]`.

use armlab::spatial::{pose_from_xyz_rpy, trvec2tform};
use armlab::{Geometry, Joint, JointType, Material, RigidBody, RigidBodyTree, Shape};
use armlab_viz::{build_scene, render_svg, write_figure, Layout, SceneOptions, Style, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).map(String::as_str).unwrap_or("visuals.png");
    let view = View::parse(args.get(2).map(String::as_str).unwrap_or("3d"), None, None)?;
    let mut tree = RigidBodyTree::new("base")?;
    let mut b1 = RigidBody::new("upper")?;
    let mut j1 = Joint::new("j1", JointType::Revolute)?;
    j1.set_fixed_transform(&trvec2tform([0.0, 0.0, 0.1]))?;
    b1.set_joint(j1);
    let mut g = Geometry::new(
        Shape::Box {
            size: [0.5, 0.1, 0.1],
        },
        pose_from_xyz_rpy([0.25, 0.0, 0.0], [0.0; 3]),
    );
    g.material = Some(Material {
        name: "orange".into(),
        rgba: Some([0.9, 0.5, 0.1, 1.0]),
        texture: None,
    });
    b1.add_visual(g)?;
    tree.add_body(b1, "base")?;
    let mut b2 = RigidBody::new("fore")?;
    let mut j2 = Joint::revolute("j2", [0.0, 1.0, 0.0])?;
    j2.set_fixed_transform(&trvec2tform([0.5, 0.0, 0.0]))?;
    b2.set_joint(j2);
    b2.add_visual(Geometry::new(
        Shape::Cylinder {
            radius: 0.05,
            length: 0.4,
        },
        pose_from_xyz_rpy([0.2, 0.0, 0.0], [0.0, std::f64::consts::FRAC_PI_2, 0.0]),
    ))?;
    b2.add_visual(Geometry::new(
        Shape::Sphere { radius: 0.07 },
        pose_from_xyz_rpy([0.4, 0.0, 0.0], [0.0; 3]),
    ))?;
    tree.add_body(b2, "upper")?;
    tree.base_visuals.push(Geometry::new(
        Shape::Cylinder {
            radius: 0.12,
            length: 0.1,
        },
        pose_from_xyz_rpy([0.0, 0.0, 0.05], [0.0; 3]),
    ));
    let model = tree.compile()?;
    let scene = build_scene(
        &model,
        &[vec![0.6, -0.5]],
        &["box, cylinder and sphere visuals".into()],
        &SceneOptions {
            names: true,
            ..SceneOptions::default()
        },
    )?;
    let svg = render_svg(&scene, &view, Layout::Overlay, &Style::default());
    write_figure(std::path::Path::new(out), &svg)?;
    println!("wrote {out}");
    Ok(())
}
