//! A design at one parameter point as a sail whose size is known only at
//! run time ([`DesignSail`]): one variant per number of coordinates, each
//! the d'Alembert engine on the design's geometry, so that every generic
//! route (equilibrium, AD Jacobian, integrator) runs monomorphised.
//!
//! Building one checks the point: the parameters against their ranges,
//! and at the start of the equilibrium search every formula finite, the
//! validity conditions met and the mass matrix non-singular
//! ([`DesignSail::new`]).

use sailstab_design::conditioning::{condition_number, MAX_MASS_CONDITION};
use sailstab_design::file::{Design, DesignGeometry, TableRead};
use sailstab_model::dalembert::Geometry;
use sailstab_model::error::ParamError;
use sailstab_model::sail::Sail;
use std::sync::Arc;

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
            $crate::design::DesignSail::Q1($s) => $body,
            $crate::design::DesignSail::Q2($s) => $body,
            $crate::design::DesignSail::Q3($s) => $body,
            $crate::design::DesignSail::Q4($s) => $body,
            $crate::design::DesignSail::Q5($s) => $body,
            $crate::design::DesignSail::Q6($s) => $body,
            $crate::design::DesignSail::Q7($s) => $body,
            $crate::design::DesignSail::Q8($s) => $body,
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
    pub fn table_reads(&self, q: &[f64]) -> Vec<TableRead> {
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

fn point_report<const Q: usize>(g: &DesignGeometry<Q>, q: &[f64; Q]) -> PointReport {
    let m = g.mass_at(q);
    let mass_condition = condition_number(&m);
    PointReport {
        coordinates: q.to_vec(),
        mass_matrix: m.iter().map(|r| r.to_vec()).collect(),
        mass_condition,
        conditions: g.named_conditions(q),
    }
}

/// A design's geometry as a sail: the d'Alembert engine
/// ([`sailstab_model::dalembert::Engine`]) for a design, a type of this
/// crate's own, so that it may implement the model crate's
/// [`sailstab_model::sail::Sail`].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignEngine<const Q: usize>(pub DesignGeometry<Q>);

/// `DesignEngine<Q>` as a [`sailstab_model::sail::Sail`] of 2Q states
/// (the engine's equations; the state names and the beam coordinate the
/// design's; the Jacobian at rest by the fast path).
macro_rules! design_sail {
    ($($q:literal => $n:literal),*) => {$(
        sailstab_model::engine_sail!(
            for DesignEngine<$q>, $q, $n, "design",
            |sail| std::array::from_fn(|i| sail.0.design.state_names[i].as_str()),
            {
                fn cyclic(&self) -> usize {
                    self.0.design.y
                }

                /// On the compiled route, one program run for q̈ and both
                /// powers.
                fn rhs_and_powers(&self, z: &[f64; $n]) -> ([f64; $n], Option<f64>, Option<f64>) {
                    let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                    let v: [f64; $q] = std::array::from_fn(|i| z[$q + i]);
                    let (a, dissipated, intercepted) = match self.0.compiled_frames() {
                        Some((compiled, frames)) => compiled.accelerations_and_powers(frames, &q, &v),
                        None => (
                            sailstab_model::dalembert::accelerations(&self.0, &q, &v),
                            Geometry::dissipated_power(&self.0, &q, &v),
                            Geometry::intercepted_power(&self.0, &q),
                        ),
                    };
                    (std::array::from_fn(|i| if i < $q { v[i] } else { a[i - $q] }), dissipated, intercepted)
                }

                /// At rest (every velocity zero, as at every Newton iterate
                /// of the equilibrium) by
                /// [`sailstab_model::dalembert::rest_derivatives`]; elsewhere the AD
                /// Jacobian of the equations.
                fn jacobian(&self, z: &[f64; $n]) -> ([f64; $n], [[f64; $n]; $n]) {
                    if z[$q..].iter().any(|v| *v != 0.0) {
                        return sailstab_model::jacobian::jacobian(self, z);
                    }
                    let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                    let (a, da_dq, da_dv) = match self.0.compiled_frames() {
                        Some((compiled, frames)) => compiled.rest(frames, &q),
                        None => sailstab_model::dalembert::rest_derivatives(&self.0, &q),
                    };
                    let f = std::array::from_fn(|i| if i < $q { 0.0 } else { a[i - $q] });
                    let j = std::array::from_fn(|r| {
                        std::array::from_fn(|c| match (r < $q, c < $q) {
                            (true, true) => 0.0,
                            (true, false) => f64::from(u8::from(c - $q == r)),
                            (false, true) => da_dq[r - $q][c],
                            (false, false) => da_dv[r - $q][c - $q],
                        })
                    });
                    (f, j)
                }
            }
        );
    )*};
}

design_sail!(1 => 2, 2 => 4, 3 => 6, 4 => 8, 5 => 10, 6 => 12, 7 => 14, 8 => 16);
