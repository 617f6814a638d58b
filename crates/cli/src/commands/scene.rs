//! `cerebra scene probe|render|export-mjcf`: build a LIBERO task's scene and look at it.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use cerebra_assets::Install;
use cerebra_env::{CompiledTask, init_row};
use cerebra_scene::AssetPaths;
use cerebra_sim::{MeshDetail, ObjKind, RenderSettings, Renderer, Sim};

use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// How to put the scene into a state.
#[derive(Debug, Clone, clap::Args)]
pub struct StateArgs {
    /// A LIBERO `.init` / `.pruned_init` file (default: the task's own `.pruned_init`).
    #[arg(long)]
    init: Option<PathBuf>,
    /// Row of the init file to load; without it, the objects stay where the reset sampled them.
    #[arg(long)]
    row: Option<usize>,
    /// Seed of the reset draws (`env.seed(S)`; fixture poses come from it).
    #[arg(long, default_value_t = 0)]
    seed: u32,
}

/// Scene subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// Load a state and print poses, the end effector, the gripper and the goal atoms.
    Probe {
        /// The BDDL task file.
        bddl: PathBuf,
        #[command(flatten)]
        state: StateArgs,
        /// A JSON list of 7-D actions to run after loading (OSC_POSE, 20 Hz).
        #[arg(long)]
        actions: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
    /// Render one camera to a PNG (image order, top row first).
    Render {
        /// The BDDL task file.
        bddl: PathBuf,
        #[command(flatten)]
        state: StateArgs,
        /// Camera name (agentview, robot0_eye_in_hand, frontview, birdview, …).
        #[arg(long, default_value = "agentview")]
        camera: String,
        /// Image width and height in pixels.
        #[arg(long, default_value_t = 256)]
        size: usize,
        #[command(flatten)]
        look: LookArgs,
        /// Output PNG.
        #[arg(short, long)]
        output: PathBuf,
        /// Also write the depth image beside it (`NAME_depth.png`, 16-bit grey, normalised to
        /// the frame's nearest and farthest pixel).
        #[arg(long)]
        depth: bool,
    },
    /// Print the composed MJCF.
    ExportMjcf {
        /// The BDDL task file.
        bddl: PathBuf,
    },
}

fn load(bddl: &Path) -> anyhow::Result<CompiledTask> {
    let install = Install::discover()?;
    let libero = install.libero_assets_dir();
    if !libero.is_dir() {
        bail!(
            "LIBERO assets not found at {}; run setup/setup.sh",
            libero.display()
        );
    }
    CompiledTask::load(bddl, &AssetPaths::of(&install))
        .with_context(|| format!("could not build the scene of {}", bddl.display()))
}

fn default_init(bddl: &Path) -> Option<PathBuf> {
    let suite = bddl.parent()?.file_name()?;
    let stem = bddl.file_stem()?.to_str()?;
    Some(
        Install::discover()
            .ok()?
            .init_dir()
            .join(suite)
            .join(format!("{stem}.pruned_init")),
    )
}

fn state_row(bddl: &Path, s: &StateArgs) -> anyhow::Result<Option<Vec<f64>>> {
    Ok(match s.row {
        None => None,
        Some(k) => {
            let file = s
                .init
                .clone()
                .or_else(|| default_init(bddl))
                .context("no init file given")?;
            Some(init_row(&file, k).with_context(|| format!("could not read {}", file.display()))?)
        }
    })
}

fn state(task: &CompiledTask, bddl: &Path, s: &StateArgs) -> anyhow::Result<Sim> {
    let row = state_row(bddl, s)?;
    Ok(task.reset(s.seed, row.as_deref())?)
}

/// Runs a scene subcommand.
pub fn run(_global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    match cmd {
        Cmd::Probe {
            bddl,
            state: s,
            actions,
            output_format,
        } => {
            let task = load(&bddl)?;
            let row = state_row(&bddl, &s)?;
            let (mut sim, mut ctl) = task.reset_with_controller(s.seed, row.as_deref())?;
            if let Some(path) = actions {
                let text = std::fs::read_to_string(&path)
                    .with_context(|| format!("could not read {}", path.display()))?;
                let list: Vec<Vec<f64>> = serde_json::from_str(&text).with_context(|| {
                    format!("{} is not a JSON list of 7-D actions", path.display())
                })?;
                for (k, a) in list.iter().enumerate() {
                    let a7: [f64; 7] = a.as_slice().try_into().map_err(|_| {
                        anyhow::anyhow!(
                            "action {k} in {} has {} values, expected 7",
                            path.display(),
                            a.len()
                        )
                    })?;
                    ctl.step(&mut sim, &a7);
                }
            }
            let p = task.probe(&sim)?;
            match output_format {
                OutputFormat::Json => print_json(&p)?,
                OutputFormat::Text => {
                    let mut t = format!(
                        "nq {} nv {}\neef {:?} quat_xyzw {:?} gripper {:?}\n",
                        p.nq, p.nv, p.eef_pos, p.eef_quat_xyzw, p.gripper_qpos
                    );
                    for (n, o) in &p.objects {
                        t += &format!("{n:40} pos {:?} quat {:?}\n", o.pos, o.quat_wxyz);
                    }
                    for a in &p.goal.atoms {
                        t += &format!("{} {} = {}\n", a.pred, a.args.join(" "), a.value);
                    }
                    t += &format!("success {}\n", p.goal.success);
                    print_stdout(&t)?;
                }
            }
            Ok(Status::Success)
        }
        Cmd::Render {
            bddl,
            state: s,
            camera,
            size,
            look,
            output,
            depth,
        } => {
            let task = load(&bddl)?;
            let mut sim = state(&task, &bddl, &s)?;
            let cam = sim.model().require(ObjKind::Camera, &camera)?;
            let mut r = Renderer::new(sim.model(), size, size, look.settings(), depth)?;
            let markers = cerebra_env::visual_markers(&task, &sim);
            r.render_with_markers(&mut sim, cam, &markers)?;
            r.save_png(&output)?;
            if depth {
                let stem = output
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .unwrap_or("image");
                let path = output.with_file_name(format!("{stem}_depth.png"));
                let (near, far) = r.save_depth_png(&path)?;
                eprintln!(
                    "depth: {} ({near:.3} m black to {far:.3} m white)",
                    path.display()
                );
            }
            Ok(Status::Success)
        }
        Cmd::ExportMjcf { bddl } => {
            let task = load(&bddl)?;
            print_stdout(&task.scene.mjcf_text())?;
            Ok(Status::Success)
        }
    }
}

/// How images are rendered: the fast settings at a mesh detail level, or LIBERO's look.
#[derive(Debug, Clone, clap::Args)]
pub struct LookArgs {
    /// Render as LIBERO does: shadows, 4× multisampling and the meshes at full detail (much
    /// slower on software GL).
    #[arg(long)]
    pub libero_quality: bool,
    /// Mesh detail: full (the assets' meshes), fine, balanced or coarse; physics never changes
    /// with it (default: the fast settings' level, full with --libero-quality; see
    /// `cerebra bench render`).
    #[arg(long, value_parser = parse_detail)]
    pub mesh_detail: Option<MeshDetail>,
}

impl LookArgs {
    /// The render settings asked for.
    pub fn settings(&self) -> RenderSettings {
        let base = if self.libero_quality {
            RenderSettings::libero()
        } else {
            RenderSettings::fast()
        };
        match self.mesh_detail {
            Some(d) => base.with_detail(d),
            None => base,
        }
    }
}

fn parse_detail(s: &str) -> Result<MeshDetail, String> {
    MeshDetail::parse(s).ok_or_else(|| {
        let names: Vec<&str> = MeshDetail::ALL.iter().map(|d| d.name()).collect();
        format!("unknown mesh detail '{s}' (one of {})", names.join(", "))
    })
}
