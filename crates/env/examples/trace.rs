//! Prints the eef and gripper per control step for a task and row.
use cerebra_env::{Task, init_row};
use cerebra_scene::{AssetPaths, cache_home};
use cerebra_sim::ObjKind;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let home = cache_home();
    let t = Task::load(std::path::Path::new(&a[1]), &AssetPaths::under(&home)).unwrap();
    std::fs::write("/tmp/trace.xml", t.scene.mjcf_text()).unwrap();
    let row = init_row(std::path::Path::new(&a[2]), 0).unwrap();
    let (mut sim, mut ctl) = t.reset_with_controller(0, Some(&row)).unwrap();
    let s = sim
        .model()
        .require(ObjKind::Site, "gripper0_grip_site")
        .unwrap();
    println!(
        "goal_ori {:?}\ninitial_joint {:?}",
        ctl.osc.goal_ori, ctl.osc.initial_joint
    );
    {
        let mut buf = Vec::new();
        sim.forward();
        let st = ctl.ids.arm_state(&sim, &mut buf);
        let mut osc = ctl.osc.clone();
        osc.set_goal(&[0.0; 6], &st);
        println!("tau0 {:?}", osc.torques(&st, &[-80.0; 7], &[80.0; 7]));
        println!(
            "ee {:?} ori {:?}\nbias {:?}\nmass diag {:?}",
            st.ee_pos,
            st.ee_ori,
            st.bias,
            (0..7).map(|i| st.mass[i * 8]).collect::<Vec<_>>()
        );
    }
    for k in 0..5 {
        ctl.step(&mut sim, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        println!(
            "{k} eef {:?} grip {:?} ctrl {:?}",
            sim.site_xpos(s).unwrap(),
            &sim.qpos()[7..9],
            &sim.ctrl()[..3]
        );
    }
}
