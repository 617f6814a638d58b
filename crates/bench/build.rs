//! Stamps the build with a digest of System 1's sources (the scripted skills, the policy layer,
//! the controller, the environment and the scene composer), so anchor states recorded by the
//! scripted GT run are cached per version of the code that produced them.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default()).join("..");
    let mut all = Vec::new();
    for c in ["skills", "policies", "control", "env", "scene", "sim"] {
        let dir = root.join(c).join("src");
        println!("cargo:rerun-if-changed={}", dir.display());
        files(&dir, &mut all);
    }
    all.sort();
    // FNV-1a over the relative paths and contents.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in &all {
        let rel = p
            .strip_prefix(&root)
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned();
        let body = std::fs::read(p).unwrap_or_default();
        for b in rel.as_bytes().iter().chain(&body) {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    println!("cargo:rustc-env=CEREBRA_SYSTEM1_DIGEST={h:016x}");
}
