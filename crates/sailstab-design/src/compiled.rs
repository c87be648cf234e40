//! A design's equations of motion compiled once into register programs
//! ([`Compiled`]), the fast route beside the reference route (the
//! d'Alembert engine pushing dual numbers through each formula,
//! [`sailstab_model::dalembert`]).
//!
//! The same mathematics, written out symbolically on one expression graph
//! ([`super::graph`]): with the positions x_i(q), their Jacobians
//! J_i = ∂x_i/∂q and the Coriolis and centrifugal terms
//! h_i = q̇ᵀ(∇²x_i)q̇ as derivative nodes, Eq. `eq:d_alembert` reads
//!
//! $$ M(q) = \sum_i m_i J_i^{\mathsf T} J_i, \qquad
//!    F(q, \dot q) = Q_{\rm extra} + \sum_i J_i^{\mathsf T}\big(F_i - m_i h_i\big), \qquad
//!    M\ddot q = F, $$
//!
//! with the mirrors' laser force of Eq. `eq:laser_force`. These programs
//! come out of the graph, their common subexpressions shared and the
//! parameters' part run once per parameter point:
//!
//! - *motion*: M (upper triangle), F, and the dissipated and intercepted
//!   powers, for the right-hand side over any scalar;
//! - *accel*: q̈ = M⁻¹F by M = L D Lᵀ on the graph, D's pivots and the
//!   powers, with the sines and cosines of θ ± φ split
//!   ([`Graph::split_angles`]): the f64 right-hand side in one run;
//! - *rest*: at q̇ = 0, M, F and their exact derivatives ∂M/∂q_k,
//!   ∂F/∂q_k, ∂F/∂q̇_k, for the Jacobian at rest
//!   ([`sailstab_model::dalembert::rest_derivatives`]'s formula);
//! - *valid*: the validity conditions; *all*: every formula at rest, for
//!   the start check; *constants*: the masses and the start.
//!
//! Tests hold every program to the reference route on random states of
//! every shipped design.

use super::file::Design;
use super::graph::{self, Bin, Graph, Id, Read};
use super::program::{BodyRoute, Program};
use sailstab_model::sail::Scalar;
use std::sync::OnceLock;

/// Which route evaluates a design's equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Route {
    /// The compiled programs ([`Compiled`]).
    #[default]
    Compiled,
    /// The d'Alembert engine over the formula interpreter, for
    /// cross-checks.
    Reference,
}

/// A design whose equations need more than [`graph::MAX_NODES`] graph
/// nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "the design's equations and their derivatives need more than {} expression-graph nodes",
    graph::MAX_NODES
)]
pub struct TooLarge;

/// A design's programs.
#[derive(Debug, Clone, PartialEq)]
pub struct Compiled {
    q: usize,
    motion: Program,
    /// q̈ = M⁻¹F by M = L D Lᵀ written out on the graph (then D's pivots),
    /// and the powers: the f64 right-hand side in one run.
    accel: Program,
    rest: Program,
    valid: Program,
    /// Every formula at rest (velocities zero; the beam at the first
    /// mirror's x), for the check that all are finite.
    all: Program,
    /// The parameter expressions: the masses, the start, the printed
    /// forms (the file's order).
    constants: Program,
    dissipated: bool,
    intercepted: bool,
}

/// The programs' parameter parts at one parameter point, each computed
/// when first needed (a sweep's point builds only those its work runs).
#[derive(Debug, Clone)]
pub struct Frames {
    params: Vec<f64>,
    motion: OnceLock<Vec<f64>>,
    accel: OnceLock<Vec<f64>>,
    rest: OnceLock<Vec<f64>>,
    valid: OnceLock<Vec<f64>>,
    all: OnceLock<Vec<f64>>,
}

/// Frames are equal where their parameters are.
impl PartialEq for Frames {
    fn eq(&self, other: &Frames) -> bool {
        self.params == other.params
    }
}

/// `program`'s frame in `cell`, computed at `params` the first time.
fn frame<'a>(cell: &'a OnceLock<Vec<f64>>, program: &Program, params: &[f64]) -> &'a [f64] {
    cell.get_or_init(|| program.frame(params))
}

/// A matrix factored once as PA = LU (Gaussian elimination with partial
/// pivoting, as [`sailstab_model::dalembert`]'s solve eliminates), for several
/// right-hand sides.
struct Lu<const Q: usize> {
    lu: [[f64; Q]; Q],
    perm: [usize; Q],
}

impl<const Q: usize> Lu<Q> {
    #[allow(clippy::needless_range_loop)] // textbook elimination by index
    fn new(mut a: [[f64; Q]; Q]) -> Lu<Q> {
        let mut perm: [usize; Q] = std::array::from_fn(|i| i);
        for col in 0..Q {
            let pivot = (col..Q)
                .max_by(|&r, &s| a[r][col].abs().total_cmp(&a[s][col].abs()))
                .unwrap_or(col);
            a.swap(col, pivot);
            perm.swap(col, pivot);
            for r in col + 1..Q {
                let factor = a[r][col] / a[col][col];
                a[r][col] = factor;
                for k in col + 1..Q {
                    a[r][k] -= a[col][k] * factor;
                }
            }
        }
        Lu { lu: a, perm }
    }

    #[allow(clippy::needless_range_loop)]
    fn solve(&self, b: [f64; Q]) -> [f64; Q] {
        let mut y: [f64; Q] = std::array::from_fn(|i| b[self.perm[i]]);
        for r in 0..Q {
            for k in 0..r {
                y[r] -= self.lu[r][k] * y[k];
            }
        }
        let mut x = [0.0; Q];
        for r in (0..Q).rev() {
            let mut s = y[r];
            for k in r + 1..Q {
                s -= self.lu[r][k] * x[k];
            }
            x[r] = s / self.lu[r][r];
        }
        x
    }
}

/// M x = b for a symmetric positive definite M (a mass matrix wherever the
/// geometry is non-degenerate) by M = L D Lᵀ: one division per column,
/// none in the substitutions. None where a pivot is not positive (the
/// caller eliminates with pivoting then).
#[allow(clippy::needless_range_loop)] // textbook factorisation by index
fn ldl_solve<const Q: usize>(m: &[[f64; Q]; Q], b: &[f64; Q]) -> Option<[f64; Q]> {
    let mut l = [[0.0; Q]; Q];
    let mut d = [0.0; Q];
    let mut inv = [0.0; Q];
    for j in 0..Q {
        let mut dj = m[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        if dj.is_nan() || dj <= 0.0 {
            return None;
        }
        d[j] = dj;
        inv[j] = 1.0 / dj;
        for i in j + 1..Q {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s * inv[j];
        }
    }
    let mut y = *b;
    for i in 0..Q {
        for k in 0..i {
            y[i] -= l[i][k] * y[k];
        }
    }
    let mut x = [0.0; Q];
    for i in (0..Q).rev() {
        let mut s = y[i] * inv[i];
        for k in i + 1..Q {
            s -= l[k][i] * x[k];
        }
        x[i] = s;
    }
    Some(x)
}

/// [`ldl_solve`] on the graph: M x = b for M given by its upper
/// triangle, row by row, the same operations in the same order (constant
/// entries fold, a zero of M's pattern costs nothing). The solution and
/// D's pivots; the solution stands where every pivot is positive.
fn ldl_nodes(g: &mut Graph, q: usize, upper_m: &[Id], b: &[Id]) -> (Vec<Id>, Vec<Id>) {
    let mut m = vec![vec![0; q]; q];
    for (e, (a, c)) in upper(q).enumerate() {
        m[a][c] = upper_m[e];
        m[c][a] = upper_m[e];
    }
    let one = g.constant(1.0);
    let mut l = vec![vec![g.constant(0.0); q]; q];
    let (mut d, mut inv) = (Vec::new(), Vec::new());
    for j in 0..q {
        let mut dj = m[j][j];
        for k in 0..j {
            let t = g.mul(l[j][k], l[j][k]);
            let t = g.mul(t, d[k]);
            dj = g.sub(dj, t);
        }
        d.push(dj);
        inv.push(g.div(one, dj));
        for i in j + 1..q {
            let mut s = m[i][j];
            for k in 0..j {
                let t = g.mul(l[i][k], l[j][k]);
                let t = g.mul(t, d[k]);
                s = g.sub(s, t);
            }
            l[i][j] = g.mul(s, inv[j]);
        }
    }
    let mut y = b.to_vec();
    for i in 0..q {
        for k in 0..i {
            let t = g.mul(l[i][k], y[k]);
            y[i] = g.sub(y[i], t);
        }
    }
    let mut x = vec![g.constant(0.0); q];
    for i in (0..q).rev() {
        let mut s = g.mul(y[i], inv[i]);
        for k in i + 1..q {
            let t = g.mul(l[k][i], x[k]);
            s = g.sub(s, t);
        }
        x[i] = s;
    }
    (x, d)
}

/// Entries of the upper triangle of a q × q matrix, row by row.
fn upper(q: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..q).flat_map(move |a| (a..q).map(move |b| (a, b)))
}

/// The graph's nodes for a design's M (upper triangle), F and powers.
struct Equations {
    mass: Vec<Id>,
    force: Vec<Id>,
    dissipated: Option<Id>,
    intercepted: Option<Id>,
}

/// Builds a design's equations on `g` (inputs: q, q̇, then the
/// parameters, as the formulas number their slots).
fn equations(d: &Design, g: &mut Graph) -> Equations {
    let q = d.coordinates.len();
    let slots = 2 * q + d.params.len();
    let input = |g: &mut Graph, s: usize| g.input(s as u32);
    // Formulas read with the velocities zero (and X = 0), as the reference
    // evaluates positions and the intercepted power.
    let at_rest = |g: &mut Graph, s: usize| {
        if (q..2 * q).contains(&s) {
            g.constant(0.0)
        } else {
            g.input(s as u32)
        }
    };
    let masses: Vec<Id> = d.masses.iter().map(|m| g.formula(&m.mass, input)).collect();
    let positions: Vec<[Id; 2]> = d
        .masses
        .iter()
        .map(|m| [g.formula(&m.x, at_rest), g.formula(&m.y, at_rest)])
        .collect();
    let jac: Vec<[Vec<Id>; 2]> = positions
        .iter()
        .map(|x| x.map(|c| (0..q).map(|k| g.diff(c, k as u32)).collect()))
        .collect();
    // h = Σ_k q̇_k ∂/∂q_k (Σ_j q̇_j ∂x/∂q_j).
    let velocity = |g: &mut Graph, k: usize| g.input((q + k) as u32);
    let h: Vec<[Id; 2]> = jac
        .iter()
        .map(|j| {
            j.clone().map(|row| {
                let terms: Vec<Id> = (0..q)
                    .map(|k| {
                        let v = velocity(g, k);
                        g.mul(row[k], v)
                    })
                    .collect();
                let along = g.sum(terms);
                let terms: Vec<Id> = (0..q)
                    .map(|k| {
                        let d = g.diff(along, k as u32);
                        let v = velocity(g, k);
                        g.mul(d, v)
                    })
                    .collect();
                g.sum(terms)
            })
        })
        .collect();
    // The point forces: the mirrors' laser force, then the listed ones
    // (each total summed pairwise at the end, as every sum here).
    let mut f_terms: Vec<[Vec<Id>; 2]> = vec![[Vec::new(), Vec::new()]; d.masses.len()];
    let beam_at = |g: &mut Graph, x: Id, rest: bool| {
        g.formula(&d.beam, |g, s| {
            if s == slots {
                x
            } else if rest {
                at_rest(g, s)
            } else {
                g.input(s as u32)
            }
        })
    };
    for m in &d.mirrors {
        let n = [
            g.formula(&m.normal[0], input),
            g.formula(&m.normal[1], input),
        ];
        let intensity = beam_at(g, positions[m.mass][0], false);
        let scale = match &m.scale {
            Some(s) => g.formula(s, input),
            None => g.constant(1.0),
        };
        match &m.response {
            // Eq. `eq:laser_force`: F = −s Ī(x)(n̂·ŷ)² n̂.
            None => {
                let k = g.mul(scale, intensity);
                let k = g.mul(k, n[1]);
                let k = g.mul(k, n[1]);
                let k = g.neg(k);
                for (c, terms) in f_terms[m.mass].iter_mut().enumerate() {
                    terms.push(g.mul(k, n[c]));
                }
            }
            // F = s Ī(x) (f_x(ϑ), f_y(ϑ)), ϑ = atan2(n_x, −n_y).
            Some(r) => {
                let minus_ny = g.neg(n[1]);
                let angle = g.bin(Bin::Atan2, n[0], minus_ny);
                let lambda = match &r.wavelength {
                    Some(w) => g.formula(w, input),
                    None => g.constant(0.0),
                };
                let k = g.mul(scale, intensity);
                for (c, terms) in f_terms[m.mass].iter_mut().enumerate() {
                    let read = Read {
                        table: r.table as u16,
                        comp: c as u8,
                        da: 0,
                        dw: 0,
                    };
                    let f = g.table(read, angle, lambda);
                    terms.push(g.mul(k, f));
                }
            }
        }
    }
    for force in &d.forces {
        for (c, formula) in force.f.iter().enumerate() {
            let t = g.formula(formula, input);
            f_terms[force.mass][c].push(t);
        }
    }
    let f: Vec<[Id; 2]> = f_terms
        .into_iter()
        .map(|[x, y]| [g.sum(x), g.sum(y)])
        .collect();
    let mut force_terms: Vec<Vec<Id>> = vec![Vec::new(); q];
    for (k, gen) in &d.generalised {
        let t = g.formula(gen, input);
        force_terms[*k].push(t);
    }
    let mut mass_terms: Vec<Vec<Id>> = vec![Vec::new(); q * (q + 1) / 2];
    for i in 0..d.masses.len() {
        let load: [Id; 2] = std::array::from_fn(|c| {
            let t = g.mul(h[i][c], masses[i]);
            g.sub(f[i][c], t)
        });
        for (a, terms) in force_terms.iter_mut().enumerate() {
            let (x, y) = (g.mul(jac[i][0][a], load[0]), g.mul(jac[i][1][a], load[1]));
            terms.push(g.add(x, y));
        }
        for (e, (a, b)) in upper(q).enumerate() {
            let x = g.mul(jac[i][0][a], jac[i][0][b]);
            let y = g.mul(jac[i][1][a], jac[i][1][b]);
            let t = g.add(x, y);
            mass_terms[e].push(g.mul(t, masses[i]));
        }
    }
    let force: Vec<Id> = force_terms.into_iter().map(|t| g.sum(t)).collect();
    let mass: Vec<Id> = mass_terms.into_iter().map(|t| g.sum(t)).collect();
    let dissipated = d.dissipated.as_ref().map(|p| g.formula(p, input));
    let intercepted = (!d.mirrors.is_empty()).then(|| {
        let mut terms = Vec::new();
        for m in &d.mirrors {
            let ny = g.formula(&m.normal[1], at_rest);
            let intensity = beam_at(g, positions[m.mass][0], true);
            let ny = g.neg(ny);
            terms.push(g.mul(intensity, ny));
        }
        // From the left, as the reference adds them: the powers agree bit
        // for bit.
        let zero = g.constant(0.0);
        terms.into_iter().fold(zero, |s, t| g.add(s, t))
    });
    Equations {
        mass,
        force,
        dissipated,
        intercepted,
    }
}

/// Every formula of the design as a node (the beam at the first mirror's
/// x, X = 0 elsewhere), in the reference check's order.
fn every_formula(d: &Design, g: &mut Graph) -> Vec<Id> {
    let q = d.coordinates.len();
    let slots = 2 * q + d.params.len();
    let at_rest = |g: &mut Graph, s: usize| {
        if (q..2 * q).contains(&s) {
            g.constant(0.0)
        } else {
            g.input(s as u32)
        }
    };
    let mut all = Vec::new();
    for m in &d.masses {
        all.push(g.formula(&m.x, at_rest));
        all.push(g.formula(&m.y, at_rest));
    }
    for m in &d.mirrors {
        let wavelength = m.response.iter().flat_map(|r| &r.wavelength);
        for f in m.normal.iter().chain(&m.scale).chain(wavelength) {
            all.push(g.formula(f, at_rest));
        }
    }
    for f in &d.forces {
        all.push(g.formula(&f.f[0], at_rest));
        all.push(g.formula(&f.f[1], at_rest));
    }
    for (_, f) in &d.generalised {
        all.push(g.formula(f, at_rest));
    }
    let x = match d.mirrors.first() {
        Some(m) => g.formula(&d.masses[m.mass].x, at_rest),
        None => g.constant(0.0),
    };
    all.push(g.formula(&d.beam, |g, s| if s == slots { x } else { at_rest(g, s) }));
    for f in d.dissipated.iter().chain(d.valid.iter().map(|(_, f)| f)) {
        all.push(g.formula(f, at_rest));
    }
    all
}

impl Compiled {
    /// Compiles a design's equations; a design whose graph would exceed
    /// [`graph::MAX_NODES`] nodes is refused.
    pub fn new(d: &Design) -> Result<Compiled, TooLarge> {
        let q = d.coordinates.len();
        let mut g = Graph::with_tables(d.tables.clone());
        let eq = equations(d, &mut g);
        let mut motion: Vec<Id> = eq.mass.iter().chain(&eq.force).copied().collect();
        motion.extend(eq.dissipated.iter().chain(&eq.intercepted));
        let (acc, pivots) = ldl_nodes(&mut g, q, &eq.mass, &eq.force);
        let mut accel: Vec<Id> = acc.into_iter().chain(pivots).collect();
        accel.extend(eq.dissipated.iter().chain(&eq.intercepted));
        let accel = g.split_angles(&accel, 2 * q as u32);
        // At rest: M, F, ∂M/∂q_k, ∂F/∂q_k, ∂F/∂q̇_k, with q̇ = 0 after
        // differentiating.
        let mut rest: Vec<Id> = eq.mass.iter().chain(&eq.force).copied().collect();
        for k in 0..q {
            for &m in &eq.mass {
                rest.push(g.diff(m, k as u32));
            }
        }
        for &f in &eq.force {
            for k in 0..q {
                rest.push(g.diff(f, k as u32));
            }
        }
        for &f in &eq.force {
            for k in 0..q {
                rest.push(g.diff(f, (q + k) as u32));
            }
        }
        let still =
            |g: &mut Graph, i: u32| ((q..2 * q).contains(&(i as usize))).then(|| g.constant(0.0));
        let rest = g.substitute_all(&rest, &still);
        let valid: Vec<Id> = d
            .valid
            .iter()
            .map(|(_, f)| {
                let v = g.formula(f, |g, s| g.input(s as u32));
                g.substitute(v, &still)
            })
            .collect();
        let mut all = every_formula(d, &mut g);
        all.extend(&eq.mass);
        let all = g.substitute_all(&all, &still);
        let param_only =
            |g: &mut Graph, f: &super::expr::Formula| g.formula(f, |g, s| g.input(s as u32));
        let mut constants: Vec<Id> = d
            .masses
            .iter()
            .map(|m| param_only(&mut g, &m.mass))
            .collect();
        for f in d.start_formulas() {
            constants.push(param_only(&mut g, f));
        }
        if g.is_full() {
            return Err(TooLarge);
        }
        Ok(Compiled {
            q,
            constants: Program::new(&g, 2 * q, &constants),
            all: Program::new(&g, 2 * q, &all),
            motion: Program::new(&g, 2 * q, &motion),
            accel: Program::new(&g, 2 * q, &accel),
            rest: Program::new(&g, 2 * q, &rest),
            valid: Program::new(&g, 2 * q, &valid),
            dissipated: eq.dissipated.is_some(),
            intercepted: eq.intercepted.is_some(),
        })
    }

    /// Which code runs the programs' f64 bodies: machine code for every
    /// one, or the interpreter for those named, and why.
    pub fn route(&self) -> String {
        let programs = [
            ("motion", &self.motion),
            ("accel", &self.accel),
            ("rest", &self.rest),
            ("valid", &self.valid),
            ("all", &self.all),
            ("constants", &self.constants),
        ];
        let interpreted: Vec<(&str, String)> = programs
            .iter()
            .filter_map(|(name, p)| match p.route() {
                BodyRoute::MachineCode => None,
                BodyRoute::Interpreter(why) => Some((*name, why)),
            })
            .collect();
        let Some((_, first)) = interpreted.first() else {
            return format!(
                "compiled, as x86-64 machine code ({} programs)",
                programs.len()
            );
        };
        // One reason for all is said once.
        let why = if interpreted.iter().all(|(_, w)| w == first) {
            first.clone()
        } else {
            let each: Vec<String> = interpreted
                .iter()
                .map(|(name, why)| format!("{name}: {why}"))
                .collect();
            each.join("; ")
        };
        format!(
            "compiled, by the interpreter for {} of {} programs ({why})",
            interpreted.len(),
            programs.len(),
        )
    }

    /// The programs' parameter parts at `params` (one per parameter).
    pub fn frames(&self, params: &[f64]) -> Frames {
        Frames {
            params: params.to_vec(),
            motion: OnceLock::new(),
            accel: OnceLock::new(),
            rest: OnceLock::new(),
            valid: OnceLock::new(),
            all: OnceLock::new(),
        }
    }

    /// The masses, then the start values, at `params`.
    pub fn constants(&self, params: &[f64]) -> Vec<f64> {
        let frame = self.constants.frame(params);
        let mut out = vec![0.0; self.constants.outputs()];
        self.constants
            .run::<f64>(&frame, &[0.0; 16][..2 * self.q], &mut out);
        out
    }

    /// The number of instructions each evaluation runs: motion, rest,
    /// valid.
    pub fn sizes(&self) -> [usize; 3] {
        [self.motion.len(), self.rest.len(), self.valid.len()]
    }

    /// M and F at (q, q̇), and the powers where defined (f64 only: 0 in
    /// any other scalar's derivative parts).
    #[allow(clippy::type_complexity)]
    fn motion<D: Scalar, const Q: usize>(
        &self,
        frames: &Frames,
        q: &[D; Q],
        v: &[D; Q],
    ) -> ([[D; Q]; Q], [D; Q], Option<D>, Option<D>) {
        debug_assert_eq!(Q, self.q);
        let mut state = [D::zero(); 16];
        state[..Q].copy_from_slice(q);
        state[Q..2 * Q].copy_from_slice(v);
        // M's upper triangle, F and two powers: 16 for up to 4 coordinates.
        let need = Q * (Q + 1) / 2 + Q + 2;
        let mut small = [D::zero(); 16];
        let mut spill = Vec::new();
        let out: &mut [D] = if need <= small.len() {
            &mut small
        } else {
            spill.resize(need, D::zero());
            &mut spill
        };
        self.motion.run(
            frame(&frames.motion, &self.motion, &frames.params),
            &state[..2 * Q],
            out,
        );
        let mut m = [[D::zero(); Q]; Q];
        for (e, (a, b)) in upper(Q).enumerate() {
            m[a][b] = out[e];
            m[b][a] = out[e];
        }
        let u = Q * (Q + 1) / 2;
        let f = std::array::from_fn(|a| out[u + a]);
        let (dissipated, intercepted) = self.powers(&out[u + Q..]);
        (m, f, dissipated, intercepted)
    }

    /// The dissipated and intercepted powers where the design defines
    /// them, from a program's outputs after q̈ (or M and F): the first
    /// value the dissipated power's, the next the intercepted power's.
    fn powers<D: Copy>(&self, rest: &[D]) -> (Option<D>, Option<D>) {
        let dissipated = self.dissipated.then(|| rest[0]);
        let next = usize::from(self.dissipated);
        (dissipated, self.intercepted.then(|| rest[next]))
    }

    /// The mass matrix M(q).
    pub fn mass_matrix<const Q: usize>(&self, frames: &Frames, q: &[f64; Q]) -> [[f64; Q]; Q] {
        self.motion(frames, q, &[0.0; Q]).0
    }

    /// q̈ at (q, q̇) (Eq. `eq:d_alembert`).
    pub fn accelerations<D: Scalar, const Q: usize>(
        &self,
        frames: &Frames,
        q: &[D; Q],
        v: &[D; Q],
    ) -> [D; Q] {
        let (m, f, _, _) = self.motion(frames, q, v);
        sailstab_model::dalembert::solve(m, f)
    }

    /// q̈ at (q, q̇), with the dissipated and intercepted powers where the
    /// design defines them.
    pub fn accelerations_and_powers<const Q: usize>(
        &self,
        frames: &Frames,
        q: &[f64; Q],
        v: &[f64; Q],
    ) -> ([f64; Q], Option<f64>, Option<f64>) {
        debug_assert_eq!(Q, self.q);
        let mut state = [0.0; 16];
        state[..Q].copy_from_slice(q);
        state[Q..2 * Q].copy_from_slice(v);
        // q̈, the pivots and two powers: 16 for up to 7 coordinates.
        let mut small = [0.0; 16];
        let mut spill = Vec::new();
        let out: &mut [f64] = if 2 * Q + 2 <= small.len() {
            &mut small
        } else {
            spill.resize(2 * Q + 2, 0.0);
            &mut spill
        };
        self.accel.run(
            frame(&frames.accel, &self.accel, &frames.params),
            &state[..2 * Q],
            out,
        );
        let (dissipated, intercepted) = self.powers(&out[2 * Q..]);
        if out[Q..2 * Q].iter().all(|&d| d > 0.0) {
            return (std::array::from_fn(|i| out[i]), dissipated, intercepted);
        }
        // A pivot not positive: eliminate with pivoting.
        let (m, f, _, _) = self.motion(frames, q, v);
        let a = ldl_solve(&m, &f).unwrap_or_else(|| sailstab_model::dalembert::solve(m, f));
        (a, dissipated, intercepted)
    }

    /// q̈, ∂q̈/∂q and ∂q̈/∂q̇ at rest (q̇ = 0), rows by the component of q̈,
    /// as [`sailstab_model::dalembert::rest_derivatives`] defines them:
    /// q̈ = M⁻¹F, ∂q̈/∂q_k = M⁻¹(∂F/∂q_k − (∂M/∂q_k) q̈),
    /// ∂q̈/∂q̇_k = M⁻¹ ∂F/∂q̇_k.
    #[allow(clippy::type_complexity, clippy::needless_range_loop)]
    pub fn rest<const Q: usize>(
        &self,
        frames: &Frames,
        q: &[f64; Q],
    ) -> ([f64; Q], [[f64; Q]; Q], [[f64; Q]; Q]) {
        let mut state = [0.0; 16];
        state[..Q].copy_from_slice(q);
        let mut out = vec![0.0; self.rest.outputs()];
        self.rest.run(
            frame(&frames.rest, &self.rest, &frames.params),
            &state[..2 * Q],
            &mut out,
        );
        let u = Q * (Q + 1) / 2;
        let sym = |block: &[f64]| {
            let mut m = [[0.0; Q]; Q];
            for (e, (a, b)) in upper(Q).enumerate() {
                m[a][b] = block[e];
                m[b][a] = block[e];
            }
            m
        };
        let lu = Lu::new(sym(&out[..u]));
        let force: [f64; Q] = std::array::from_fn(|a| out[u + a]);
        let acc = lu.solve(force);
        let dm = u + Q;
        let dfq = dm + Q * u;
        let dfv = dfq + Q * Q;
        let mut da_dq = [[0.0; Q]; Q];
        let mut da_dv = [[0.0; Q]; Q];
        for k in 0..Q {
            let dmk = sym(&out[dm + k * u..dm + (k + 1) * u]);
            let rhs_q: [f64; Q] = std::array::from_fn(|a| {
                out[dfq + a * Q + k] - (0..Q).map(|b| dmk[a][b] * acc[b]).sum::<f64>()
            });
            let dq = lu.solve(rhs_q);
            let dv = lu.solve(std::array::from_fn(|a| out[dfv + a * Q + k]));
            for a in 0..Q {
                da_dq[a][k] = dq[a];
                da_dv[a][k] = dv[a];
            }
        }
        (acc, da_dq, da_dv)
    }

    /// The validity conditions' values at q (velocities zero), in the
    /// file's order, into `out`.
    pub fn conditions<const Q: usize>(&self, frames: &Frames, q: &[f64; Q], out: &mut [f64]) {
        let mut state = [0.0; 16];
        state[..Q].copy_from_slice(q);
        self.valid.run(
            frame(&frames.valid, &self.valid, &frames.params),
            &state[..2 * Q],
            out,
        );
    }

    /// Whether every formula is finite at q with the velocities zero (the
    /// beam at the first mirror's x).
    pub fn all_finite<const Q: usize>(&self, frames: &Frames, q: &[f64; Q]) -> bool {
        self.start_check(frames, q).0
    }

    /// At q with the velocities zero: whether every formula is finite
    /// (the beam at the first mirror's x), the validity conditions, and
    /// the mass matrix.
    pub fn start_check<const Q: usize>(
        &self,
        frames: &Frames,
        q: &[f64; Q],
    ) -> (bool, Vec<f64>, [[f64; Q]; Q]) {
        let mut state = [0.0; 16];
        state[..Q].copy_from_slice(q);
        let mut out = vec![0.0; self.all.outputs()];
        self.all.run(
            frame(&frames.all, &self.all, &frames.params),
            &state[..2 * Q],
            &mut out,
        );
        let u = Q * (Q + 1) / 2;
        let (formulas, mass) = out.split_at(out.len() - u);
        let mut m = [[0.0; Q]; Q];
        for (e, (a, b)) in upper(Q).enumerate() {
            m[a][b] = mass[e];
            m[b][a] = mass[e];
        }
        let conditions = formulas[formulas.len() - self.valid.outputs()..].to_vec();
        (formulas.iter().all(|v| v.is_finite()), conditions, m)
    }

    /// The number of validity conditions.
    pub fn condition_count(&self) -> usize {
        self.valid.outputs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::DesignGeometry;
    use num_dual::DualSVec64;
    use sailstab_model::dalembert::{accelerations, rest_derivatives, Geometry};
    use sailstab_poly::ball::dd::DdBall;
    use sailstab_testkit::{rel_diff, Stream};
    use std::sync::Arc;

    /// The shipped designs.
    const SHIPPED: [&str; 9] = [
        "mm.toml",
        "ma.toml",
        "ma-internal.toml",
        "pendulum.toml",
        "simple.toml",
        "cross-mass.toml",
        "mm-table.toml",
        "grating-table.toml",
        "grating.toml",
    ];

    fn shipped(name: &str) -> Design {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        Design::read(std::path::Path::new(&path)).unwrap()
    }

    /// The largest difference between two vectors relative to the larger
    /// one's largest entry (rounding in one entry is relative to the scale
    /// of the terms that made it, which is at most that of the vector).
    fn scaled_diff(a: &[f64], b: &[f64]) -> f64 {
        let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
        a.iter()
            .zip(b)
            .map(|(x, y)| rel_diff(*x, *y, scale))
            .fold(0.0, f64::max)
    }

    /// The compiled route against the reference route (the d'Alembert
    /// engine over the formula interpreter) at random states and
    /// parameter points of every shipped design with 4 coordinates: the
    /// worst scaled differences of q̈ (from the double-double truth), the
    /// powers, the rest derivatives, the conditions, the dual Jacobian, and
    /// the reference route's own q̈ from the truth.
    fn compare<const Q: usize>(name: &str, seed: u64) -> [f64; 6] {
        let design = shipped(name);
        assert_eq!(design.coordinates.len(), Q, "{name}");
        let reference = Arc::new(design.clone().with_route(Route::Reference));
        let compiled = Arc::new(design);
        let mut s = Stream::new(seed);
        let mut worst = [0.0f64; 6];
        let mut tried = 0;
        while tried < 40 {
            // Parameters within 20 % of the defaults (and their ranges).
            let values: Vec<f64> = compiled
                .params
                .iter()
                .map(|p| {
                    let v = p.default * (1.0 + 0.2 * s.signed());
                    v.clamp(p.min.unwrap_or(f64::MIN), p.max.unwrap_or(f64::MAX))
                })
                .collect();
            let (Ok(a), Ok(b)) = (
                DesignGeometry::<Q>::new(compiled.clone(), values.clone()),
                DesignGeometry::<Q>::new(reference.clone(), values),
            ) else {
                continue;
            };
            let start = a.start();
            let q: [f64; Q] = std::array::from_fn(|k| start[k] + 0.05 * s.signed());
            let v: [f64; Q] = std::array::from_fn(|_| 0.3 * s.signed());
            if b.check(&q).is_err() {
                continue;
            }
            tried += 1;
            assert!(
                a.check(&q).is_ok(),
                "{name}: the routes' validity differs at {q:?}"
            );
            // q̈ and the powers.
            let (fast, e1, p1) = a
                .compiled_frames()
                .map(|(c, f)| c.accelerations_and_powers(f, &q, &v))
                .unwrap();
            let slow = accelerations(&b, &q, &v);
            // Both against q̈ in double-double balls through the reference
            // route (radii below 1e-29: the truth, for this purpose).
            let exact =
                |x: &[f64; Q]| -> [DdBall; Q] { std::array::from_fn(|k| DdBall::exact(x[k])) };
            let truth: Vec<f64> = accelerations(&b, &exact(&q), &exact(&v))
                .iter()
                .map(|x| x.mid())
                .collect();
            worst[0] = worst[0].max(scaled_diff(&fast, &truth));
            worst[5] = worst[5].max(scaled_diff(&slow, &truth));
            let e2 = b.dissipated_power(&q, &v);
            let p2 = b.intercepted_power(&q);
            assert_eq!((e1.is_some(), p1.is_some()), (e2.is_some(), p2.is_some()));
            let powers = |e: Option<f64>, p: Option<f64>| [e.unwrap_or(0.0), p.unwrap_or(0.0)];
            worst[1] = worst[1].max(scaled_diff(&powers(e1, p1), &powers(e2, p2)));
            // At rest: q̈ and its derivatives.
            let (a1, dq1, dv1) = a.compiled_frames().map(|(c, f)| c.rest(f, &q)).unwrap();
            let (a2, dq2, dv2) = rest_derivatives(&b, &q);
            let flat = |a: [f64; Q], dq: [[f64; Q]; Q], dv: [[f64; Q]; Q]| {
                let mut out = a.to_vec();
                out.extend(dq.iter().flatten());
                out.extend(dv.iter().flatten());
                out
            };
            worst[2] = worst[2].max(scaled_diff(&flat(a1, dq1, dv1), &flat(a2, dq2, dv2)));
            // The validity conditions.
            worst[3] = worst[3].max(scaled_diff(&a.conditions(&q), &b.conditions(&q)));
            // Dual numbers through the compiled route: the Jacobian of q̈ in
            // (q, q̇) away from rest against the reference's.
            let seed = |x: &[f64; Q], off: usize| -> [DualSVec64<8>; Q] {
                std::array::from_fn(|k| {
                    let d = DualSVec64::<8>::from_re(x[k]);
                    if off + k < 8 {
                        d.derivative(off + k)
                    } else {
                        d
                    }
                })
            };
            let (dq, dv) = (seed(&q, 0), seed(&v, Q));
            let jf = a.q_ddot(&dq, &dv);
            let js = accelerations(&b, &dq, &dv);
            let grads = |j: &[DualSVec64<8>; Q]| -> Vec<f64> {
                j.iter()
                    .flat_map(|d| {
                        let e = d.eps.unwrap_generic(nalgebra::Const::<8>, nalgebra::U1);
                        (0..8).map(move |i| e[i])
                    })
                    .collect()
            };
            worst[4] = worst[4].max(scaled_diff(&grads(&jf), &grads(&js)));
        }
        worst
    }

    /// Every shipped design, 40 states each: the f64 q̈ (L D Lᵀ, angles
    /// split) no farther from q̈ in double-double than the reference route
    /// is, plus 1e-15 of its scale (measured: 2.0e-15 against the
    /// reference's 3.1e-15 on `pendulum.toml`, under 1e-15 elsewhere);
    /// q̈'s derivatives at rest, its dual-number Jacobian away from rest
    /// and the powers to 1e-15 of their scale (other operations in another
    /// order); the validity conditions bit for bit (the same operations).
    #[test]
    fn the_compiled_route_is_the_reference_route() {
        for name in SHIPPED {
            let q = shipped(name).coordinates.len();
            let worst = match q {
                3 => compare::<3>(name, 11),
                4 => compare::<4>(name, 11),
                _ => panic!("{name}: {q} coordinates"),
            };
            let shown = worst.map(|w| format!("{w:.1e}"));
            // q̈ by other operations (L D Lᵀ, split angles): no farther from
            // the truth than the reference route's own rounding and 1e-15
            // (both reach a few 1e-15 where M is ill-conditioned).
            assert!(worst[0] <= worst[5] + 1e-15, "{name}: q̈ {shown:?}");
            assert!(worst[2] <= 1e-15, "{name}: at rest {shown:?}");
            assert!(worst[4] <= 1e-15, "{name}: dual Jacobian {shown:?}");
            // The powers through the split angles (Graph::split_angles);
            // the conditions by the same operations, bit for bit.
            assert!(worst[1] <= 1e-15, "{name}: powers {shown:?}");
            assert_eq!(worst[3], 0.0, "{name}: {shown:?}");
        }
    }

    /// L D Lᵀ against Gaussian elimination with pivoting on random
    /// positive definite matrices, to the rounding of their condition; an
    /// indefinite matrix is left to the elimination.
    #[test]
    fn ldl_solves_as_the_elimination_does() {
        let mut s = Stream::new(31);
        for k in 0..500 {
            let a: [[f64; 4]; 4] = std::array::from_fn(|_| std::array::from_fn(|_| s.signed()));
            let shift = 10f64.powf(-3.0 * (k % 4) as f64 / 3.0);
            let mut m: [[f64; 4]; 4] = std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..4).map(|t| a[i][t] * a[j][t]).sum::<f64>())
            });
            for (i, row) in m.iter_mut().enumerate() {
                row[i] += shift;
            }
            let b: [f64; 4] = std::array::from_fn(|_| s.signed());
            let fast = ldl_solve(&m, &b).expect("positive definite");
            let slow = sailstab_model::dalembert::solve(m, b);
            let cond = crate::conditioning::condition_number(&m);
            let d = scaled_diff(&fast, &slow);
            assert!(d <= 8.0 * cond * f64::EPSILON, "{d} at condition {cond}");
        }
        let indefinite = [[1.0, 2.0], [2.0, 1.0]];
        assert!(ldl_solve(&indefinite, &[1.0, 0.0]).is_none());
    }

    /// Every shipped design's programs as machine code against the
    /// interpreter, bit for bit, at random states about the defaults (the
    /// same operations in the same order).
    #[test]
    fn the_machine_code_is_the_interpreter_bit_for_bit() {
        let mut s = Stream::new(23);
        for name in SHIPPED {
            let design = shipped(name);
            let c = design.compiled();
            let params: Vec<f64> = design.params.iter().map(|p| p.default).collect();
            let frames = c.frames(&params);
            let n = 2 * design.coordinates.len();
            for (prog, frame) in [
                (&c.motion, frame(&frames.motion, &c.motion, &frames.params)),
                (&c.accel, frame(&frames.accel, &c.accel, &frames.params)),
                (&c.rest, frame(&frames.rest, &c.rest, &frames.params)),
                (&c.valid, frame(&frames.valid, &c.valid, &frames.params)),
                (&c.all, frame(&frames.all, &c.all, &frames.params)),
            ] {
                #[cfg(target_arch = "x86_64")]
                assert!(prog.is_native(), "{name}: no machine code");
                for _ in 0..50 {
                    let state: Vec<f64> = (0..n).map(|_| 0.5 * s.signed()).collect();
                    let mut a = vec![0.0; prog.outputs()];
                    let mut b = a.clone();
                    prog.run(frame, &state, &mut a);
                    prog.interpret(frame, &state, &mut b);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                    assert_eq!(bits(&a), bits(&b), "{name} at {state:?}");
                }
            }
        }
    }

    /// The graph's L D Lᵀ ([`ldl_nodes`], angles unsplit) is
    /// [`ldl_solve`] on the same program's M and F, bit for bit, on random
    /// states of every shipped design, and its pivots say when that
    /// applies.
    #[test]
    fn the_graphs_ldl_is_the_solvers() {
        let mut s = Stream::new(29);
        for name in SHIPPED {
            let design = shipped(name);
            let q = design.coordinates.len();
            let mut g = Graph::with_tables(design.tables.clone());
            let eq = equations(&design, &mut g);
            let (acc, pivots) = ldl_nodes(&mut g, q, &eq.mass, &eq.force);
            let outputs: Vec<Id> = eq
                .mass
                .iter()
                .chain(&eq.force)
                .chain(&acc)
                .chain(&pivots)
                .copied()
                .collect();
            let p = Program::new(&g, 2 * q, &outputs);
            let params: Vec<f64> = design.params.iter().map(|p| p.default).collect();
            let frame = p.frame(&params);
            let u = q * (q + 1) / 2;
            let mut checked = 0;
            for _ in 0..50 {
                let state: Vec<f64> = (0..2 * q).map(|_| 0.5 * s.signed()).collect();
                let mut out = vec![0.0; p.outputs()];
                p.run(&frame, &state, &mut out);
                let (a, d) = out[u + q..].split_at(q);
                macro_rules! check {
                    ($($n:literal),*) => {
                        match q {
                            $($n => {
                                let mut m = [[0.0; $n]; $n];
                                for (e, (i, j)) in upper($n).enumerate() {
                                    m[i][j] = out[e];
                                    m[j][i] = out[e];
                                }
                                let f: [f64; $n] = std::array::from_fn(|i| out[u + i]);
                                if let Some(x) = ldl_solve(&m, &f) {
                                    assert!(d.iter().all(|&d| d > 0.0), "{name}");
                                    for (xi, ai) in x.iter().zip(a) {
                                        assert_eq!(xi.to_bits(), ai.to_bits(), "{name} at {state:?}");
                                    }
                                    checked += 1;
                                } else {
                                    assert!(d.iter().any(|&d| d.is_nan() || d <= 0.0), "{name}");
                                }
                            })*
                            _ => panic!("{name}: {q} coordinates"),
                        }
                    };
                }
                check!(1, 2, 3, 4, 5, 6);
            }
            assert!(checked > 25, "{name}: {checked} positive definite states");
        }
    }
}
