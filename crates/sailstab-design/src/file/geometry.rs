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
            && crate::sail::condition_at_most(&mass, max_condition)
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

/// A design's geometry as a sail: the d'Alembert engine
/// ([`sailstab_model::dalembert::Engine`]) for a design, a type of this
/// crate's own so that it may implement the model crate's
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
                    let (a, dissipated, intercepted) = match &self.0.bound.frames {
                        Some(frames) => self.0.design.compiled().accelerations_and_powers(frames, &q, &v),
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
                    let (a, da_dq, da_dv) = match &self.0.bound.frames {
                        Some(frames) => self.0.design.compiled().rest(frames, &q),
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

#[cfg(test)]
mod shipped_designs {
    use super::*;
    use sailstab_model::dalembert::Engine;
    use sailstab_model::geometry::{
        CrossMassGeometry, MaGeometry, MaInternalGeometry, SimpleGeometry,
    };
    use sailstab_model::linearise::linearise;
    use sailstab_model::sail::Sail;
    use sailstab_testkit::max_rel_diff;

    fn load(name: &str) -> Arc<Design> {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Arc::new(Design::parse(&text).unwrap_or_else(|e| panic!("{path}:{e}")))
    }

    /// The design's equations against a sail's at random states near `base`,
    /// and their equilibria and characteristic polynomials (each test runs
    /// three parameter points).
    fn same<const N: usize>(a: &impl Sail<N>, b: &impl Sail<N>, base: [f64; N], seed: u64) {
        let mut s = sailstab_testkit::Stream::new(seed);
        for _ in 0..50 {
            let z: [f64; N] = std::array::from_fn(|i| base[i] + 0.2 * s.signed());
            let (x, y) = (a.rhs(&z), b.rhs(&z));
            assert!(max_rel_diff(&x, &y, 1e-3) < 1e-12, "{x:?}\n{y:?}");
            assert_eq!(
                a.dissipated_power(&z).is_some(),
                b.dissipated_power(&z).is_some()
            );
        }
        let (la, lb) = (linearise(a).unwrap(), linearise(b).unwrap());
        assert!(max_rel_diff(&la.equilibrium.state, &lb.equilibrium.state, 1e-3) < 1e-12);
        assert!(max_rel_diff(&la.char_poly, &lb.char_poly, 0.0) < 1e-12);
    }

    fn values(d: &Design, by_name: impl Fn(&str) -> f64) -> Vec<f64> {
        d.params.iter().map(|p| by_name(&p.name)).collect()
    }

    #[test]
    fn simple_cross_mass_and_the_two_ma_are_the_engine_geometries() {
        use sailstab_model::params::Value;
        let mut seed = 3;
        for (delta0, phi_ratio) in [(0.0, 1.05), (0.1, 1.2), (0.3, 1.5)] {
            let d = load("simple.toml");
            let spec = sailstab_model::simple::SimpleSpec {
                delta0,
                phi: Value::Ratio(phi_ratio),
            };
            let p = spec.resolve().unwrap();
            let v = values(&d, |n| if n == "delta0" { p.delta0 } else { p.phi });
            seed += 1;
            same(
                &DesignEngine(DesignGeometry::<3>::new(d, v).unwrap()),
                &Engine(SimpleGeometry(p)),
                [0.0; 6],
                seed,
            );
        }
        for (delta0, epsilon, phi_ratio, k_ratio, gamma) in [
            (0.0, 0.1, 1.05, 1.1, 0.01),
            (0.1, 0.25, 1.15, 4.6869, 0.04),
            (0.3, 0.4, 1.2, 2.0, 0.1),
        ] {
            let d = load("cross-mass.toml");
            let spec = sailstab_model::mm::MmSpec {
                delta0,
                epsilon,
                phi: Value::Ratio(phi_ratio),
                k: Value::Ratio(k_ratio),
                gamma,
            };
            let p = spec.resolve().unwrap();
            let by = |n: &str| match n {
                "delta0" => p.delta0,
                "epsilon" => p.epsilon,
                "phi" => p.phi,
                "k" => p.k,
                _ => p.gamma,
            };
            let v = values(&d, by);
            seed += 1;
            same(
                &DesignEngine(DesignGeometry::<4>::new(d, v).unwrap()),
                &Engine(CrossMassGeometry(p)),
                [0.0; 8],
                seed,
            );
        }
        for (delta0, phi, k, gamma, alpha0) in [
            (0.1, 0.2, 1.0, 0.1, 1.0),
            (0.0, 0.1, 0.5, 0.02, 0.8),
            (0.3, 0.3, 2.0, 0.5, 1.3),
        ] {
            let p = sailstab_model::ma::MaParams::new(delta0, phi, k, gamma, alpha0).unwrap();
            let by = |n: &str| match n {
                "delta0" => p.delta0,
                "phi" => p.phi,
                "k" => p.k,
                "gamma" => p.gamma,
                _ => p.alpha0,
            };
            let mut base = [0.0; 8];
            base[3] = p.alpha0;
            let d = load("ma-internal.toml");
            let v = values(&d, by);
            seed += 1;
            same(
                &DesignEngine(DesignGeometry::<4>::new(d, v.clone()).unwrap()),
                &Engine(MaInternalGeometry(p)),
                base,
                seed,
            );
            let d = load("ma.toml");
            same(
                &DesignEngine(DesignGeometry::<4>::new(d, v).unwrap()),
                &Engine(MaGeometry(p)),
                base,
                seed + 100,
            );
        }
    }
}

#[cfg(test)]
mod response_tables {
    use super::*;
    use crate::any::{AnySail, SailSpec};
    use num_complex::Complex64;

    fn path(name: &str) -> std::path::PathBuf {
        format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR")).into()
    }

    fn text(name: &str) -> String {
        std::fs::read_to_string(path(name)).unwrap()
    }

    /// A design's text with its tables from `tables` (path → CSV).
    fn with_tables(text: &str, tables: &[(&str, String)]) -> Arc<Design> {
        let lookup = |p: &str| {
            tables
                .iter()
                .find(|(q, _)| *q == p)
                .map(|(_, t)| t.clone())
                .ok_or_else(|| format!("no table {p}"))
        };
        Arc::new(Design::parse_with(text, &lookup).unwrap_or_else(|e| panic!("{e}")))
    }

    /// The law (f_x, f_y) at every `step` degrees over [−90°, 90°], as CSV.
    fn sampled(step: f64, law: impl Fn(f64) -> (f64, f64)) -> String {
        let mut t = String::from("angle,fx,fy\n");
        let n = (180.0 / step).round() as i64;
        for i in 0..=n {
            let a = (-90.0 + step * i as f64).to_radians();
            let (x, y) = law(a);
            t.push_str(&format!("{a:e},{x:e},{y:e}\n"));
        }
        t
    }

    fn ideal(a: f64) -> (f64, f64) {
        (-a.cos().powi(2) * a.sin(), a.cos().powi(3))
    }

    fn grating(lateral: f64) -> impl Fn(f64) -> (f64, f64) {
        move |a: f64| (a.cos().powi(2) * (lateral - a.sin()), a.cos().powi(3))
    }

    /// The eigenvalues of the design at the parameters `given` over its
    /// defaults.
    fn eigenvalues(d: &Arc<Design>, given: &[(&str, f64)]) -> Vec<Complex64> {
        let mut spec = SailSpec::design(d.clone());
        for (n, v) in given {
            spec = spec.with(n, *v).unwrap();
        }
        let sail: AnySail = spec.resolve().unwrap();
        let lin = sail.linearise().unwrap();
        let roots = sailstab_poly::poly::Poly::new(&lin.char_poly)
            .unwrap()
            .roots()
            .unwrap();
        roots
            .roots
            .iter()
            .map(|r| Complex64::new(r.re, r.im))
            .collect()
    }

    /// The largest distance from an eigenvalue of `a` to the nearest of
    /// `b`'s, relative to the largest modulus.
    fn distance(a: &[Complex64], b: &[Complex64]) -> f64 {
        let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max);
        a.iter()
            .map(|z| {
                b.iter()
                    .map(|w| (z - w).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
            / scale
    }

    const POINTS: [&[(&str, f64)]; 3] = [
        &[],
        &[("gamma", 0.04), ("k", 0.006)],
        &[("epsilon", 0.2), ("phi", 0.9), ("k", 0.02)],
    ];

    /// mm-table.toml (the ideal mirror at every degree) has mm.toml's
    /// eigenvalues to the spline's accuracy, and the error falls by more
    /// than 6× when the table's step halves (the Jacobian reads the
    /// spline's first derivative, O(h³)).
    #[test]
    fn the_tabulated_ideal_mirror_is_mm_toml() {
        let shipped = Arc::new(Design::read(&path("mm-table.toml")).unwrap());
        let formula = Arc::new(Design::read(&path("mm.toml")).unwrap());
        let source = text("mm-table.toml");
        let at = |step: f64| with_tables(&source, &[("tables/mm-ideal.csv", sampled(step, ideal))]);
        let (coarse, fine) = (at(2.0), at(1.0));
        for given in POINTS {
            let exact = eigenvalues(&formula, given);
            let e_shipped = distance(&eigenvalues(&shipped, given), &exact);
            let e2 = distance(&eigenvalues(&coarse, given), &exact);
            let e1 = distance(&eigenvalues(&fine, given), &exact);
            assert!(e_shipped < 5e-6, "{given:?}: {e_shipped:.2e}");
            assert!(
                (e_shipped - e1).abs() <= 1e-12,
                "{given:?}: {e_shipped:.2e} {e1:.2e}"
            );
            assert!(e2 / e1 > 6.0, "{given:?}: 2°: {e2:.2e}, 1°: {e1:.2e}");
        }
    }

    /// A two-axis table constant along the wavelength is the one-axis
    /// table; one that varies is its formula twin's law at every
    /// wavelength (the law is linear in λ, which the spline holds exactly:
    /// what differs is the angle's spline error, as on one axis).
    #[test]
    fn two_axis_tables_against_one_axis_and_formulas() {
        let two_axes = |lambdas: &[f64], law: &dyn Fn(f64, f64) -> (f64, f64)| {
            let mut t = String::from("wavelength,angle,fx,fy\n");
            for &w in lambdas {
                for i in 0..=180 {
                    let a = (-90.0 + i as f64).to_radians();
                    let (x, y) = law(a, w);
                    t.push_str(&format!("{w:e},{a:e},{x:e},{y:e}\n"));
                }
            }
            t
        };
        let lambdas = [0.8, 0.9, 1.0, 1.1, 1.2, 1.3];
        // Constant in λ.
        let source = text("mm-table.toml");
        let one = with_tables(&source, &[("tables/mm-ideal.csv", sampled(1.0, ideal))]);
        let constant = source.replace(
            "response = { table = \"tables/mm-ideal.csv\" }",
            "response = { table = \"tables/mm-2d.csv\", wavelength = \"1.05 + 0.1*xi\" }",
        );
        let two = with_tables(
            &constant,
            &[("tables/mm-2d.csv", two_axes(&lambdas, &|a, _| ideal(a)))],
        );
        for given in POINTS {
            let d = distance(&eigenvalues(&two, given), &eigenvalues(&one, given));
            assert!(d <= 1e-12, "{given:?}: {d:.2e}");
        }
        // Varying in λ: f_x = cos²ϑ (0.05 λ − sin ϑ) against the formulas.
        let param = "[parameters]\nlambda = { default = 1.0, min = 0.8, max = 1.3 }\n";
        let table = text("grating-table.toml")
            .replacen("[parameters]\n", param, 1)
            .replace(
                "response = { table = \"tables/grating.csv\" }",
                "response = { table = \"tables/grating-2d.csv\", wavelength = \"lambda\" }",
            );
        let law = |a: f64, w: f64| grating(0.05 * w)(a);
        let table = with_tables(
            &table,
            &[("tables/grating-2d.csv", two_axes(&lambdas, &law))],
        );
        let twin = text("grating.toml")
            .replacen("[parameters]\n", param, 1)
            .replace("(0.05 - sin", "(0.05*lambda - sin");
        let twin = Arc::new(Design::parse(&twin).unwrap());
        let one_axis = Arc::new(Design::read(&path("grating-table.toml")).unwrap());
        let formula = Arc::new(Design::read(&path("grating.toml")).unwrap());
        let tolerance = 10.0 * distance(&eigenvalues(&one_axis, &[]), &eigenvalues(&formula, &[]));
        for lambda in [0.85, 1.0, 1.17, 1.3] {
            let given = [("lambda", lambda)];
            let d = distance(&eigenvalues(&table, &given), &eigenvalues(&twin, &given));
            assert!(
                d <= tolerance,
                "λ = {lambda}: {d:.2e} (tolerance {tolerance:.2e})"
            );
        }
        assert!(tolerance < 1e-4, "{tolerance:.2e}");
    }

    /// grating-table.toml against its formula twin grating.toml: the same
    /// eigenvalues to the spline's accuracy over Γ, on both routes.
    #[test]
    fn the_grating_table_is_its_formula_twin() {
        let table = Arc::new(Design::read(&path("grating-table.toml")).unwrap());
        let reference = Arc::new((*table).clone().with_route(Route::Reference));
        let twin = Arc::new(Design::read(&path("grating.toml")).unwrap());
        for gamma in [0.001, 0.01, 0.1, 1.0] {
            let given = [("gamma", gamma)];
            let exact = eigenvalues(&twin, &given);
            let fast = eigenvalues(&table, &given);
            assert!(distance(&fast, &exact) < 5e-6, "Γ = {gamma}");
            assert!(
                distance(&eigenvalues(&reference, &given), &fast) < 1e-13,
                "Γ = {gamma}: the routes differ"
            );
        }
    }

    /// A table's problems are refused at the design's `response` with the
    /// table's own line; a design given as text reads no table file.
    #[test]
    fn table_problems_name_the_table_and_its_line() {
        let source = text("mm-table.toml");
        let mut bad = sampled(1.0, ideal);
        bad = bad.replacen("\n-1.5533", "\n-1.5533x", 1);
        let lookup = |_: &str| Ok::<_, String>(bad.clone());
        let e = Design::parse_with(&source, &lookup).unwrap_err();
        assert!(
            e.message
                .starts_with("table 'tables/mm-ideal.csv':3: angle = '-1.5533"),
            "{e}"
        );
        let line = source
            .lines()
            .position(|l| l.contains("response = {"))
            .unwrap()
            + 1;
        assert_eq!(e.line, line, "{e}");
        let e = Design::parse(&source).unwrap_err();
        assert!(e.message.contains("reads no files"), "{e}");
        let two = source.replace(
            "response = { table = \"tables/mm-ideal.csv\" }",
            "response = { table = \"tables/mm-ideal.csv\", wavelength = \"1\" }",
        );
        let good = sampled(1.0, ideal);
        let lookup = |_: &str| Ok::<_, String>(good.clone());
        let e = Design::parse_with(&two, &lookup).unwrap_err();
        assert!(e.message.contains("no wavelength column"), "{e}");
    }
}
