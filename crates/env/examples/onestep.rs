//! Same constant-torque 25 substeps as a Python check, for MuJoCo version comparison.
use cerebra_sim::{Model, ObjKind, Sim};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let m = Model::from_xml_str(&std::fs::read_to_string("/tmp/trace.xml").unwrap()).unwrap();
    let mut sim = Sim::new(&m).unwrap();
    let row = cerebra_env::init_row(std::path::Path::new(&a[1]), 0).unwrap();
    sim.set_flat_state(&row).unwrap();
    let tau = [
        5.091434665434929,
        -17.414842219167056,
        5.910106683969737,
        16.32493348615323,
        -4.346126885871577,
        0.288776652965069,
        -5.49105203492801,
    ];
    for k in 0..25 {
        sim.forward();
        let c = sim.ctrl_mut();
        c[..7].copy_from_slice(&tau);
        c[7] = 0.02 + 0.02 * (0.01 * (k as f64 + 1.0));
        c[8] = -0.02 - 0.02 * (0.01 * (k as f64 + 1.0));
        sim.step();
    }
    let s = m.require(ObjKind::Site, "gripper0_grip_site").unwrap();
    println!(
        "{} {:?} {:?}",
        cerebra_sim::mujoco_version(),
        sim.site_xpos(s).unwrap(),
        &sim.qpos()[..3]
    );
}
