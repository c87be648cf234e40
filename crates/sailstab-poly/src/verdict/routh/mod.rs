//! The Routh array, with both singular cases handled without an ε
//! substitution, and the Liénard–Chipart test.
//!
//! Rows r₀ = (a₀, a₂, …), r₁ = (a₁, a₃, …), then
//! r_{k+1}\[j\] = (r_k\[0\] r_{k−1}\[j+1\] − r_{k−1}\[0\] r_k\[j+1\]) / r_k\[0\].
//! The number of sign changes down the first column is the number of roots in
//! the open right half-plane (Gantmacher, *Theory of Matrices* II, ch. XV).
//!
//! - A row whose first m entries vanish but which is not all zero is replaced
//!   by itself plus (−1)^m times itself shifted left by m (Benidir &
//!   Picinbono, "Extended table for eliminating the singularities in Routh's
//!   array", IEEE Trans. Autom. Control 35, 1990), which keeps the count.
//! - An all-zero row after row r (degree d) means the auxiliary polynomial
//!   A(λ) = r\[0\]λ^d + r\[1\]λ^{d−2} + … divides p; its roots are symmetric about
//!   the origin. The zero row is replaced by the coefficients of A′(λ); the
//!   sign changes from row r down count the right-half-plane roots of A, and
//!   the rest of A's roots (d − 2·that) lie on the imaginary axis.
//!
//! Exact zero roots (trailing zero coefficients) are split off first and
//! counted on the axis. Floating point: an entry is treated as zero when it
//! is below `ZERO_TOL` times the largest entry of its two parent rows. The
//! recursion amplifies rounding (an exactly zero row of a degree-8 integer
//! polynomial was computed as 1.5e-9 relative), so exact zero rows of
//! floating-point data are detected only up to that tolerance; the root
//! discs, not the table, carry the guarantee.

pub mod batch;

/// Relative size below which a computed Routh entry is taken as zero.
pub const ZERO_TOL: f64 = 1e-9;

/// Root counts by half-plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// Roots with Re λ > 0.
    pub rhp: usize,
    /// Roots with Re λ = 0.
    pub imag_axis: usize,
    /// Roots with Re λ < 0.
    pub lhp: usize,
}

/// One number per row or per degree (the first column, the Hurwitz
/// determinants), on the stack up to eight of them.
pub type Values = smallvec::SmallVec<[f64; 8]>;

/// The Routh array's first column and the counts it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Routh {
    /// The first column, one entry per row (n + 1 rows for degree n after
    /// splitting off zero roots).
    pub first_column: Values,
    /// Half-plane root counts.
    pub counts: Counts,
    /// Whether a leading-zero row was met (Benidir–Picinbono rule used).
    pub leading_zero_rows: usize,
    /// Degree of the auxiliary polynomial, if an all-zero row was met.
    pub auxiliary_degree: Option<usize>,
    /// Whether every row came from the plain recursion: no singular case,
    /// no entry taken as zero by the tolerance, no zero roots split off.
    /// The first column then gives the Hurwitz determinants
    /// ([`crate::verdict::hurwitz::from_routh`]).
    pub regular: bool,
}

/// Routh's table of the polynomial with descending coefficients `a`
/// (leading coefficient nonzero).
///
/// ```
/// use sailstab_poly::verdict::routh::routh;
/// // (λ − 1)(λ + 2)(λ + 3) = λ³ + 4λ² + λ − 6: one root to the right.
/// let r = routh(&[1.0, 4.0, 1.0, -6.0]);
/// assert_eq!((r.counts.rhp, r.counts.imag_axis, r.counts.lhp), (1, 0, 2));
/// // λ⁴ + 5λ² + 4 = (λ² + 1)(λ² + 4): all four on the axis.
/// let r = routh(&[1.0, 0.0, 5.0, 0.0, 4.0]);
/// assert_eq!((r.counts.rhp, r.counts.imag_axis, r.counts.lhp), (0, 4, 0));
/// ```
pub fn routh(a: &[f64]) -> Routh {
    regular_routh(a).unwrap_or_else(|| general_routh(a))
}

/// [`routh`] where every row comes from the plain recursion (the usual
/// case): two rolling rows on the stack, the same arithmetic as
/// [`general_routh`] and so the same result. `None` at the first singular
/// case, thresholded entry or zero root, and above degree 32.
fn regular_routh(a: &[f64]) -> Option<Routh> {
    let n = a.len().checked_sub(1)?;
    if n == 0 || n > crate::simd::MAX_DEGREE || a[n] == 0.0 {
        return None;
    }
    let width = n / 2 + 1;
    let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
    let (mut prev, mut cur) = ([0.0; 17], [0.0; 17]);
    for (i, &c) in a.iter().enumerate() {
        if i % 2 == 0 {
            prev[i / 2] = c * sign;
        } else {
            cur[i / 2] = c * sign;
        }
    }
    let mut first_column: Values = smallvec::smallvec![prev[0], cur[0]];
    // Each row's largest modulus, carried along (max is exact in any order).
    let max_abs = |row: &[f64]| row.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (mut prev_max, mut cur_max) = (max_abs(&prev[..width]), max_abs(&cur[..width]));
    for _ in 2..=n {
        let tol = ZERO_TOL * cur_max.max(prev_max);
        if cur[0].abs() <= tol {
            return None;
        }
        let mut next = [0.0; 17];
        if next_row(&prev[..width], &cur[..width], tol, &mut next[..width]) {
            return None;
        }
        first_column.push(next[0]);
        (prev_max, cur_max) = (cur_max, max_abs(&next[..width]));
        (prev, cur) = (cur, next);
    }
    Some(Routh::regular(first_column))
}

impl Routh {
    /// The table of a regular first column (n + 1 entries): no root on the
    /// axis, as many to the right as the column has sign changes.
    fn regular(first_column: Values) -> Routh {
        let n = first_column.len() - 1;
        let rhp = first_column
            .windows(2)
            .filter(|w| (w[0] < 0.0) != (w[1] < 0.0))
            .count();
        Routh {
            first_column,
            counts: Counts {
                rhp,
                imag_axis: 0,
                lhp: n - rhp,
            },
            leading_zero_rows: 0,
            auxiliary_degree: None,
            regular: true,
        }
    }
}

/// The plain recursion r_{k+1}[j] = (r_k[0] r_{k−1}[j+1] − r_{k−1}[0]
/// r_k[j+1]) / r_k[0] from `prev` = r_{k−1} and `cur` = r_k into `next`,
/// entries of modulus ≤ `tol` taken as zero; whether a nonzero one was.
fn next_row(prev: &[f64], cur: &[f64], tol: f64, next: &mut [f64]) -> bool {
    let width = next.len();
    let mut thresholded = false;
    for (j, entry) in next.iter_mut().enumerate() {
        let (p1, c1) = if j + 1 < width {
            (prev[j + 1], cur[j + 1])
        } else {
            (0.0, 0.0)
        };
        let v = (cur[0] * p1 - prev[0] * c1) / cur[0];
        let tiny = v.abs() <= tol;
        thresholded |= tiny && v != 0.0;
        *entry = if tiny { 0.0 } else { v };
    }
    thresholded
}

/// [`routh`] with both singular cases.
pub(crate) fn general_routh(a: &[f64]) -> Routh {
    let zeros = a
        .iter()
        .rev()
        .take_while(|&&x| x == 0.0)
        .count()
        .min(a.len().saturating_sub(1));
    let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
    let a: smallvec::SmallVec<[f64; 36]> = a[..a.len() - zeros].iter().map(|x| x * sign).collect();
    let n = a.len() - 1;
    let width = n / 2 + 1;
    // All n + 1 rows, flat; rows never reached stay zero (only after the
    // pass cap below: the counts then flag nothing).
    let mut rows: smallvec::SmallVec<[f64; 256]> = smallvec::smallvec![0.0; (n + 1) * width];
    for (i, &c) in a.iter().enumerate() {
        rows[(i % 2) * width + i / 2] = c;
    }
    let mut count = if n >= 1 { 2 } else { 1 };
    let mut leading_zero_rows = 0;
    let mut aux: Option<(usize, usize)> = None; // (row index of A, degree of A)
    let mut thresholded = false;
    let mut passes = 0;
    while count <= n && passes < 3 * n + 3 {
        passes += 1;
        let k = count - 1;
        let (before, rest) = rows.split_at_mut(k * width);
        let prev = &before[(k - 1) * width..];
        let (cur, after) = rest.split_at_mut(width);
        let scale = cur
            .iter()
            .chain(prev.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let tol = ZERO_TOL * scale;
        if cur.iter().all(|x| x.abs() <= tol) {
            // An all-zero row: the derivative of the auxiliary polynomial.
            let d = n - (k - 1);
            if aux.is_none() {
                aux = Some((k - 1, d));
            }
            for j in 0..width {
                cur[j] = if d >= 2 * j {
                    prev[j] * (d - 2 * j) as f64
                } else {
                    0.0
                };
            }
            continue;
        }
        if cur[0].abs() <= tol {
            // A leading zero: the row plus (−1)^m times itself shifted by m.
            leading_zero_rows += 1;
            let m = cur.iter().position(|x| x.abs() > tol).unwrap_or(0);
            let sgn = if m % 2 == 0 { 1.0 } else { -1.0 };
            let old: smallvec::SmallVec<[f64; 17]> = cur.iter().copied().collect();
            for j in 0..width {
                let shifted = old.get(j + m).copied().unwrap_or(0.0);
                cur[j] = if old[j].abs() <= tol { 0.0 } else { old[j] } + sgn * shifted;
            }
            continue;
        }
        thresholded |= next_row(prev, cur, tol, &mut after[..width]);
        count += 1;
    }
    let first_column: Values = rows.iter().step_by(width).copied().collect();
    let changes = |col: &[f64]| {
        col.windows(2)
            .filter(|w| (w[0] < 0.0) != (w[1] < 0.0))
            .count()
    };
    let rhp = changes(&first_column);
    let imag = match aux {
        Some((row, d)) => d - 2 * changes(&first_column[row..]),
        None => 0,
    };
    Routh {
        first_column,
        counts: Counts {
            rhp,
            imag_axis: imag + zeros,
            lhp: n - rhp - imag,
        },
        leading_zero_rows,
        auxiliary_degree: aux.map(|(_, d)| d),
        regular: zeros == 0
            && leading_zero_rows == 0
            && aux.is_none()
            && !thresholded
            && count == n + 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_regular_form_is_the_general_one() {
        let mut s = sailstab_testkit::Stream::new(31);
        let mut regular = 0;
        for n in 1..=20 {
            for _ in 0..30 {
                let a: Vec<f64> = (0..=n).map(|_| s.signed()).collect();
                if let Some(r) = regular_routh(&a) {
                    regular += 1;
                    assert_eq!(r, general_routh(&a), "{a:?}");
                } else {
                    assert!(!general_routh(&a).regular, "{a:?}");
                }
            }
        }
        assert!(regular > 400, "only {regular}");
    }

    #[test]
    fn leading_zero_case() {
        // λ⁴ + λ³ + 2λ² + 2λ + 3: row 2 starts with zero (classic ε example): two RHP roots.
        let r = routh(&[1.0, 1.0, 2.0, 2.0, 3.0]);
        assert!(r.leading_zero_rows >= 1);
        assert_eq!((r.counts.rhp, r.counts.imag_axis, r.counts.lhp), (2, 0, 2));
    }

    #[test]
    fn all_zero_row_case() {
        // (λ + 2)(λ² + 1)(λ − 3) = λ⁴ − λ³ − 5λ² − λ − 6.
        let r = routh(&[1.0, -1.0, -5.0, -1.0, -6.0]);
        assert_eq!((r.counts.rhp, r.counts.imag_axis, r.counts.lhp), (1, 2, 1));
        // (λ + 1)(λ² + 4) = λ³ + λ² + 4λ + 4.
        let r = routh(&[1.0, 1.0, 4.0, 4.0]);
        assert_eq!(r.auxiliary_degree, Some(2));
        assert_eq!((r.counts.rhp, r.counts.imag_axis, r.counts.lhp), (0, 2, 1));
    }

    #[test]
    fn zero_roots_are_on_the_axis() {
        let r = routh(&[1.0, 3.0, 2.0, 0.0, 0.0]); // λ²(λ + 1)(λ + 2)
        assert_eq!((r.counts.rhp, r.counts.imag_axis, r.counts.lhp), (0, 2, 2));
    }
}
