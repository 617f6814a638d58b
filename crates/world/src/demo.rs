//! RoboCerebraBench `demo.hdf5`: the demonstration whose states are the anchor states
//! (docs/protocol.md §1.2, §2.3).
//!
//! The file follows robomimic's layout; RoboCerebra reads only `data/demo_1`:
//!
//! | dataset | shape | type | meaning |
//! |---|---|---|---|
//! | `data/demo_1/states` | (T, 1 + nq + nv) | float64 | MuJoCo's flattened state per frame: time, qpos, qvel |
//! | `data/demo_1/actions` | (T, 7) | float64 | the 7-D OSC_POSE + gripper action per frame |
//!
//! The anchor state of step `s` is `states[start_frame(s)]`, the start frame coming from the step's
//! `[start, end]` line in `task_description.txt`.
//!
//! Reading and writing use `hdf5-pure`, a pure-Rust HDF5 implementation, so no system library is
//! needed. Checked against files h5py made (`tests/fixtures/make_demo_hdf5.py`), it reads:
//! - what h5py writes by default (contiguous datasets, the earliest file format);
//! - chunked datasets with the gzip (deflate) and shuffle filters, partial edge chunks included;
//! - robomimic's fuller layout (long string attributes, `obs` groups, other demos) in HDF5 1.10's
//!   format (superblock v3, v2 object headers).
//!
//! It does not read chunked datasets that HDF5 2.x writes with `libver="latest"` (data layout
//! message version 5); such a file gives a clean error naming the file and dataset. A file shorter
//! than its superblock's end address is reported as truncated. [`Demo::write`] writes contiguous,
//! uncompressed datasets, which h5py reads.

use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The dataset of the demonstration states.
pub const STATES: &str = "data/demo_1/states";
/// The dataset of the demonstration actions.
pub const ACTIONS: &str = "data/demo_1/actions";
/// The demonstration file name in a case folder.
pub const DEMO_FILE: &str = "demo.hdf5";
/// The width of an action (OSC_POSE delta + gripper).
pub const ACTION_DIM: usize = 7;

/// A 2-D float64 table stored row-major.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Columns per row.
    pub width: usize,
    /// `rows × width` values.
    pub values: Vec<f64>,
}

impl Table {
    /// A table of `width` columns over `values` (its length must be a multiple of `width`).
    pub fn new(width: usize, values: Vec<f64>) -> Table {
        Table { width, values }
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    /// Row `i`, if it exists.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        (i < self.rows()).then(|| &self.values[i * self.width..(i + 1) * self.width])
    }
}

/// One demonstration: its states and actions, frame by frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Demo {
    /// `data/demo_1/states`: T rows of `1 + nq + nv`.
    pub states: Table,
    /// `data/demo_1/actions`: T rows of 7.
    pub actions: Table,
}

/// A `demo.hdf5` could not be read or written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), dataset.map(|d| format!(" (dataset {d})")).unwrap_or_default())]
pub struct DemoError {
    /// The file.
    pub path: PathBuf,
    /// The dataset at fault, when the problem is in one.
    pub dataset: Option<&'static str>,
    /// What is wrong.
    pub message: String,
}

impl DemoError {
    fn new(path: &Path, dataset: Option<&'static str>, message: impl Into<String>) -> DemoError {
        DemoError {
            path: path.to_path_buf(),
            dataset,
            message: message.into(),
        }
    }
}

impl Demo {
    /// Reads `data/demo_1/states` and `data/demo_1/actions` from the file at `path`.
    ///
    /// # Errors
    /// [`DemoError`] naming the file and the dataset: unreadable, not HDF5, truncated or corrupt,
    /// a dataset missing or not 2-D, actions not 7 wide, or states and actions of different lengths.
    pub fn read(path: &Path) -> Result<Demo, DemoError> {
        let bytes = std::fs::read(path)
            .map_err(|e| DemoError::new(path, None, format!("cannot read: {e}")))?;
        Demo::from_bytes(path, bytes)
    }

    /// Reads a demo from the bytes of an HDF5 file (`path` is used in error messages).
    ///
    /// # Errors
    /// As [`Demo::read`].
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Demo, DemoError> {
        // The reader is defensive, but a corrupt file must never take the run down with it.
        let len = bytes.len() as u64;
        let read = std::panic::catch_unwind(|| -> Result<Demo, DemoError> {
            let file = hdf5_pure::File::from_bytes(bytes).map_err(|e| {
                DemoError::new(path, None, format!("not a readable HDF5 file: {e}"))
            })?;
            // As libhdf5 does, a file shorter than the end address its superblock records is
            // truncated, even when the part that is left happens to hold the datasets.
            let sb = file.superblock();
            let eof = sb.base_address.get().saturating_add(sb.eof_address);
            if len < eof {
                return Err(DemoError::new(
                    path,
                    None,
                    format!("truncated: {len} bytes, the superblock says {eof}"),
                ));
            }
            let states = read_table(path, &file, STATES)?;
            let actions = read_table(path, &file, ACTIONS)?;
            Ok(Demo { states, actions })
        });
        let demo = read.unwrap_or_else(|_| {
            Err(DemoError::new(
                path,
                None,
                "the HDF5 reader failed on this file (corrupt or truncated)",
            ))
        })?;
        if demo.actions.width != ACTION_DIM {
            return Err(DemoError::new(
                path,
                Some(ACTIONS),
                format!(
                    "actions are {} wide, {ACTION_DIM} expected",
                    demo.actions.width
                ),
            ));
        }
        if demo.states.rows() != demo.actions.rows() {
            return Err(DemoError::new(
                path,
                Some(STATES),
                format!(
                    "{} states but {} actions",
                    demo.states.rows(),
                    demo.actions.rows()
                ),
            ));
        }
        Ok(demo)
    }

    /// Writes the demo as `data/demo_1/{states,actions}` (contiguous float64), with robomimic's
    /// `total` and `num_samples` attributes.
    ///
    /// # Errors
    /// [`DemoError`] naming the file.
    pub fn write(&self, path: &Path) -> Result<(), DemoError> {
        let t = self.states.rows() as u64;
        let mut b = hdf5_pure::FileBuilder::new();
        let mut data = b.create_group("data");
        data.set_attr("total", hdf5_pure::AttrValue::I64(t as i64));
        let mut demo = data.create_group("demo_1");
        demo.set_attr("num_samples", hdf5_pure::AttrValue::I64(t as i64));
        for (name, table) in [("states", &self.states), ("actions", &self.actions)] {
            demo.create_dataset(name)
                .with_f64_data(&table.values)
                .with_shape(&[table.rows() as u64, table.width as u64]);
        }
        data.add_group(demo.finish());
        b.add_group(data.finish());
        b.write(path)
            .map_err(|e| DemoError::new(path, None, format!("cannot write: {e}")))
    }

    /// The anchor states: `states[start]` for each start frame, shared.
    ///
    /// # Errors
    /// [`DemoError`] naming the states dataset when a start frame lies beyond the demonstration.
    pub fn anchor_states(&self, path: &Path, starts: &[u64]) -> Result<AnchorStates, DemoError> {
        let mut rows = Vec::with_capacity(starts.len());
        for (s, &f) in starts.iter().enumerate() {
            let row = usize::try_from(f)
                .ok()
                .and_then(|f| self.states.row(f))
                .ok_or_else(|| {
                    DemoError::new(
                        path,
                        Some(STATES),
                        format!(
                            "step {} starts at frame {f}, but the demonstration has {} frames",
                            s + 1,
                            self.states.rows()
                        ),
                    )
                })?;
            rows.push(row.to_vec());
        }
        Ok(AnchorStates {
            width: self.states.width,
            states: Arc::new(rows),
        })
    }
}

/// The flattened MuJoCo anchor state of every step (`1 + nq + nv` values each).
#[derive(Debug, Clone, PartialEq)]
pub struct AnchorStates {
    /// Values per state.
    pub width: usize,
    /// One state per step, in step order.
    pub states: Arc<Vec<Vec<f64>>>,
}

fn read_table(path: &Path, file: &hdf5_pure::File, name: &'static str) -> Result<Table, DemoError> {
    let err = |m: String| DemoError::new(path, Some(name), m);
    let ds = file
        .dataset(name)
        .map_err(|e| err(format!("cannot open: {e}")))?;
    let shape = ds
        .shape()
        .map_err(|e| err(format!("cannot read the shape: {e}")))?;
    let &[rows, width] = shape.as_slice() else {
        return Err(err(format!("shape {shape:?} is not 2-D (T, width)")));
    };
    let values = ds
        .read_f64()
        .map_err(|e| err(format!("cannot read the values: {e}")))?;
    let width = usize::try_from(width).map_err(|_| err(format!("width {width} is too large")))?;
    if width == 0 || u64::try_from(values.len()).ok() != rows.checked_mul(width as u64) {
        return Err(err(format!(
            "{} values for shape [{rows}, {width}]",
            values.len()
        )));
    }
    Ok(Table { width, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_index_rows() {
        let t = Table::new(3, (0..6).map(f64::from).collect());
        assert_eq!(t.rows(), 2);
        assert_eq!(t.row(1), Some(&[3.0, 4.0, 5.0][..]));
        assert_eq!(t.row(2), None);
        assert_eq!(Table::default().rows(), 0);
    }
}
