//! The Routh array's regular case (`regular_routh`) for up to
//! [`WIDTH`] polynomials of one degree at once, one polynomial per SIMD
//! lane. Each lane does the scalar form's arithmetic in the scalar form's
//! order (the same divisions, tolerances and sign counts), so a lane's
//! table is bit for bit the scalar one (tested); a lane that meets a
//! singular case or a thresholded entry is reported as `None`, and the
//! caller takes the general form for it.
//!
//! The scalar recursion is a chain of dependent divisions, bound by their
//! latency; across sixteen independent polynomials the same divisions
//! overlap.

use super::{Routh, ZERO_TOL};
pub use crate::simd::WIDTH;
use crate::simd::{flag, select};
use crate::simd::{Row, RowMask};

/// Largest degree of the batched form (that of `regular_routh`).
pub use crate::simd::MAX_DEGREE;

/// Entries per Routh row at [`MAX_DEGREE`].
const MAX_WIDTH: usize = MAX_DEGREE / 2 + 1;

/// The regular Routh tables of the polynomials with descending
/// coefficients `a[l]` (at most [`WIDTH`] of them, one degree n with
/// 1 ≤ n ≤ [`MAX_DEGREE`]), each what [`super::routh`] gives when its table
/// is regular; `None` for a lane whose table is not (a singular case, an
/// entry taken as zero, a zero root), and for every lane if the shapes do
/// not fit.
///
/// ```
/// use sailstab_poly::verdict::routh::{batch::regular_routh_batch, routh};
/// let a: [&[f64]; 2] = [&[1.0, 6.0, 11.0, 6.0], &[1.0, 1.0, 4.0, 4.0]];
/// let t = regular_routh_batch(&a);
/// assert_eq!(t[0].as_ref(), Some(&routh(a[0]))); // (λ+1)(λ+2)(λ+3)
/// assert!(t[1].is_none()); // (λ+1)(λ²+4): an all-zero row
/// ```
pub fn regular_routh_batch(a: &[&[f64]]) -> Vec<Option<Routh>> {
    let tables = RegularTables::new(a);
    (0..a.len()).map(|l| tables.table(l)).collect()
}

/// The first columns of the regular Routh tables of up to [`WIDTH`]
/// polynomials of one degree, by lane: what [`regular_routh_batch`]
/// returns, each table built only when asked for ([`RegularTables::table`]).
pub struct RegularTables {
    /// n + 1 rows of first-column entries by lane (none if the shapes do
    /// not fit).
    column: smallvec::SmallVec<[Row; 8]>,
    regular: [bool; WIDTH],
}

impl RegularTables {
    /// The tables of the polynomials with descending coefficients `a[l]`,
    /// with the shapes of [`regular_routh_batch`].
    pub fn new(a: &[&[f64]]) -> RegularTables {
        let mut t = RegularTables {
            column: smallvec::SmallVec::new(),
            regular: [false; WIDTH],
        };
        let Some(n) = a.first().map(|c| c.len().wrapping_sub(1)) else {
            return t;
        };
        let fits =
            (1..=MAX_DEGREE).contains(&n) && a.len() <= WIDTH && a.iter().all(|c| c.len() == n + 1);
        if !fits {
            return t;
        }
        t.column = smallvec::smallvec![[0.0; WIDTH]; n + 1];
        let irregular = pulp::Arch::new().dispatch(Table {
            a,
            column: &mut t.column,
        });
        // A zero root (a_n = 0) is split off by the general form.
        for (l, c) in a.iter().enumerate() {
            t.regular[l] = irregular[l] == 0 && c[n] != 0.0;
        }
        t
    }

    /// Lane `l`'s table, `None` where it is not regular.
    pub fn table(&self, l: usize) -> Option<Routh> {
        let regular = self.regular.get(l).copied().unwrap_or(false);
        regular.then(|| Routh::regular(self.column.iter().map(|c| c[l]).collect()))
    }
}

/// The first columns as a `pulp` operation (inlined once per instruction
/// set): which lanes were not regular.
struct Table<'a> {
    a: &'a [&'a [f64]],
    column: &'a mut [Row],
}

impl pulp::WithSimd for Table<'_> {
    type Output = RowMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowMask {
        first_columns(self.a, self.column)
    }
}

/// The regular recursion of [`super::regular_routh`] in every lane (unused
/// lanes repeat lane 0): the first columns into `column` (n + 1 rows),
/// and the lanes that met a singular case or a thresholded entry.
#[inline(always)]
fn first_columns(a: &[&[f64]], column: &mut [Row]) -> RowMask {
    let n = column.len() - 1;
    let width = n / 2 + 1;
    // Rows r_{k−1}, r_k, r_{k+1} in turn (indices rotate, rows stay put).
    let mut rows = [[[0.0; WIDTH]; MAX_WIDTH]; 3];
    for l in 0..WIDTH {
        let c = a[if l < a.len() { l } else { 0 }];
        let sign = if c[0] < 0.0 { -1.0 } else { 1.0 };
        for (i, &x) in c.iter().enumerate() {
            rows[i % 2][i / 2][l] = x * sign;
        }
    }
    (column[0], column[1]) = (rows[0][0], rows[1][0]);
    let mut max = [row_max(&rows[0][..width]), row_max(&rows[1][..width])];
    let mut irregular = [0u64; WIDTH];
    for (k, entry) in column.iter_mut().enumerate().skip(2) {
        let [prev, cur, next] = rows
            .get_disjoint_mut([(k - 2) % 3, (k - 1) % 3, k % 3])
            .expect("three distinct rows");
        let (prev_max, cur_max) = (&max[k % 2], &max[(k - 1) % 2]);
        let mut tol = [0.0; WIDTH];
        for l in 0..WIDTH {
            let m = if cur_max[l] > prev_max[l] {
                cur_max[l]
            } else {
                prev_max[l]
            };
            tol[l] = ZERO_TOL * m;
            irregular[l] |= flag(cur[0][l].abs() <= tol[l]);
        }
        for j in 0..width {
            for l in 0..WIDTH {
                let (p1, c1) = if j + 1 < width {
                    (prev[j + 1][l], cur[j + 1][l])
                } else {
                    (0.0, 0.0)
                };
                let v = (cur[0][l] * p1 - prev[0][l] * c1) / cur[0][l];
                let tiny = v.abs() <= tol[l];
                irregular[l] |= flag(tiny && v != 0.0);
                next[j][l] = select(flag(tiny), 0.0, v);
            }
        }
        *entry = next[0];
        // r_{k+1}'s maximum replaces r_{k−1}'s.
        max[k % 2] = row_max(&next[..width]);
    }
    irregular
}

/// The largest modulus of each lane's row (max is exact in any order).
#[inline(always)]
fn row_max(row: &[Row]) -> Row {
    let mut m = [0.0f64; WIDTH];
    for x in row {
        for l in 0..WIDTH {
            m[l] = m[l].max(x[l].abs());
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verdict::routh::routh;

    #[test]
    fn each_lane_is_the_scalar_table() {
        let mut s = sailstab_testkit::Stream::new(47);
        let (mut regular, mut irregular) = (0, 0);
        for n in 1..=MAX_DEGREE {
            for count in [1, 5, WIDTH] {
                let a: Vec<Vec<f64>> = (0..count)
                    .map(|i| {
                        let mut c: Vec<f64> = (0..=n).map(|_| s.signed()).collect();
                        // Now and then an all-zero row: an even polynomial.
                        if i % 4 == 3 {
                            c.iter_mut().skip(1).step_by(2).for_each(|x| *x = 0.0);
                        }
                        c
                    })
                    .collect();
                let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
                for (c, got) in a.iter().zip(regular_routh_batch(&rows)) {
                    let want = routh(c);
                    match got {
                        Some(t) => {
                            assert_eq!(t, want, "{c:?}");
                            regular += 1;
                        }
                        None => {
                            assert!(!want.regular, "{c:?}");
                            irregular += 1;
                        }
                    }
                }
            }
        }
        assert!(regular > 300 && irregular > 50, "{regular} / {irregular}");
    }

    #[test]
    fn shapes_that_do_not_fit_are_refused() {
        let one: &[f64] = &[1.0, 2.0];
        let two: &[f64] = &[1.0, 2.0, 3.0];
        assert!(regular_routh_batch(&[]).is_empty());
        assert_eq!(regular_routh_batch(&[one, two]), vec![None, None]);
        assert_eq!(regular_routh_batch(&[&[1.0]]), vec![None]);
        assert_eq!(regular_routh_batch(&[&[1.0, 0.0], two]), vec![None, None]);
        assert_eq!(
            regular_routh_batch(&[&[1.0, 0.0], one])[1],
            Some(routh(one))
        );
        assert_eq!(
            regular_routh_batch(&vec![one; WIDTH + 1]),
            vec![None; WIDTH + 1]
        );
    }
}
