//! Where the installed files live: the per-user cache that `setup/setup.sh` fills.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The MuJoCo version the installation carries (`<root>/mujoco-<version>/lib`).
pub const MUJOCO_VERSION: &str = "3.17.0";

/// The installed files, rooted at the cache root.
///
/// The root is, in order: `$CEREBRA_HOME` (made absolute), `$XDG_CACHE_HOME/cerebra`, `~/.cache/cerebra`;
/// empty variables count as unset. This is the rule `setup/fetch.py` follows. Layout below the root:
///
/// ```text
/// manifest.json                      installed packages (name, version, file, sha256)
/// libero/assets/                     LIBERO's asset tree, byte for byte
/// libero/bddl_files/<suite>/*.bddl   the 130 LIBERO tasks
/// libero/init_files/<suite>/         .init / .pruned_init state files
/// robosuite/assets/                  base.xml, robots/panda, grippers, mounts, arenas, textures
/// robosuite/controllers/config/      controller JSON files (osc_pose.json, …)
/// mujoco-3.17.0/lib/                 libmujoco.so.3.17.0
/// ```
///
/// Constructing an `Install` touches no file; [`Install::check`] reports what is missing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Install {
    root: PathBuf,
}

impl Install {
    /// The installation at the cache root named by the environment (see the type's docs).
    ///
    /// Fails only when no root can be derived at all ([`Error::NoCacheRoot`]); it does not check that
    /// anything is installed there.
    pub fn discover() -> Result<Install> {
        let root = resolve_root(
            std::env::var_os("CEREBRA_HOME"),
            std::env::var_os("XDG_CACHE_HOME"),
            std::env::var_os("HOME"),
        )?;
        Ok(Install { root })
    }

    /// The installation at an explicit cache root.
    pub fn at(root: impl Into<PathBuf>) -> Install {
        Install { root: root.into() }
    }

    /// The cache root.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `<root>/manifest.json`.
    pub fn manifest_path(&self) -> PathBuf {
        self.root.join("manifest.json")
    }

    /// LIBERO's asset tree, `<root>/libero/assets` (the catalog's file paths are relative to it).
    pub fn libero_assets_dir(&self) -> PathBuf {
        self.root.join("libero").join("assets")
    }

    /// LIBERO's task files, `<root>/libero/bddl_files` (one folder per suite).
    pub fn bddl_dir(&self) -> PathBuf {
        self.root.join("libero").join("bddl_files")
    }

    /// LIBERO's init-state files, `<root>/libero/init_files` (one folder per suite).
    pub fn init_dir(&self) -> PathBuf {
        self.root.join("libero").join("init_files")
    }

    /// robosuite's model assets, `<root>/robosuite/assets`.
    pub fn robosuite_assets_dir(&self) -> PathBuf {
        self.root.join("robosuite").join("assets")
    }

    /// robosuite's controller configurations, `<root>/robosuite/controllers/config`.
    pub fn robosuite_controllers_dir(&self) -> PathBuf {
        self.root
            .join("robosuite")
            .join("controllers")
            .join("config")
    }

    /// robosuite's `base.xml` (compiler, option and size settings every scene starts from).
    pub fn robosuite_base_xml(&self) -> PathBuf {
        self.robosuite_assets_dir().join("base.xml")
    }

    /// The Franka Panda arm, `robosuite/assets/robots/panda/robot.xml`.
    pub fn panda_robot_xml(&self) -> PathBuf {
        self.robosuite_assets_dir()
            .join("robots")
            .join("panda")
            .join("robot.xml")
    }

    /// The Panda gripper, `robosuite/assets/grippers/panda_gripper.xml`.
    pub fn panda_gripper_xml(&self) -> PathBuf {
        self.robosuite_assets_dir()
            .join("grippers")
            .join("panda_gripper.xml")
    }

    /// The Rethink mount that LIBERO's `MountedPanda` stands on, `robosuite/assets/mounts/rethink_mount.xml`.
    pub fn rethink_mount_xml(&self) -> PathBuf {
        self.robosuite_assets_dir()
            .join("mounts")
            .join("rethink_mount.xml")
    }

    /// The OSC_POSE controller configuration, `robosuite/controllers/config/osc_pose.json`.
    pub fn osc_pose_config(&self) -> PathBuf {
        self.robosuite_controllers_dir().join("osc_pose.json")
    }

    /// The folder holding MuJoCo's shared library, `<root>/mujoco-3.17.0/lib`.
    pub fn mujoco_lib_dir(&self) -> PathBuf {
        self.root
            .join(format!("mujoco-{MUJOCO_VERSION}"))
            .join("lib")
    }

    /// MuJoCo's shared library itself, `<root>/mujoco-3.17.0/lib/libmujoco.so.3.17.0`.
    pub fn mujoco_library(&self) -> PathBuf {
        self.mujoco_lib_dir()
            .join(format!("libmujoco.so.{MUJOCO_VERSION}"))
    }

    /// Reads and parses `manifest.json`.
    pub fn manifest(&self) -> Result<Manifest> {
        let path = self.manifest_path();
        let text = read_to_string(&path, "installation manifest")?;
        serde_json::from_str(&text).map_err(|source| Error::Manifest { path, source })
    }

    /// Every `*.bddl` file below [`Install::bddl_dir`], sorted by path.
    pub fn bddl_files(&self) -> Result<Vec<PathBuf>> {
        let dir = self.bddl_dir();
        if !dir.is_dir() {
            return Err(Error::Missing {
                what: "libero bddl files".into(),
                path: dir,
            });
        }
        let mut out = Vec::new();
        collect_files(&dir, "bddl", &mut out)?;
        out.sort();
        Ok(out)
    }

    /// Checks that every piece of the installation is present, without reading file contents beyond the
    /// manifest. The report lists each item and whether it was found.
    pub fn check(&self) -> CheckReport {
        let mut items = Vec::new();
        let mut item = |what: &str, path: PathBuf, dir: bool| {
            let present = if dir { path.is_dir() } else { path.is_file() };
            items.push(CheckItem {
                what: what.to_owned(),
                path,
                present,
            });
        };
        item("cache root", self.root.clone(), true);
        item("installation manifest", self.manifest_path(), false);
        let assets = self.libero_assets_dir();
        item("libero asset tree", assets.clone(), true);
        for family in [
            "articulated_objects",
            "stable_hope_objects",
            "stable_scanned_objects",
            "turbosquid_objects",
        ] {
            item(&format!("libero {family}"), assets.join(family), true);
        }
        item("libero scenes", assets.join("scenes"), true);
        item("libero textures", assets.join("textures"), true);
        item("libero bddl files", self.bddl_dir(), true);
        item("libero init files", self.init_dir(), true);
        item("robosuite base.xml", self.robosuite_base_xml(), false);
        item("panda robot", self.panda_robot_xml(), false);
        item("panda gripper", self.panda_gripper_xml(), false);
        item("rethink mount", self.rethink_mount_xml(), false);
        item("osc_pose controller config", self.osc_pose_config(), false);
        item("mujoco library", self.mujoco_library(), false);

        let mut manifest_error = None;
        if self.manifest_path().is_file()
            && let Err(err) = self.manifest()
        {
            manifest_error = Some(err.to_string());
        }
        CheckReport {
            root: self.root.clone(),
            items,
            manifest_error,
        }
    }

    /// [`Install::check`], turned into [`Error::Incomplete`] (listing every missing item) when anything is
    /// missing or the manifest does not parse. Its [`Error::hint`] says to run `setup/setup.sh`.
    pub fn require(&self) -> Result<()> {
        self.check().into_result()
    }
}

/// The cache-root rule, as a pure function of the three environment values (see [`Install`]).
pub fn resolve_root(
    cerebra_home: Option<OsString>,
    xdg_cache_home: Option<OsString>,
    home: Option<OsString>,
) -> Result<PathBuf> {
    let nonempty = |v: Option<OsString>| v.filter(|s| !s.is_empty());
    if let Some(root) = nonempty(cerebra_home) {
        let root = PathBuf::from(root);
        return Ok(std::path::absolute(&root).unwrap_or(root));
    }
    if let Some(xdg) = nonempty(xdg_cache_home) {
        return Ok(PathBuf::from(xdg).join("cerebra"));
    }
    match nonempty(home) {
        Some(home) => Ok(PathBuf::from(home).join(".cache").join("cerebra")),
        None => Err(Error::NoCacheRoot),
    }
}

/// One thing [`Install::check`] looked for.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CheckItem {
    /// What it is, e.g. `"libero asset tree"`.
    pub what: String,
    /// Where it should be.
    pub path: PathBuf,
    /// Whether it was found (a directory or a file, as appropriate).
    pub present: bool,
}

/// The result of [`Install::check`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CheckReport {
    /// The cache root that was checked.
    pub root: PathBuf,
    /// Every item looked for, present or not.
    pub items: Vec<CheckItem>,
    /// Set when `manifest.json` exists but does not parse.
    pub manifest_error: Option<String>,
}

impl CheckReport {
    /// Whether everything is present and the manifest parses.
    pub fn is_complete(&self) -> bool {
        self.manifest_error.is_none() && self.items.iter().all(|i| i.present)
    }

    /// The items that are missing.
    pub fn missing(&self) -> impl Iterator<Item = &CheckItem> {
        self.items.iter().filter(|i| !i.present)
    }

    /// `Ok(())` when complete, else [`Error::Incomplete`] listing what is missing (an unparsable manifest is
    /// listed as a missing "valid installation manifest").
    pub fn into_result(self) -> Result<()> {
        if self.is_complete() {
            return Ok(());
        }
        let mut missing: Vec<(String, PathBuf)> = self
            .missing()
            .map(|i| (i.what.clone(), i.path.clone()))
            .collect();
        if self.manifest_error.is_some() {
            missing.push((
                "valid installation manifest".into(),
                self.root.join("manifest.json"),
            ));
        }
        Err(Error::Incomplete {
            root: self.root,
            missing,
        })
    }

    /// A human-readable report: one line per missing item, then the setup hint; or one line saying the
    /// installation is complete.
    pub fn render_text(&self) -> String {
        let mut out = String::new();
        if self.is_complete() {
            out.push_str(&format!(
                "installation at {} is complete\n",
                self.root.display()
            ));
            return out;
        }
        out.push_str(&format!(
            "installation at {} is incomplete:\n",
            self.root.display()
        ));
        for item in self.missing() {
            out.push_str(&format!(
                "  missing {}: {}\n",
                item.what,
                item.path.display()
            ));
        }
        if let Some(err) = &self.manifest_error {
            out.push_str(&format!("  {err}\n"));
        }
        out.push_str(&format!("hint: {}\n", crate::error::SETUP_HINT));
        out
    }
}

/// `manifest.json`: what `setup/setup.sh` installed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format identifier, `"cerebra.install/1"`.
    pub schema: String,
    /// The root the files were installed into.
    pub root: PathBuf,
    /// One entry per fetched package.
    pub packages: Vec<ManifestPackage>,
}

impl Manifest {
    /// The package called `name`, if installed.
    pub fn package(&self, name: &str) -> Option<&ManifestPackage> {
        self.packages.iter().find(|p| p.name == name)
    }
}

/// One installed package.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManifestPackage {
    /// Package name, e.g. `"robosuite"`.
    pub name: String,
    /// Exact version, e.g. `"1.4.1"`.
    pub version: String,
    /// The wheel or archive file it came from.
    pub file: String,
    /// The file's SHA-256, hex.
    pub sha256: String,
}

pub(crate) fn read_to_string(path: &Path, what: &str) -> Result<String> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(text),
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => Err(Error::Missing {
            what: what.to_owned(),
            path: path.to_owned(),
        }),
        Err(source) => Err(Error::Io {
            path: path.to_owned(),
            source,
        }),
    }
}

fn collect_files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) -> Result<()> {
    let io = |source| Error::Io {
        path: dir.to_owned(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.is_dir() {
            collect_files(&path, ext, out)?;
        } else if path.extension().is_some_and(|e| e == ext) {
            out.push(path);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_rule_follows_setup() {
        let s = |v: &str| Some(OsString::from(v));
        assert_eq!(
            resolve_root(s("/x/c"), s("/xdg"), s("/h")).unwrap(),
            PathBuf::from("/x/c")
        );
        assert_eq!(
            resolve_root(s(""), s("/xdg"), s("/h")).unwrap(),
            PathBuf::from("/xdg/cerebra")
        );
        assert_eq!(
            resolve_root(None, s(""), s("/h")).unwrap(),
            PathBuf::from("/h/.cache/cerebra")
        );
        assert!(matches!(
            resolve_root(None, None, None),
            Err(Error::NoCacheRoot)
        ));
        assert!(resolve_root(s("rel"), None, None).unwrap().is_absolute());
    }

    #[test]
    fn check_on_empty_root_lists_everything() {
        let install = Install::at("/nonexistent/cerebra-root");
        let report = install.check();
        assert!(!report.is_complete());
        assert!(report.missing().count() >= 10);
        let text = report.render_text();
        assert!(text.contains("setup/setup.sh"), "{text}");
        let err = report.into_result().unwrap_err();
        assert!(
            err.to_string()
                .starts_with("incomplete installation at /nonexistent/cerebra-root")
        );
        assert_eq!(err.hint(), Some(crate::error::SETUP_HINT));
    }
}
