//! Starting the replay policy servers of `tools/policy-servers/` from tests and benches of this
//! workspace: each in its own throw-away virtualenv under `$CEREBRA_HOME/venvs/`, built once by
//! `setup_venv.sh` from hash-pinned requirements.
//!
//! [`ReplayServer::start`] answers [`Unavailable`] (a reason to print, and skip) when the venv
//! cannot be built here: no `python3.11`, no `venv`/`pip`, no network on the first run.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Which replay server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServerKind {
    /// openpi's websocket protocol (`openpi_replay_server.py`, venv `openpi-replay`).
    Openpi,
    /// OpenVLA's REST deploy (`rest_replay_server.py`, venv `rest-replay`).
    Rest,
}

impl ServerKind {
    fn venv(self) -> &'static str {
        match self {
            ServerKind::Openpi => "openpi",
            ServerKind::Rest => "rest",
        }
    }

    fn script(self) -> &'static str {
        match self {
            ServerKind::Openpi => "openpi_replay_server.py",
            ServerKind::Rest => "rest_replay_server.py",
        }
    }

    /// The URL of a server of this kind on a local port.
    pub fn url(self, port: u16) -> String {
        match self {
            ServerKind::Openpi => format!("ws://127.0.0.1:{port}"),
            ServerKind::Rest => format!("http://127.0.0.1:{port}/act"),
        }
    }
}

/// Why no replay server could be started here (print it and skip).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("replay server unavailable: {0}")]
pub struct Unavailable(pub String);

/// The folder of the server scripts in this workspace.
pub fn tools_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/policy-servers")
}

/// Builds (once) the venv of `kind` and returns its python.
///
/// # Errors
/// [`Unavailable`] with setup's message.
pub fn venv_python(kind: ServerKind) -> Result<PathBuf, Unavailable> {
    let out = Command::new("bash")
        .arg(tools_dir().join("setup_venv.sh"))
        .arg(kind.venv())
        .stdin(Stdio::null())
        .output()
        .map_err(|e| Unavailable(format!("cannot run setup_venv.sh: {e}")))?;
    if !out.status.success() {
        return Err(Unavailable(format!(
            "setup_venv.sh {} failed ({}): {}",
            kind.venv(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let py = String::from_utf8_lossy(&out.stdout)
        .lines()
        .last()
        .unwrap_or("")
        .trim()
        .to_string();
    Ok(PathBuf::from(py))
}

/// A free local port (bound and released; a race with another process is possible but rare).
pub fn free_port() -> Option<u16> {
    std::net::TcpListener::bind("127.0.0.1:0")
        .ok()?
        .local_addr()
        .ok()
        .map(|a| a.port())
}

/// A running replay server; killed when dropped.
#[derive(Debug)]
pub struct ReplayServer {
    kind: ServerKind,
    port: u16,
    child: Option<Child>,
}

impl ReplayServer {
    /// Starts a server of `kind` serving `demo` with extra arguments (`--horizon`, `--dump`, …)
    /// on a free port, and waits until it accepts connections.
    ///
    /// # Errors
    /// [`Unavailable`] when the venv cannot be built or the server does not come up.
    pub fn start(
        kind: ServerKind,
        demo: &Path,
        args: &[&str],
    ) -> Result<ReplayServer, Unavailable> {
        let py = venv_python(kind)?;
        let port = free_port().ok_or_else(|| Unavailable("no free local port".into()))?;
        Self::start_on(kind, &py, demo, port, args)
    }

    /// Starts a server on a given port with a given python.
    ///
    /// # Errors
    /// [`Unavailable`] when it does not come up within 20 s.
    pub fn start_on(
        kind: ServerKind,
        python: &Path,
        demo: &Path,
        port: u16,
        args: &[&str],
    ) -> Result<ReplayServer, Unavailable> {
        let child = Command::new(python)
            .arg(tools_dir().join(kind.script()))
            .arg("--demo")
            .arg(demo)
            .arg("--port")
            .arg(port.to_string())
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| Unavailable(format!("cannot start {}: {e}", kind.script())))?;
        let mut s = ReplayServer {
            kind,
            port,
            child: Some(child),
        };
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(20) {
            if let Some(c) = s.child.as_mut()
                && let Ok(Some(status)) = c.try_wait()
            {
                return Err(Unavailable(format!(
                    "{} exited at once: {status}",
                    kind.script()
                )));
            }
            if std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() {
                return Ok(s);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        s.kill();
        Err(Unavailable(format!(
            "{} did not listen on port {port}",
            kind.script()
        )))
    }

    /// Its URL.
    pub fn url(&self) -> String {
        self.kind.url(self.port)
    }

    /// Its port.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Whether the process has exited, with its exit code.
    pub fn exited(&mut self) -> Option<Option<i32>> {
        let c = self.child.as_mut()?;
        c.try_wait().ok().flatten().map(|s| s.code())
    }

    /// Kills the server (SIGKILL) and reaps it.
    pub fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Drop for ReplayServer {
    fn drop(&mut self) {
        self.kill();
    }
}
