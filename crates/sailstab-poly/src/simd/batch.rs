//! The batch layout: [`WIDTH`] polynomials of one degree in SIMD lanes,
//! lane l of every row holding polynomial l.

use super::{Row, MAX_DEGREE, WIDTH};
use num_complex::Complex64;

/// Up to [`WIDTH`] polynomials of one degree n and their approximations,
/// lane by lane; unused lanes repeat lane 0 and are never reported.
pub struct Batch {
    /// n + 1 coefficient rows (descending powers), then n rows of real and
    /// n of imaginary parts of the approximations.
    rows: Vec<Row>,
    n: usize,
}

impl Batch {
    /// The batch of the polynomials with descending coefficients `a[l]`
    /// (each of length n + 1, 1 ≤ n ≤ [`MAX_DEGREE`]) and the starting
    /// points `z[l]` (n each); `None` for any other shape or more than
    /// [`WIDTH`] polynomials.
    pub fn new(a: &[&[f64]], z: &[&[Complex64]]) -> Option<Batch> {
        let n = z.first()?.len();
        let mut b = Batch {
            rows: vec![[0.0; WIDTH]; 3 * n + 1],
            n,
        };
        b.refill(a, z).then_some(b)
    }

    /// Replaces every lane as [`Batch::new`] would fill it, keeping the
    /// rows (no allocation); false, and the batch unchanged, unless the
    /// polynomials have this batch's degree and [`Batch::new`]'s shapes.
    pub fn refill(&mut self, a: &[&[f64]], z: &[&[Complex64]]) -> bool {
        let n = self.n;
        let fits = (1..=MAX_DEGREE).contains(&n)
            && !a.is_empty()
            && a.len() == z.len()
            && a.len() <= WIDTH
            && a.iter().all(|c| c.len() == n + 1)
            && z.iter().all(|w| w.len() == n);
        if fits {
            for l in 0..WIDTH {
                let src = if l < a.len() { l } else { 0 };
                self.load(l, a[src], z[src]);
            }
        }
        fits
    }

    /// Degree of the polynomials.
    #[inline]
    pub fn degree(&self) -> usize {
        self.n
    }

    /// Coefficient rows: entry i holds the coefficient of z^{n−i} by lane.
    #[inline]
    pub fn coefficients(&self) -> &[Row] {
        &self.rows[..=self.n]
    }

    /// Real and imaginary parts of approximation k by lane, for k < n.
    #[inline]
    pub fn points(&self) -> (&[Row], &[Row]) {
        self.rows[self.n + 1..].split_at(self.n)
    }

    /// Real and imaginary parts of the approximations, to change.
    #[inline]
    pub fn points_mut(&mut self) -> (&mut [Row], &mut [Row]) {
        let (_, re, im) = self.parts_mut();
        (re, im)
    }

    /// The coefficient rows, and the real and imaginary parts to change.
    #[inline]
    pub fn parts_mut(&mut self) -> (&[Row], &mut [Row], &mut [Row]) {
        let (a, z) = self.rows.split_at_mut(self.n + 1);
        let (re, im) = z.split_at_mut(self.n);
        (a, re, im)
    }

    /// Puts the polynomial `a` (n + 1 coefficients) and its approximations
    /// `z` (n) into lane `l`.
    #[inline]
    pub fn load(&mut self, l: usize, a: &[f64], z: &[Complex64]) {
        for (row, &c) in self.rows.iter_mut().zip(a) {
            row[l] = c;
        }
        self.set_points(l, z);
    }

    /// Replaces the approximations of lane `l` by `z` (n points).
    #[inline]
    pub fn set_points(&mut self, l: usize, z: &[Complex64]) {
        let (_, re, im) = self.parts_mut();
        for (k, zk) in z.iter().enumerate().take(re.len()) {
            (re[k][l], im[k][l]) = (zk.re, zk.im);
        }
    }
}
