//! Equations of motion from geometry by d'Alembert's principle (paper
//! Eq. `eq:d_alembert`), with no equation of motion typed in by hand.
//!
//! A sail is a set of point masses m_i at positions x_i(q) in the plane of
//! the beam (D = 2: x, y) or in space (D = 3: x, y, z, the beam along +y
//! and the lateral axes x and z, so that a planar sail is the z = 0 slice),
//! written generically over the scalar, and the non-constraint forces F_i
//! on them ([`Geometry`]). Every sum below runs over the D components. With J_i = ∂x_i/∂q, d'Alembert's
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
use nalgebra::{Const, U1};
use num_dual::{Dual, Dual2, Dual2SVec64, DualSVec64};

/// A point in the plane of the beam, (x, y); the beam points along +y.
pub type Vec2<S> = [S; 2];

/// A point in space, (x, y, z): the beam along +y, the lateral axes x and z.
pub type Vec3<S> = [S; 3];

/// A sail described by geometry alone: `Q` generalised coordinates with the
/// cyclic beam coordinate y at index 1, its masses at points of `D`
/// components (2, the plane of the beam, unless given).
pub trait Geometry<const Q: usize, const D: usize = 2> {
    /// Names of the generalised coordinates.
    fn coordinate_names(&self) -> [&str; Q];

    /// The point masses, in the model's mass unit.
    fn masses(&self) -> Vec<f64>;

    /// The positions x_i(q), in the order of [`Geometry::masses`].
    fn positions<S: Scalar>(&self, q: &[S; Q]) -> Vec<[S; D]>;

    /// The non-constraint forces on each mass (laser, springs, dampers) at
    /// coordinates `q` and velocities `v`.
    fn forces<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> Vec<[S; D]>;

    /// Generalised forces not carried by point forces (e.g. a torsion spring
    /// at a massless hinge, whose virtual work is a torque times δ(angle)).
    fn generalised_forces<S: Scalar>(&self, _q: &[S; Q], _v: &[S; Q]) -> [S; Q] {
        [S::zero(); Q]
    }

    /// Checks that `q` lies where the model holds (e.g. the beam meets the
    /// reflecting sides of the mirrors).
    fn check(&self, q: &[f64; Q]) -> Result<(), StateError>;

    /// q̈ at (q, q̇): by default d'Alembert's engine ([`accelerations`]);
    /// a geometry with a faster route to the same equations overrides it.
    fn q_ddot<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> [S; Q]
    where
        Self: Sized,
    {
        accelerations(self, q, v)
    }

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

/// [`laser_force`] in space: F = −s Ī(X, Z)(n̂·ŷ)² n̂ on a point mirror
/// with unit normal `n` at `x`, with Ī = δ₀ + X² + Z² (the planar profile
/// made axisymmetric about the beam).
pub fn laser_force_3d<S: Scalar>(delta0: f64, scale: f64, x: &Vec3<S>, n: &Vec3<S>) -> Vec3<S> {
    let intensity = x[0] * x[0] + x[2] * x[2] + delta0;
    let f = intensity * n[1] * n[1] * (-scale);
    [f * n[0], f * n[1], f * n[2]]
}

/// Positions with the derivative in direction `k` of q (first-order duals).
fn seeded<S: Scalar, const Q: usize>(q: &[S; Q], k: usize) -> [Dual<S>; Q] {
    std::array::from_fn(|j| Dual::new(q[j], if j == k { S::one() } else { S::zero() }))
}

/// J_i = ∂x_i/∂q for every mass at q, one dual pass per coordinate.
fn position_jacobians<G: Geometry<Q, D>, S: Scalar, const Q: usize, const D: usize>(
    g: &G,
    q: &[S; Q],
) -> Vec<[[S; D]; Q]> {
    let mut jac: Vec<[[S; D]; Q]> = Vec::new();
    for k in 0..Q {
        for (i, x) in g.positions(&seeded(q, k)).iter().enumerate() {
            if i == jac.len() {
                jac.push([[S::zero(); D]; Q]);
            }
            jac[i][k] = std::array::from_fn(|c| x[c].eps);
        }
    }
    jac
}

/// The mass matrix Σ_i m_i J_iᵀ J_i at q (the left-hand side of
/// [`accelerations`]), with J_i from one pass of dual numbers over all
/// of q.
pub fn mass_matrix<G: Geometry<Q, D>, const Q: usize, const D: usize>(
    g: &G,
    q: &[f64; Q],
) -> [[f64; Q]; Q] {
    let seeded: [DualSVec64<Q>; Q] =
        std::array::from_fn(|k| DualSVec64::<Q>::from_re(q[k]).derivative(k));
    let mut mass = [[0.0; Q]; Q];
    for (x, m) in g.positions(&seeded).iter().zip(g.masses()) {
        let j: [_; D] = std::array::from_fn(|c| x[c].eps.unwrap_generic(Const::<Q>, U1));
        for a in 0..Q {
            for b in 0..Q {
                mass[a][b] += (0..D).map(|c| j[c][a] * j[c][b]).sum::<f64>() * m;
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
pub fn accelerations<G: Geometry<Q, D>, S: Scalar, const Q: usize, const D: usize>(
    g: &G,
    q: &[S; Q],
    v: &[S; Q],
) -> [S; Q] {
    let m = g.masses();
    let jac = position_jacobians(g, q);
    // h_i = d²/ds² x_i(q + s v) at s = 0.
    let along: [Dual2<S>; Q] = std::array::from_fn(|j| Dual2::new(q[j], v[j], S::zero()));
    let h: Vec<[S; D]> = g
        .positions(&along)
        .iter()
        .map(|x| std::array::from_fn(|c| x[c].v2))
        .collect();
    let f = g.forces(q, v);
    let mut mass = [[S::zero(); Q]; Q];
    let mut rhs = g.generalised_forces(q, v);
    for i in 0..m.len() {
        let load: [S; D] = std::array::from_fn(|c| f[i][c] - h[i][c] * m[i]);
        for a in 0..Q {
            let ja = jac[i][a];
            // Each dot product over the D components summed left to right
            // before it is added (the planar sums' order, to the bit).
            let mut work = ja[0] * load[0];
            for c in 1..D {
                work += ja[c] * load[c];
            }
            rhs[a] += work;
            for b in 0..Q {
                let jb = jac[i][b];
                let mut inertia = ja[0] * jb[0];
                for c in 1..D {
                    inertia += ja[c] * jb[c];
                }
                mass[a][b] += inertia * m[i];
            }
        }
    }
    solve(mass, rhs)
}

/// q̈ and its derivatives ∂q̈/∂q, ∂q̈/∂q̇ at rest (q̇ = 0), rows indexed by
/// the component of q̈: the fast path to the Jacobian at an equilibrium.
///
/// At q̇ = 0 the Coriolis and centrifugal terms h_i vanish with their first
/// derivatives (they are quadratic in q̇), so with M = Σ m_i J_iᵀ J_i and
/// Q = Σ J_iᵀ F_i + Q_extra,
///
/// $$ \ddot q = M^{-1} Q, \quad
///    \frac{\partial \ddot q}{\partial q_k} = M^{-1}\Big(\frac{\partial Q}{\partial q_k} - \frac{\partial M}{\partial q_k}\ddot q\Big), \quad
///    \frac{\partial \ddot q}{\partial \dot q_k} = M^{-1}\frac{\partial Q}{\partial \dot q_k}, $$
///
/// with ∂J_i/∂q_k from one pass of second-order dual numbers over q (the
/// Hessians of the positions) and ∂F_i/∂q, ∂F_i/∂q̇ from two first-order
/// passes, instead of pushing a dual number per state component through
/// [`accelerations`] and its nested duals. Tests hold the two to rounding.
/// Not finite if M is singular.
#[allow(clippy::needless_range_loop)] // index loops read as the formulas
pub fn rest_derivatives<G: Geometry<Q, D>, const Q: usize, const D: usize>(
    g: &G,
    q: &[f64; Q],
) -> ([f64; Q], [[f64; Q]; Q], [[f64; Q]; Q]) {
    let m = g.masses();
    let n = m.len();
    // x_i's gradient and Hessian in q, per component.
    let q2: [Dual2SVec64<Q>; Q] =
        std::array::from_fn(|k| Dual2SVec64::<Q>::from_re(q[k]).derivative(k));
    let mut jac = vec![[[0.0; Q]; D]; n];
    let mut hess = vec![[[[0.0; Q]; Q]; D]; n];
    for (i, x) in g.positions(&q2).iter().enumerate().take(n) {
        for c in 0..D {
            let v1 = x[c].v1.unwrap_generic(U1, Const::<Q>);
            let v2 = x[c].v2.unwrap_generic(Const::<Q>, Const::<Q>);
            for a in 0..Q {
                jac[i][c][a] = v1[a];
                for b in 0..Q {
                    hess[i][c][a][b] = v2[(a, b)];
                }
            }
        }
    }
    // The forces with their derivatives in q, then in q̇.
    let dual = |x: f64| DualSVec64::<Q>::from_re(x);
    let seeded: [DualSVec64<Q>; Q] = std::array::from_fn(|k| dual(q[k]).derivative(k));
    let plain: [DualSVec64<Q>; Q] = std::array::from_fn(|k| dual(q[k]));
    let rest: [DualSVec64<Q>; Q] = [dual(0.0); Q];
    let moving: [DualSVec64<Q>; Q] = std::array::from_fn(|k| dual(0.0).derivative(k));
    let grad = |d: &DualSVec64<Q>| d.eps.unwrap_generic(Const::<Q>, U1);
    let (fq, gq) = (
        g.forces(&seeded, &rest),
        g.generalised_forces(&seeded, &rest),
    );
    let (fv, gv) = (
        g.forces(&plain, &moving),
        g.generalised_forces(&plain, &moving),
    );
    let mut mass = [[0.0; Q]; Q];
    let mut dmass = [[[0.0; Q]; Q]; Q];
    let mut force = [0.0; Q];
    let mut dforce_q = [[0.0; Q]; Q];
    let mut dforce_v = [[0.0; Q]; Q];
    for a in 0..Q {
        force[a] = gq[a].re;
        let (dq, dv) = (grad(&gq[a]), grad(&gv[a]));
        for k in 0..Q {
            dforce_q[a][k] = dq[k];
            dforce_v[a][k] = dv[k];
        }
    }
    for i in 0..n.min(fq.len()) {
        for c in 0..D {
            let (f, dfq, dfv) = (fq[i][c].re, grad(&fq[i][c]), grad(&fv[i][c]));
            let (j, h) = (&jac[i][c], &hess[i][c]);
            for a in 0..Q {
                force[a] += j[a] * f;
                for k in 0..Q {
                    dforce_q[a][k] += h[a][k] * f + j[a] * dfq[k];
                    dforce_v[a][k] += j[a] * dfv[k];
                }
                for b in 0..Q {
                    mass[a][b] += m[i] * j[a] * j[b];
                    for k in 0..Q {
                        dmass[k][a][b] += m[i] * (h[a][k] * j[b] + j[a] * h[b][k]);
                    }
                }
            }
        }
    }
    let acc = solve(mass, force);
    let mut da_dq = [[0.0; Q]; Q];
    let mut da_dv = [[0.0; Q]; Q];
    for k in 0..Q {
        let rhs_q: [f64; Q] = std::array::from_fn(|a| {
            dforce_q[a][k] - (0..Q).map(|b| dmass[k][a][b] * acc[b]).sum::<f64>()
        });
        let dq = solve(mass, rhs_q);
        let dv = solve(mass, std::array::from_fn(|a| dforce_v[a][k]));
        for a in 0..Q {
            da_dq[a][k] = dq[a];
            da_dv[a][k] = dv[a];
        }
    }
    (acc, da_dq, da_dv)
}

/// Solves A x = b by Gaussian elimination with partial pivoting on the real
/// parts, generic over the scalar (the mass matrix is symmetric positive
/// definite wherever the geometry is non-degenerate).
#[allow(clippy::needless_range_loop)] // textbook elimination, rows and columns by index
pub fn solve<S: Scalar, const Q: usize>(mut a: [[S; Q]; Q], mut b: [S; Q]) -> [S; Q] {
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
pub fn momentum<G: Geometry<Q, D>, const Q: usize, const D: usize>(
    g: &G,
    q: &[f64; Q],
    v: &[f64; Q],
) -> [f64; D] {
    let m = g.masses();
    let mut p = [0.0; D];
    for k in 0..Q {
        for (i, x) in g.positions(&seeded(q, k)).iter().enumerate() {
            for c in 0..D {
                p[c] += m[i] * x[c].eps * v[k];
            }
        }
    }
    p
}

/// The kinetic energy ½ Σ m_i |ẋ_i|² at (q, v) (Eq. `eq:kinetic_energy`).
pub fn kinetic_energy<G: Geometry<Q, D>, const Q: usize, const D: usize>(
    g: &G,
    q: &[f64; Q],
    v: &[f64; Q],
) -> f64 {
    let along: [Dual<f64>; Q] = std::array::from_fn(|j| Dual::new(q[j], v[j]));
    g.positions(&along)
        .iter()
        .zip(g.masses())
        .map(|(x, m)| 0.5 * m * x.iter().map(|c| c.eps * c.eps).sum::<f64>())
        .sum()
}

/// A sail built from its geometry: the first-order system z = (q, q̇),
/// ż = (q̇, q̈) with q̈ from [`accelerations`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engine<G>(pub G);

/// Implements [`crate::sail::Sail`] for `Engine<G>` with `Q` coordinates and
/// `N = 2Q` states. The state names are an expression (in the second form,
/// of the sail bound to `$this`). The second form implements it for any
/// type `for S` whose field `.0` is the geometry (another crate's own
/// wrapper, as the orphan rule asks: a design's), and takes more trait
/// items (a design's cyclic index and Jacobian at rest).
#[macro_export]
macro_rules! engine_sail {
    (for $sail:ty, $q:literal, $n:literal, $name:literal, |$this:ident| $names:expr,
     { $($extra:item)* }) => {
        impl $crate::sail::Sail<$n> for $sail {
            const NAME: &'static str = $name;

            fn state_names(&self) -> [&str; $n] {
                let $this = self;
                $names
            }

            $($extra)*

            fn rhs<D: $crate::sail::Scalar>(&self, z: &[D; $n]) -> [D; $n] {
                let q: [D; $q] = std::array::from_fn(|i| z[i]);
                let v: [D; $q] = std::array::from_fn(|i| z[$q + i]);
                let a = $crate::dalembert::Geometry::q_ddot(&self.0, &q, &v);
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
    ($geometry:ty, $q:literal, $n:literal, $name:literal, $names:expr) => {
        $crate::engine_sail!(
            for $crate::dalembert::Engine<$geometry>, $q, $n, $name, |_this| $names, {}
        );
    };
}

/// 1 as the scalar type (for geometry descriptions).
pub fn one<S: Scalar>() -> S {
    c(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{CrossMassGeometry, MaInternalGeometry, MmGeometry};
    use crate::jacobian::jacobian;
    use crate::sail::Sail;

    /// [`rest_derivatives`] against the AD Jacobian of the engine's
    /// equations (the reference route) at random states at rest.
    fn fast_path_is_the_ad_jacobian<G>(g: G, base: [f64; 4], seed: u64)
    where
        G: Geometry<4> + Clone,
        Engine<G>: Sail<8>,
    {
        let mut s = sailstab_testkit::Stream::new(seed);
        let sail = Engine(g.clone());
        for _ in 0..30 {
            let q: [f64; 4] = std::array::from_fn(|i| base[i] + 0.2 * s.signed());
            let z: [f64; 8] = std::array::from_fn(|i| if i < 4 { q[i] } else { 0.0 });
            let (f, j) = jacobian(&sail, &z);
            let (a, da_dq, da_dv) = rest_derivatives(&g, &q);
            for r in 0..4 {
                let scale = 1.0 + f[4 + r].abs();
                assert!((a[r] - f[4 + r]).abs() <= 1e-13 * scale, "{a:?} {f:?}");
                for k in 0..4 {
                    let (x, y) = (da_dq[r][k], j[4 + r][k]);
                    assert!(
                        (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                        "dq {r} {k}: {x} {y}"
                    );
                    let (x, y) = (da_dv[r][k], j[4 + r][4 + k]);
                    assert!(
                        (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                        "dv {r} {k}: {x} {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn rest_derivatives_are_the_ad_jacobian() {
        let mm = crate::mm::MmSpec::default().resolve().unwrap();
        fast_path_is_the_ad_jacobian(MmGeometry(mm), [0.0; 4], 1);
        fast_path_is_the_ad_jacobian(CrossMassGeometry(mm), [0.0; 4], 2);
        let ma = crate::ma::MaSpec::default().resolve().unwrap();
        fast_path_is_the_ad_jacobian(MaInternalGeometry(ma), [0.0, 0.0, 0.0, ma.alpha0], 3);
    }
}
