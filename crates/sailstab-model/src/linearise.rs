//! Linearisation about the solved relative equilibrium: exact Jacobian,
//! exact split of the trivial λ² of the cyclic y, and the monic non-trivial
//! factor of the characteristic polynomial.

use crate::charpoly::{char_poly, char_poly_small, SMALL};
use crate::equilibrium::{solve_with_jacobian, Equilibrium, NewtonParams};
use crate::error::ModelError;
use crate::sail::Sail;
use nalgebra::DMatrix;
use num_dual::DualStruct;
use num_traits::{One, Zero};
use serde::Serialize;

/// The result of linearising a sail about its equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Linearisation {
    /// The relative equilibrium linearised about.
    pub equilibrium: Equilibrium,
    /// J = ∂f/∂z at the equilibrium (rows = components of f), N × N.
    pub jacobian: Vec<Vec<f64>>,
    /// The monic non-trivial factor of det(λI − J), descending powers.
    pub char_poly: Vec<f64>,
    /// Number of zero roots split off exactly (the λ² of the cyclic y, ẏ).
    pub trivial_zero_roots: usize,
}

/// Linearises `sail` about its relative equilibrium.
///
/// The columns of y and ẏ in J vanish except ∂ẏ/∂ẏ-row entry `J[y][ẏ]` = 1,
/// exactly (y is cyclic and no force depends on ẏ); after moving (y, ẏ) last,
/// J is block lower-triangular with the nilpotent block [[0, 1], [0, 0]], so
/// det(λI − J) = λ² det(λI − J′) with J′ the Jacobian without y and ẏ. This is
/// checked entry by entry, never assumed.
///
/// ```
/// use sailstab_model::{linearise::linearise, mm::{MmSail, MmSpec, lambda}};
/// let sail = MmSail::new(MmSpec::default().resolve().unwrap());
/// let lin = linearise(&sail).unwrap();
/// assert_eq!(lin.trivial_zero_roots, 2);
/// let l = lambda(sail.params());
/// assert!((lin.char_poly[6] - l[0]).abs() < 1e-12 * l[0].abs());
/// ```
pub fn linearise<S: Sail<N>, const N: usize>(sail: &S) -> Result<Linearisation, ModelError> {
    let (equilibrium, j) = solve_with_jacobian(sail, &NewtonParams::default())?;
    let char_poly = non_trivial_factor(&j, sail.cyclic())?;
    Ok(Linearisation {
        equilibrium,
        jacobian: j.iter().map(|row| row.to_vec()).collect(),
        char_poly,
        trivial_zero_roots: 2,
    })
}

/// The Jacobian at an arbitrary valid state `z` and the monic non-trivial
/// factor of its characteristic polynomial. Not a linearisation unless `z` is
/// an equilibrium: this exists to evaluate printed formulas at the points
/// where the paper evaluates them (Appendix B's α = α₀, see `docs/errata.md`).
pub fn char_poly_at<S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
) -> Result<Vec<f64>, ModelError> {
    sail.check_state(z)?;
    let (_, j) = sail.jacobian(z);
    non_trivial_factor(&j, sail.cyclic())
}

/// det(λI − J) / λ² for a Jacobian whose cyclic (y, ẏ) columns (y at
/// index `y`) are checked to decouple; an error if J or the result is not
/// finite.
fn non_trivial_factor<const N: usize>(j: &[[f64; N]; N], y: usize) -> Result<Vec<f64>, ModelError> {
    if j.iter().flatten().any(|v| !v.is_finite()) {
        return Err(ModelError::NonFinite {
            what: "the Jacobian",
        });
    }
    let vy = N / 2 + y;
    check_cyclic(j, y, vy)?;
    let p = reduced_char_poly_small(j, y, vy).unwrap_or_else(|| reduced_char_poly(j, y, vy));
    if p.iter().any(|c| !c.is_finite()) {
        return Err(ModelError::NonFinite {
            what: "the characteristic polynomial",
        });
    }
    Ok(p)
}

/// det(λI − J) without the cyclic rows and columns: det(λ²I − K) where the
/// rest has the undamped form [[0, I], [K, 0]] ([`stiffness_block`]).
fn reduced_char_poly<const N: usize>(j: &[[f64; N]; N], y: usize, vy: usize) -> Vec<f64> {
    let reduced = without_cyclic(j, y, vy);
    let matrix = |rows: &[Vec<f64>]| DMatrix::from_fn(rows.len(), rows.len(), |r, c| rows[r][c]);
    match stiffness_block(&reduced) {
        Some(k) => even_in_lambda(&char_poly(&matrix(&k))),
        None => char_poly(&matrix(&reduced)),
    }
}

/// [`reduced_char_poly`] on the stack ([`char_poly_small`]), for a reduced
/// order up to [`SMALL`]; None above.
fn reduced_char_poly_small<const N: usize>(
    j: &[[f64; N]; N],
    y: usize,
    vy: usize,
) -> Option<Vec<f64>> {
    let m = N.checked_sub(2)?;
    if m > SMALL {
        return None;
    }
    let mut a = [0.0; SMALL * SMALL];
    let keep = (0..N).filter(|&i| i != y && i != vy);
    for (r, jr) in keep.clone().enumerate() {
        for (c, jc) in keep.clone().enumerate() {
            a[r * m + c] = j[jr][jc];
        }
    }
    let h = m / 2;
    let undamped = h > 0
        && m == 2 * h
        && (0..h).all(|r| {
            (0..h).all(|c| {
                a[r * m + c] == 0.0
                    && a[r * m + h + c] == f64::from(u8::from(r == c))
                    && a[(h + r) * m + h + c] == 0.0
            })
        });
    if undamped {
        let mut k = [0.0; SMALL * SMALL];
        for r in 0..h {
            k[r * h..(r + 1) * h].copy_from_slice(&a[(h + r) * m..(h + r) * m + h]);
        }
        return Some(even_in_lambda(&char_poly_small(&k[..h * h], h)?));
    }
    char_poly_small(&a[..m * m], m)
}

/// [`stiffness_block`] on a matrix.
#[cfg(test)]
fn stiffness_only(j: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let rows: Vec<Vec<f64>> = j.row_iter().map(|r| r.iter().copied().collect()).collect();
    let k = stiffness_block(&rows)?;
    Some(DMatrix::from_fn(k.len(), k.len(), |r, c| k[r][c]))
}

/// K for a reduced Jacobian (rows) of the form [[0, I], [K, 0]] exactly (no
/// force depends on a velocity there: an undamped sail), else `None`. Then
/// det(λI − J) = det(λ²I − K), whose odd coefficients are exact zeros,
/// which Hessenberg reduction of the whole J would leave at rounding level.
/// Over any scalar with exact 0 and 1: f64, or the balls of
/// [`crate::enclosure`], whose structural entries are exact.
pub(crate) fn stiffness_block<T>(j: &[Vec<T>]) -> Option<Vec<Vec<T>>>
where
    T: Copy + PartialEq + Zero + One,
{
    let n = j.len() / 2;
    if n == 0 || j.len() != 2 * n {
        return None;
    }
    for r in 0..n {
        for c in 0..n {
            let identity = if r == c { T::one() } else { T::zero() };
            if j[r][c] != T::zero() || j[r][n + c] != identity || j[n + r][n + c] != T::zero() {
                return None;
            }
        }
    }
    Some((0..n).map(|r| j[n + r][..n].to_vec()).collect())
}

/// q(λ²) from q's descending coefficients: a zero after each one.
pub(crate) fn even_in_lambda<T: Copy + Zero>(q: &[T]) -> Vec<T> {
    let mut p = Vec::with_capacity(2 * q.len() - 1);
    for (i, c) in q.iter().enumerate() {
        if i > 0 {
            p.push(T::zero());
        }
        p.push(*c);
    }
    p
}

/// Checks that the columns of y and ẏ are zero but for J[y][ẏ] = 1.
pub(crate) fn check_cyclic<T, const N: usize>(
    j: &[[T; N]; N],
    y: usize,
    vy: usize,
) -> Result<(), ModelError>
where
    T: Copy + PartialEq + Zero + One + DualStruct<Real = f64>,
{
    for (row, r) in j.iter().enumerate() {
        for col in [y, vy] {
            let expect = if row == y && col == vy {
                T::one()
            } else {
                T::zero()
            };
            if r[col] != expect {
                return Err(ModelError::NotCyclic {
                    row,
                    col,
                    value: r[col].re(),
                });
            }
        }
    }
    Ok(())
}

/// J without the rows and columns of y and ẏ.
pub(crate) fn without_cyclic<T: Copy, const N: usize>(
    j: &[[T; N]; N],
    y: usize,
    vy: usize,
) -> Vec<Vec<T>> {
    let keep: Vec<usize> = (0..N).filter(|&i| i != y && i != vy).collect();
    keep.iter()
        .map(|&r| keep.iter().map(|&c| j[r][c]).collect())
        .collect()
}

/// Largest relative difference between two routes' coefficients (the AD
/// route `ad` and a closed form `closed`), relative where the closed form is
/// nonzero, else against the natural scale C(n,k)‖J‖_F^k of the Jacobian
/// `j`. Near 1e-15 at the paper's parameters; large values flag a badly
/// graded Jacobian (ε ≲ 10⁻⁶, say) where Hessenberg + La Budde loses the
/// small coefficients, or a coefficient near a cancellation (k ≈ k_min).
pub fn routes_max_rel_diff(ad: &[f64], closed: &[f64], j: &[Vec<f64>]) -> f64 {
    let norm = j.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let n = ad.len().saturating_sub(1);
    let binom = |k: usize| (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64);
    ad.iter()
        .zip(closed)
        .enumerate()
        .map(|(k, (&a, &c))| {
            // An exact zero (Γ = 0) is measured against the natural scale.
            let scale = if c == 0.0 {
                binom(k) * norm.powi(k as i32)
            } else {
                a.abs().max(c.abs())
            };
            if a == c {
                0.0
            } else {
                (a - c).abs() / scale
            }
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sailstab_testkit::max_rel_diff;

    /// The stack route is the nalgebra route to 1e-14 of the coefficients'
    /// scale on random cyclic Jacobians, damped and undamped (then with
    /// exact odd zeros on both).
    #[test]
    fn the_stack_route_reduces_as_the_reference_does() {
        let mut s = sailstab_testkit::Stream::new(17);
        for undamped in [false, true] {
            for _ in 0..50 {
                const N: usize = 8;
                let (y, vy) = (1, 5);
                let mut j = [[0.0; N]; N];
                for (r, row) in j.iter_mut().enumerate() {
                    for (c, v) in row.iter_mut().enumerate() {
                        *v = match (r < N / 2, c < N / 2) {
                            _ if c == y || c == vy => 0.0,
                            (true, true) if undamped => 0.0,
                            (true, false) if undamped => f64::from(u8::from(c - N / 2 == r)),
                            (false, false) if undamped => 0.0,
                            _ => s.signed(),
                        };
                    }
                }
                j[y][vy] = 1.0;
                let fast = reduced_char_poly_small(&j, y, vy).unwrap();
                let slow = reduced_char_poly(&j, y, vy);
                assert_eq!(fast.len(), slow.len());
                let norm = j.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
                for (k, (f, r)) in fast.iter().zip(&slow).enumerate() {
                    assert!(
                        (f - r).abs() <= 1e-14 * norm.max(1.0).powi(k as i32) * 20.0,
                        "{k}: {f} vs {r}"
                    );
                    if undamped && k % 2 == 1 {
                        assert_eq!((*f, *r), (0.0, 0.0));
                    }
                }
            }
        }
    }

    /// [[0, I], [K, 0]] gives det(λ²I − K) with exact odd zeros, equal to
    /// the whole matrix's polynomial to rounding.
    #[test]
    fn an_undamped_jacobian_has_an_even_polynomial() {
        let k = [[-2.0, 0.3, 0.1], [0.4, -1.5, 0.2], [0.0, 0.7, -0.9]];
        let j = DMatrix::from_fn(6, 6, |r, c| match (r < 3, c < 3) {
            (true, false) => f64::from(u8::from(c - 3 == r)),
            (false, true) => k[r - 3][c],
            _ => 0.0,
        });
        let kk = stiffness_only(&j).unwrap();
        let p = even_in_lambda(&char_poly(&kk));
        let whole = char_poly(&j);
        assert_eq!(p.len(), 7);
        assert!(p[1] == 0.0 && p[3] == 0.0 && p[5] == 0.0, "{p:?}");
        assert!(max_rel_diff(&p, &whole, 1.0) < 1e-13, "{p:?}\n{whole:?}");
        let mut damped = j.clone();
        damped[(4, 4)] = -0.01;
        assert!(stiffness_only(&damped).is_none());
    }
}
