//! A dense array as numpy describes it: a dtype string, a shape and C-order bytes.

use std::fmt;

/// The element types the wire formats carry (numpy's `dtype.str`, little-endian or byte-sized).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    /// `|b1`.
    Bool,
    /// `|u1`.
    U8,
    /// `|i1`.
    I8,
    /// `<i4`.
    I32,
    /// `<i8`.
    I64,
    /// `<f4`.
    F32,
    /// `<f8`.
    F64,
}

impl Dtype {
    /// numpy's `dtype.str` (`|u1`, `<f4`, …).
    pub fn descr(self) -> &'static str {
        match self {
            Dtype::Bool => "|b1",
            Dtype::U8 => "|u1",
            Dtype::I8 => "|i1",
            Dtype::I32 => "<i4",
            Dtype::I64 => "<i8",
            Dtype::F32 => "<f4",
            Dtype::F64 => "<f8",
        }
    }

    /// Parses numpy's `dtype.str`; `None` for big-endian, complex, object and other kinds.
    pub fn parse(s: &str) -> Option<Dtype> {
        Some(match s {
            "|b1" | "b1" | "?" => Dtype::Bool,
            "|u1" | "u1" => Dtype::U8,
            "|i1" | "i1" => Dtype::I8,
            "<i4" => Dtype::I32,
            "<i8" => Dtype::I64,
            "<f4" => Dtype::F32,
            "<f8" => Dtype::F64,
            _ => return None,
        })
    }

    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Dtype::Bool | Dtype::U8 | Dtype::I8 => 1,
            Dtype::I32 | Dtype::F32 => 4,
            Dtype::I64 | Dtype::F64 => 8,
        }
    }
}

impl fmt::Display for Dtype {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.descr())
    }
}

/// Why bytes do not make an array.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ArrayError {
    /// The dtype is not one the wire formats carry here.
    #[error("unsupported dtype '{0}' (expected one of |b1 |u1 |i1 <i4 <i8 <f4 <f8)")]
    Dtype(String),
    /// The byte count does not fit the shape and dtype.
    #[error("{got} data bytes do not fit shape {shape:?} of dtype {dtype} ({needed} needed)")]
    Size {
        /// Bytes given.
        got: usize,
        /// Bytes the shape needs.
        needed: usize,
        /// The shape.
        shape: Vec<usize>,
        /// The dtype.
        dtype: Dtype,
    },
}

/// A dense C-order array.
#[derive(Debug, Clone, PartialEq)]
pub struct NdArray {
    /// Element type.
    pub dtype: Dtype,
    /// Shape (`[]` for a 0-d array).
    pub shape: Vec<usize>,
    /// `product(shape) × dtype.size()` bytes, C order, little-endian.
    pub data: Vec<u8>,
}

impl NdArray {
    /// An array from parts, checking the byte count.
    ///
    /// # Errors
    /// [`ArrayError::Size`] when `data` does not fit.
    pub fn new(dtype: Dtype, shape: Vec<usize>, data: Vec<u8>) -> Result<NdArray, ArrayError> {
        let needed = shape
            .iter()
            .try_fold(dtype.size(), |n, &d| n.checked_mul(d))
            .unwrap_or(usize::MAX);
        if data.len() != needed {
            return Err(ArrayError::Size {
                got: data.len(),
                needed,
                shape,
                dtype,
            });
        }
        Ok(NdArray { dtype, shape, data })
    }

    /// A `uint8` array (an image `[h, w, 3]`).
    ///
    /// # Panics
    /// Never: a size mismatch is a bug of the caller and is caught by a debug assertion; the
    /// array is then still well-formed with the bytes given as a flat vector.
    pub fn u8(shape: Vec<usize>, data: Vec<u8>) -> NdArray {
        let n: usize = shape.iter().product();
        debug_assert_eq!(n, data.len(), "uint8 array of shape {shape:?}");
        if n == data.len() {
            NdArray {
                dtype: Dtype::U8,
                shape,
                data,
            }
        } else {
            NdArray {
                dtype: Dtype::U8,
                shape: vec![data.len()],
                data,
            }
        }
    }

    /// A 1-d `float64` array.
    pub fn f64(values: &[f64]) -> NdArray {
        NdArray {
            dtype: Dtype::F64,
            shape: vec![values.len()],
            data: values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        }
    }

    /// A 2-d `float64` array from rows of equal length.
    pub fn f64_rows(rows: &[[f64; 7]]) -> NdArray {
        NdArray {
            dtype: Dtype::F64,
            shape: vec![rows.len(), 7],
            data: rows
                .iter()
                .flatten()
                .flat_map(|v| v.to_le_bytes())
                .collect(),
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether it holds no element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The elements as `f64`, in C order.
    pub fn to_f64(&self) -> Vec<f64> {
        let c = |b: &[u8], n: usize| -> Vec<u8> { b[..n].to_vec() };
        self.data
            .chunks_exact(self.dtype.size())
            .map(|b| match self.dtype {
                Dtype::Bool | Dtype::U8 => f64::from(b[0]),
                Dtype::I8 => f64::from(b[0] as i8),
                Dtype::I32 => f64::from(i32::from_le_bytes(c(b, 4).try_into().unwrap_or([0; 4]))),
                Dtype::I64 => i64::from_le_bytes(c(b, 8).try_into().unwrap_or([0; 8])) as f64,
                Dtype::F32 => f64::from(f32::from_le_bytes(c(b, 4).try_into().unwrap_or([0; 4]))),
                Dtype::F64 => f64::from_le_bytes(c(b, 8).try_into().unwrap_or([0; 8])),
            })
            .collect()
    }

    /// The array as rows of its last axis (a chunk of actions `[n, d]`, or one action `[d]`).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        let v = self.to_f64();
        match self.shape.as_slice() {
            [] => vec![v],
            [_] => vec![v],
            s => {
                let d = s[s.len() - 1].max(1);
                v.chunks(d).map(<[f64]>::to_vec).collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dtypes_round_trip_and_reject_big_endian() {
        for d in [
            Dtype::Bool,
            Dtype::U8,
            Dtype::I8,
            Dtype::I32,
            Dtype::I64,
            Dtype::F32,
            Dtype::F64,
        ] {
            assert_eq!(Dtype::parse(d.descr()), Some(d));
        }
        assert_eq!(Dtype::parse(">f4"), None);
        assert_eq!(Dtype::parse("<c8"), None);
    }

    #[test]
    fn rows_split_the_last_axis() {
        let a = NdArray::f64_rows(&[[1.0; 7], [2.0; 7]]);
        assert_eq!(a.rows().len(), 2);
        assert_eq!(a.rows()[1][6], 2.0);
        let f = NdArray::new(
            Dtype::F32,
            vec![3],
            [1f32, 2.0, 3.0]
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect(),
        )
        .unwrap();
        assert_eq!(f.to_f64(), vec![1.0, 2.0, 3.0]);
        assert!(NdArray::new(Dtype::F32, vec![2], vec![0; 4]).is_err());
        assert!(NdArray::new(Dtype::F64, vec![1 << 40, 1 << 40], vec![0; 8]).is_err());
    }
}
