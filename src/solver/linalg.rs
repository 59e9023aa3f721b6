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
    for k in 0..n {
        let mut p = k;
        let mut max = a[k * n + k].abs();
        for i in k + 1..n {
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
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let l = a[i * n + k] * inv;
            a[i * n + k] = l;
            if l != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= l * a[k * n + j];
                }
            }
        }
    }
    Ok(())
}

/// Solves `A x = b` in place (`b` becomes `x`) with the factors of [`lu_factor`].
pub fn lu_solve(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(k, p);
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= lu[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= lu[i * n + j] * b[j];
        }
        b[i] = s / lu[i * n + i];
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

    #[test]
    fn spectral_radius_of_a_diagonal_matrix() {
        let a = vec![-3.0, 0.0, 0.0, 0.0, -1e7, 0.0, 0.0, 0.0, 2.0];
        let r = spectral_radius(&a, 3);
        assert!((r - 1e7).abs() < 1e-3 * 1e7, "{r}");
    }
}
