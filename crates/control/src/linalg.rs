//! Small dense matrices: just what OSC needs (products, inverse, symmetric pseudo-inverse).

/// A row-major dense matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Mat {
    /// Rows.
    pub r: usize,
    /// Columns.
    pub c: usize,
    /// Entries, row-major.
    pub d: Vec<f64>,
}

impl Mat {
    /// A zero matrix.
    pub fn zeros(r: usize, c: usize) -> Mat {
        Mat {
            r,
            c,
            d: vec![0.0; r * c],
        }
    }
    /// The identity.
    pub fn eye(n: usize) -> Mat {
        let mut m = Mat::zeros(n, n);
        for i in 0..n {
            m.d[i * n + i] = 1.0;
        }
        m
    }
    /// From a row-major slice.
    pub fn from_slice(r: usize, c: usize, s: &[f64]) -> Mat {
        Mat {
            r,
            c,
            d: s[..r * c].to_vec(),
        }
    }
    /// Entry.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.d[i * self.c + j]
    }
    /// Mutable entry.
    pub fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.d[i * self.c + j]
    }
    /// Product.
    pub fn mul(&self, o: &Mat) -> Mat {
        let mut m = Mat::zeros(self.r, o.c);
        for i in 0..self.r {
            for k in 0..self.c {
                let a = self.d[i * self.c + k];
                if a == 0.0 {
                    continue;
                }
                for j in 0..o.c {
                    m.d[i * o.c + j] += a * o.d[k * o.c + j];
                }
            }
        }
        m
    }
    /// Transpose.
    pub fn t(&self) -> Mat {
        let mut m = Mat::zeros(self.c, self.r);
        for i in 0..self.r {
            for j in 0..self.c {
                m.d[j * self.r + i] = self.d[i * self.c + j];
            }
        }
        m
    }
    /// Difference.
    pub fn sub(&self, o: &Mat) -> Mat {
        Mat {
            r: self.r,
            c: self.c,
            d: self.d.iter().zip(&o.d).map(|(a, b)| a - b).collect(),
        }
    }
    /// Stack rows.
    pub fn vstack(&self, o: &Mat) -> Mat {
        let mut d = self.d.clone();
        d.extend_from_slice(&o.d);
        Mat {
            r: self.r + o.r,
            c: self.c,
            d,
        }
    }
}

/// Inverse by Gauss–Jordan elimination with partial pivoting; `None` if singular.
pub fn inv(m: &Mat) -> Option<Mat> {
    let n = m.r;
    let mut a = m.clone();
    let mut b = Mat::eye(n);
    for col in 0..n {
        let p = (col..n).max_by(|&i, &j| a.at(i, col).abs().total_cmp(&a.at(j, col).abs()))?;
        if a.at(p, col).abs() < 1e-300 {
            return None;
        }
        for k in 0..n {
            a.d.swap(col * n + k, p * n + k);
            b.d.swap(col * n + k, p * n + k);
        }
        let piv = a.at(col, col);
        for k in 0..n {
            *a.at_mut(col, k) /= piv;
            *b.at_mut(col, k) /= piv;
        }
        for i in 0..n {
            if i != col {
                let f = a.at(i, col);
                if f != 0.0 {
                    for k in 0..n {
                        let (ak, bk) = (a.at(col, k), b.at(col, k));
                        *a.at_mut(i, k) -= f * ak;
                        *b.at_mut(i, k) -= f * bk;
                    }
                }
            }
        }
    }
    Some(b)
}

/// Pseudo-inverse of a symmetric matrix through a Jacobi eigendecomposition, with NumPy's
/// cutoff (singular values below 1e-15 × the largest are dropped).
pub fn pinv_sym(m: &Mat) -> Mat {
    // Full rank and well conditioned (the usual case away from singularities): the
    // pseudo-inverse is the inverse. Gauss-Jordan is far cheaper than the eigen route.
    if let Some(i) = inv(m) {
        let norm = |a: &Mat| a.d.iter().fold(0.0f64, |x, y| x.max(y.abs()));
        if norm(m) * norm(&i) < 1e10 {
            return i;
        }
    }
    let n = m.r;
    let mut a = m.clone();
    let mut v = Mat::eye(n);
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a.at(i, j).powi(2))
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a.at(p, q);
                if apq.abs() < 1e-300 {
                    continue;
                }
                let theta = (a.at(q, q) - a.at(p, p)) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a.at(k, p), a.at(k, q));
                    *a.at_mut(k, p) = c * akp - s * akq;
                    *a.at_mut(k, q) = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a.at(p, k), a.at(q, k));
                    *a.at_mut(p, k) = c * apk - s * aqk;
                    *a.at_mut(q, k) = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v.at(k, p), v.at(k, q));
                    *v.at_mut(k, p) = c * vkp - s * vkq;
                    *v.at_mut(k, q) = s * vkp + c * vkq;
                }
            }
        }
    }
    let eig: Vec<f64> = (0..n).map(|i| a.at(i, i)).collect();
    let maxe = eig.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let cut = 1e-15 * maxe;
    let mut out = Mat::zeros(n, n);
    for (k, &e) in eig.iter().enumerate() {
        if e.abs() <= cut {
            continue;
        }
        for i in 0..n {
            for j in 0..n {
                *out.at_mut(i, j) += v.at(i, k) * v.at(j, k) / e;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_pinv_agree_on_spd() {
        let m = Mat::from_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let a = inv(&m).unwrap();
        let b = pinv_sym(&m);
        for (x, y) in a.d.iter().zip(&b.d) {
            assert!((x - y).abs() < 1e-12);
        }
        let id = m.mul(&a);
        assert!((id.at(0, 0) - 1.0).abs() < 1e-12 && id.at(0, 1).abs() < 1e-12);
    }
}
