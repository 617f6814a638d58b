//! Prints the gripper's collision geoms in the grip-site frame (fingers open).
use cerebra_skills::geometry::{Gripper, frame_bounds};
fn main() {
    let home = cerebra_scene::cache_home();
    let bddl =
        home.join("libero/bddl_files/libero_goal/open_the_middle_drawer_of_the_cabinet.bddl");
    let task = cerebra_env::Task::load(&bddl, &cerebra_scene::AssetPaths::under(&home)).unwrap();
    let sim = task.reset(0, None).unwrap();
    let g = Gripper::resolve(&sim).unwrap();
    let (p, r) = g.pose(&sim);
    println!("opening {:.4}", g.opening(&sim));
    for &id in &g.geoms {
        let b = frame_bounds(&sim, &[id], p, &r);
        println!(
            "{:40} x [{:.4}, {:.4}] y [{:.4}, {:.4}] z [{:.4}, {:.4}]",
            sim.model()
                .name(cerebra_sim::ObjKind::Geom, id)
                .unwrap_or("?"),
            b.min[0],
            b.max[0],
            b.min[1],
            b.max[1],
            b.min[2],
            b.max[2]
        );
    }
}
