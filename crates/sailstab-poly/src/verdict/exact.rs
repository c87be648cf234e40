//! The exact Routh–Hurwitz counts of a polynomial as given: every f64
//! coefficient is an exact binary fraction, so how many roots lie right of,
//! on and left of the imaginary axis has an exact answer, computed here in
//! rational arithmetic (num-rational) with no singular case left out.
//!
//! With z₀ zero roots split off, P = G·H where G = gcd(P(s), P(−s)) holds
//! every root whose mirror −s is a root too (the imaginary-axis roots among
//! them, with their multiplicities) and H has none:
//! - H has no root on the axis, so the argument principle on H(iω) =
//!   U(ω) + iV(ω) gives, by Routh's theorem, L_H − R_H = −Ind(V/U) + b, with
//!   b = sgn(lc V / lc U) if deg V > deg U and 0 otherwise, and the Cauchy
//!   index Ind over (−∞, ∞) from Sturm's signed remainder sequence of
//!   (U, V), which needs no regularity (Gantmacher, *The Theory of
//!   Matrices* II, Ch. XV).
//! - G is even, G(s) = E(s²): a root μ < 0 of E of multiplicity m is a pair
//!   ±i√(−μ) on the axis, each of multiplicity m; every other root of E a
//!   pair ±√μ with one root on each side. The negative roots of each
//!   square-free factor of E (Yun's algorithm) are counted by Sturm's
//!   theorem on (−∞, 0).
//!
//! The verdict: unstable with a root on the right or a multiple root on the
//! axis, asymptotically stable with every root on the left, marginally
//! stable otherwise.

use super::routh::Counts;
use super::Stability;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

/// A polynomial with rational coefficients, descending powers, no leading
/// zero (the zero polynomial is empty).
type RPoly = Vec<BigRational>;

/// The exact counts and verdict of the polynomial with descending
/// coefficients `a` (finite, leading coefficient nonzero); `None` if a
/// coefficient is not finite.
pub fn exact_counts(a: &[f64]) -> Option<(Counts, Stability)> {
    let mut p: RPoly = a
        .iter()
        .map(|&c| BigRational::from_float(c))
        .collect::<Option<_>>()?;
    trim(&mut p);
    let n = p.len().checked_sub(1)?;
    let mut zeros = 0;
    while p.len() > 1 && p.last().is_some_and(|c| c.is_zero()) {
        p.pop();
        zeros += 1;
    }
    let g = gcd(&p, &mirror(&p));
    let h = divide(&p, &g);
    let rhp_h = right_of_axis(&h);
    // G is even (G(0) ≠ 0 and G(−s) divides P(−s) and P(s)): E(x) = G(√x).
    let e: RPoly = {
        let d = g.len() - 1;
        (0..g.len())
            .filter(|i| (d - i).is_multiple_of(2))
            .map(|i| g[i].clone())
            .collect()
    };
    let (mut on_axis, mut repeated) = (0, zeros > 1);
    for (multiplicity, factor) in square_free(&e).into_iter().enumerate() {
        let negative = negative_roots(&factor);
        on_axis += 2 * (multiplicity + 1) * negative;
        repeated |= multiplicity > 0 && negative > 0;
    }
    let off_axis_pairs = (g.len() - 1 - on_axis) / 2;
    let rhp = rhp_h + off_axis_pairs;
    let imag_axis = on_axis + zeros;
    let counts = Counts {
        rhp,
        imag_axis,
        lhp: n - rhp - imag_axis,
    };
    let stability = if rhp > 0 || repeated {
        Stability::Unstable
    } else if imag_axis == 0 {
        Stability::AsymptoticallyStable
    } else {
        Stability::MarginallyStable
    };
    Some((counts, stability))
}

fn trim(p: &mut RPoly) {
    let lead = p.iter().take_while(|c| c.is_zero()).count();
    p.drain(..lead);
}

fn degree(p: &RPoly) -> usize {
    p.len().saturating_sub(1)
}

/// P(−s).
fn mirror(p: &RPoly) -> RPoly {
    let d = degree(p);
    p.iter()
        .enumerate()
        .map(|(i, c)| {
            if (d - i) % 2 == 1 {
                -c.clone()
            } else {
                c.clone()
            }
        })
        .collect()
}

/// The remainder of a / b (b nonzero).
fn remainder(a: &RPoly, b: &RPoly) -> RPoly {
    let mut r = a.clone();
    while r.len() >= b.len() && !r.is_empty() {
        let q = &r[0] / &b[0];
        for (ri, bi) in r.iter_mut().zip(b) {
            *ri -= &q * bi;
        }
        r.remove(0);
        trim(&mut r);
    }
    r
}

/// The quotient of a / b, exact division assumed.
fn divide(a: &RPoly, b: &RPoly) -> RPoly {
    let mut r = a.clone();
    let mut q = Vec::new();
    while r.len() >= b.len() {
        let c = &r[0] / &b[0];
        for (ri, bi) in r.iter_mut().zip(b) {
            *ri -= &c * bi;
        }
        r.remove(0);
        q.push(c);
    }
    q
}

fn monic(mut p: RPoly) -> RPoly {
    if let Some(lead) = p.first().cloned() {
        for c in &mut p {
            *c /= &lead;
        }
    }
    p
}

/// The monic greatest common divisor.
fn gcd(a: &RPoly, b: &RPoly) -> RPoly {
    let (mut a, mut b) = (a.clone(), b.clone());
    while !b.is_empty() {
        let r = remainder(&a, &b);
        a = b;
        b = r;
    }
    monic(a)
}

fn derivative(p: &RPoly) -> RPoly {
    let d = degree(p);
    let mut out: RPoly = p[..d]
        .iter()
        .enumerate()
        .map(|(i, c)| c * BigRational::from_integer(BigInt::from(d - i)))
        .collect();
    trim(&mut out);
    out
}

fn sub(a: &RPoly, b: &RPoly) -> RPoly {
    let n = a.len().max(b.len());
    let at = |p: &RPoly, i: usize| {
        let pad = n - p.len();
        if i < pad {
            BigRational::zero()
        } else {
            p[i - pad].clone()
        }
    };
    let mut out: RPoly = (0..n).map(|i| at(a, i) - at(b, i)).collect();
    trim(&mut out);
    out
}

/// The square-free factors f₁, f₂, … of p = f₁ f₂² f₃³ … (Yun's algorithm),
/// entry m − 1 the factor of multiplicity m (1 where there is none).
fn square_free(p: &RPoly) -> Vec<RPoly> {
    if degree(p) == 0 {
        return Vec::new();
    }
    let dp = derivative(p);
    let b = gcd(p, &dp);
    let mut c = divide(p, &b);
    let mut d = sub(&divide(&dp, &b), &derivative(&c));
    let mut out = Vec::new();
    while degree(&c) > 0 {
        let a = gcd(&c, &d);
        c = divide(&c, &a);
        d = sub(&divide(&d, &a), &derivative(&c));
        out.push(a);
    }
    out
}

/// The sign of p at +∞ (`at_plus`) or −∞.
fn sign_at_infinity(p: &RPoly, at_plus: bool) -> i32 {
    let s = if p[0].is_positive() { 1 } else { -1 };
    if !at_plus && degree(p) % 2 == 1 {
        -s
    } else {
        s
    }
}

/// Sign changes in a sequence of signs, zeros skipped.
fn variations(signs: impl Iterator<Item = i32>) -> usize {
    let mut last = 0;
    let mut count = 0;
    for s in signs.filter(|&s| s != 0) {
        if last != 0 && s != last {
            count += 1;
        }
        last = s;
    }
    count
}

/// Sturm's signed remainder sequence p₀ = a, p₁ = b, p_{k+1} = −rem(p_{k−1}, p_k).
fn sturm(a: &RPoly, b: &RPoly) -> Vec<RPoly> {
    let mut seq = vec![a.clone()];
    if b.is_empty() {
        return seq;
    }
    seq.push(b.clone());
    loop {
        let k = seq.len();
        let r = remainder(&seq[k - 2], &seq[k - 1]);
        if r.is_empty() {
            return seq;
        }
        seq.push(r.into_iter().map(|c| -c).collect());
    }
}

/// Roots of the square-free `p` in (−∞, 0) (p(0) ≠ 0), by Sturm's theorem.
fn negative_roots(p: &RPoly) -> usize {
    if degree(p) == 0 {
        return 0;
    }
    let seq = sturm(p, &derivative(p));
    let at_zero = |q: &RPoly| {
        let c = &q[q.len() - 1];
        if c.is_zero() {
            0
        } else if c.is_positive() {
            1
        } else {
            -1
        }
    };
    let minus = variations(seq.iter().map(|q| sign_at_infinity(q, false)));
    let zero = variations(seq.iter().map(at_zero));
    minus - zero
}

/// Roots of `h` (no root on the imaginary axis) in the open right
/// half-plane, by Routh's theorem on the Cauchy index of V/U.
fn right_of_axis(h: &RPoly) -> usize {
    let d = degree(h);
    if d == 0 {
        return 0;
    }
    // H(iω) = U(ω) + iV(ω): the coefficient h_j of s^j goes to U (j even,
    // sign (−1)^{j/2}) or V (j odd, sign (−1)^{(j−1)/2}).
    let (mut u, mut v): (RPoly, RPoly) = (
        vec![BigRational::zero(); d + 1],
        vec![BigRational::zero(); d + 1],
    );
    for (i, c) in h.iter().enumerate() {
        let j = d - i;
        let sign = if (j / 2).is_multiple_of(2) {
            BigRational::one()
        } else {
            -BigRational::one()
        };
        if j.is_multiple_of(2) {
            u[i] = c * sign;
        } else {
            v[i] = c * sign;
        }
    }
    trim(&mut u);
    trim(&mut v);
    let index = if v.is_empty() {
        0
    } else {
        let seq = sturm(&u, &v);
        let minus = variations(seq.iter().map(|q| sign_at_infinity(q, false))) as i64;
        let plus = variations(seq.iter().map(|q| sign_at_infinity(q, true))) as i64;
        minus - plus
    };
    let boundary = if !v.is_empty() && degree(&v) > degree(&u) {
        if (v[0].is_positive()) == (u[0].is_positive()) {
            1
        } else {
            -1
        }
    } else {
        0
    };
    let left_minus_right = -index + boundary;
    ((d as i64 - left_minus_right) / 2) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(a: &[f64]) -> (usize, usize, usize, Stability) {
        let (c, s) = exact_counts(a).unwrap();
        (c.rhp, c.imag_axis, c.lhp, s)
    }

    #[test]
    fn the_polynomials_a_user_met() {
        use Stability::*;
        assert_eq!(counts(&[1.0, 1e-12, 1.0]), (0, 0, 2, AsymptoticallyStable));
        assert_eq!(counts(&[1e20, 1.0, 1.0]), (0, 0, 2, AsymptoticallyStable));
        assert_eq!(counts(&[1.0, 1e-17, 1.0]), (0, 0, 2, AsymptoticallyStable));
        assert_eq!(counts(&[1.0, 1.0, 1e300]), (0, 0, 2, AsymptoticallyStable));
        assert_eq!(counts(&[1.0, 0.0, 1.0]), (0, 2, 0, MarginallyStable));
        // (s² + 1)²: a repeated pair on the axis grows like t·sin t.
        assert_eq!(counts(&[1.0, 0.0, 2.0, 0.0, 1.0]), (0, 4, 0, Unstable));
        assert_eq!(counts(&[1.0, -1e-300, 1.0]), (2, 0, 0, Unstable));
        // s(s + 1) and s²(s + 1).
        assert_eq!(counts(&[1.0, 1.0, 0.0]), (0, 1, 1, MarginallyStable));
        assert_eq!(counts(&[1.0, 1.0, 0.0, 0.0]), (0, 2, 1, Unstable));
        // (s − 1)(s + 1) = s² − 1: a mirrored pair off the axis.
        assert_eq!(counts(&[1.0, 0.0, -1.0]), (1, 0, 1, Unstable));
        // Routh's singular cases: s⁴ + s³ + 2s² + 2s + 3 (a zero pivot):
        // two roots on the right.
        assert_eq!(counts(&[1.0, 1.0, 2.0, 2.0, 3.0]).0, 2);
    }
}
