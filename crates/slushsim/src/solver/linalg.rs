//! Small dense linear algebra for the implicit integrator: LU with partial
//! pivoting on a row-major matrix, and a spectral-radius estimate.
//!
//! Hand-written because the systems are tiny (N + 2 = 11 unknowns in the
//! reference run): a general linear-algebra crate would add allocation and
//! dispatch per call for no gain, and this loop is the inner kernel of every
//! implicit step.

/// Error of a singular factorisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singular {
    /// Column at which no usable pivot was found.
    pub column: usize,
}

/// In-place LU factorisation `P A = L U` of an `n × n` row-major matrix.
pub fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), Singular> {
    let b = n.saturating_sub(1);
    lu_factor_banded(a, n, b, b, piv)
}

/// Solves `A x = b` in place (`b` becomes `x`) with the factors of [`lu_factor`].
pub fn lu_solve(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    let w = n.saturating_sub(1);
    lu_solve_banded(lu, n, w, w, piv, b)
}

/// [`lu_factor`] for a matrix with `kl` sub- and `ku` super-diagonals (zero
/// outside them), stored dense. Partial pivoting as in LAPACK's `gbtrf`:
/// the pivot is searched among the `kl` rows below, so `U` fills up to
/// `kl + ku` super-diagonals; the multipliers of step k stay in column k,
/// rows k+1..k+kl, and the diagonal holds `1/U_kk`. Nothing outside the band is read or written, so the cost
/// is O(n·kl·(kl + ku)) instead of O(n³).
pub fn lu_factor_banded(
    a: &mut [f64],
    n: usize,
    kl: usize,
    ku: usize,
    piv: &mut [usize],
) -> Result<(), Singular> {
    if kl == 1 && ku == 1 {
        return tri_factor(a, n, piv);
    }
    if kl == 3 && ku == 3 {
        return band_factor::<3, 6>(a, n, piv);
    }
    for k in 0..n {
        factor_step(a, n, kl, ku, k, piv)?;
    }
    Ok(())
}

/// Step k of [`lu_factor_banded`]: the pivot of column k, the interchange,
/// the multipliers and the update of the rows below.
#[inline(always)]
fn factor_step(
    a: &mut [f64],
    n: usize,
    kl: usize,
    ku: usize,
    k: usize,
    piv: &mut [usize],
) -> Result<(), Singular> {
    {
        let last_row = (k + kl).min(n - 1);
        let last_col = (k + kl + ku).min(n - 1);
        let mut p = k;
        let mut max = a[k * n + k].abs();
        for i in k + 1..=last_row {
            let v = a[i * n + k].abs();
            if v > max {
                max = v;
                p = i;
            }
        }
        if max == 0.0 || !max.is_finite() {
            return Err(Singular { column: k });
        }
        piv[k] = p;
        if p != k {
            // only the active part moves: the multipliers of earlier steps stay
            // where they were computed, and the solve applies each interchange
            // at its own step (LAPACK's gbtrf/gbtrs convention)
            for j in k..=last_col {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        // the diagonal keeps 1/U_kk: the back substitution is a chain of
        // dependent steps, and a multiply is several times shorter than a divide
        a[k * n + k] = inv;
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let pivot_row = &top[k * n + k + 1..=k * n + last_col];
        for row in bottom.chunks_exact_mut(n).take(last_row - k) {
            let l = row[k] * inv;
            row[k] = l;
            if l != 0.0 {
                for (x, p) in row[k + 1..=last_col].iter_mut().zip(pivot_row) {
                    *x -= l * p;
                }
            }
        }
    }
    Ok(())
}

/// [`lu_factor_banded`] for `kl = KL` sub- and `ku = W − KL` super-diagonals
/// (the planar model: `(3, 3)`): away from the last `W` rows every step has
/// `KL` rows below and `W` columns of fill, loops of fixed length the
/// compiler unrolls; the same operations in the same order as the general
/// code (test `fixed_band_path_gives_the_bits_of_the_general_band_code`).
fn band_factor<const KL: usize, const W: usize>(
    a: &mut [f64],
    n: usize,
    piv: &mut [usize],
) -> Result<(), Singular> {
    assert!(a.len() >= n * n && piv.len() >= n && W > KL);
    for k in 0..n {
        if k + W >= n {
            factor_step(a, n, KL, W - KL, k, piv)?;
            continue;
        }
        let d = k * n + k;
        let mut p = k;
        let mut max = a[d].abs();
        for i in 1..=KL {
            let v = a[d + i * n].abs();
            if v > max {
                max = v;
                p = k + i;
            }
        }
        if max == 0.0 || !max.is_finite() {
            return Err(Singular { column: k });
        }
        piv[k] = p;
        if p != k {
            for j in 0..=W {
                a.swap(d + j, p * n + k + j);
            }
        }
        let inv = 1.0 / a[d];
        a[d] = inv;
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let pivot_row: &[f64; W] = top[d + 1..d + 1 + W].try_into().expect("W entries");
        for row in bottom.chunks_exact_mut(n).take(KL) {
            let l = row[k] * inv;
            row[k] = l;
            if l != 0.0 {
                let r: &mut [f64; W] = (&mut row[k + 1..k + 1 + W]).try_into().expect("W entries");
                for j in 0..W {
                    r[j] -= l * pivot_row[j];
                }
            }
        }
    }
    Ok(())
}

/// [`lu_solve_banded`] for the factors of [`band_factor`], operation for
/// operation: fixed-length loops away from the last rows.
fn band_solve<const KL: usize, const W: usize>(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    let (lu, piv, b) = (&lu[..n * n], &piv[..n], &mut b[..n]);
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(k, p);
        }
        let bk = b[k];
        if bk != 0.0 {
            if k + KL < n {
                for i in 1..=KL {
                    b[k + i] -= lu[(k + i) * n + k] * bk;
                }
            } else {
                for i in k + 1..n {
                    b[i] -= lu[i * n + k] * bk;
                }
            }
        }
    }
    for i in (0..n).rev() {
        let d = i * n + i;
        let s = if i + W < n {
            let row: &[f64; W] = lu[d + 1..d + 1 + W].try_into().expect("W entries");
            let x: &[f64; W] = b[i + 1..i + 1 + W].try_into().expect("W entries");
            (0..W).map(|j| row[j] * x[j]).sum::<f64>()
        } else {
            let end = n;
            lu[d + 1..i * n + end]
                .iter()
                .zip(&b[i + 1..])
                .map(|(u, x)| u * x)
                .sum::<f64>()
        };
        b[i] = (b[i] - s) * lu[d];
    }
}

/// Solves with the factors of [`lu_factor_banded`] (same `kl`, `ku`).
pub fn lu_solve_banded(lu: &[f64], n: usize, kl: usize, ku: usize, piv: &[usize], b: &mut [f64]) {
    if kl == 1 && ku == 1 {
        return tri_solve(lu, n, piv, b);
    }
    if kl == 3 && ku == 3 {
        return band_solve::<3, 6>(lu, n, piv, b);
    }
    // apply the interchanges and L together, in elimination order, as LAPACK's
    // gbtrs does: each step touches only the kl rows below the pivot
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(k, p);
        }
        let bk = b[k];
        if bk != 0.0 {
            for i in k + 1..=(k + kl).min(n.saturating_sub(1)) {
                b[i] -= lu[i * n + k] * bk;
            }
        }
    }
    for i in (0..n).rev() {
        let end = (i + kl + ku + 1).min(n);
        let row = &lu[i * n + i + 1..i * n + end];
        let (head, tail) = b.split_at_mut(i + 1);
        let s = head[i] - row.iter().zip(tail.iter()).map(|(u, x)| u * x).sum::<f64>();
        head[i] = s * lu[i * n + i];
    }
}

/// [`lu_factor_banded`] for `kl = ku = 1` (the model without thermal
/// states): the same operations in the same order, written out for one row
/// below the pivot and two super-diagonals of fill, so the per-step factor
/// of the implicit method costs no loop bookkeeping. Results are bit for
/// bit those of the general band code.
fn tri_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), Singular> {
    assert!(a.len() >= n * n && piv.len() >= n);
    for k in 0..n {
        let d = k * n + k;
        let mut p = k;
        let mut max = a[d].abs();
        if k + 1 < n && a[d + n].abs() > max {
            max = a[d + n].abs();
            p = k + 1;
        }
        if max == 0.0 || !max.is_finite() {
            return Err(Singular { column: k });
        }
        piv[k] = p;
        let width = (n - k).min(3);
        if p != k {
            for j in 0..width {
                a.swap(d + j, d + n + j);
            }
        }
        let inv = 1.0 / a[d];
        a[d] = inv;
        if k + 1 < n {
            let l = a[d + n] * inv;
            a[d + n] = l;
            if l != 0.0 {
                for j in 1..width {
                    a[d + n + j] -= l * a[d + j];
                }
            }
        }
    }
    Ok(())
}

/// [`lu_solve_banded`] for the factors of [`tri_factor`], operation for
/// operation.
fn tri_solve(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    if n == 0 {
        return;
    }
    let (lu, piv, b) = (&lu[..n * n], &piv[..n], &mut b[..n]);
    // the last pivot is its own row (none below it)
    for k in 0..n - 1 {
        if piv[k] != k {
            b.swap(k, k + 1);
        }
        let bk = b[k];
        if bk != 0.0 {
            b[k + 1] -= lu[(k + 1) * n + k] * bk;
        }
    }
    // back substitution with x_{i+1}, x_{i+2} carried along
    let last = (n - 1) * (n + 1);
    let mut x1 = b[n - 1] * lu[last];
    b[n - 1] = x1;
    if n == 1 {
        return;
    }
    let d = last - n - 1;
    let mut x2 = x1;
    x1 = (b[n - 2] - lu[d + 1] * x2) * lu[d];
    b[n - 2] = x1;
    for i in (0..n - 2).rev() {
        let d = i * (n + 1);
        let row = &lu[d..d + 3];
        let x = (b[i] - (row[1] * x1 + row[2] * x2)) * row[0];
        b[i] = x;
        x2 = x1;
        x1 = x;
    }
}

/// Estimate of the spectral radius of a row-major `n × n` matrix.
///
/// Power iteration (deterministic start vector), capped by the Gershgorin
/// bound `max_i Σ_j |a_ij|`, which always holds.
pub fn spectral_radius(a: &[f64], n: usize) -> f64 {
    let gersh = (0..n)
        .map(|i| (0..n).map(|j| a[i * n + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if gersh == 0.0 || !gersh.is_finite() {
        return gersh;
    }
    let mut x: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * (i as f64).sin()).collect();
    let mut y = vec![0.0; n];
    let mut est = 0.0;
    for _ in 0..200 {
        for i in 0..n {
            y[i] = (0..n).map(|j| a[i * n + j] * x[j]).sum();
        }
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        let new = norm / xn;
        for i in 0..n {
            x[i] = y[i] / norm;
        }
        if (new - est).abs() <= 1e-6 * new {
            est = new;
            break;
        }
        est = new;
    }
    est.min(gersh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        let a0 = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a0[i * 3 + j] * x[j]).sum())
            .collect();
        let mut a = a0.clone();
        let mut piv = [0; 3];
        lu_factor(&mut a, 3, &mut piv).unwrap();
        let mut s = b.clone();
        lu_solve(&a, 3, &piv, &mut s);
        for i in 0..3 {
            assert!((s[i] - x[i]).abs() < 1e-14);
        }
        let mut z = vec![0.0; 4];
        assert_eq!(
            lu_factor(&mut z, 2, &mut piv[..2]),
            Err(Singular { column: 0 })
        );
    }

    /// Every band shape, with rows that pivot, against the dense LU; NaN
    /// outside the band and its fill (the storage there is neither read
    /// nor written, as the docs say), so reading one entry too many, or
    /// missing one of the kl + ku fill diagonals, shows.
    #[test]
    fn banded_lu_reads_only_its_band_and_fill_for_every_shape() {
        let n = 9;
        for (kl, ku) in [
            (0, 1),
            (1, 0),
            (1, 2),
            (2, 1),
            (2, 2),
            (3, 1),
            (1, 3),
            (2, 4),
        ] {
            let mut a0 = vec![0.0; n * n];
            for i in 0..n {
                for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                    // sub-diagonals larger than the diagonal: partial pivoting swaps
                    let h = ((i * 7 + j * 3) % 11) as f64 - 5.0;
                    a0[i * n + j] = if j == i { 2.0 + 0.1 * h } else { h + 0.3 };
                }
            }
            let x: Vec<f64> = (0..n).map(|i| 1.0 + 0.25 * i as f64).collect();
            let b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a0[i * n + j] * x[j]).sum())
                .collect();
            let mut band = a0.clone();
            for i in 0..n {
                for j in 0..n {
                    if j + kl < i || j > i + kl + ku {
                        band[i * n + j] = f64::NAN;
                    }
                }
            }
            let mut piv = vec![0; n];
            lu_factor_banded(&mut band, n, kl, ku, &mut piv).unwrap();
            let mut sb = b.clone();
            lu_solve_banded(&band, n, kl, ku, &piv, &mut sb);
            let mut dense = a0.clone();
            let mut pd = vec![0; n];
            lu_factor(&mut dense, n, &mut pd).unwrap();
            let mut sd = b.clone();
            lu_solve(&dense, n, &pd, &mut sd);
            // the same partial pivoting: below the band a column holds zeros,
            // which never win, so the band's rows k..k+kl give the dense pivot
            assert_eq!(piv, pd, "kl {kl}, ku {ku}: pivots");
            for i in 0..n {
                assert!(
                    (sb[i] - x[i]).abs() < 1e-9 && (sd[i] - x[i]).abs() < 1e-9,
                    "kl {kl}, ku {ku}, x_{i}: band {} dense {} exact {}",
                    sb[i],
                    sd[i],
                    x[i]
                );
            }
        }
    }

    #[test]
    fn banded_lu_matches_dense_on_a_tridiagonal_system_that_needs_pivoting() {
        // tridiagonal with small diagonal entries: partial pivoting swaps rows
        let n = 12;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = if i % 3 == 0 { 1e-3 } else { 2.0 + i as f64 };
            if i > 0 {
                a[i * n + i - 1] = -1.5 - 0.1 * i as f64;
            }
            if i + 1 < n {
                a[i * n + i + 1] = 3.0 - 0.2 * i as f64;
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 0.3).collect();
        let rhs: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
            .collect();
        let mut band = a.clone();
        let mut piv = vec![0; n];
        lu_factor_banded(&mut band, n, 1, 1, &mut piv).unwrap();
        assert!(
            piv.iter().enumerate().any(|(k, &p)| p != k),
            "the test must pivot"
        );
        let mut s = rhs.clone();
        lu_solve_banded(&band, n, 1, 1, &piv, &mut s);
        for i in 0..n {
            assert!((s[i] - x[i]).abs() < 1e-12, "{i}: {} vs {}", s[i], x[i]);
        }
        let mut dense = a.clone();
        lu_factor(&mut dense, n, &mut piv).unwrap();
        let mut d = rhs.clone();
        lu_solve(&dense, n, &piv, &mut d);
        for i in 0..n {
            assert!((d[i] - x[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn fixed_band_path_gives_the_bits_of_the_general_band_code() {
        // kl = ku = 3 takes band_factor/band_solve; the dense code (kl = ku
        // = n − 1) does the same operations plus exact ones on zeros, with
        // pivoting across the band's rows
        for n in [1, 2, 4, 7, 8, 13, 22, 23] {
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in i.saturating_sub(3)..(i + 4).min(n) {
                    a[i * n + j] = if i == j && i % 4 == 1 {
                        1e-4
                    } else {
                        // a hash of (i, j): entries of full rank and no pattern
                        (((i * 73_856_093) ^ (j * 19_349_663)) % 1000) as f64 / 100.0 - 5.0
                    };
                }
            }
            let b: Vec<f64> = (0..n).map(|i| (1.3 * i as f64).sin() - 0.2).collect();
            let (mut band, mut dense) = (a.clone(), a.clone());
            let (mut pb, mut pd) = (vec![0; n], vec![0; n]);
            lu_factor_banded(&mut band, n, 3, 3, &mut pb).unwrap();
            lu_factor(&mut dense, n, &mut pd).unwrap();
            assert_eq!(pb, pd, "n = {n}");
            let (mut sb, mut sd) = (b.clone(), b.clone());
            lu_solve_banded(&band, n, 3, 3, &pb, &mut sb);
            lu_solve(&dense, n, &pd, &mut sd);
            for i in 0..n {
                assert_eq!(sb[i].to_bits(), sd[i].to_bits(), "n = {n}, x[{i}]");
            }
            // and it solves the system
            for i in 0..n {
                let r: f64 = (0..n).map(|j| a[i * n + j] * sb[j]).sum::<f64>() - b[i];
                assert!(r.abs() < 1e-9, "n = {n}: residual {r}");
            }
            if n > 7 {
                assert!(
                    pb.iter().enumerate().any(|(k, &p)| p != k),
                    "n = {n}: no interchange tested"
                );
            }
        }
    }

    #[test]
    fn tridiagonal_path_gives_the_bits_of_the_general_band_code() {
        // kl = ku = 1 takes tri_factor/tri_solve; the dense code (kl = ku =
        // n − 1) does the same operations plus exact ones on zeros
        for n in [1, 2, 3, 11, 12] {
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                a[i * n + i] = if i % 3 == 1 {
                    1e-4
                } else {
                    -3.0 - 0.37 * i as f64
                };
                if i > 0 {
                    a[i * n + i - 1] = 2.1 + (i as f64).cos();
                }
                if i + 1 < n {
                    a[i * n + i + 1] = 0.9 - 0.31 * i as f64;
                }
            }
            let b: Vec<f64> = (0..n).map(|i| (1.3 * i as f64).sin() - 0.2).collect();
            let (mut tri, mut dense) = (a.clone(), a.clone());
            let (mut pt, mut pd) = (vec![0; n], vec![0; n]);
            lu_factor_banded(&mut tri, n, 1, 1, &mut pt).unwrap();
            lu_factor(&mut dense, n, &mut pd).unwrap();
            assert_eq!(pt, pd, "n = {n}");
            let (mut st, mut sd) = (b.clone(), b.clone());
            lu_solve_banded(&tri, n, 1, 1, &pt, &mut st);
            lu_solve(&dense, n, &pd, &mut sd);
            for i in 0..n {
                assert_eq!(st[i].to_bits(), sd[i].to_bits(), "n = {n}, x[{i}]");
            }
        }
        // a tie |a_10| = |a_00|, and |a_21| = |U_11| after the first step:
        // the first of equal candidates is the pivot, as in the dense code
        let a = [2.0, 1.0, 0.0, -2.0, 3.0, 1.0, 0.0, 4.0, 6.0];
        let (mut tri, mut dense) = (a.to_vec(), a.to_vec());
        let (mut pt, mut pd) = (vec![9; 3], vec![9; 3]);
        lu_factor_banded(&mut tri, 3, 1, 1, &mut pt).unwrap();
        lu_factor(&mut dense, 3, &mut pd).unwrap();
        assert_eq!(pt, [0, 1, 2]);
        assert_eq!(pt, pd);
        let mut z = vec![0.0; 4];
        assert_eq!(
            lu_factor_banded(&mut z, 2, 1, 1, &mut [0; 2]),
            Err(Singular { column: 0 })
        );
    }

    /// The general band code (here the dense one, kl = ku = n − 1, which
    /// does not take the tridiagonal path) refuses a zero or a non-finite
    /// pivot column and names it.
    #[test]
    fn general_band_lu_names_the_singular_column() {
        // rows 1 and 2 of column 1 are exactly 0 after the first step (pivot 4)
        let mut a = vec![1.0, 2.0, 3.0, 2.0, 4.0, 1.0, 4.0, 8.0, 5.0];
        assert_eq!(
            lu_factor(&mut a, 3, &mut [0; 3]),
            Err(Singular { column: 1 })
        );
        let mut a = vec![0.0; 9];
        assert_eq!(
            lu_factor(&mut a, 3, &mut [0; 3]),
            Err(Singular { column: 0 })
        );
        for bad in [f64::NAN, f64::INFINITY] {
            let mut a = vec![bad, 1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0];
            assert_eq!(
                lu_factor_banded(&mut a, 3, 2, 1, &mut [0; 3]),
                Err(Singular { column: 0 }),
                "{bad}"
            );
        }
    }

    #[test]
    fn spectral_radius_of_a_diagonal_matrix() {
        let a = vec![-3.0, 0.0, 0.0, 0.0, -1e7, 0.0, 0.0, 0.0, 2.0];
        let r = spectral_radius(&a, 3);
        assert!((r - 1e7).abs() < 1e-3 * 1e7, "{r}");
    }

    /// The power iteration's stop is relative (a change ≤ 1e-6 of the
    /// estimate), so the estimate scales with the matrix: bit for bit for a
    /// power of 2. Eigenvalues 1, −0.95, 0.5 converge slowly (the ratio 0.95);
    /// the estimate is then 8.4e-6 low (86 iterations, measured).
    #[test]
    fn spectral_radius_scales_with_the_matrix() {
        let a = [1.0, 0.0, 0.0, 0.0, -0.95, 0.0, 0.0, 0.0, 0.5];
        let r = spectral_radius(&a, 3);
        // stopped at the first change ≤ 1e-6, not run on to rounding (200
        // iterations would bring it within 1e-9)
        assert!(r <= 1.0 && 1.0 - r < 2e-5 && 1.0 - r > 1e-6, "{r}");
        for k in [-30, -10, 10, 30] {
            let s = 2f64.powi(k);
            let scaled: Vec<f64> = a.iter().map(|v| v * s).collect();
            assert_eq!(spectral_radius(&scaled, 3), r * s, "2^{k}");
        }
    }
}
