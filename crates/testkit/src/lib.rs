//! What the workspace's tests share: scratch paths under the system temp dir that remove
//! themselves, so that a test leaves nothing behind, also when it fails.
//!
//! ```
//! let dir = cerebra_testkit::Scratch::new("cerebra-testkit-doc");
//! std::fs::create_dir_all(&*dir).unwrap();
//! let kept = dir.to_path_buf();
//! drop(dir);
//! assert!(!kept.exists());
//! ```

use std::ffi::OsStr;
use std::ops::Deref;
use std::path::{Path, PathBuf};

/// `temp_dir()/<name>`: whatever an earlier run left there is removed at once, and the path (a
/// folder with everything in it, or a file) is removed again when this guard is dropped, by a
/// panicking test too. Keep it alive for as long as the test uses the path.
pub struct Scratch(PathBuf);

impl Scratch {
    /// The scratch path `temp_dir()/<name>`, cleared.
    pub fn new(name: &str) -> Scratch {
        let s = Scratch(std::env::temp_dir().join(name));
        s.remove();
        s
    }

    fn remove(&self) {
        let _ = match std::fs::symlink_metadata(&self.0) {
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(&self.0),
            Ok(_) => std::fs::remove_file(&self.0),
            Err(_) => Ok(()),
        };
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        self.remove();
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<OsStr> for Scratch {
    fn as_ref(&self) -> &OsStr {
        self.0.as_os_str()
    }
}
