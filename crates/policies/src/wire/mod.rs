//! The wire formats of policy servers: numpy arrays inside msgpack (openpi's
//! `msgpack_numpy`) and inside JSON (`json_numpy`, OpenVLA's REST deploy).
//!
//! A query is a [`Request`]: named fields in order, each an array, a text or a JSON value. Each
//! format encodes it the way its Python peer does, and decodes the reply into a tree from which
//! the action array is read.

pub mod json_numpy;
pub mod msgpack_numpy;
mod ndarray;

pub use ndarray::{ArrayError, Dtype, NdArray};

/// One field of a query.
#[derive(Debug, Clone, PartialEq)]
pub enum Field {
    /// A numpy array.
    Array(NdArray),
    /// A string.
    Text(String),
    /// Any other JSON-shaped value (an `unnorm_key`, a flag).
    Json(serde_json::Value),
}

/// A query: named fields, in the order they are written.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Request {
    /// `(key, value)` pairs.
    pub fields: Vec<(String, Field)>,
}

impl Request {
    /// The field named `key`.
    pub fn get(&self, key: &str) -> Option<&Field> {
        self.fields.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// Bytes of array payload (images and vectors), the size that dominates encoding.
    pub fn payload_bytes(&self) -> usize {
        self.fields
            .iter()
            .map(|(_, f)| match f {
                Field::Array(a) => a.data.len(),
                Field::Text(t) => t.len(),
                Field::Json(_) => 0,
            })
            .sum()
    }
}

/// Why a reply could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum WireError {
    /// The bytes are not a value of the format.
    #[error("malformed {format} message: {message}")]
    Malformed {
        /// `msgpack` or `json`.
        format: &'static str,
        /// What is wrong.
        message: String,
    },
    /// An array inside is malformed.
    #[error("bad array: {0}")]
    Array(#[from] ArrayError),
    /// The reply has no usable actions.
    #[error("{0}")]
    Actions(String),
}

/// Reads a chunk of 7-D actions from an action array: shape `[7]` (one action) or `[n, d]` with
/// `d ≥ 7` (a chunk; dimensions past the seventh, padding of some models, are dropped).
///
/// # Errors
/// [`WireError::Actions`] for other shapes, an empty chunk, or values that are not finite.
pub fn actions_of(a: &NdArray) -> Result<Vec<[f64; 7]>, WireError> {
    let d = match a.shape.as_slice() {
        [d] | [_, d] => *d,
        s => {
            return Err(WireError::Actions(format!(
                "actions of shape {s:?}: expected [7] or [n, 7]"
            )));
        }
    };
    if d < 7 {
        return Err(WireError::Actions(format!(
            "actions of shape {:?}: fewer than 7 dimensions",
            a.shape
        )));
    }
    let rows = a.rows();
    if rows.is_empty() || a.is_empty() {
        return Err(WireError::Actions("an empty action chunk".into()));
    }
    let mut out = Vec::with_capacity(rows.len());
    for r in rows {
        let mut x = [0.0; 7];
        x.copy_from_slice(&r[..7]);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(WireError::Actions(format!("non-finite action {x:?}")));
        }
        out.push(x);
    }
    Ok(out)
}
