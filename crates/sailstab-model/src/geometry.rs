//! The paper's sails, and one new design, described by geometry alone for
//! the d'Alembert engine ([`crate::dalembert`]): point masses, their
//! positions and the forces on them, in the non-dimensional units of
//! Eq. `eq:MLT_scale_factors` (simple and MM: mass M, length L) and of
//! Eq. `eq:MLT_scale_factors_ma` with m_s = m₁ (MA; see `docs/errata.md`, E3).
//! The validity regions are those of the hand-typed models.

use crate::dalembert::{intercepted, laser_force, one, Geometry, Vec2};
use crate::engine_sail;
use crate::error::StateError;
use crate::ma::{MaParams, MaSail};
use crate::mm::{MmParams, MmSail};
use crate::sail::{Sail, Scalar};
use crate::simple::{SimpleParams, SimpleSail};

/// r̂ = (cos θ, sin θ) along the rod and n̂ = (−sin θ, cos θ) across it.
fn axes<S: Scalar>(theta: S) -> (Vec2<S>, Vec2<S>) {
    let (s, c) = theta.sin_cos();
    ([c, s], [-s, c])
}

/// a + t·b.
fn along<S: Scalar>(a: [S; 2], t: S, b: Vec2<S>) -> Vec2<S> {
    [a[0] + t * b[0], a[1] + t * b[1]]
}

fn add<S: Scalar>(a: Vec2<S>, b: Vec2<S>) -> Vec2<S> {
    [a[0] + b[0], a[1] + b[1]]
}

/// The mirror normals n̂_{L,R} = [sin(θ ∓ φ), −cos(θ ∓ φ)] of
/// Eq. `eq:normals_mirrors` (simple and MM sails).
fn rod_mirror_normals<S: Scalar>(theta: S, phi: f64) -> [Vec2<S>; 2] {
    let (sl, cl) = (theta - phi).sin_cos();
    let (sr, cr) = (theta + phi).sin_cos();
    [[sl, -cl], [sr, -cr]]
}

/// The q of a state with zero velocities, for the hand-typed models' checks.
fn at_rest<const Q: usize, const N: usize>(q: &[f64; Q]) -> [f64; N] {
    std::array::from_fn(|i| if i < Q { q[i] } else { 0.0 })
}

/// The simple rigid sail (Fig. 2(a)): mirrors of mass ½ at x_c ∓ r̂.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleGeometry(pub SimpleParams);

impl Geometry<3> for SimpleGeometry {
    fn coordinate_names(&self) -> [&'static str; 3] {
        ["x", "y", "theta"]
    }
    fn masses(&self) -> Vec<f64> {
        vec![0.5, 0.5]
    }
    fn positions<S: Scalar>(&self, q: &[S; 3]) -> Vec<Vec2<S>> {
        let (r, _) = axes(q[2]);
        let c = [q[0], q[1]];
        vec![along(c, -one::<S>(), r), along(c, one(), r)]
    }
    fn forces<S: Scalar>(&self, q: &[S; 3], _v: &[S; 3]) -> Vec<Vec2<S>> {
        let x = self.positions(q);
        let n = rod_mirror_normals(q[2], self.0.phi);
        (0..2)
            .map(|i| laser_force(self.0.delta0, 1.0, &x[i], &n[i]))
            .collect()
    }
    fn check(&self, q: &[f64; 3]) -> Result<(), StateError> {
        SimpleSail(self.0).check_state(&at_rest::<3, 6>(q))
    }
    /// No damper: nothing is dissipated.
    fn dissipated_power(&self, _q: &[f64; 3], _v: &[f64; 3]) -> Option<f64> {
        Some(0.0)
    }
    fn intercepted_power(&self, q: &[f64; 3]) -> Option<f64> {
        let x = self.positions(q);
        let n = rod_mirror_normals(q[2], self.0.phi);
        Some(
            (0..2)
                .map(|i| intercepted(self.0.delta0, &x[i], &n[i]))
                .sum(),
        )
    }
}

/// The MM sail (Fig. 2(b), Eq. `eq:positions_mm`): mirrors of mass (1 − ε)/2
/// at x_c ∓ (1 ± εξ) r̂, the moveable mass ε at x_c + (1 − ε)ξ r̂; the damped
/// springs push (kξ + Γξ̇) r̂ on each mirror and −2(kξ + Γξ̇) r̂ on the mass
/// (Eq. `eq:spring_force_mm`): internal forces, summing to zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MmGeometry(pub MmParams);

impl Geometry<4> for MmGeometry {
    fn coordinate_names(&self) -> [&'static str; 4] {
        ["x", "y", "theta", "xi"]
    }
    fn masses(&self) -> Vec<f64> {
        let e = self.0.epsilon;
        vec![(1.0 - e) / 2.0, (1.0 - e) / 2.0, e]
    }
    fn positions<S: Scalar>(&self, q: &[S; 4]) -> Vec<Vec2<S>> {
        let e = self.0.epsilon;
        let (r, _) = axes(q[2]);
        let c = [q[0], q[1]];
        let exi = q[3] * e;
        vec![
            along(c, -(exi + 1.0), r),
            along(c, -exi + 1.0, r),
            along(c, q[3] * (1.0 - e), r),
        ]
    }
    fn forces<S: Scalar>(&self, q: &[S; 4], v: &[S; 4]) -> Vec<Vec2<S>> {
        let x = self.positions(q);
        let (r, _) = axes(q[2]);
        let n = rod_mirror_normals(q[2], self.0.phi);
        let spring = q[3] * self.0.k + v[3] * self.0.gamma;
        let on_mirror = [spring * r[0], spring * r[1]];
        vec![
            add(laser_force(self.0.delta0, 1.0, &x[0], &n[0]), on_mirror),
            add(laser_force(self.0.delta0, 1.0, &x[1], &n[1]), on_mirror),
            [on_mirror[0] * (-2.0), on_mirror[1] * (-2.0)],
        ]
    }
    fn check(&self, q: &[f64; 4]) -> Result<(), StateError> {
        MmSail::new(self.0).check_state(&at_rest::<4, 8>(q))
    }
    /// Minus the power of the dampers' forces (Γξ̇ r̂ on each mirror,
    /// −2Γξ̇ r̂ on the mass, Eq. `eq:spring_force_mm`), from the masses'
    /// velocities (dual numbers along q̇), not from the closed form 2Γξ̇².
    fn dissipated_power(&self, q: &[f64; 4], v: &[f64; 4]) -> Option<f64> {
        let (r, _) = axes(q[2]);
        Some(sliding_mass_dissipation(self, q, v, self.0.gamma, r))
    }
    fn intercepted_power(&self, q: &[f64; 4]) -> Option<f64> {
        Some(rod_mirrors_intercepted(self, q, &self.0))
    }
}

/// Minus the power of a sliding mass's dampers: Γ·v₃ along `along` on each
/// mirror (masses 0 and 1), −2Γ·v₃ on the mass (2), from the masses'
/// velocities ([`damper_power`]).
fn sliding_mass_dissipation<G: Geometry<4>>(
    g: &G,
    q: &[f64; 4],
    v: &[f64; 4],
    gamma: f64,
    along: Vec2<f64>,
) -> f64 {
    let damper = v[3] * gamma;
    -damper_power(g, q, v, |i| {
        let s = if i == 2 { -2.0 } else { 1.0 };
        [s * damper * along[0], s * damper * along[1]]
    })
}

/// The laser power the two rod mirrors (masses 0 and 1, normals of
/// Eq. `eq:normals_mirrors`) intercept.
fn rod_mirrors_intercepted<G: Geometry<4>>(g: &G, q: &[f64; 4], p: &MmParams) -> f64 {
    let x = g.positions(q);
    let n = rod_mirror_normals(q[2], p.phi);
    (0..2).map(|i| intercepted(p.delta0, &x[i], &n[i])).sum()
}

/// The power Σ_i F_i·ẋ_i of forces `f(i)` on the masses of `g` at (q, v),
/// with ẋ_i = J_i q̇ from dual numbers along q̇.
fn damper_power<G: Geometry<Q>, const Q: usize>(
    g: &G,
    q: &[f64; Q],
    v: &[f64; Q],
    f: impl Fn(usize) -> Vec2<f64>,
) -> f64 {
    use num_dual::Dual64;
    let along_v: [Dual64; Q] = std::array::from_fn(|j| Dual64::new(q[j], v[j]));
    g.positions(&along_v)
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let fi = f(i);
            fi[0] * x[0].eps + fi[1] * x[1].eps
        })
        .sum()
}

/// The MA sail (Fig. 2(c), Eq. `eq:app:positions_ma`): mirrors of mass 1 at
/// x_c ∓ sin α r̂ with the normals of Eq. `eq:app:normals_mirrors`; the hinge
/// is massless. The torsion spring acts as the paper states it
/// (Eq. `eq:app:spring_force_ma`): f n̂_{Lr,Rr} on the mirrors with
/// f = k(α₀ − α) − Γα̇ and n̂_{Lr,Rr} = [∓cos(α ± θ), −sin(α ± θ)]. These
/// forces do not sum to zero (errata E6): this description reproduces the
/// printed equations, not an internal spring; [`MaInternalGeometry`] is the
/// internal one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaGeometry(pub MaParams);

/// MA positions, shared by both spring models.
fn ma_positions<S: Scalar>(q: &[S; 4]) -> Vec<Vec2<S>> {
    let (r, _) = axes(q[2]);
    let c = [q[0], q[1]];
    let reach = q[3].sin();
    vec![along(c, -reach, r), along(c, reach, r)]
}

/// MA laser forces (scale 2 in the units m_s = m₁).
fn ma_laser<S: Scalar>(p: &MaParams, q: &[S; 4]) -> Vec<Vec2<S>> {
    let x = ma_positions(q);
    let (th, al) = (q[2], q[3]);
    let (sl, cl) = (al + th - p.phi).sin_cos();
    let (sr, cr) = (al - th - p.phi).sin_cos();
    let n = [[-cl, -sl], [cr, -sr]];
    (0..2)
        .map(|i| laser_force(p.delta0, 2.0, &x[i], &n[i]))
        .collect()
}

/// The parts the two MA descriptions share: coordinates, masses,
/// positions, validity region and starting point.
macro_rules! ma_common {
    () => {
        fn coordinate_names(&self) -> [&'static str; 4] {
            ["x", "y", "theta", "alpha"]
        }
        fn masses(&self) -> Vec<f64> {
            vec![1.0, 1.0]
        }
        fn positions<S: Scalar>(&self, q: &[S; 4]) -> Vec<Vec2<S>> {
            ma_positions(q)
        }
        fn check(&self, q: &[f64; 4]) -> Result<(), StateError> {
            MaSail(self.0).check_state(&at_rest::<4, 8>(q))
        }
        fn start(&self) -> [f64; 4] {
            [0.0, 0.0, 0.0, self.0.alpha0]
        }
    };
}

impl Geometry<4> for MaGeometry {
    ma_common!();
    fn forces<S: Scalar>(&self, q: &[S; 4], v: &[S; 4]) -> Vec<Vec2<S>> {
        let p = &self.0;
        let (th, al) = (q[2], q[3]);
        let f = (-al + p.alpha0) * p.k - v[3] * p.gamma;
        let (sl, cl) = (al + th).sin_cos();
        let (sr, cr) = (al - th).sin_cos();
        let arm = [[-cl, -sl], [cr, -sr]];
        ma_laser(p, q)
            .into_iter()
            .zip(arm)
            .map(|(l, a)| add(l, [f * a[0], f * a[1]]))
            .collect()
    }
}

/// The MA sail with an internal torsion spring: a torque
/// τ = k(α₀ − α) − Γα̇ between the arms, whose opening angle is 2α, does
/// virtual work τ·2δα, a generalised force Q_α = 2τ and nothing else (the
/// hinge is massless, the spring's forces on the two arms cancel). The
/// laser and masses are those of [`MaGeometry`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaInternalGeometry(pub MaParams);

impl Geometry<4> for MaInternalGeometry {
    ma_common!();
    fn forces<S: Scalar>(&self, q: &[S; 4], _v: &[S; 4]) -> Vec<Vec2<S>> {
        ma_laser(&self.0, q)
    }
    fn generalised_forces<S: Scalar>(&self, q: &[S; 4], v: &[S; 4]) -> [S; 4] {
        let tau = (-q[3] + self.0.alpha0) * self.0.k - v[3] * self.0.gamma;
        [S::zero(), S::zero(), S::zero(), tau * 2.0]
    }
    /// The damping torque −Γα̇ does work −Γα̇ · 2α̇ per unit time: 2Γα̇².
    fn dissipated_power(&self, _q: &[f64; 4], v: &[f64; 4]) -> Option<f64> {
        Some(2.0 * self.0.gamma * v[3] * v[3])
    }
    fn intercepted_power(&self, q: &[f64; 4]) -> Option<f64> {
        Some(ma_intercepted(&self.0, q))
    }
}

/// The MA mirrors' intercepted power (normals of Eq.
/// `eq:app:normals_mirrors`, as in [`ma_laser`]).
fn ma_intercepted(p: &MaParams, q: &[f64; 4]) -> f64 {
    let x = ma_positions(q);
    let (th, al) = (q[2], q[3]);
    let (sl, cl) = (al + th - p.phi).sin_cos();
    let (sr, cr) = (al - th - p.phi).sin_cos();
    let n = [[-cl, -sl], [cr, -sr]];
    (0..2).map(|i| intercepted(p.delta0, &x[i], &n[i])).sum()
}

/// A design of our own (not in the paper): the MM sail with its moveable
/// mass sliding across the rod instead of along it. The rod centre is
/// x_c − εη n̂, the mirrors of mass (1 − ε)/2 at x_c − εη n̂ ∓ r̂, the mass ε
/// at x_c + (1 − ε)η n̂, the springs push (kη + Γη̇) n̂ on each mirror and
/// −2(kη + Γη̇) n̂ on the mass. Parameters as for the MM sail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossMassGeometry(pub MmParams);

impl Geometry<4> for CrossMassGeometry {
    fn coordinate_names(&self) -> [&'static str; 4] {
        ["x", "y", "theta", "eta"]
    }
    fn masses(&self) -> Vec<f64> {
        let e = self.0.epsilon;
        vec![(1.0 - e) / 2.0, (1.0 - e) / 2.0, e]
    }
    fn positions<S: Scalar>(&self, q: &[S; 4]) -> Vec<Vec2<S>> {
        let e = self.0.epsilon;
        let (r, n) = axes(q[2]);
        let centre = along([q[0], q[1]], q[3] * (-e), n);
        vec![
            along(centre, -one::<S>(), r),
            along(centre, one(), r),
            along([q[0], q[1]], q[3] * (1.0 - e), n),
        ]
    }
    fn forces<S: Scalar>(&self, q: &[S; 4], v: &[S; 4]) -> Vec<Vec2<S>> {
        let x = self.positions(q);
        let (_, n) = axes(q[2]);
        let normals = rod_mirror_normals(q[2], self.0.phi);
        let spring = q[3] * self.0.k + v[3] * self.0.gamma;
        let on_mirror = [spring * n[0], spring * n[1]];
        vec![
            add(
                laser_force(self.0.delta0, 1.0, &x[0], &normals[0]),
                on_mirror,
            ),
            add(
                laser_force(self.0.delta0, 1.0, &x[1], &normals[1]),
                on_mirror,
            ),
            [on_mirror[0] * (-2.0), on_mirror[1] * (-2.0)],
        ]
    }
    fn check(&self, q: &[f64; 4]) -> Result<(), StateError> {
        MmSail::new(self.0).check_state(&at_rest::<4, 8>(q))
    }
    /// Minus the power of the dampers' forces (Γη̇ n̂ on each mirror,
    /// −2Γη̇ n̂ on the mass), from the masses' velocities.
    fn dissipated_power(&self, q: &[f64; 4], v: &[f64; 4]) -> Option<f64> {
        let (_, n) = axes(q[2]);
        Some(sliding_mass_dissipation(self, q, v, self.0.gamma, n))
    }
    fn intercepted_power(&self, q: &[f64; 4]) -> Option<f64> {
        Some(rod_mirrors_intercepted(self, q, &self.0))
    }
}

const NAMES_3: [&str; 6] = ["x", "y", "theta", "vx", "vy", "vtheta"];
engine_sail!(SimpleGeometry, 3, 6, "simple-geometry", NAMES_3);
engine_sail!(
    MmGeometry,
    4,
    8,
    "mm-geometry",
    ["x", "y", "theta", "xi", "vx", "vy", "vtheta", "vxi"]
);
engine_sail!(
    MaGeometry,
    4,
    8,
    "ma-geometry",
    ["x", "y", "theta", "alpha", "vx", "vy", "vtheta", "valpha"]
);
engine_sail!(
    MaInternalGeometry,
    4,
    8,
    "ma-internal-geometry",
    ["x", "y", "theta", "alpha", "vx", "vy", "vtheta", "valpha"]
);
engine_sail!(
    CrossMassGeometry,
    4,
    8,
    "cross-mass-geometry",
    ["x", "y", "theta", "eta", "vx", "vy", "vtheta", "veta"]
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dalembert::{accelerations, kinetic_energy, momentum, Engine};
    use crate::linearise::linearise;
    use crate::simple::SimpleSpec;
    use sailstab_testkit::max_rel_diff;

    /// A fixed stream in [0, 1).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut s = sailstab_testkit::Stream::new(seed);
        move || s.unit()
    }

    /// Random states near the beam centre (valid for φ well inside (0, π/2)).
    fn states<const N: usize>(
        u: &mut impl FnMut() -> f64,
        base: [f64; N],
        count: usize,
    ) -> Vec<[f64; N]> {
        (0..count)
            .map(|_| std::array::from_fn(|i| base[i] + 0.3 * (2.0 * u() - 1.0)))
            .collect()
    }

    /// The geometries' power flows, from their positions, velocities and
    /// normals, equal the hand-typed models' closed forms (MM 2Γξ̇² and
    /// Σ Ī cos(θ ∓ φ); simple 0 and the same sum), and the cross-mass
    /// design's dampers dissipate 2Γη̇² (the rotation's share cancels
    /// between the mirrors), at random states.
    #[test]
    fn power_flows_agree_with_the_closed_forms() {
        let mut u = stream(41);
        let mm = crate::mm::MmSpec::default().resolve().unwrap();
        let (g, hand) = (Engine(MmGeometry(mm)), MmSail::new(mm));
        for z in states(&mut u, [0.0; 8], 200) {
            let (a, b) = (
                g.dissipated_power(&z).unwrap(),
                hand.dissipated_power(&z).unwrap(),
            );
            assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-3), "{a} {b}");
            let (a, b) = (
                g.intercepted_power(&z).unwrap(),
                hand.intercepted_power(&z).unwrap(),
            );
            assert!((a - b).abs() <= 1e-14 * b.abs(), "{a} {b}");
            let cross = Engine(CrossMassGeometry(mm)).dissipated_power(&z).unwrap();
            let want = 2.0 * mm.gamma * z[7] * z[7];
            assert!(
                (cross - want).abs() <= 1e-14 * want.max(1e-3),
                "{cross} {want}"
            );
        }
        let simple = SimpleSpec::default().resolve().unwrap();
        let (g, hand) = (Engine(SimpleGeometry(simple)), SimpleSail(simple));
        for z in states(&mut u, [0.0; 6], 100) {
            assert_eq!(g.dissipated_power(&z), Some(0.0));
            let (a, b) = (
                g.intercepted_power(&z).unwrap(),
                hand.intercepted_power(&z).unwrap(),
            );
            assert!((a - b).abs() <= 1e-14 * b.abs(), "{a} {b}");
        }
    }

    #[test]
    fn engine_reproduces_the_printed_mm_equations() {
        let mut u = stream(11);
        for _ in 0..20 {
            let p = MmParams::new(u(), 0.05 + 0.8 * u(), 0.7 + 0.6 * u(), u(), u()).unwrap();
            let (engine, printed) = (Engine(MmGeometry(p)), MmSail::new(p));
            for z in states(&mut u, [0.0; 8], 10) {
                let (a, b) = (engine.rhs(&z), printed.rhs(&z));
                assert!(
                    max_rel_diff(&a, &b, 1.0) < 1e-12,
                    "{p:?} {z:?}\n{a:?}\n{b:?}"
                );
            }
        }
    }

    #[test]
    fn engine_reproduces_the_printed_simple_equations() {
        let mut u = stream(12);
        for _ in 0..20 {
            let spec = SimpleSpec {
                delta0: u(),
                phi: crate::params::Value::Absolute(0.7 + 0.6 * u()),
            };
            let p = spec.resolve().unwrap();
            let (engine, printed) = (Engine(SimpleGeometry(p)), SimpleSail(p));
            for z in states(&mut u, [0.0; 6], 10) {
                let (a, b) = (engine.rhs(&z), printed.rhs(&z));
                assert!(max_rel_diff(&a, &b, 1.0) < 1e-12, "{z:?}\n{a:?}\n{b:?}");
            }
        }
    }

    /// With the paper's own spring forces (E6) and m_s = m₁ (E3), the
    /// printed MA equations are what d'Alembert's principle gives.
    #[test]
    fn engine_reproduces_the_printed_ma_equations() {
        let mut u = stream(13);
        for _ in 0..20 {
            let p = MaParams::new(u(), 0.1 + 0.2 * u(), u(), u(), 0.9 + 0.3 * u()).unwrap();
            let (engine, printed) = (Engine(MaGeometry(p)), MaSail(p));
            let base = [0.0, 0.0, 0.0, p.alpha0, 0.0, 0.0, 0.0, 0.0];
            for z in states(&mut u, base, 10) {
                if printed.check_state(&z).is_err() {
                    continue;
                }
                let (a, b) = (engine.rhs(&z), printed.rhs(&z));
                assert!(max_rel_diff(&a, &b, 1.0) < 1e-12, "{z:?}\n{a:?}\n{b:?}");
            }
        }
    }

    #[test]
    fn engine_linearisation_gives_the_closed_form_mm_polynomial() {
        let p = crate::mm::MmSpec::default().resolve().unwrap();
        let from_geometry = linearise(&Engine(MmGeometry(p))).unwrap().char_poly;
        let closed = MmSail::new(p).closed_form_char_poly();
        assert!(
            max_rel_diff(&from_geometry, &closed, 1e-12) < 1e-10,
            "{from_geometry:?}\n{closed:?}"
        );
    }

    /// docs/geometry.md: the cross-mass design damps only its own mode; the
    /// lateral modes stay on the imaginary axis (to the roots' radii).
    #[test]
    fn cross_mass_sail_does_not_damp_the_lateral_modes() {
        let p = crate::mm::MmSpec {
            gamma: 0.04,
            ..crate::mm::MmSpec::default()
        }
        .resolve()
        .unwrap();
        let lin = linearise(&Engine(CrossMassGeometry(p))).unwrap();
        let roots = sailstab_poly::poly::Poly::new(&lin.char_poly)
            .unwrap()
            .roots()
            .unwrap();
        let on_axis = roots
            .roots
            .iter()
            .filter(|r| r.re.abs() <= r.radius.max(1e-14))
            .count();
        let damped = roots.roots.iter().filter(|r| r.re < -1e-3).count();
        assert_eq!((on_axis, damped), (4, 2), "{roots:?}");
        assert!(
            lin.equilibrium.state[3] < -1.0,
            "the mass lags behind: {:?}",
            lin.equilibrium.state
        );
    }

    /// The MM springs and masses without the laser: no external force.
    struct FreeMm(MmParams);

    impl Geometry<4> for FreeMm {
        fn coordinate_names(&self) -> [&'static str; 4] {
            ["x", "y", "theta", "xi"]
        }
        fn masses(&self) -> Vec<f64> {
            MmGeometry(self.0).masses()
        }
        fn positions<S: Scalar>(&self, q: &[S; 4]) -> Vec<Vec2<S>> {
            MmGeometry(self.0).positions(q)
        }
        fn forces<S: Scalar>(&self, q: &[S; 4], v: &[S; 4]) -> Vec<Vec2<S>> {
            let (r, _) = axes(q[2]);
            let spring = q[3] * self.0.k + v[3] * self.0.gamma;
            let m = [spring * r[0], spring * r[1]];
            vec![m, m, [m[0] * (-2.0), m[1] * (-2.0)]]
        }
        fn check(&self, _q: &[f64; 4]) -> Result<(), StateError> {
            Ok(())
        }
    }

    /// Classical RK4 on (q, v) with the engine's accelerations.
    fn rk4<G: Geometry<4>>(g: &G, z: [f64; 8], h: f64, steps: usize) -> Vec<[f64; 8]> {
        let f = |z: &[f64; 8]| -> [f64; 8] {
            let q: [f64; 4] = std::array::from_fn(|i| z[i]);
            let v: [f64; 4] = std::array::from_fn(|i| z[4 + i]);
            let a = accelerations(g, &q, &v);
            std::array::from_fn(|i| if i < 4 { v[i] } else { a[i - 4] })
        };
        let add = |z: &[f64; 8], k: &[f64; 8], t: f64| -> [f64; 8] {
            std::array::from_fn(|i| z[i] + t * k[i])
        };
        let mut out = vec![z];
        let mut z = z;
        for _ in 0..steps {
            let k1 = f(&z);
            let k2 = f(&add(&z, &k1, h / 2.0));
            let k3 = f(&add(&z, &k2, h / 2.0));
            let k4 = f(&add(&z, &k3, h));
            z = std::array::from_fn(|i| {
                z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            out.push(z);
        }
        out
    }

    #[test]
    fn momentum_is_conserved_without_external_forces() {
        let p = MmParams::new(0.0, 0.2, 0.9, 0.3, 0.05).unwrap();
        let g = FreeMm(p);
        let z0 = [0.1, -0.2, 0.3, 0.2, 0.05, 0.1, 0.4, -0.3];
        let q = |z: &[f64; 8]| -> ([f64; 4], [f64; 4]) {
            (
                std::array::from_fn(|i| z[i]),
                std::array::from_fn(|i| z[4 + i]),
            )
        };
        let (q0, v0) = q(&z0);
        let p0 = momentum(&g, &q0, &v0);
        for z in rk4(&g, z0, 1e-2, 1000) {
            let (qz, vz) = q(&z);
            let pz = momentum(&g, &qz, &vz);
            // Linear invariants are kept by Runge–Kutta to rounding.
            assert!(
                (pz[0] - p0[0]).abs() < 1e-12 && (pz[1] - p0[1]).abs() < 1e-12,
                "{pz:?} vs {p0:?}"
            );
        }
    }

    #[test]
    fn energy_is_conserved_without_damping_and_laser() {
        let p = MmParams::new(0.0, 0.2, 0.9, 0.3, 0.0).unwrap();
        let g = FreeMm(p);
        let z0 = [0.1, -0.2, 0.3, 0.2, 0.05, 0.1, 0.4, -0.3];
        // Two springs, each ½kξ²: V = kξ², the generalised force −2kξ.
        let energy = |z: &[f64; 8]| {
            let q: [f64; 4] = std::array::from_fn(|i| z[i]);
            let v: [f64; 4] = std::array::from_fn(|i| z[4 + i]);
            kinetic_energy(&g, &q, &v) + p.k * z[3] * z[3]
        };
        let e0 = energy(&z0);
        let drift = rk4(&g, z0, 1e-3, 10_000)
            .iter()
            .map(|z| (energy(z) - e0).abs() / e0)
            .fold(0.0, f64::max);
        assert!(drift < 1e-9, "relative energy drift {drift:e}");
    }

    /// The internal-spring MA sail differs from the printed equations only
    /// by the spring terms: without a spring (k = Γ = 0) they agree.
    #[test]
    fn internal_and_printed_ma_agree_without_the_spring() {
        let p = MaParams::new(0.1, 0.2, 0.0, 0.0, 1.0).unwrap();
        let z = [0.05, 0.0, 0.02, 1.01, 0.01, 0.2, -0.03, 0.02];
        let (a, b) = (Engine(MaInternalGeometry(p)).rhs(&z), MaSail(p).rhs(&z));
        assert!(max_rel_diff(&a, &b, 1.0) < 1e-12, "{a:?}\n{b:?}");
    }
}

#[cfg(test)]
mod energy_tests {
    use super::*;
    use crate::dalembert::Geometry;
    use crate::mm::MmSpec;
    use num_dual::Dual64;

    /// Σ_i F_i·ẋ_i: the power of every non-constraint force of `g` at
    /// (q, v), the velocities ẋ_i from dual numbers along v.
    fn power<G: Geometry<4>>(g: &G, q: &[f64; 4], v: &[f64; 4]) -> f64 {
        let along: [Dual64; 4] = std::array::from_fn(|j| Dual64::new(q[j], v[j]));
        let velocities: Vec<[f64; 2]> = g
            .positions(&along)
            .iter()
            .map(|x| [x[0].eps, x[1].eps])
            .collect();
        g.forces(q, v)
            .iter()
            .zip(&velocities)
            .map(|(f, u)| f[0] * u[0] + f[1] * u[1])
            .sum()
    }

    /// The MM sail's dissipated power and intercepted laser power against
    /// the d'Alembert engine's geometry: the internal forces' power is
    /// −d(kξ²)/dt − 2Γξ̇² (the laser's taken out by the same geometry with
    /// k = Γ = 0), and each mirror's laser force −Ī(n̂·ŷ)²n̂ gives
    /// −n̂·ŷ = (F_y/Ī)^{1/3}.
    #[test]
    fn mm_power_flows_agree_with_the_geometry() {
        let mut s = sailstab_testkit::Stream::new(17);
        for _ in 0..200 {
            let spec = MmSpec {
                delta0: 0.3 * s.unit(),
                epsilon: 0.05 + 0.4 * s.unit(),
                phi: crate::params::Value::Ratio(1.0 + 0.3 * s.unit()),
                k: crate::params::Value::Ratio(1.0 + 5.0 * s.unit()),
                gamma: 0.1 * s.unit(),
            };
            let p = spec.resolve().unwrap();
            let q = [0.2 * s.signed(), 0.0, 0.05 * s.signed(), 0.3 * s.signed()];
            let v = [
                0.2 * s.signed(),
                0.1 * s.signed(),
                0.2 * s.signed(),
                0.3 * s.signed(),
            ];
            let z = [q[0], q[1], q[2], q[3], v[0], v[1], v[2], v[3]];
            let sail = MmSail::new(p);
            if sail.check_state(&z).is_err() {
                continue;
            }
            let laser_only = MmGeometry(MmParams {
                k: 0.0,
                gamma: 0.0,
                ..p
            });
            let internal = power(&MmGeometry(p), &q, &v) - power(&laser_only, &q, &v);
            let dissipated = -internal - 2.0 * p.k * q[3] * v[3];
            let d = sail.dissipated_power(&z).unwrap();
            assert!(
                (d - dissipated).abs() <= 1e-12 * (1.0 + d.abs()),
                "{d} against {dissipated}"
            );
            let x = laser_only.positions(&q);
            let f = laser_only.forces(&q, &v);
            let intercepted: f64 = (0..2)
                .map(|i| {
                    let ibar = p.delta0 + x[i][0] * x[i][0];
                    ibar * (f[i][1] / ibar).cbrt()
                })
                .sum();
            let got = sail.intercepted_power(&z).unwrap();
            assert!(
                (got - intercepted).abs() <= 1e-12 * got.abs(),
                "{got} against {intercepted}"
            );
        }
    }
}
