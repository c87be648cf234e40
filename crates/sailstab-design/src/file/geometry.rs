//! A design at a parameter point as the d'Alembert engine's geometry
//! ([`DesignGeometry`], one per number of coordinates): its formulas bound
//! to the values, constants folded ([`Design`]'s `bind`), the positions,
//! velocities, forces and powers they give, and the sail
//! ([`DesignEngine`]) the model crate's `Sail` sees.

use super::*;

impl Design {
    /// The design at the parameter point `values` (one per parameter,
    /// checked against the ranges): the constants (masses, start, printed
    /// forms) evaluated, the compiled programs' parameter parts run on the
    /// compiled route; the formulas are bound on first use
    /// ([`Design::bind_formulas`]).
    fn bind(&self, values: &[f64]) -> Result<Bound, ParamError> {
        self.check_params(values)?;
        let q = self.coordinates.len();
        // Slots: the state (zero: these formulas read none), the
        // parameters, X.
        let values_of: Vec<f64> = match self.route {
            Route::Compiled => self.compiled().constants(values),
            Route::Reference => {
                let mut slots = vec![0.0; 2 * q];
                slots.extend_from_slice(values);
                slots.push(0.0);
                self.masses
                    .iter()
                    .map(|m| &m.mass)
                    .chain(&self.start)
                    .map(|f| f.eval::<f64>(&slots))
                    .collect()
            }
        };
        let (masses, start) = values_of.split_at(self.masses.len());
        Ok(Bound {
            masses: masses.to_vec(),
            start: start.to_vec(),
            printed: Cache::default(),
            frames: (self.route == Route::Compiled).then(|| self.compiled().frames(values)),
            formulas: Cache::default(),
        })
    }

    /// The start values' formulas, by coordinate.
    pub(crate) fn start_formulas(&self) -> &[Formula] {
        &self.start
    }

    /// The printed forms at the parameter point `values`.
    fn printed_at(&self, values: &[f64]) -> Printed<f64> {
        let mut slots = vec![0.0; 2 * self.coordinates.len()];
        slots.extend_from_slice(values);
        slots.push(0.0);
        let constant = |f: &Formula| f.eval::<f64>(&slots);
        let p = &self.printed;
        Printed {
            char_poly: p
                .char_poly
                .as_ref()
                .map(|c| std::iter::once(1.0).chain(c.iter().map(constant)).collect()),
            k_min: p.k_min.as_ref().map(constant),
            phi_min: p.phi_min.as_ref().map(constant),
        }
    }

    /// The formulas at the parameter point `values`: parameters bound,
    /// constants folded (the reference route's form).
    fn bind_formulas(&self, values: &[f64]) -> Formulas {
        let q = self.coordinates.len();
        let b = |f: &Formula| {
            if self.unfolded {
                f.bind_unfolded(2 * q, values)
            } else {
                f.bind(2 * q, values)
            }
        };
        Formulas {
            positions: self.masses.iter().map(|m| [b(&m.x), b(&m.y)]).collect(),
            mirrors: self
                .mirrors
                .iter()
                .map(|m| Mirror {
                    mass: m.mass,
                    normal: [b(&m.normal[0]), b(&m.normal[1])],
                    scale: m.scale.as_ref().map(b),
                    response: m.response.as_ref().map(|r| Response {
                        table: r.table,
                        wavelength: r.wavelength.as_ref().map(b),
                    }),
                })
                .collect(),
            forces: self
                .forces
                .iter()
                .map(|f| Force {
                    mass: f.mass,
                    f: [b(&f.f[0]), b(&f.f[1])],
                })
                .collect(),
            generalised: self.generalised.iter().map(|(k, g)| (*k, b(g))).collect(),
            beam: b(&self.beam),
            dissipated: self.dissipated.as_ref().map(b),
            valid: self.valid.iter().map(|(_, f)| b(f)).collect(),
        }
    }
}

/// The most coordinates a design may have.
pub const MAX_Q: usize = 8;

/// A design at one parameter point: its constants, the compiled
/// programs' parameter parts, and its formulas bound (on first use).
#[derive(Debug, Clone, PartialEq)]
struct Bound {
    masses: Vec<f64>,
    start: Vec<f64>,
    /// The printed forms, evaluated on first use (only the commands that
    /// compare them read them).
    printed: Cache<Printed<f64>>,
    /// The compiled programs' parameter parts (on the compiled route).
    frames: Option<Frames>,
    formulas: Cache<Formulas>,
}

/// A design's formulas at one parameter point (slots: the coordinates,
/// their velocities, then X).
#[derive(Debug, Clone, PartialEq)]
struct Formulas {
    positions: Vec<[Formula; 2]>,
    mirrors: Vec<Mirror>,
    forces: Vec<Force>,
    generalised: Vec<(usize, Formula)>,
    beam: Formula,
    dissipated: Option<Formula>,
    valid: Vec<Formula>,
}

/// Whether the bound constants (masses, start) are finite.
fn b_constants(b: &Bound) -> bool {
    b.masses.iter().chain(&b.start).all(|v| v.is_finite())
}

/// A design at parameter values, as the engine's [`Geometry`] with `Q`
/// coordinates (the design's number). Its formulas are bound to the values
/// once, at construction; an evaluation reads its slots from the stack.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignGeometry<const Q: usize> {
    pub design: Arc<Design>,
    pub values: Vec<f64>,
    bound: Arc<Bound>,
}

impl<const Q: usize> DesignGeometry<Q> {
    /// The design at `values` (one per parameter, in the file's order,
    /// checked against the ranges); `Q` must be its number of coordinates.
    pub fn new(design: Arc<Design>, values: Vec<f64>) -> Result<Self, ParamError> {
        if design.coordinates.len() != Q {
            return Err(ParamError::Arity(format!(
                "the design has {} coordinates, not {Q}",
                design.coordinates.len()
            )));
        }
        if values.len() != design.params.len() {
            return Err(ParamError::Arity(format!(
                "{} values for the design's {} parameters",
                values.len(),
                design.params.len()
            )));
        }
        let bound = Arc::new(design.bind(&values)?);
        Ok(DesignGeometry {
            design,
            values,
            bound,
        })
    }

    fn printed(&self) -> &Printed<f64> {
        self.bound
            .printed
            .get_or_init(|| self.design.printed_at(&self.values))
    }

    /// Whether the start point passes [`super::sail::DesignSail::new`]'s
    /// checks on the compiled route: every formula and constant finite,
    /// the validity conditions positive, the mass matrix's condition
    /// number at most `max_condition`. `false` also off that route (the
    /// reference checks then, and names what fails).
    pub fn start_is_fine(&self, max_condition: f64) -> bool {
        let Some(frames) = &self.bound.frames else {
            return false;
        };
        if !b_constants(&self.bound) {
            return false;
        }
        let q = self.start();
        let (finite, conditions, mass) = self.design.compiled().start_check(frames, &q);
        finite
            && conditions.iter().all(|v| *v > 0.0)
            && crate::conditioning::condition_at_most(&mass, max_condition)
    }

    /// The compiled programs and their parameter parts, on the compiled
    /// route.
    pub fn compiled_frames(&self) -> Option<(&Compiled, &Frames)> {
        self.bound
            .frames
            .as_ref()
            .map(|f| (self.design.compiled().as_ref(), f))
    }

    /// The formulas bound to the parameter point (the reference route's;
    /// bound on first use).
    fn formulas(&self) -> &Formulas {
        self.bound
            .formulas
            .get_or_init(|| self.design.bind_formulas(&self.values))
    }

    /// The first formula (as `FILE:LINE:COL: `text``) that is not finite at
    /// the coordinates `q` with the velocities zero (the beam at the first
    /// mirror's x).
    pub fn first_non_finite(&self, q: &[f64]) -> Option<String> {
        let q: [f64; Q] = std::array::from_fn(|k| q[k]);
        let constants = b_constants(&self.bound);
        if let Some(frames) = &self.bound.frames {
            // The compiled route: every formula in one program run.
            if constants && self.design.compiled().all_finite(frames, &q) {
                return None;
            }
        }
        let v = [0.0; Q];
        let x = self.formulas().mirrors.first().map_or(0.0, |m| {
            self.formulas().positions[m.mass][0].eval_at(&q, &v, 0.0)
        });
        let mut s = [0.0; 2 * MAX_Q + 1];
        s[..Q].copy_from_slice(&q);
        s[2 * Q] = x;
        let b = self.formulas();
        let all = b.positions.iter().flatten();
        let all = all.chain(b.mirrors.iter().flat_map(|m| {
            m.normal
                .iter()
                .chain(&m.scale)
                .chain(m.response.iter().flat_map(|r| &r.wavelength))
        }));
        let all = all.chain(b.forces.iter().flat_map(|f| &f.f));
        let all = all.chain(b.generalised.iter().map(|(_, g)| g));
        let all = all.chain([&b.beam]).chain(&b.dissipated).chain(&b.valid);
        if constants && all.map(|f| f.eval(&s)).all(f64::is_finite) {
            return None;
        }
        // Which one, by its place in the file (the slow route, for the message).
        self.design.sites.iter().find_map(|site| {
            let v = site.formula.bind(2 * Q, &self.values).eval(&s);
            (!v.is_finite()).then(|| {
                format!(
                    "{}:{}:{}: '{}' (= {v})",
                    self.design.origin, site.line, site.column, site.text
                )
            })
        })
    }

    /// The printed characteristic polynomial (monic, descending), if the
    /// design has one.
    pub fn printed_char_poly(&self) -> Option<&[f64]> {
        self.printed().char_poly.as_deref()
    }

    /// The printed k_min and φ_min, where the design has them.
    pub fn printed_minima(&self) -> (Option<f64>, Option<f64>) {
        let p = self.printed();
        (p.k_min, p.phi_min)
    }

    /// Where each mirror with a response table reads it at the
    /// coordinates `q` (velocities zero).
    pub fn table_reads(&self, q: &[f64; Q]) -> Vec<TableRead> {
        let v = [0.0; Q];
        self.formulas()
            .mirrors
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                let r = m.response.as_ref()?;
                let n = [
                    m.normal[0].eval_at(q, &v, 0.0),
                    m.normal[1].eval_at(q, &v, 0.0),
                ];
                Some(TableRead {
                    mirror: i + 1,
                    table: r.table,
                    angle: n[0].atan2(-n[1]),
                    wavelength: r.wavelength.as_ref().map(|w| w.eval_at(q, &v, 0.0)),
                })
            })
            .collect()
    }

    /// The mass matrix at `q` (by the compiled program where there is
    /// one).
    pub fn mass_at(&self, q: &[f64; Q]) -> [[f64; Q]; Q] {
        match self.compiled_frames() {
            Some((compiled, frames)) => compiled.mass_matrix(frames, q),
            None => sailstab_model::dalembert::mass_matrix(self, q),
        }
    }

    /// The validity conditions' values at `q`, by name.
    pub fn named_conditions(&self, q: &[f64; Q]) -> Vec<(String, f64)> {
        self.design
            .condition_names()
            .into_iter()
            .map(String::from)
            .zip(self.conditions(q))
            .collect()
    }

    /// The validity conditions' values at q, in the file's order.
    pub fn conditions(&self, q: &[f64; Q]) -> Vec<f64> {
        if let Some(frames) = &self.bound.frames {
            let compiled = self.design.compiled();
            let mut out = vec![0.0; compiled.condition_count()];
            compiled.conditions(frames, q, &mut out);
            return out;
        }
        let v = [0.0; Q];
        self.formulas()
            .valid
            .iter()
            .map(|f| f.eval_at(q, &v, 0.0))
            .collect()
    }
}

impl<const Q: usize> Geometry<Q> for DesignGeometry<Q> {
    fn coordinate_names(&self) -> [&str; Q] {
        std::array::from_fn(|k| self.design.state_names[k].as_str())
    }

    fn masses(&self) -> Vec<f64> {
        self.bound.masses.clone()
    }

    fn positions<S: Scalar>(&self, q: &[S; Q]) -> Vec<Vec2<S>> {
        self.formulas()
            .positions
            .iter()
            .map(|[x, y]| [x.eval_at(q, &[], S::zero()), y.eval_at(q, &[], S::zero())])
            .collect()
    }

    fn forces<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> Vec<Vec2<S>> {
        let zero = S::zero();
        let mut f = vec![[S::zero(); 2]; self.bound.masses.len()];
        for m in &self.formulas().mirrors {
            let n = [
                m.normal[0].eval_at(q, v, zero),
                m.normal[1].eval_at(q, v, zero),
            ];
            let x = self.formulas().positions[m.mass][0].eval_at(q, &[], zero);
            let intensity = self.formulas().beam.eval_at(q, v, x);
            let scale = m
                .scale
                .as_ref()
                .map_or(c::<S>(1.0), |k| k.eval_at(q, v, zero));
            match &m.response {
                // Eq. `eq:laser_force`: F = −s Ī(x)(n̂·ŷ)² n̂.
                None => {
                    let k = -(scale * intensity * n[1] * n[1]);
                    f[m.mass][0] += k * n[0];
                    f[m.mass][1] += k * n[1];
                }
                // F = s Ī(x) (f_x(ϑ), f_y(ϑ)), ϑ = atan2(n_x, −n_y).
                Some(r) => {
                    let angle = n[0].atan2(-n[1]);
                    let lambda = r
                        .wavelength
                        .as_ref()
                        .map_or(zero, |w| w.eval_at(q, v, zero));
                    let t = &self.design.tables[r.table];
                    let k = scale * intensity;
                    f[m.mass][0] += k * t.at(0, 0, 0, angle, lambda);
                    f[m.mass][1] += k * t.at(1, 0, 0, angle, lambda);
                }
            }
        }
        for force in &self.formulas().forces {
            f[force.mass][0] += force.f[0].eval_at(q, v, zero);
            f[force.mass][1] += force.f[1].eval_at(q, v, zero);
        }
        f
    }

    fn generalised_forces<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> [S; Q] {
        let mut out = [S::zero(); Q];
        for (k, g) in &self.formulas().generalised {
            out[*k] += g.eval_at(q, v, S::zero());
        }
        out
    }

    fn q_ddot<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> [S; Q] {
        match &self.bound.frames {
            Some(frames) => self.design.compiled().accelerations(frames, q, v),
            None => sailstab_model::dalembert::accelerations(self, q, v),
        }
    }

    fn check(&self, q: &[f64; Q]) -> Result<(), StateError> {
        if let Some(frames) = &self.bound.frames {
            // On the compiled route, without allocating.
            let compiled = self.design.compiled();
            let mut out = [0.0; 64];
            let n = compiled.condition_count();
            if n <= out.len() {
                compiled.conditions(frames, q, &mut out[..n]);
                match out[..n].iter().position(|v| v.is_nan() || *v <= 0.0) {
                    None => return Ok(()),
                    Some(i) => {
                        return Err(StateError::Design {
                            condition: self.design.valid[i].0.clone(),
                            value: out[i],
                        })
                    }
                }
            }
        }
        for ((name, _), value) in self.design.valid.iter().zip(self.conditions(q)) {
            if value.is_nan() || value <= 0.0 {
                return Err(StateError::Design {
                    condition: name.clone(),
                    value,
                });
            }
        }
        Ok(())
    }

    fn start(&self) -> [f64; Q] {
        std::array::from_fn(|k| self.bound.start[k])
    }

    fn dissipated_power(&self, q: &[f64; Q], v: &[f64; Q]) -> Option<f64> {
        self.formulas()
            .dissipated
            .as_ref()
            .map(|d| d.eval_at(q, v, 0.0))
    }

    fn intercepted_power(&self, q: &[f64; Q]) -> Option<f64> {
        if self.formulas().mirrors.is_empty() {
            return None;
        }
        let v = [0.0; Q];
        let mut total = 0.0;
        for m in &self.formulas().mirrors {
            let ny = m.normal[1].eval_at(q, &v, 0.0);
            let x = self.formulas().positions[m.mass][0].eval_at(q, &[], 0.0);
            total += self.formulas().beam.eval_at(q, &v, x) * (-ny);
        }
        Some(total)
    }
}
