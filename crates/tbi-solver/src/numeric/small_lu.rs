//! Small dense solves: the W×W capacitance matrix of the structured step (W = wheels on the
//! span, usually ≤ 8), by LU with partial pivoting, and the inverse of a unit's d×d vehicle
//! block (Gauss–Jordan). Unrolled in registers for a compile-time size when no row swap is
//! needed, otherwise a factorisation kept apart from its solves (the batched integration
//! factorises once and solves every job's right-hand side).

/// The row (≥ `col`) of the largest |a[r, col]| of a row-major m×m matrix: the partial pivot;
/// None when that column is zero or not finite below the diagonal (singular).
#[inline]
fn pivot_row(a: &[f64], m: usize, col: usize) -> Option<usize> {
    let mut p = col;
    let mut best = a[col * m + col].abs();
    for r in col + 1..m {
        let v = a[r * m + col].abs();
        if v > best {
            best = v;
            p = r;
        }
    }
    (best != 0.0 && best.is_finite()).then_some(p)
}

/// LU factorisation with partial pivoting of the row-major m×m matrix `a`, in place: U on and
/// above the diagonal, the multipliers l_rc = a_rc/u_cc below it (each stored where it was made:
/// a row swap exchanges columns ≥ the pivot's only), the reciprocal of every pivot in `inv` and
/// the row swapped into place at each column in `piv`. Returns false if singular (a zero or
/// non-finite pivot column).
///
/// With [`lu_solve_factored`] it does, step for step, the arithmetic of [`lu_solve_no_swap`]
/// when no swap is needed (the same bits), which lets the batched integration factorise the
/// shared capacitance matrix once and solve every job's right-hand side apart (with a swap,
/// `solve_small` takes nalgebra's LU, which the batch calls lane by lane instead).
pub(crate) fn lu_factor(a: &mut [f64], m: usize, inv: &mut [f64], piv: &mut [usize]) -> bool {
    for col in 0..m {
        let Some(p) = pivot_row(a, m, col) else {
            return false;
        };
        piv[col] = p;
        if p != col {
            for c in col..m {
                a.swap(col * m + c, p * m + c);
            }
        }
        inv[col] = 1.0 / a[col * m + col];
        for r in col + 1..m {
            let f = a[r * m + col] * inv[col];
            a[r * m + col] = f;
            for c in col + 1..m {
                a[r * m + c] -= f * a[col * m + c];
            }
        }
    }
    true
}

/// Solve with the factors of [`lu_factor`]: b becomes x. False if x is not finite. (The
/// batched integration does these operations four jobs at a time; this is their reference.)
#[cfg(test)]
fn lu_solve_factored(a: &[f64], m: usize, inv: &[f64], piv: &[usize], b: &mut [f64]) -> bool {
    for col in 0..m {
        if piv[col] != col {
            b.swap(col, piv[col]);
        }
        for r in col + 1..m {
            b[r] -= a[r * m + col] * b[col];
        }
    }
    for r in (0..m).rev() {
        let mut acc = b[r];
        for c in r + 1..m {
            acc -= a[r * m + c] * b[c];
        }
        b[r] = acc * inv[r];
    }
    b[..m].iter().all(|x| x.is_finite())
}

/// Solve the dense m×m system `a x = b` in place (b becomes x) by LU with partial pivoting.
/// Returns false if the matrix is singular (a non-finite x is left to the caller). The solve
/// of the capacitance matrix beyond 8 wheels.
pub(crate) fn lu_solve_in_place(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
    for col in 0..m {
        let Some(p) = pivot_row(a, m, col) else {
            return false;
        };
        if p != col {
            for c in 0..m {
                a.swap(col * m + c, p * m + c);
            }
            b.swap(col, p);
        }
        let inv = 1.0 / a[col * m + col];
        for r in col + 1..m {
            let f = a[r * m + col] * inv;
            if f != 0.0 {
                for c in col + 1..m {
                    a[r * m + c] -= f * a[col * m + c];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for r in (0..m).rev() {
        let mut acc = b[r];
        for c in r + 1..m {
            acc -= a[r * m + c] * b[c];
        }
        b[r] = acc / a[r * m + r];
    }
    true
}

/// The factorisation of [`lu_solve_in_place`] kept apart from its solves: the same row
/// operations (a zero multiplier skips its row), the multipliers stored below the diagonal
/// (a swap exchanges columns ≥ the pivot's only), the row swapped in at each column in `piv`.
/// With [`lu_solve_large_factored`] the same bits as `lu_solve_in_place`.
pub(crate) fn lu_factor_large(a: &mut [f64], m: usize, piv: &mut [usize]) -> bool {
    for col in 0..m {
        let Some(p) = pivot_row(a, m, col) else {
            return false;
        };
        piv[col] = p;
        if p != col {
            for c in col..m {
                a.swap(col * m + c, p * m + c);
            }
        }
        let inv = 1.0 / a[col * m + col];
        for r in col + 1..m {
            let f = a[r * m + col] * inv;
            a[r * m + col] = f;
            if f != 0.0 {
                for c in col + 1..m {
                    a[r * m + c] -= f * a[col * m + c];
                }
            }
        }
    }
    true
}

/// Solve with the factors of [`lu_factor_large`] (b becomes x), as [`lu_solve_in_place`] does.
#[cfg(test)]
fn lu_solve_large_factored(a: &[f64], m: usize, piv: &[usize], b: &mut [f64]) {
    for col in 0..m {
        if piv[col] != col {
            b.swap(col, piv[col]);
        }
        for r in col + 1..m {
            let f = a[r * m + col];
            if f != 0.0 {
                b[r] -= f * b[col];
            }
        }
    }
    for r in (0..m).rev() {
        let mut acc = b[r];
        for c in r + 1..m {
            acc -= a[r * m + c] * b[c];
        }
        b[r] = acc / a[r * m + r];
    }
}

/// LU with partial pivoting for a compile-time size when no row swap is needed (every pivot at
/// least as large as the entries below it, the usual case: the capacitance matrix is I plus a
/// small coupling): unrolled, the matrix in registers, and each pivot's reciprocal computed
/// once (the back substitution multiplies by it, which keeps the divisions off the dependency
/// chain). Returns None when a swap would be needed, so the caller pivots.
// index loops over compile-time bounds: fully unrolled, the matrix stays in registers (the
// iterator form measured 3 % slower per step)
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn lu_solve_no_swap<const N: usize>(a: &[f64], b: &[f64]) -> Option<[f64; N]> {
    let mut m: [[f64; N]; N] = std::array::from_fn(|r| std::array::from_fn(|c| a[r * N + c]));
    let mut x: [f64; N] = std::array::from_fn(|r| b[r]);
    let mut inv = [0.0; N];
    for col in 0..N {
        let best = m[col][col].abs();
        let mut below = 0.0f64;
        for row in m.iter().skip(col + 1) {
            below = below.max(row[col].abs());
        }
        // (a NaN below the pivot reaches a later pivot or the solution, both checked)
        if best == 0.0 || !best.is_finite() || below > best {
            return None;
        }
        inv[col] = 1.0 / m[col][col];
        for r in col + 1..N {
            let f = m[r][col] * inv[col];
            for c in col + 1..N {
                m[r][c] -= f * m[col][c];
            }
            x[r] -= f * x[col];
        }
    }
    for r in (0..N).rev() {
        let mut acc = x[r];
        for c in r + 1..N {
            acc -= m[r][c] * x[c];
        }
        x[r] = acc * inv[r];
    }
    Some(x)
}

/// Solve the m×m row-major system `a x = b` in place (b becomes x) by LU with partial
/// pivoting: for m ≤ 8 unrolled when no row swap is needed (the same bits as [`lu_factor`] and
/// [`lu_solve_factored`]), nalgebra's fixed-size LU otherwise; [`lu_solve_in_place`] beyond.
/// False if singular or (m ≤ 8) x not finite.
pub(crate) fn solve_small(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
    macro_rules! no_swap {
        ($n:literal) => {{
            if let Some(x) = lu_solve_no_swap::<$n>(a, b) {
                b[..$n].copy_from_slice(&x);
                return x.iter().all(|v| v.is_finite());
            }
        }};
    }
    match m {
        1 => no_swap!(1),
        2 => no_swap!(2),
        3 => no_swap!(3),
        4 => no_swap!(4),
        5 => no_swap!(5),
        6 => no_swap!(6),
        7 => no_swap!(7),
        8 => no_swap!(8),
        _ => {}
    }
    macro_rules! fixed {
        ($n:literal) => {{
            let lu = nalgebra::SMatrix::<f64, $n, $n>::from_row_slice(a).lu();
            let mut x = nalgebra::SVector::<f64, $n>::from_column_slice(b);
            let ok = lu.solve_mut(&mut x) && x.iter().all(|v| v.is_finite());
            b.copy_from_slice(x.as_slice());
            ok
        }};
    }
    match m {
        0 => true,
        1 => fixed!(1),
        2 => fixed!(2),
        3 => fixed!(3),
        4 => fixed!(4),
        5 => fixed!(5),
        6 => fixed!(6),
        7 => fixed!(7),
        8 => fixed!(8),
        _ => lu_solve_in_place(a, m, b),
    }
}

/// Invert the dense m×m matrix `a` (destroyed) into `inv` by Gauss–Jordan elimination with
/// partial pivoting, without allocating. Returns false if the matrix is singular. The layout
/// is row-major; a column-major `a` gives its inverse column-major (the inverse of the
/// transpose is the transpose of the inverse).
pub(crate) fn invert_in_place(a: &mut [f64], m: usize, inv: &mut [f64]) -> bool {
    debug_assert!(a.len() >= m * m && inv.len() >= m * m);
    inv[..m * m].iter_mut().for_each(|x| *x = 0.0);
    for i in 0..m {
        inv[i * m + i] = 1.0;
    }
    for col in 0..m {
        let Some(p) = pivot_row(a, m, col) else {
            return false;
        };
        if p != col {
            for c in 0..m {
                a.swap(col * m + c, p * m + c);
                inv.swap(col * m + c, p * m + c);
            }
        }
        let s = 1.0 / a[col * m + col];
        for c in 0..m {
            a[col * m + c] *= s;
            inv[col * m + c] *= s;
        }
        for r in 0..m {
            if r == col {
                continue;
            }
            let f = a[r * m + col];
            if f != 0.0 {
                for c in 0..m {
                    a[r * m + c] -= f * a[col * m + c];
                    inv[r * m + c] -= f * inv[col * m + c];
                }
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rand_stream(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The small solves: the unrolled path without swaps (I plus a small coupling, as the
    /// capacitance matrix), the pivoting paths (a permuted matrix that needs swaps, m > 8),
    /// against nalgebra's dense LU; singular matrices are reported.
    #[test]
    fn small_solves_match_dense_lu_with_and_without_row_swaps() {
        let mut rnd = rand_stream(0x9E3779B97F4A7C15);
        for m in 1..=10 {
            for case in 0..3 {
                let mut a: Vec<f64> = (0..m * m).map(|_| 0.1 * rnd()).collect();
                for i in 0..m {
                    a[i * m + i] += 1.0;
                }
                if case == 1 {
                    // reverse the rows: partial pivoting must swap
                    let rows: Vec<Vec<f64>> = a.chunks(m).rev().map(|r| r.to_vec()).collect();
                    a = rows.concat();
                }
                if case == 2 {
                    a.iter_mut().for_each(|x| *x *= 1e7); // scale does not matter
                }
                let b: Vec<f64> = (0..m).map(|_| rnd()).collect();
                // which path: no swap for I + small, a swap for the reversed rows
                if m == 4 {
                    let fast = lu_solve_no_swap::<4>(&a, &b);
                    assert_eq!(fast.is_some(), case != 1, "case {case}: no-swap path taken");
                }
                // beyond 8 (and for any m), the large factorisation kept apart gives the bits of
                // the one-pass solve, with and without swaps
                {
                    let (mut lu, mut x) = (a.clone(), b.clone());
                    let mut piv = vec![0; m];
                    assert!(lu_factor_large(&mut lu, m, &mut piv));
                    lu_solve_large_factored(&lu, m, &piv, &mut x);
                    let (mut a2, mut y) = (a.clone(), b.clone());
                    assert!(lu_solve_in_place(&mut a2, m, &mut y));
                    assert_eq!(x, y, "large path, m = {m}, case {case}");
                }
                // up to 8 without swaps, the factorisation kept apart gives the unrolled path's bits
                if case != 1 && m <= 8 {
                    let (mut lu, mut x) = (a.clone(), b.clone());
                    let (mut inv, mut piv) = (vec![0.0; m], vec![0; m]);
                    assert!(lu_factor(&mut lu, m, &mut inv, &mut piv));
                    assert!(lu_solve_factored(&lu, m, &inv, &piv, &mut x));
                    let (mut a2, mut y) = (a.clone(), b.clone());
                    assert!(solve_small(&mut a2, m, &mut y));
                    assert_eq!(x, y, "m = {m}, case {case}");
                }
                let dense = nalgebra::DMatrix::from_row_slice(m, m, &a);
                let want = dense
                    .clone()
                    .lu()
                    .solve(&nalgebra::DVector::from_column_slice(&b))
                    .unwrap();
                let (mut a2, mut x) = (a.clone(), b.clone());
                assert!(solve_small(&mut a2, m, &mut x), "m = {m}, case {case}");
                let err = (0..m).map(|i| (x[i] - want[i]).abs()).fold(0.0, f64::max) / want.amax();
                assert!(err < 1e-13, "m = {m}, case {case}: {err:e}");
            }
            // a NaN below the first pivot: no fast path, and the solve reports failure
            if m >= 2 {
                let mut a: Vec<f64> = (0..m * m).map(|_| 0.1 * rnd()).collect();
                for i in 0..m {
                    a[i * m + i] += 1.0;
                }
                a[m] = f64::NAN;
                let mut b = vec![1.0; m];
                assert!(!solve_small(&mut a, m, &mut b), "m = {m}: NaN not reported");
            }
            // exactly singular (a zero row): reported, not a solution of huge numbers
            {
                let mut a: Vec<f64> = (0..m * m).map(|_| rnd()).collect();
                a[(m - 1) / 2 * m..((m - 1) / 2 + 1) * m].fill(0.0);
                let mut b = vec![1.0; m];
                assert!(
                    !solve_small(&mut a, m, &mut b),
                    "m = {m}: singular not reported"
                );
            }
        }
    }

    /// The Gauss–Jordan inverse against nalgebra's, with and without row swaps, up to the
    /// 34 DOFs of an 8-body articulated set; singular reported.
    #[test]
    fn inverse_matches_dense_inverse() {
        let mut rnd = rand_stream(0x2545F4914F6CDD1D);
        for m in [1, 2, 6, 13, 34] {
            for reversed in [false, true] {
                let mut a: Vec<f64> = (0..m * m).map(|_| rnd()).collect();
                for i in 0..m {
                    a[i * m + i] += 2.0;
                }
                if reversed {
                    let rows: Vec<Vec<f64>> = a.chunks(m).rev().map(|r| r.to_vec()).collect();
                    a = rows.concat();
                }
                let want = nalgebra::DMatrix::from_row_slice(m, m, &a)
                    .try_inverse()
                    .unwrap();
                let mut inv = vec![0.0; m * m];
                assert!(invert_in_place(&mut a.clone(), m, &mut inv));
                let err = (0..m * m)
                    .map(|i| (inv[i] - want[(i / m, i % m)]).abs())
                    .fold(0.0, f64::max)
                    / want.amax();
                // measured ≤ 2e-15 (m = 34)
                assert!(err < 1e-13, "m = {m}, reversed {reversed}: {err:e}");
            }
            let mut a: Vec<f64> = (0..m * m).map(|_| rnd()).collect();
            a[..m].fill(0.0);
            let mut inv = vec![0.0; m * m];
            assert!(!invert_in_place(&mut a, m, &mut inv), "m = {m}: singular");
        }
    }
}
