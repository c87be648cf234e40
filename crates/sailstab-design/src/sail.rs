//! A design at one parameter point as a sail whose size is known only at
//! run time ([`DesignSail`]): one variant per number of coordinates, each
//! the d'Alembert engine on the design's geometry, so that every generic
//! route (equilibrium, AD Jacobian, integrator) runs monomorphised.
//!
//! Building one checks the point: the parameters against their ranges,
//! and at the start of the equilibrium search every formula finite, the
//! validity conditions met and the mass matrix non-singular
//! ([`DesignSail::new`]).

use super::file::{Design, DesignEngine, DesignGeometry};
use nalgebra::{DMatrix, SymmetricEigen};
use sailstab_model::dalembert::{mass_matrix, Geometry};
use sailstab_model::error::ParamError;
use sailstab_model::sail::Sail;
use std::sync::Arc;

/// The largest condition number of the mass matrix at the start that a
/// design may have: beyond it, q̈ loses all digits (a coordinate that
/// moves no mass there, or two that move the same).
pub const MAX_MASS_CONDITION: f64 = 1e12;

/// A design at one parameter point, by its number of coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignSail {
    Q1(DesignEngine<1>),
    Q2(DesignEngine<2>),
    Q3(DesignEngine<3>),
    Q4(DesignEngine<4>),
    Q5(DesignEngine<5>),
    Q6(DesignEngine<6>),
    Q7(DesignEngine<7>),
    Q8(DesignEngine<8>),
}

/// Runs `$body` with `$s` bound to the variant's `DesignEngine<Q>>`.
macro_rules! each_design {
    ($sail:expr, $s:ident => $body:expr) => {
        match $sail {
            $crate::sail::DesignSail::Q1($s) => $body,
            $crate::sail::DesignSail::Q2($s) => $body,
            $crate::sail::DesignSail::Q3($s) => $body,
            $crate::sail::DesignSail::Q4($s) => $body,
            $crate::sail::DesignSail::Q5($s) => $body,
            $crate::sail::DesignSail::Q6($s) => $body,
            $crate::sail::DesignSail::Q7($s) => $body,
            $crate::sail::DesignSail::Q8($s) => $body,
        }
    };
}
pub(crate) use each_design;

/// A design at a point of its coordinates ([`DesignSail::start_report`],
/// [`DesignSail::point_report`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointReport {
    /// The coordinates.
    pub coordinates: Vec<f64>,
    /// The mass matrix there, rows.
    pub mass_matrix: Vec<Vec<f64>>,
    /// Its condition number (largest over smallest eigenvalue; infinite
    /// if it is singular; written as `null` then).
    #[serde(deserialize_with = "sailstab_model::params::null_as_nan")]
    pub mass_condition: f64,
    /// The validity conditions' values there, by name.
    pub conditions: Vec<(String, f64)>,
}

impl DesignSail {
    /// The design at `values` (one per parameter, in the file's order).
    /// Errors: a value outside its range, and at the start point a formula
    /// that is not finite, a validity condition that fails, or a mass
    /// matrix with condition number above [`MAX_MASS_CONDITION`].
    pub fn new(design: Arc<Design>, values: Vec<f64>) -> Result<DesignSail, ParamError> {
        macro_rules! of {
            ($($q:literal => $v:ident),*) => {
                match design.coordinates.len() {
                    $($q => DesignSail::$v(DesignEngine(DesignGeometry::<$q>::new(design, values)?)),)*
                    q => return Err(ParamError::Arity(format!(
                        "{q} coordinates: a design has 1 to 8"
                    ))),
                }
            };
        }
        let sail = of!(1 => Q1, 2 => Q2, 3 => Q3, 4 => Q4, 5 => Q5, 6 => Q6, 7 => Q7, 8 => Q8);
        sail.check_start()?;
        Ok(sail)
    }

    /// The design.
    pub fn design(&self) -> &Arc<Design> {
        each_design!(self, s => &s.0.design)
    }

    /// The parameter values, in the file's order.
    pub fn values(&self) -> &[f64] {
        each_design!(self, s => &s.0.values)
    }

    /// The printed characteristic polynomial (monic, descending), if the
    /// design has one.
    pub fn printed_char_poly(&self) -> Option<Vec<f64>> {
        each_design!(self, s => s.0.printed_char_poly().map(<[f64]>::to_vec))
    }

    /// The printed k_min and φ_min, where the design has them.
    pub fn printed_minima(&self) -> (Option<f64>, Option<f64>) {
        each_design!(self, s => s.0.printed_minima())
    }

    /// The start point's coordinates, mass matrix and conditions.
    pub fn start_report(&self) -> PointReport {
        each_design!(self, s => point_report(&s.0, &s.0.start()))
    }

    /// The mass matrix and conditions at the coordinates `q` (as many as
    /// the design has; missing ones are 0).
    pub fn point_report(&self, q: &[f64]) -> PointReport {
        each_design!(self, s => {
            let q = std::array::from_fn(|k| q.get(k).copied().unwrap_or(0.0));
            point_report(&s.0, &q)
        })
    }

    /// Where each mirror with a response table reads it at the
    /// coordinates `q` (as many as the design has; missing ones are 0).
    pub fn table_reads(&self, q: &[f64]) -> Vec<super::file::TableRead> {
        each_design!(self, s => {
            let q = std::array::from_fn(|k| q.get(k).copied().unwrap_or(0.0));
            s.0.table_reads(&q)
        })
    }

    /// The point masses' masses, in the file's order.
    pub fn masses(&self) -> Vec<f64> {
        each_design!(self, s => s.0.masses())
    }

    fn check_start(&self) -> Result<(), ParamError> {
        if each_design!(self, s => s.0.start_is_fine(MAX_MASS_CONDITION)) {
            return Ok(());
        }
        let bad = |m: String| Err(ParamError::InvalidStart(m));
        let start = self.start_report();
        if let Some(site) = each_design!(self, s => s.0.first_non_finite(&start.coordinates)) {
            return bad(format!(
                "{site} is not finite at the start point {}",
                self.at(&start.coordinates)
            ));
        }
        for (name, value) in &start.conditions {
            if value.is_nan() || *value <= 0.0 {
                return bad(format!(
                    "the start point {} is outside the validity region: '{name}' is {value}",
                    self.at(&start.coordinates)
                ));
            }
        }
        if start.mass_condition.is_nan() || start.mass_condition > MAX_MASS_CONDITION {
            return Err(ParamError::SingularMass {
                at: self.at(&start.coordinates),
                condition: start.mass_condition,
            });
        }
        Ok(())
    }

    /// `name = value, …` for the coordinates `q`.
    fn at(&self, q: &[f64]) -> String {
        let names = &self.design().coordinates;
        let parts: Vec<String> = names
            .iter()
            .zip(q)
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        format!("({})", parts.join(", "))
    }

    /// The sail's state dimension.
    pub fn dim(&self) -> usize {
        2 * self.design().coordinates.len()
    }

    /// The sail as a [`Sail`] (its state names, the generic routes).
    pub fn state_names(&self) -> Vec<&str> {
        each_design!(self, s => s.state_names().to_vec())
    }
}

fn point_report<G: Geometry<Q> + ConditionSource<Q>, const Q: usize>(
    g: &G,
    q: &[f64; Q],
) -> PointReport {
    let m = g.mass_at(q);
    let mass_condition = condition_number(&m);
    PointReport {
        coordinates: q.to_vec(),
        mass_matrix: m.iter().map(|r| r.to_vec()).collect(),
        mass_condition,
        conditions: g.named_conditions(q),
    }
}

/// The condition number of a symmetric matrix (largest over smallest
/// eigenvalue; infinite if it is not positive definite, NaN if an entry is
/// NaN).
pub fn condition_number<const Q: usize>(m: &[[f64; Q]; Q]) -> f64 {
    if m.iter().flatten().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let eig = SymmetricEigen::new(DMatrix::from_fn(Q, Q, |r, c| m[r][c]));
    let (lo, hi) = eig
        .eigenvalues
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
            (lo.min(l), hi.max(l.abs()))
        });
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// Whether [`condition_number`]`(m) <= max`, cheaply where it is clearly
/// so: a Cholesky factor proves M positive definite, and
/// ‖M‖∞‖M⁻¹‖∞ bounds its condition number from above (for a symmetric
/// matrix the 2-norm is at most the ∞-norm); a bound within half of `max`
/// answers, anything else goes to the eigenvalues. The same answer as
/// `condition_number(m) <= max`, without the eigen decomposition's heap
/// at every parameter point of a sweep.
#[allow(clippy::needless_range_loop)] // textbook Cholesky, by index
pub fn condition_at_most<const Q: usize>(m: &[[f64; Q]; Q], max: f64) -> bool {
    let exact = || condition_number(m) <= max;
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return exact();
    }
    // M = L Lᵀ.
    let mut l = [[0.0; Q]; Q];
    for j in 0..Q {
        let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return exact();
        }
        l[j][j] = d.sqrt();
        for i in j + 1..Q {
            l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
        }
    }
    // M⁻¹'s columns, by forward and back substitution.
    let mut inv_norm = 0.0f64;
    let mut row_sums = [0.0; Q];
    for c in 0..Q {
        let mut y = [0.0; Q];
        for i in 0..Q {
            let e = if i == c { 1.0 } else { 0.0 };
            y[i] = (e - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
        }
        let mut x = [0.0; Q];
        for i in (0..Q).rev() {
            x[i] = (y[i] - (i + 1..Q).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
        }
        for i in 0..Q {
            row_sums[i] += x[i].abs();
        }
    }
    for v in row_sums {
        inv_norm = inv_norm.max(v);
    }
    let norm = m
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let bound = norm * inv_norm;
    if bound.is_finite() && bound <= 0.5 * max {
        true
    } else {
        exact()
    }
}

/// The mass matrix and the validity conditions' values, for
/// [`point_report`].
trait ConditionSource<const Q: usize> {
    fn named_conditions(&self, q: &[f64; Q]) -> Vec<(String, f64)>;
    fn mass_at(&self, q: &[f64; Q]) -> [[f64; Q]; Q];
}

impl<const Q: usize> ConditionSource<Q> for DesignGeometry<Q> {
    fn mass_at(&self, q: &[f64; Q]) -> [[f64; Q]; Q] {
        match self.compiled_frames() {
            Some((compiled, frames)) => compiled.mass_matrix(frames, q),
            None => mass_matrix(self, q),
        }
    }

    fn named_conditions(&self, q: &[f64; Q]) -> Vec<(String, f64)> {
        self.design
            .condition_names()
            .into_iter()
            .map(String::from)
            .zip(self.conditions(q))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sailstab_testkit::Stream;

    /// The cheap test answers as the eigenvalues do: random symmetric
    /// matrices well and badly conditioned, indefinite, singular and NaN,
    /// against limits around their condition numbers.
    #[test]
    fn the_cheap_condition_test_answers_as_the_eigenvalues_do() {
        let mut s = Stream::new(5);
        let mut cheap = 0usize;
        for k in 0..2000 {
            // A Aᵀ + shift I: positive definite for shift > 0, the shift
            // setting the condition; some indefinite (shift < 0).
            let a: [[f64; 4]; 4] = std::array::from_fn(|_| std::array::from_fn(|_| s.signed()));
            let shift =
                10f64.powf(-8.0 * (k % 9) as f64 / 8.0) * if k % 7 == 0 { -1.0 } else { 1.0 };
            let mut m: [[f64; 4]; 4] = std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..4).map(|t| a[i][t] * a[j][t]).sum::<f64>())
            });
            for (i, row) in m.iter_mut().enumerate() {
                row[i] += shift;
            }
            let c = condition_number(&m);
            for max in [1e2, 1e4, 1e6, 1e9, 1e12] {
                let fast = condition_at_most(&m, max);
                assert_eq!(fast, c <= max, "{m:?}: condition {c}, limit {max}");
                cheap += usize::from(fast);
            }
        }
        assert!(
            cheap > 1000,
            "too few within their limits to test the bound: {cheap}"
        );
        let singular = [[1.0, 1.0], [1.0, 1.0]];
        assert!(!condition_at_most(&singular, 1e12));
        assert!(!condition_at_most(&[[f64::NAN, 0.0], [0.0, 1.0]], 1e12));
    }
}
