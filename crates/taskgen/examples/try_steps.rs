//! Runs a list of skills on a generation scene under the scripted System 1 in physics and prints
//! how far it gets: the quick way to see whether an object can join a scene's activities.
//! `cargo run --release -p cerebra-taskgen --example try_steps -- SCENE BUDGET SKILL...`
//! (`kitchen 300 'pick(butter_1)' 'place_on(butter_1, wooden_cabinet_1_top_side)'`).
//! `TRY_RENDER=start.png` also writes the agentview camera at the start (hidden objects seated).
//! `CEREBRA_LOG=cerebra_skills=debug` shows what each skill does.
//! `TRY_PLACE=object=region,…` starts objects elsewhere (`chocolate_pudding_1=wooden_cabinet_1_top_region`), hidden there.

use cerebra_bench::starter::Draft;
use cerebra_taskgen::{scenes, verify};
use cerebra_world::{ActionType, MemoryNotes, Skill, TaskType};

fn main() {
    if let Ok(filter) = std::env::var("CEREBRA_LOG") {
        tracing_subscriber::fmt()
            .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
            .with_writer(std::io::stderr)
            .init();
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [key, budget, skills @ ..] = args.as_slice() else {
        eprintln!("usage: try_steps SCENE BUDGET SKILL...");
        std::process::exit(2);
    };
    let Some(scene) = scenes::scene(key) else {
        eprintln!("no scene {key}");
        std::process::exit(2);
    };
    let budget: usize = budget.parse().unwrap_or(300);
    let mut goal = Vec::new();
    for s in skills {
        let Ok(k) = Skill::parse(s) else {
            eprintln!("not a skill: {s}");
            std::process::exit(2);
        };
        let pred = match k.action {
            ActionType::PlaceOn | ActionType::Stack => "On",
            ActionType::PlaceIn => "In",
            _ => continue,
        };
        goal.push(format!("({pred} {} {})", k.args[0], k.args[1]));
    }
    if goal.is_empty() {
        goal.push(format!("(On {} {})", "plate_1", scene.spots[0].0));
    }
    let place: Vec<(String, String)> = std::env::var("TRY_PLACE")
        .unwrap_or_default()
        .split(',')
        .filter_map(|p| p.split_once('='))
        .map(|(o, r)| (o.to_string(), r.to_string()))
        .collect();
    let memory = MemoryNotes {
        hidden_objects: place.iter().map(|(o, _)| o.clone()).collect(),
        ..MemoryNotes::default()
    };
    let draft = Draft {
        id: "try".into(),
        task_type: TaskType::Ideal,
        scene: scene.def,
        instruction: "try".into(),
        place,
        extra: vec![],
        goal,
        steps: skills
            .iter()
            .map(|s| (s.clone(), s.clone(), false))
            .collect(),
        disturbances: vec![],
        memory,
        mismatch: None,
    };
    let task = match verify::compile_checked(&draft, None) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e:?}");
            std::process::exit(1);
        }
    };
    let home = cerebra_assets::Install::discover()
        .map(|i| i.root().to_path_buf())
        .unwrap_or_default();
    if let Ok(png) = std::env::var("TRY_RENDER") {
        render_start(&task, &home, std::path::Path::new(&png));
    }
    match verify::verify_physical(&task, &home, budget) {
        Ok(v) => println!("passed: ticks {:?}", v.ticks),
        Err(e) => println!("failed: {}", e.reason),
    }
}

/// The agentview camera after a fresh seed-0 reset, hidden objects seated, and 50 physics steps.
fn render_start(task: &cerebra_world::Task, home: &std::path::Path, png: &std::path::Path) {
    use cerebra_sim::{ObjKind, RenderSettings, Renderer};
    let scene = cerebra_bench::backend::compose(task, home).expect("the scene composes");
    let mut sim = scene.reset(0, None).expect("a reset");
    cerebra_bench::backend::seat_hidden(
        &mut sim,
        &cerebra_bench::backend::hidden_seats(task, &scene),
    );
    for _ in 0..50 {
        sim.step();
    }
    let cam = sim
        .model()
        .require(ObjKind::Camera, "agentview")
        .expect("agentview");
    let mut r = Renderer::new(sim.model(), 384, 384, RenderSettings::fast(), false).expect("GL");
    r.render(&mut sim, cam).expect("a frame");
    r.save_png(png).expect("the PNG");
}
