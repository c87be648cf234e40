//! Routh's counts for every polynomial within a polynomial's coefficient
//! errors ([`crate::poly::Poly::with_errors`]): the regular Routh table in
//! ball arithmetic ([`crate::ball`]). Where every first-column ball excludes
//! zero, each polynomial in the box has that table's sign pattern, so the
//! same number of roots in each half-plane and none on the axis.

use super::routh::Counts;
use crate::ball::Ball;
use crate::poly::Poly;

/// The half-plane counts shared by every polynomial within `p`'s errors,
/// or `None` where a first-column entry's ball holds 0 (the table cannot
/// decide: a root near the axis, or a singular table).
///
/// ```
/// use sailstab_poly::{poly::Poly, verdict::balls::certain_counts};
/// // λ² + 2λ + 1 ± 1e-9: both roots left for all.
/// let p = Poly::with_errors(&[1.0, 2.0, 1.0], &[0.0, 0.0, 1e-9]).unwrap();
/// assert_eq!(certain_counts(&p).unwrap().lhp, 2);
/// // λ² + 1e-12 λ + 1 ± 1e-9 in the damping: undecided.
/// let q = Poly::with_errors(&[1.0, 1e-12, 1.0], &[0.0, 1e-9, 0.0]).unwrap();
/// assert!(certain_counts(&q).is_none());
/// ```
pub fn certain_counts(p: &Poly) -> Option<Counts> {
    let c = p.coeffs();
    let e = p.errors();
    let a: Vec<Ball> = c
        .iter()
        .enumerate()
        .map(|(i, &x)| Ball::new(x, e.map_or(0.0, |e| e[i])))
        .collect();
    let n = a.len() - 1;
    let mut prev: Vec<Ball> = a.iter().step_by(2).copied().collect();
    let mut row: Vec<Ball> = a.iter().skip(1).step_by(2).copied().collect();
    let mut first = vec![prev[0]];
    for _ in 0..n {
        let pivot = *row.first()?;
        if !(pivot.is_certainly_positive() || pivot.is_certainly_negative()) {
            return None;
        }
        first.push(pivot);
        let next: Vec<Ball> = (0..prev.len().saturating_sub(1))
            .map(|j| {
                let below = row.get(j + 1).copied().unwrap_or(Ball::exact(0.0));
                (pivot * prev[j + 1] - prev[0] * below) / pivot
            })
            .collect();
        prev = std::mem::replace(&mut row, next);
        if row.is_empty() && first.len() <= n {
            row = vec![Ball::exact(0.0)];
        }
    }
    if !(first[0].is_certainly_positive() || first[0].is_certainly_negative()) {
        return None;
    }
    let changes = first
        .windows(2)
        .filter(|w| w[0].is_certainly_positive() != w[1].is_certainly_positive())
        .count();
    Some(Counts {
        rhp: changes,
        imag_axis: 0,
        lhp: n - changes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact coefficients: the counts of the floating Routh table where
    /// it is regular.
    #[test]
    fn agrees_with_the_routh_table_on_exact_coefficients() {
        let mut s = sailstab_testkit::Stream::new(20261222);
        for i in 0..300 {
            let n = 1 + i % 8;
            let c = crate::testing::random_monic(&mut s, n);
            let p = Poly::new(&c).unwrap();
            let table = super::super::routh::routh(p.coeffs());
            if let Some(counts) = certain_counts(&p) {
                assert!(table.regular, "{c:?}");
                assert_eq!(counts, table.counts, "{c:?}");
            }
        }
    }
}
