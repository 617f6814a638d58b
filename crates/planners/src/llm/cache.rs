//! A response cache keyed by the request: one JSON file per distinct request body.
//!
//! The key is a 128-bit FNV-1a hash of the canonical request JSON (model, messages, sampling
//! settings; never the API key). Each file stores the full request next to the answer, and a lookup
//! compares them, so a hash collision can never return a wrong answer. Replaying a run from the cache
//! needs no server and gives the same results.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// 128-bit FNV-1a of `bytes`, as 32 hex digits.
pub fn fnv128_hex(bytes: &[u8]) -> String {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in bytes {
        h ^= *b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    format!("{h:032x}")
}

/// A cached answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CachedReply {
    /// The message content.
    pub content: String,
    /// Prompt tokens the server reported.
    pub prompt_tokens: u64,
    /// Completion tokens the server reported.
    pub completion_tokens: u64,
}

#[derive(Debug, Serialize, Deserialize)]
struct Entry {
    request: Value,
    reply: CachedReply,
}

/// A cache directory.
#[derive(Debug, Clone)]
pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    /// A cache in `dir` (created on first store).
    pub fn new(dir: &Path) -> Cache {
        Cache {
            dir: dir.to_path_buf(),
        }
    }

    fn path(&self, request: &Value) -> PathBuf {
        self.dir.join(format!(
            "{}.json",
            fnv128_hex(request.to_string().as_bytes())
        ))
    }

    /// The stored answer to exactly this request.
    pub fn get(&self, request: &Value) -> Option<CachedReply> {
        let text = std::fs::read_to_string(self.path(request)).ok()?;
        let e: Entry = serde_json::from_str(&text).ok()?;
        (e.request == *request).then_some(e.reply)
    }

    /// Stores an answer (written to a temporary file and renamed, so readers never see half a file).
    ///
    /// # Errors
    /// I/O errors.
    pub fn put(&self, request: &Value, reply: &CachedReply) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let p = self.path(request);
        let tmp = p.with_extension(format!("tmp{}", std::process::id()));
        let e = Entry {
            request: request.clone(),
            reply: reply.clone(),
        };
        std::fs::write(&tmp, serde_json::to_vec(&e).map_err(std::io::Error::other)?)?;
        std::fs::rename(tmp, p)
    }
}
