//! LIBERO `.init` / `.pruned_init` files: a `torch.save` zip holding a pickled NumPy
//! `float64` array of shape `(N, 1 + nq + nv)`, one flattened MuJoCo state per row.
//!
//! Read by hand (zip directory of stored entries, then the few pickle opcodes NumPy emits);
//! no Python at run time.

use std::path::Path;

use crate::SceneError;

/// The rows of an init-state file: each `[time, qpos…, qvel…]`.
#[derive(Debug, Clone, PartialEq)]
pub struct InitStates {
    /// Row width, `1 + nq + nv`.
    pub width: usize,
    /// The rows.
    pub rows: Vec<Vec<f64>>,
}

impl InitStates {
    /// Reads a file.
    pub fn read(path: &Path) -> Result<InitStates, SceneError> {
        let bytes = std::fs::read(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        InitStates::from_bytes(&bytes).map_err(|message| SceneError::InitFile {
            path: path.display().to_string(),
            message,
        })
    }

    /// Parses the bytes of a file.
    pub fn from_bytes(bytes: &[u8]) -> Result<InitStates, String> {
        let pkl = zip_entry(bytes, "data.pkl")?;
        parse_pickle(pkl)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

fn u16le(b: &[u8], at: usize) -> Result<usize, String> {
    b.get(at..at + 2)
        .map(|s| u16::from_le_bytes([s[0], s[1]]) as usize)
        .ok_or_else(|| "truncated zip".to_string())
}
fn u32le(b: &[u8], at: usize) -> Result<usize, String> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]) as usize)
        .ok_or_else(|| "truncated zip".to_string())
}

/// Finds a stored entry whose name ends with `suffix` via the central directory.
fn zip_entry<'a>(b: &'a [u8], suffix: &str) -> Result<&'a [u8], String> {
    // End of central directory record.
    let eocd = (0..b.len().saturating_sub(21))
        .rev()
        .find(|&i| b[i..i + 4] == [0x50, 0x4b, 0x05, 0x06])
        .ok_or("not a zip archive (no end-of-directory record)")?;
    let entries = u16le(b, eocd + 10)?;
    let mut at = u32le(b, eocd + 16)?;
    for _ in 0..entries {
        if b.get(at..at + 4) != Some(&[0x50, 0x4b, 0x01, 0x02]) {
            return Err("corrupt zip central directory".into());
        }
        let method = u16le(b, at + 10)?;
        let csize = u32le(b, at + 20)?;
        let nlen = u16le(b, at + 28)?;
        let xlen = u16le(b, at + 30)?;
        let clen = u16le(b, at + 32)?;
        let local = u32le(b, at + 42)?;
        let name = String::from_utf8_lossy(b.get(at + 46..at + 46 + nlen).ok_or("truncated zip")?);
        if name.ends_with(suffix) {
            if method != 0 {
                return Err(format!(
                    "entry {name} is compressed (method {method}); only stored entries are read"
                ));
            }
            let lnlen = u16le(b, local + 26)?;
            let lxlen = u16le(b, local + 28)?;
            let start = local + 30 + lnlen + lxlen;
            return b
                .get(start..start + csize)
                .ok_or_else(|| "truncated zip entry".to_string());
        }
        at += 46 + nlen + xlen + clen;
    }
    Err(format!("no entry ending in {suffix}"))
}

fn read_int(p: &[u8], at: &mut usize) -> Result<i64, String> {
    let op = *p.get(*at).ok_or("truncated pickle")?;
    *at += 1;
    let v = match op {
        b'K' => {
            let v = *p.get(*at).ok_or("truncated pickle")? as i64;
            *at += 1;
            v
        }
        b'M' => {
            let v = u16::from_le_bytes([p[*at], p[*at + 1]]) as i64;
            *at += 2;
            v
        }
        b'J' => {
            let s = p.get(*at..*at + 4).ok_or("truncated pickle")?;
            *at += 4;
            i32::from_le_bytes([s[0], s[1], s[2], s[3]]) as i64
        }
        other => return Err(format!("expected an int opcode, found 0x{other:02x}")),
    };
    Ok(v)
}

fn find(p: &[u8], needle: &[u8], from: usize) -> Option<usize> {
    p.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|i| i + from)
}

fn parse_pickle(p: &[u8]) -> Result<InitStates, String> {
    let nd = find(p, b"numpy\nndarray\n", 0).ok_or("pickle holds no numpy ndarray")?;
    // BUILD args: MARK, version, shape tuple, dtype, fortran flag, raw bytes.
    let dt = find(p, b"numpy\ndtype\n", nd).ok_or("pickle has no dtype")?;
    let mark = p[..dt]
        .iter()
        .rposition(|&c| c == b'(')
        .ok_or("no MARK before dtype")?;
    let mut at = mark + 1;
    let _version = read_int(p, &mut at)?;
    let mut shape = Vec::new();
    while p.get(at).is_some_and(|c| matches!(c, b'K' | b'M' | b'J')) {
        shape.push(read_int(p, &mut at)? as usize);
    }
    if shape.len() != 2 {
        return Err(format!("expected a 2-D array, found shape {shape:?}"));
    }
    if find(p, b"f8", dt).is_none_or(|i| i > dt + 40) || find(p, b"<", dt).is_none() {
        return Err("array is not little-endian float64".into());
    }
    let (n, w) = (shape[0], shape[1]);
    // The raw data: BINUNICODE ('X', u32 length, UTF-8 text whose code points are the bytes).
    let mut best: Option<(usize, usize)> = None;
    let mut i = dt;
    while let Some(x) = find(p, b"X", i) {
        if x + 5 > p.len() {
            break;
        }
        let len = u32::from_le_bytes([p[x + 1], p[x + 2], p[x + 3], p[x + 4]]) as usize;
        if x + 5 + len <= p.len() && best.is_none_or(|(_, l)| len > l) {
            best = Some((x + 5, len));
        }
        i = x + 1;
        if len > 8 * n * w / 2 && best.is_some() {
            break;
        }
    }
    let (start, len) = best.ok_or("no raw data in pickle")?;
    let text = std::str::from_utf8(&p[start..start + len])
        .map_err(|e| format!("raw data is not UTF-8: {e}"))?;
    let mut raw = Vec::with_capacity(n * w * 8);
    for ch in text.chars() {
        let c = ch as u32;
        if c > 255 {
            return Err("raw data has a code point above 255".into());
        }
        raw.push(c as u8);
    }
    if raw.len() != n * w * 8 {
        return Err(format!(
            "raw data has {} bytes, shape ({n}, {w}) needs {}",
            raw.len(),
            n * w * 8
        ));
    }
    let vals: Vec<f64> = raw
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    Ok(InitStates {
        width: w,
        rows: vals.chunks_exact(w).map(<[f64]>::to_vec).collect(),
    })
}
