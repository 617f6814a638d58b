//! `cerebra doctor`: what is installed where, versions, whether an offscreen frame renders, and
//! which ffmpeg writes the videos.

use serde::Serialize;

use cerebra_assets::{CheckReport, Install, Manifest};

use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// Doctor options.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub output_format: OutputFormat,
    /// Size of the test frame, in pixels per side.
    #[arg(long, default_value_t = 64)]
    pub size: usize,
}

/// Everything the doctor found; serialized as `cerebra.doctor/1`.
#[derive(Debug, Serialize)]
struct Report {
    schema: &'static str,
    cerebra_version: &'static str,
    cache_root: Option<String>,
    cache_root_error: Option<String>,
    installation: Option<CheckReport>,
    packages: Option<Manifest>,
    mujoco: Mujoco,
    render: Render,
    video: Video,
    ok: bool,
}

#[derive(Debug, Serialize)]
struct Video {
    ok: bool,
    program: String,
    version: Option<String>,
}

#[derive(Debug, Serialize)]
struct Mujoco {
    version: String,
    expected: &'static str,
    library: Option<String>,
}

#[derive(Debug, Serialize)]
struct Render {
    ok: bool,
    width: Option<usize>,
    height: Option<usize>,
    mean_pixel: Option<f64>,
    gl_driver: Option<String>,
    elapsed_ms: Option<f64>,
    error: Option<String>,
    /// The mesh detail level the fast settings draw at.
    mesh_detail: &'static str,
}

/// Runs the doctor: exit 0 when everything works, 1 when something is missing or broken.
pub fn run(_global: &Global, args: Args) -> anyhow::Result<Status> {
    let report = gather(args.size);
    match args.output_format {
        OutputFormat::Json => print_json(&report)?,
        OutputFormat::Text => print_stdout(&render_text(&report))?,
    }
    Ok(if report.ok {
        Status::Success
    } else {
        Status::Failure
    })
}

fn gather(size: usize) -> Report {
    let (install, cache_root_error) = match Install::discover() {
        Ok(i) => (Some(i), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let installation = install.as_ref().map(Install::check);
    let packages = install.as_ref().and_then(|i| i.manifest().ok());
    let mujoco = Mujoco {
        version: cerebra_sim::mujoco_version(),
        expected: "3.17.0",
        library: loaded_library("libmujoco"),
    };
    let render = match cerebra_sim::render_check(size, size) {
        Ok(r) => Render {
            ok: r.mean_pixel > 0.0,
            width: Some(r.width),
            height: Some(r.height),
            mean_pixel: Some(r.mean_pixel),
            gl_driver: r.gl_renderer,
            elapsed_ms: Some(r.elapsed_ms),
            error: (r.mean_pixel <= 0.0).then(|| "the frame is all black".to_owned()),
            mesh_detail: cerebra_sim::MeshDetail::default().name(),
        },
        Err(e) => Render {
            ok: false,
            width: None,
            height: None,
            mean_pixel: None,
            gl_driver: None,
            elapsed_ms: None,
            error: Some(e.to_string()),
            mesh_detail: cerebra_sim::MeshDetail::default().name(),
        },
    };
    let program = cerebra_bench::video::ffmpeg();
    let version = std::process::Command::new(program)
        .arg("-version")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| {
            // "ffmpeg version 7.0.2-static https://… Copyright …": the first three words.
            let text = String::from_utf8_lossy(&o.stdout);
            let words: Vec<&str> = text.split_whitespace().take(3).collect();
            (!words.is_empty()).then(|| words.join(" "))
        });
    let video = Video {
        ok: version.is_some(),
        program: program.display().to_string(),
        version,
    };
    let ok = installation.as_ref().is_some_and(CheckReport::is_complete)
        && mujoco.version == mujoco.expected
        && render.ok
        && video.ok;
    Report {
        schema: "cerebra.doctor/1",
        cerebra_version: env!("CARGO_PKG_VERSION"),
        cache_root: install.as_ref().map(|i| i.root().display().to_string()),
        cache_root_error,
        installation,
        packages,
        mujoco,
        render,
        video,
        ok,
    }
}

/// The path of a shared library this process has mapped whose file name starts with `prefix`.
fn loaded_library(prefix: &str) -> Option<String> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines()
        .filter_map(|l| l.split_whitespace().nth(5))
        .find(|p| p.rsplit('/').next().is_some_and(|f| f.starts_with(prefix)))
        .map(str::to_owned)
}

fn render_text(r: &Report) -> String {
    let mut out = format!("cerebra {}\n", r.cerebra_version);
    let mark = |ok: bool| if ok { "ok  " } else { "FAIL" };
    match (&r.cache_root, &r.cache_root_error) {
        (Some(root), _) => out.push_str(&format!("ok   cache root   {root}\n")),
        (None, Some(e)) => out.push_str(&format!("FAIL cache root   {e}\n")),
        _ => {}
    }
    if let Some(pkgs) = &r.packages {
        for p in &pkgs.packages {
            out.push_str(&format!(
                "ok   package      {} {} (sha256 {}…)\n",
                p.name,
                p.version,
                &p.sha256[..p.sha256.len().min(12)]
            ));
        }
    }
    if let Some(inst) = &r.installation {
        if inst.is_complete() {
            out.push_str(&format!(
                "ok   installation {} items present\n",
                inst.items.len()
            ));
        } else {
            for line in inst.render_text().lines() {
                out.push_str(&format!("FAIL installation {line}\n"));
            }
        }
    }
    out.push_str(&format!(
        "{} mujoco       {} loaded (expected {}) from {}\n",
        mark(r.mujoco.version == r.mujoco.expected),
        r.mujoco.version,
        r.mujoco.expected,
        r.mujoco.library.as_deref().unwrap_or("an unknown path")
    ));
    let rd = &r.render;
    match &rd.error {
        None => out.push_str(&format!(
            "ok   render       offscreen {}x{} frame in {:.0} ms, mean pixel {:.1}, GL driver {}, meshes at {} detail\n",
            rd.width.unwrap_or(0),
            rd.height.unwrap_or(0),
            rd.elapsed_ms.unwrap_or(0.0),
            rd.mean_pixel.unwrap_or(0.0),
            rd.gl_driver.as_deref().unwrap_or("unknown"),
            rd.mesh_detail
        )),
        Some(e) => out.push_str(&format!(
            "FAIL render       {e}\n     hint: offscreen rendering needs EGL with Mesa (Debian: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)\n"
        )),
    }
    match &r.video.version {
        Some(v) => out.push_str(&format!("ok   video        {} ({v})\n", r.video.program)),
        None => out.push_str(&format!(
            "FAIL video       {} does not run\n     hint: setup/setup.sh installs ffmpeg into the cache; CEREBRA_FFMPEG names another\n",
            r.video.program
        )),
    }
    out.push_str(if r.ok {
        "everything works\n"
    } else {
        "problems found\n"
    });
    out
}
