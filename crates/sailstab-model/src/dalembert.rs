//! Equations of motion from geometry by d'Alembert's principle (paper
//! Eq. `eq:d_alembert`), with no equation of motion typed in by hand.
//!
//! A sail is a set of point masses m_i at positions x_i(q) in the plane of
//! the beam, written generically over the scalar, and the non-constraint
//! forces F_i on them ([`Geometry`]). With J_i = ∂x_i/∂q, d'Alembert's
//! principle Σ_i (m_i ẍ_i − F_i)·∂x_i/∂q_j = 0 and ẍ_i = J_i q̈ + h_i, where
//! h_i = q̇ᵀ(∇²x_i)q̇ holds the Coriolis and centrifugal terms, give
//!
//! $$ \Big(\sum_i m_i J_i^{\mathsf T} J_i\Big)\,\ddot q = \sum_i J_i^{\mathsf T}\big(F_i - m_i h_i\big), $$
//!
//! the mass matrix on the left and the generalised forces Q_j = Σ F_i·∂x_i/∂q_j
//! on the right. J_i comes from dual numbers (one direction per coordinate),
//! h_i from second-order dual numbers along q̇; both nest inside the outer
//! scalar, so the exact AD Jacobian of the resulting first-order system (and
//! with it the characteristic polynomial) is available as for the hand-typed
//! models.

use crate::error::StateError;
use crate::sail::{c, Scalar};
use num_dual::{Dual, Dual2};

/// A point in the plane of the beam, (x, y); the beam points along +y.
pub type Vec2<S> = [S; 2];

/// A sail described by geometry alone: `Q` generalised coordinates with the
/// cyclic beam coordinate y at index 1.
pub trait Geometry<const Q: usize> {
    /// Names of the generalised coordinates.
    fn coordinate_names(&self) -> [&'static str; Q];

    /// The point masses, in the model's mass unit.
    fn masses(&self) -> Vec<f64>;

    /// The positions x_i(q), in the order of [`Geometry::masses`].
    fn positions<S: Scalar>(&self, q: &[S; Q]) -> Vec<Vec2<S>>;

    /// The non-constraint forces on each mass (laser, springs, dampers) at
    /// coordinates `q` and velocities `v`.
    fn forces<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> Vec<Vec2<S>>;

    /// Generalised forces not carried by point forces (e.g. a torsion spring
    /// at a massless hinge, whose virtual work is a torque times δ(angle)).
    fn generalised_forces<S: Scalar>(&self, _q: &[S; Q], _v: &[S; Q]) -> [S; Q] {
        [S::zero(); Q]
    }

    /// Checks that `q` lies where the model holds (e.g. the beam meets the
    /// reflecting sides of the mirrors).
    fn check(&self, q: &[f64; Q]) -> Result<(), StateError>;

    /// The point to start the equilibrium search from (velocities zero).
    fn start(&self) -> [f64; Q] {
        [0.0; Q]
    }

    /// The power the dampers dissipate at (q, v), the integrand of the heat
    /// W_Γ (Eq. `eq:heat_generated`), where the design defines it.
    fn dissipated_power(&self, _q: &[f64; Q], _v: &[f64; Q]) -> Option<f64> {
        None
    }

    /// The laser power the mirrors intercept at q per I₀A,
    /// Σ_i Ī(x_i)(−n̂_i·ŷ) (the integrand of Eq. `eq:energy_absorbed`;
    /// [`intercepted`] for one mirror), where the design defines it.
    fn intercepted_power(&self, _q: &[f64; Q]) -> Option<f64> {
        None
    }
}

/// The laser power a point mirror with unit normal `n` at `x` intercepts,
/// per I₀A: Ī(x)(−n̂·ŷ) with Ī = δ₀ + x² (Eq. `eq:beam_profile`).
pub fn intercepted(delta0: f64, x: &Vec2<f64>, n: &Vec2<f64>) -> f64 {
    (delta0 + x[0] * x[0]) * (-n[1])
}

/// The laser force on a point mirror with unit normal `n` at `x`
/// (Eq. `eq:laser_force` with the profile of Eq. `eq:beam_profile`), in units
/// where it reads F = −s Ī(x)(n̂·ŷ)² n̂ with Ī = δ₀ + x²: s = 1 in the MM
/// units of Eq. `eq:MLT_scale_factors`, s = 2 in the MA units (m_s = m₁).
pub fn laser_force<S: Scalar>(delta0: f64, scale: f64, x: &Vec2<S>, n: &Vec2<S>) -> Vec2<S> {
    let intensity = x[0] * x[0] + delta0;
    let f = intensity * n[1] * n[1] * (-scale);
    [f * n[0], f * n[1]]
}

/// Positions with the derivative in direction `k` of q (first-order duals).
fn seeded<S: Scalar, const Q: usize>(q: &[S; Q], k: usize) -> [Dual<S>; Q] {
    std::array::from_fn(|j| Dual::new(q[j], if j == k { S::one() } else { S::zero() }))
}

/// J_i = ∂x_i/∂q for every mass at q, one dual pass per coordinate.
fn position_jacobians<G: Geometry<Q>, S: Scalar, const Q: usize>(
    g: &G,
    q: &[S; Q],
) -> Vec<[Vec2<S>; Q]> {
    let mut jac: Vec<[Vec2<S>; Q]> = Vec::new();
    for k in 0..Q {
        for (i, x) in g.positions(&seeded(q, k)).iter().enumerate() {
            if i == jac.len() {
                jac.push([[S::zero(); 2]; Q]);
            }
            jac[i][k] = [x[0].eps, x[1].eps];
        }
    }
    jac
}

/// The mass matrix Σ_i m_i J_iᵀ J_i at q (the left-hand side of
/// [`accelerations`]).
pub fn mass_matrix<G: Geometry<Q>, const Q: usize>(g: &G, q: &[f64; Q]) -> [[f64; Q]; Q] {
    let mut mass = [[0.0; Q]; Q];
    for (j, m) in position_jacobians(g, q).iter().zip(g.masses()) {
        for a in 0..Q {
            for b in 0..Q {
                mass[a][b] += (j[a][0] * j[b][0] + j[a][1] * j[b][1]) * m;
            }
        }
    }
    mass
}

/// q̈ from d'Alembert's principle at (q, v).
///
/// ```
/// use sailstab_model::dalembert::accelerations;
/// use sailstab_model::geometry::MmGeometry;
/// use sailstab_model::mm::MmSpec;
/// let g = MmGeometry(MmSpec::default().resolve().unwrap());
/// let a = accelerations(&g, &[0.0f64; 4], &[0.0f64; 4]);
/// assert!(a[0].abs() < 1e-15 && a[1] > 0.0); // pushed along the beam only
/// ```
#[allow(clippy::needless_range_loop)] // index loops over J_i[:, k] read as the formula
pub fn accelerations<G: Geometry<Q>, S: Scalar, const Q: usize>(
    g: &G,
    q: &[S; Q],
    v: &[S; Q],
) -> [S; Q] {
    let m = g.masses();
    let jac = position_jacobians(g, q);
    // h_i = d²/ds² x_i(q + s v) at s = 0.
    let along: [Dual2<S>; Q] = std::array::from_fn(|j| Dual2::new(q[j], v[j], S::zero()));
    let h: Vec<Vec2<S>> = g
        .positions(&along)
        .iter()
        .map(|x| [x[0].v2, x[1].v2])
        .collect();
    let f = g.forces(q, v);
    let mut mass = [[S::zero(); Q]; Q];
    let mut rhs = g.generalised_forces(q, v);
    for i in 0..m.len() {
        let load = [f[i][0] - h[i][0] * m[i], f[i][1] - h[i][1] * m[i]];
        for a in 0..Q {
            let ja = jac[i][a];
            rhs[a] += ja[0] * load[0] + ja[1] * load[1];
            for b in 0..Q {
                let jb = jac[i][b];
                mass[a][b] += (ja[0] * jb[0] + ja[1] * jb[1]) * m[i];
            }
        }
    }
    solve(mass, rhs)
}

/// Solves A x = b by Gaussian elimination with partial pivoting on the real
/// parts, generic over the scalar (the mass matrix is symmetric positive
/// definite wherever the geometry is non-degenerate).
#[allow(clippy::needless_range_loop)] // textbook elimination, rows and columns by index
fn solve<S: Scalar, const Q: usize>(mut a: [[S; Q]; Q], mut b: [S; Q]) -> [S; Q] {
    for col in 0..Q {
        let pivot = (col..Q)
            .max_by(|&r, &s| a[r][col].re().abs().total_cmp(&a[s][col].re().abs()))
            .unwrap_or(col);
        a.swap(col, pivot);
        b.swap(col, pivot);
        for r in col + 1..Q {
            let factor = a[r][col] / a[col][col];
            for k in col..Q {
                let t = a[col][k] * factor;
                a[r][k] -= t;
            }
            let t = b[col] * factor;
            b[r] -= t;
        }
    }
    let mut x = [S::zero(); Q];
    for r in (0..Q).rev() {
        let mut s = b[r];
        for k in r + 1..Q {
            s -= a[r][k] * x[k];
        }
        x[r] = s / a[r][r];
    }
    x
}

/// The total momentum Σ m_i ẋ_i at (q, v) (conserved without external forces).
#[allow(clippy::needless_range_loop)]
pub fn momentum<G: Geometry<Q>, const Q: usize>(g: &G, q: &[f64; Q], v: &[f64; Q]) -> Vec2<f64> {
    let m = g.masses();
    let mut p = [0.0; 2];
    for k in 0..Q {
        for (i, x) in g.positions(&seeded(q, k)).iter().enumerate() {
            p[0] += m[i] * x[0].eps * v[k];
            p[1] += m[i] * x[1].eps * v[k];
        }
    }
    p
}

/// The kinetic energy ½ Σ m_i |ẋ_i|² at (q, v) (Eq. `eq:kinetic_energy`).
pub fn kinetic_energy<G: Geometry<Q>, const Q: usize>(g: &G, q: &[f64; Q], v: &[f64; Q]) -> f64 {
    let along: [Dual<f64>; Q] = std::array::from_fn(|j| Dual::new(q[j], v[j]));
    g.positions(&along)
        .iter()
        .zip(g.masses())
        .map(|(x, m)| 0.5 * m * (x[0].eps * x[0].eps + x[1].eps * x[1].eps))
        .sum()
}

/// A sail built from its geometry: the first-order system z = (q, q̇),
/// ż = (q̇, q̈) with q̈ from [`accelerations`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engine<G>(pub G);

/// Implements [`crate::sail::Sail`] for `Engine<G>` with `Q` coordinates and
/// `N = 2Q` states.
macro_rules! engine_sail {
    ($geometry:ty, $q:literal, $n:literal, $name:literal, $names:expr) => {
        impl $crate::sail::Sail<$n> for $crate::dalembert::Engine<$geometry> {
            const NAME: &'static str = $name;

            fn state_names(&self) -> [&'static str; $n] {
                $names
            }

            fn rhs<D: $crate::sail::Scalar>(&self, z: &[D; $n]) -> [D; $n] {
                let q: [D; $q] = std::array::from_fn(|i| z[i]);
                let v: [D; $q] = std::array::from_fn(|i| z[$q + i]);
                let a = $crate::dalembert::accelerations(&self.0, &q, &v);
                std::array::from_fn(|i| if i < $q { v[i] } else { a[i - $q] })
            }

            fn check_state(&self, z: &[f64; $n]) -> Result<(), $crate::error::StateError> {
                $crate::sail::check_finite(&self.state_names(), z)?;
                let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                $crate::dalembert::Geometry::check(&self.0, &q)
            }

            fn dissipated_power(&self, z: &[f64; $n]) -> Option<f64> {
                let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                let v: [f64; $q] = std::array::from_fn(|i| z[$q + i]);
                $crate::dalembert::Geometry::dissipated_power(&self.0, &q, &v)
            }

            fn intercepted_power(&self, z: &[f64; $n]) -> Option<f64> {
                let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                $crate::dalembert::Geometry::intercepted_power(&self.0, &q)
            }

            fn paper_point(&self) -> [f64; $n] {
                let s = $crate::dalembert::Geometry::start(&self.0);
                std::array::from_fn(|i| if i < $q { s[i] } else { 0.0 })
            }

            /// No closed form: the AD route at the solved equilibrium (empty
            /// if the equilibrium cannot be found).
            fn closed_form_char_poly(&self) -> Vec<f64> {
                $crate::linearise::linearise(self)
                    .map(|l| l.char_poly)
                    .unwrap_or_default()
            }
        }
    };
}
pub(crate) use engine_sail;

/// 1 as the scalar type (for geometry descriptions).
pub fn one<S: Scalar>() -> S {
    c(1.0)
}
