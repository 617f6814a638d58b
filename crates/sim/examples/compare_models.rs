//! Compares two MJCF files compiled by this MuJoCo: sizes and the physics arrays that matter.
//! Usage: compare_models A.xml B.xml
use mujoco_rs::prelude::MjModel;

fn diff(name: &str, a: &[f64], b: &[f64]) {
    if a.len() != b.len() {
        println!("{name}: length {} vs {}", a.len(), b.len());
        return;
    }
    let (mut worst, mut at) = (0.0f64, 0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let e = (x - y).abs();
        if e > worst {
            worst = e;
            at = i;
        }
    }
    println!(
        "{name}: max |diff| {worst:.3e} at {at} ({} vs {})",
        a.get(at).copied().unwrap_or(0.0),
        b.get(at).copied().unwrap_or(0.0)
    );
}

fn flat<const N: usize>(v: &[[f64; N]]) -> Vec<f64> {
    v.iter().flatten().copied().collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let a = MjModel::from_xml(&args[1]).expect("a");
    let b = MjModel::from_xml(&args[2]).expect("b");
    let (fa, fb) = (a.ffi(), b.ffi());
    println!(
        "nq {} {} nv {} {} nbody {} {} ngeom {} {} nu {} {} nsite {} {} ncam {} {}",
        fa.nq,
        fb.nq,
        fa.nv,
        fb.nv,
        fa.nbody,
        fb.nbody,
        fa.ngeom,
        fb.ngeom,
        fa.nu,
        fb.nu,
        fa.nsite,
        fb.nsite,
        fa.ncam,
        fb.ncam
    );
    diff("body_mass", a.body_mass(), b.body_mass());
    diff(
        "body_inertia",
        &flat(a.body_inertia()),
        &flat(b.body_inertia()),
    );
    diff("body_ipos", &flat(a.body_ipos()), &flat(b.body_ipos()));
    diff("body_pos", &flat(a.body_pos()), &flat(b.body_pos()));
    diff("dof_armature", a.dof_armature(), b.dof_armature());
    diff("dof_damping", a.dof_damping(), b.dof_damping());
    diff(
        "dof_frictionloss",
        a.dof_frictionloss(),
        b.dof_frictionloss(),
    );
    diff(
        "geom_friction",
        &flat(a.geom_friction()),
        &flat(b.geom_friction()),
    );
    diff("geom_size", &flat(a.geom_size()), &flat(b.geom_size()));
    diff(
        "geom_solref",
        &flat(a.geom_solref()),
        &flat(b.geom_solref()),
    );
    diff(
        "actuator_gainprm",
        &a.actuator_gainprm()
            .iter()
            .flat_map(|g| g[..3].to_vec())
            .collect::<Vec<_>>(),
        &b.actuator_gainprm()
            .iter()
            .flat_map(|g| g[..3].to_vec())
            .collect::<Vec<_>>(),
    );
    diff(
        "actuator_ctrlrange",
        &flat(a.actuator_ctrlrange()),
        &flat(b.actuator_ctrlrange()),
    );
    let (oa, ob) = (a.opt(), b.opt());
    println!(
        "opt timestep {} {} impratio {} {} density {} {} viscosity {} {} cone {} {} integrator {} {} iterations {} {} noslip {} {} tolerance {} {}",
        oa.timestep,
        ob.timestep,
        oa.impratio,
        ob.impratio,
        oa.density,
        ob.density,
        oa.viscosity,
        ob.viscosity,
        oa.cone,
        ob.cone,
        oa.integrator,
        ob.integrator,
        oa.iterations,
        ob.iterations,
        oa.noslip_iterations,
        ob.noslip_iterations,
        oa.tolerance,
        ob.tolerance
    );
    println!(
        "disableflags {} {} enableflags {} {}",
        oa.disableflags, ob.disableflags, oa.enableflags, ob.enableflags
    );
}
