//! Compares a compiled MJCF against arrays dumped from Python (`body_mass`, …).
//! Usage: compare_arrays MODEL.xml ARRAYS.json
use mujoco_rs::prelude::MjModel;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let m = MjModel::from_xml(&a[1]).expect("model");
    let text = std::fs::read_to_string(&a[2]).expect("json");
    let get = |k: &str| -> Vec<f64> {
        let i = text.find(&format!("\"{k}\": [")).expect(k) + k.len() + 5;
        let j = text[i..].find(']').unwrap() + i;
        text[i..j]
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect()
    };
    let f3 = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
    let pairs: Vec<(&str, Vec<f64>)> = vec![
        ("body_mass", m.body_mass().to_vec()),
        ("body_inertia", f3(m.body_inertia())),
        ("body_ipos", f3(m.body_ipos())),
        ("dof_armature", m.dof_armature().to_vec()),
        ("dof_damping", m.dof_damping().to_vec()),
        ("dof_frictionloss", m.dof_frictionloss().to_vec()),
        ("geom_friction", f3(m.geom_friction())),
        ("geom_margin", m.geom_margin().to_vec()),
        ("dof_invweight0", m.dof_invweight0().to_vec()),
        (
            "actuator_biasprm",
            m.actuator_biasprm()
                .iter()
                .flat_map(|g| g.to_vec())
                .collect(),
        ),
        (
            "actuator_gainprm",
            m.actuator_gainprm()
                .iter()
                .flat_map(|g| g.to_vec())
                .collect(),
        ),
        (
            "actuator_forcerange",
            m.actuator_forcerange().iter().flatten().copied().collect(),
        ),
        (
            "jnt_range",
            m.jnt_range().iter().flatten().copied().collect(),
        ),
        (
            "geom_solimp",
            m.geom_solimp().iter().flatten().copied().collect(),
        ),
        (
            "geom_solref",
            m.geom_solref().iter().flatten().copied().collect(),
        ),
        (
            "body_iquat",
            m.body_iquat().iter().flatten().copied().collect(),
        ),
    ];
    for (k, mine) in pairs {
        let theirs = get(k);
        if mine.len() != theirs.len() {
            println!("{k}: length {} vs {}", mine.len(), theirs.len());
            continue;
        }
        let mut worst = (0.0f64, 0usize);
        for (i, (x, y)) in mine.iter().zip(&theirs).enumerate() {
            let e = (x - y).abs() / (1e-12 + y.abs().max(1e-9));
            if e > worst.0 {
                worst = (e, i);
            }
        }
        println!(
            "{k}: max rel diff {:.3e} at {} ({} vs {})",
            worst.0, worst.1, mine[worst.1], theirs[worst.1]
        );
    }
}
