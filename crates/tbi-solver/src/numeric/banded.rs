//! Symmetric positive definite banded matrices: assembly, Cholesky factorisation and solves,
//! in O(n p²) and O(n p) for half-bandwidth p (the rail, pad, sleeper and ballast system of
//! the track layer: p = 5 for a thousand or more unknowns, never dense).

/// A symmetric n×n matrix with a\[i\]\[j\] = 0 for |i − j| > p, its lower band stored by rows:
/// row i keeps columns i − p … i, entry (i, j) at `i·(p + 1) + (j + p − i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SymBanded {
    n: usize,
    p: usize,
    band: Vec<f64>,
}

impl SymBanded {
    /// The n×n zero matrix of half-bandwidth p.
    pub fn zeros(n: usize, p: usize) -> SymBanded {
        SymBanded {
            n,
            p,
            band: vec![0.0; n * (p + 1)],
        }
    }

    pub fn size(&self) -> usize {
        self.n
    }

    pub fn half_bandwidth(&self) -> usize {
        self.p
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.p);
        i * (self.p + 1) + (j + self.p - i)
    }

    /// a\[i\]\[j\] (either triangle).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.p {
            0.0
        } else {
            self.band[self.at(i, j)]
        }
    }

    /// a\[i\]\[j\] += v and, off the diagonal, a\[j\]\[i\] += v (one stored entry).
    ///
    /// # Panics
    /// When |i − j| exceeds the half-bandwidth.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        assert!(
            i - j <= self.p,
            "entry ({i}, {j}) outside the band {}",
            self.p
        );
        let at = self.at(i, j);
        self.band[at] += v;
    }

    /// self + s · other (same size and band).
    pub fn plus_scaled(&self, s: f64, other: &SymBanded) -> SymBanded {
        assert_eq!((self.n, self.p), (other.n, other.p));
        SymBanded {
            n: self.n,
            p: self.p,
            band: self
                .band
                .iter()
                .zip(&other.band)
                .map(|(a, b)| a + s * b)
                .collect(),
        }
    }

    /// out = self · x.
    pub fn mul_vec(&self, x: &[f64], out: &mut [f64]) {
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        out[..n].fill(0.0);
        for i in 0..n {
            let j0 = i.saturating_sub(p);
            let row = &self.band[i * w + (j0 + p - i)..(i + 1) * w];
            let (off, diag) = row.split_at(row.len() - 1);
            let xi = x[i];
            let mut s = diag[0] * xi;
            for ((a, xj), oj) in off.iter().zip(&x[j0..i]).zip(out[j0..i].iter_mut()) {
                s += a * xj;
                *oj += a * xi;
            }
            out[i] += s;
        }
    }

    /// out = self · x + other · y (same size and band), in one pass.
    pub fn mul_vec2(&self, x: &[f64], other: &SymBanded, y: &[f64], out: &mut [f64]) {
        assert_eq!((self.n, self.p), (other.n, other.p));
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        out[..n].fill(0.0);
        for i in 0..n {
            let j0 = i.saturating_sub(p);
            let r = i * w + (j0 + p - i)..(i + 1) * w;
            let (ra, rb) = (&self.band[r.clone()], &other.band[r]);
            let m = ra.len() - 1;
            let (xi, yi) = (x[i], y[i]);
            let mut s = ra[m] * xi + rb[m] * yi;
            for k in 0..m {
                let j = j0 + k;
                s += ra[k] * x[j] + rb[k] * y[j];
                out[j] += ra[k] * xi + rb[k] * yi;
            }
            out[i] += s;
        }
    }

    /// The Cholesky factor L (A = L Lᵀ, L banded like A); None if A is not positive definite.
    pub fn cholesky(&self) -> Option<BandedCholesky> {
        let (n, p) = (self.n, self.p);
        let mut l = self.band.clone();
        for i in 0..n {
            let j0 = i.saturating_sub(p);
            for j in j0..=i {
                // l_ij = (a_ij − Σ_k l_ik l_jk) / l_jj, k from max(i, j) − p to j − 1
                let k0 = i.saturating_sub(p).max(j.saturating_sub(p));
                let mut s = l[i * (p + 1) + (j + p - i)];
                for k in k0..j {
                    s -= l[i * (p + 1) + (k + p - i)] * l[j * (p + 1) + (k + p - j)];
                }
                if i == j {
                    if s <= 0.0 || !s.is_finite() {
                        return None;
                    }
                    l[i * (p + 1) + p] = s.sqrt();
                } else {
                    l[i * (p + 1) + (j + p - i)] = s / l[j * (p + 1) + p];
                }
            }
        }
        let inv_diag = (0..n).map(|i| 1.0 / l[i * (p + 1) + p]).collect();
        Some(BandedCholesky { n, p, l, inv_diag })
    }
}

/// The Cholesky factor of a [`SymBanded`] matrix.
#[derive(Debug, Clone)]
pub struct BandedCholesky {
    n: usize,
    p: usize,
    l: Vec<f64>,
    /// 1 / l_ii.
    inv_diag: Vec<f64>,
}

impl BandedCholesky {
    pub fn size(&self) -> usize {
        self.n
    }

    /// Solve A x = b in place (b becomes x).
    pub fn solve_mut(&self, b: &mut [f64]) {
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        let (l, inv) = (&self.l, &self.inv_diag);
        // L y = b: the first p rows have fewer entries, the rest the whole band
        for i in 0..n.min(p) {
            let row = &l[i * w..(i + 1) * w];
            let mut s = b[i];
            for k in 0..i {
                s -= row[k + p - i] * b[k];
            }
            b[i] = s * inv[i];
        }
        for i in p..n {
            // the terms of the rows before the last first (they do not wait for y_{i−1}),
            // then y_{i−1}'s: one multiply-subtract on the chain from row to row
            let row = &l[i * w..i * w + p];
            let mut far = 0.0;
            for (a, y) in row[..p - 1].iter().zip(&b[i - p..i - 1]) {
                far += a * y;
            }
            b[i] = (b[i] - far - row[p - 1] * b[i - 1]) * inv[i];
        }
        // Lᵀ x = y, row by row from the last: x_i, then its column of L out of the rows above
        for i in (p..n).rev() {
            let xi = b[i] * inv[i];
            b[i] = xi;
            let row = &l[i * w..i * w + p];
            for (y, a) in b[i - p..i].iter_mut().zip(row) {
                *y -= a * xi;
            }
        }
        for i in (0..n.min(p)).rev() {
            let xi = b[i] * inv[i];
            b[i] = xi;
            for k in 0..i {
                b[k] -= l[i * w + (k + p - i)] * xi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_prod2(d: &nalgebra::DMatrix<f64>, x: &[f64]) -> nalgebra::DVector<f64> {
        d * nalgebra::DVector::from_column_slice(x)
    }

    /// A random-ish SPD banded matrix against nalgebra's dense Cholesky: the solve agrees to
    /// round-off (measured 4e-16 relative), the product to the dense product exactly.
    #[test]
    fn banded_cholesky_solves_like_the_dense_factorisation() {
        let (n, p) = (23, 4);
        let mut a = SymBanded::zeros(n, p);
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for i in 0..n {
            for j in i.saturating_sub(p)..i {
                let v = next();
                a.add(i, j, v);
                dense[(i, j)] += v;
                dense[(j, i)] += v;
            }
            a.add(i, i, 2.0 * p as f64);
            dense[(i, i)] += 2.0 * p as f64;
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut prod = vec![0.0; n];
        a.mul_vec(&b, &mut prod);
        let dense_prod = &dense * nalgebra::DVector::from_column_slice(&b);
        for i in 0..n {
            assert!((prod[i] - dense_prod[i]).abs() < 1e-14);
            for j in 0..n {
                assert_eq!(a.get(i, j), dense[(i, j)]);
            }
        }
        let mut two = vec![0.0; n];
        let c = a.plus_scaled(1.5, &a);
        c.mul_vec2(&b, &a, &prod.clone(), &mut two);
        let want =
            2.5 * &dense * nalgebra::DVector::from_column_slice(&b) + dense_prod2(&dense, &prod);
        for (i, (t, w)) in two.iter().zip(want.iter()).enumerate() {
            // measured ≤ 2e-15
            assert!((t - w).abs() < 1e-12, "{i}");
        }
        let mut x = b.clone();
        a.cholesky().expect("SPD").solve_mut(&mut x);
        let xd = dense
            .cholesky()
            .expect("SPD")
            .solve(&nalgebra::DVector::from_column_slice(&b));
        let scale = xd.amax();
        for i in 0..n {
            assert!(
                (x[i] - xd[i]).abs() < 1e-14 * scale,
                "{i}: {} {}",
                x[i],
                xd[i]
            );
        }
        // not positive definite: refused
        let mut bad = SymBanded::zeros(3, 1);
        bad.add(0, 0, 1.0);
        bad.add(1, 0, 2.0);
        bad.add(1, 1, 1.0);
        bad.add(2, 2, 1.0);
        assert!(bad.cholesky().is_none());
    }
}
