//! Balls with a double-double midpoint: [`DdBall`] (h + l) ± r stands for
//! every real within r of the exact sum h + l, so its midpoint carries about
//! 106 bits and a computation's radius is about 2⁻⁵³ of the same
//! computation's in [`Ball`].
//!
//! Its use is the enclosure of a floating computation's result: a double c̃
//! computed in double precision differs from the exact c by about 2⁻⁵³|c|
//! times the computation's amplification, while the ball around c computed
//! here has a radius of about 2⁻¹⁰⁶ times a (pessimistic) amplification, so
//! |c̃ − (h + l)| + r bounds the double's error and is nearly that error
//! itself. A bound computed in [`Ball`] instead carries the amplification
//! at 2⁻⁵³, which ball arithmetic overestimates (it cancels nothing).
//!
//! Every operation is rigorous without relying on a published error bound
//! for double-double arithmetic: the midpoint is formed from error-free
//! transformations (TwoSum, the fused multiply-add's residual), and each
//! rounding that is not error-free adds u·|result| (u = 2⁻⁵³; a sum of two
//! doubles never underflows inexactly, a product adds 2⁻¹⁰⁷⁴) to the radius.
//! A quotient and a square root are checked by their residuals (a − q b,
//! a − y²), computed in this arithmetic; sin, cos and exp by Taylor sums in
//! this arithmetic with Lagrange's remainder; ln and atan by one correction
//! of libm's value (ln m = y + ln(1 + d), d = m e⁻ʸ − 1; atan m = y +
//! atan u, u = (m − tan y)/(1 + m tan y)) with the series' remainder. The
//! functions a model rarely uses (cbrt, the hyperbolic inverses, …) go
//! through [`Ball`]: rigorous, with a radius at double precision.
//!
//! ```
//! use sailstab_poly::ball::dd::DdBall;
//! // 0.1 + 0.2 exactly: the double-double sum of two doubles is exact.
//! let s = DdBall::exact(0.1) + DdBall::exact(0.2);
//! assert_eq!(s.rad(), 0.0);
//! let (hi, lo) = s.mid_dd();
//! assert_eq!((hi, lo), (0.30000000000000004, -2.7755575615628914e-17));
//! // sin at 0.5 to about 32 digits.
//! let (sin, _) = DdBall::exact(0.5).sin_cos();
//! assert!(sin.rad() < 1e-30);
//! ```

mod dual_num;

use super::{add_up, down, mul_up, positive, squarings, two_sum, up, Ball, TINY};
use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The unit roundoff 2⁻⁵³ of round-to-nearest doubles.
const U: f64 = f64::EPSILON / 2.0;

/// (h + l) ± r: every real within r of h + l.
#[derive(Debug, Clone, Copy)]
pub struct DdBall {
    hi: f64,
    lo: f64,
    rad: f64,
}

/// A bound on the rounding error of the sum `s` of the doubles a and b
/// (zero where one is 0, or the sum is 0: a sum that rounds to 0, or to a
/// subnormal, is exact).
#[inline]
fn sum_error(a: f64, b: f64, s: f64) -> f64 {
    if a == 0.0 || b == 0.0 || s == 0.0 {
        0.0
    } else {
        up(s.abs() * U)
    }
}

/// A bound on the rounding error of the product a·b that gave `p`.
#[inline]
fn product_error(a: f64, b: f64, p: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        add_up(up(p.abs() * U), TINY)
    }
}

/// π to 106 bits: 3.14159265358979323846… − (h + l) ≈ −3.0e-33.
const PI: (f64, f64, f64) = (std::f64::consts::PI, 1.2246467991473532e-16, 4e-33);

/// ln 2 to 106 bits: 0.693147180559945309417… − (h + l) ≈ 5.7e-34.
const LN2: (f64, f64, f64) = (std::f64::consts::LN_2, 2.3190468138462996e-17, 1e-33);

impl DdBall {
    /// (hi + lo) ± rad; `rad` must be non-negative (NaN: unbounded).
    pub fn new(hi: f64, lo: f64, rad: f64) -> DdBall {
        debug_assert!(
            rad.is_nan() || rad >= 0.0,
            "a ball's radius is non-negative"
        );
        let rad = if rad.is_nan() { f64::INFINITY } else { rad };
        if !(hi.is_finite() && lo.is_finite()) {
            return DdBall {
                hi: hi + lo,
                lo: 0.0,
                rad: f64::INFINITY,
            };
        }
        let (hi, lo) = two_sum(hi, lo);
        DdBall { hi, lo, rad }
    }

    /// The exact double `x`.
    pub const fn exact(x: f64) -> DdBall {
        DdBall {
            hi: x,
            lo: 0.0,
            rad: 0.0,
        }
    }

    /// The midpoint rounded to a double.
    pub fn mid(&self) -> f64 {
        self.hi
    }

    /// The midpoint h + l as its two doubles.
    pub fn mid_dd(&self) -> (f64, f64) {
        (self.hi, self.lo)
    }

    /// The radius.
    pub fn rad(&self) -> f64 {
        self.rad
    }

    /// The exact midpoint h + l, radius 0.
    pub fn center(&self) -> DdBall {
        DdBall::new(self.hi, self.lo, 0.0)
    }

    /// A ball of doubles holding this one.
    pub fn to_ball(&self) -> Ball {
        let (s, e) = two_sum(self.hi, self.lo);
        Ball::new(
            s,
            add_up(self.rad, if e == 0.0 { 0.0 } else { up(e.abs()) }),
        )
    }

    /// The same set as a double-double ball.
    pub fn from_ball(b: Ball) -> DdBall {
        DdBall::new(b.mid(), 0.0, b.rad())
    }

    /// An upper bound on every |x| in the ball.
    pub fn mag_upper(&self) -> f64 {
        add_up(add_up(self.hi.abs(), self.lo.abs()), self.rad)
    }

    /// A lower bound on every |x| in the ball (0 where it holds 0).
    pub fn mag_lower(&self) -> f64 {
        down(down(self.hi.abs() - self.lo.abs()) - self.rad).max(0.0)
    }

    /// Whether every member is > 0.
    pub fn is_certainly_positive(&self) -> bool {
        self.hi > 0.0 && self.mag_lower() > 0.0
    }

    /// Whether every member is < 0.
    pub fn is_certainly_negative(&self) -> bool {
        self.hi < 0.0 && self.mag_lower() > 0.0
    }

    /// An upper bound on |x − y| for every y in the ball.
    pub fn distance_bound(&self, x: f64) -> f64 {
        (DdBall::exact(x) - *self).mag_upper()
    }

    /// The ball widened by `r` (rounded up).
    fn widened(self, r: f64) -> DdBall {
        DdBall::new(self.hi, self.lo, add_up(self.rad, r))
    }

    /// π as a ball.
    pub fn pi() -> DdBall {
        DdBall::new(PI.0, PI.1, PI.2)
    }

    /// A ball holding the exact value of a decimal numeral (`-0.0028889…`,
    /// `1.5e-5`) of up to 31 significant digits: the digits and 5^|e| are
    /// exact double-doubles, one division (for e < 0) rounds, 2^e scales;
    /// `None` for anything else.
    pub fn from_decimal(text: &str) -> Option<DdBall> {
        let text = text.trim();
        let (negative, text) = match text.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, text.strip_prefix('+').unwrap_or(text)),
        };
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let all = || whole.chars().chain(fraction.chars());
        if whole.is_empty() && fraction.is_empty() || !all().all(|c| c.is_ascii_digit()) {
            return None;
        }
        let digits: String = all().collect();
        let digits = digits.trim_start_matches('0');
        let significant = digits.trim_end_matches('0');
        if significant.is_empty() {
            return Some(DdBall::exact(0.0));
        }
        if significant.len() > 31 || exponent.abs() > 300 {
            return None;
        }
        let shift = exponent - fraction.len() as i32 + (digits.len() - significant.len()) as i32;
        // An integer below 2¹⁰⁶ as h + l exactly (l = n − h has ≤ 53 bits).
        let integer = |n: i128| {
            let h = n as f64;
            DdBall::new(h, (n - h as i128) as f64, 0.0)
        };
        let mut value = integer(significant.parse().ok()?);
        let mut rest = shift.unsigned_abs();
        while rest > 0 {
            let k = rest.min(45);
            let five = integer(5i128.pow(k));
            let two = 2f64.powi(k as i32);
            value = if shift > 0 {
                let v = value * five;
                DdBall::new(v.hi * two, v.lo * two, up(v.rad * two))
            } else {
                let v = value / five;
                DdBall::new(v.hi / two, v.lo / two, add_up(up(v.rad / two), TINY))
            };
            rest -= k;
        }
        Some(if negative { -value } else { value })
    }

    /// 1/x.
    pub fn recip(self) -> DdBall {
        DdBall::exact(1.0) / self
    }

    /// √x; unbounded where the ball reaches below 0 (but for exact 0).
    #[inline(never)]
    pub fn sqrt(self) -> DdBall {
        if self.hi == 0.0 && self.lo == 0.0 && self.rad == 0.0 {
            return DdBall::exact(0.0);
        }
        let m = self.center();
        let floor_m = down(down(self.hi - self.lo.abs()) - self.rad);
        if !(positive(self.hi) && positive(floor_m)) {
            return DdBall::new(self.hi.sqrt(), 0.0, f64::INFINITY);
        }
        // One Newton step from libm's value, then √m − y = (m − y²)/(√m + y).
        let y0 = self.hi.sqrt();
        let r0 = m - DdBall::exact(y0) * DdBall::exact(y0);
        let y = DdBall::new(y0, r0.hi / (2.0 * y0), 0.0);
        let residual = m - y * y;
        let floor_y = down(down(y.hi - y.lo.abs()) * (1.0 - f64::EPSILON));
        let own = up(residual.mag_upper() / floor_y);
        // |√x − √m| ≤ |x − m|/√m for x ≥ 0.
        let spread = if self.rad == 0.0 {
            0.0
        } else {
            up(self.rad / down(floor_m.sqrt() * (1.0 - f64::EPSILON)))
        };
        y.widened(add_up(own, spread))
    }

    /// sin x and cos x: x = kπ/2 + t, |t| ≲ π/4, Taylor sums of t with
    /// Lagrange's remainder |t|ⁿ/n!; the input radius adds (|f′| ≤ 1).
    #[inline(never)]
    pub fn sin_cos(self) -> (DdBall, DdBall) {
        if self.hi == 0.0 && self.lo == 0.0 && self.rad == 0.0 {
            return (DdBall::exact(0.0), DdBall::exact(1.0));
        }
        if self.hi.abs() >= 1e15 || self.hi.is_nan() {
            let (s, c) = self.to_ball().sin_cos();
            return (DdBall::from_ball(s), DdBall::from_ball(c));
        }
        let half_pi = DdBall::new(PI.0 / 2.0, PI.1 / 2.0, PI.2 / 2.0);
        let k = (self.hi / (PI.0 / 2.0)).round();
        let t = self.center() - DdBall::exact(k) * half_pi;
        let t2 = t * t;
        // Horner from the 28th term: sin t = t(1 − t²/(2·3)(1 − t²/(4·5)(…))),
        // cos t = 1 − t²/(1·2)(1 − t²/(3·4)(…)).
        let mut s = DdBall::exact(1.0);
        let mut c = DdBall::exact(1.0);
        for j in (1..=13).rev() {
            let j = j as f64;
            s = DdBall::exact(1.0) - t2 * s / DdBall::exact((2.0 * j) * (2.0 * j + 1.0));
            c = DdBall::exact(1.0) - t2 * c / DdBall::exact((2.0 * j - 1.0) * (2.0 * j));
        }
        let s = t * s;
        // The first terms left out: t²⁹/29! and t²⁸/28!.
        let reach = t.mag_upper();
        let tail = |n: i32| {
            let mut x = 1.0f64;
            for i in 1..=n {
                x = up(up(x * reach) / f64::from(i));
            }
            x
        };
        let s = s.widened(add_up(tail(29), self.rad));
        let c = c.widened(add_up(tail(28), self.rad));
        match k.rem_euclid(4.0) as u8 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// eˣ = 2ᵏ (e^{t/16})¹⁶ with x = k ln 2 + t, |t| ≲ ln 2 / 2, the inner
    /// exponential by its Taylor sum to (t/16)¹⁴ (remainder ≤ 2|t/16|¹⁵/15!);
    /// the input radius adds e^{m} (e^{r} − 1) ≤ |eˣ|_max · r e^{r}.
    #[inline(never)]
    pub fn exp(self) -> DdBall {
        if self.hi == 0.0 && self.lo == 0.0 && self.rad == 0.0 {
            return DdBall::exact(1.0);
        }
        if self.hi.abs() >= 700.0 || self.hi.is_nan() {
            return DdBall::from_ball(self.to_ball().exp());
        }
        let k = (self.hi / LN2.0).round();
        let t = (self.center() - DdBall::exact(k) * DdBall::new(LN2.0, LN2.1, LN2.2))
            * DdBall::exact(0.0625);
        let mut p = DdBall::exact(1.0);
        for j in (1..=14).rev() {
            p = DdBall::exact(1.0) + t * p / DdBall::exact(f64::from(j));
        }
        let reach = t.mag_upper();
        let mut tail = 2.0f64;
        for i in 1..=15 {
            tail = up(up(tail * reach) / f64::from(i));
        }
        let mut p = p.widened(tail);
        for _ in 0..4 {
            p = p * p;
        }
        // × 2ᵏ, exact but where l or r underflows.
        let two_k = 2f64.powi(k as i32);
        let p = DdBall::new(p.hi * two_k, p.lo * two_k, add_up(up(p.rad * two_k), TINY));
        if self.rad == 0.0 {
            return p;
        }
        let growth = up(self.rad.exp() * (1.0 + 4.0 * f64::EPSILON));
        let spread = up(up(p.mag_upper() * self.rad) * growth);
        p.widened(spread)
    }

    /// ln x: y = libm's ln of the midpoint, d = m e⁻ʸ − 1, ln m = y + d −
    /// d²/2 + R, |R| ≤ |d|³ for |d| ≤ 1/2; the input radius adds
    /// r/(m − r). Unbounded where the ball reaches 0.
    #[inline(never)]
    pub fn ln(self) -> DdBall {
        let floor_m = down(down(self.hi - self.lo.abs()) - self.rad);
        if !(positive(self.hi) && positive(floor_m) && self.hi.is_finite()) {
            return DdBall::new(self.hi.ln(), 0.0, f64::INFINITY);
        }
        if self.hi == 1.0 && self.lo == 0.0 && self.rad == 0.0 {
            return DdBall::exact(0.0);
        }
        let y = self.hi.ln();
        let d = self.center() * (-DdBall::exact(y)).exp() - DdBall::exact(1.0);
        let reach = d.mag_upper();
        if reach > 0.5 || reach.is_nan() {
            return DdBall::from_ball(self.to_ball().ln());
        }
        let value = DdBall::exact(y) + d - d * d / DdBall::exact(2.0);
        let tail = mul_up(mul_up(reach, reach), reach);
        let spread = if self.rad == 0.0 {
            0.0
        } else {
            up(self.rad / floor_m)
        };
        value.widened(add_up(tail, spread))
    }

    /// atan x: y = libm's atan of the midpoint, u = (m − tan y)/(1 + m tan y),
    /// atan m = y + u + R, |R| ≤ |u|³/3; the input radius adds (|f′| ≤ 1).
    #[inline(never)]
    pub fn atan(self) -> DdBall {
        if self.hi == 0.0 && self.lo == 0.0 && self.rad == 0.0 {
            return DdBall::exact(0.0);
        }
        if !self.hi.is_finite() {
            return DdBall::from_ball(self.to_ball().atan2(Ball::exact(1.0)));
        }
        let m = self.center();
        let y = self.hi.atan();
        let (s, c) = DdBall::exact(y).sin_cos();
        let u = (m * c - s) / (c + m * s);
        let reach = u.mag_upper();
        if reach > 0.5 || reach.is_nan() {
            return DdBall::from_ball(self.to_ball().atan2(Ball::exact(1.0)));
        }
        let tail = up(mul_up(mul_up(reach, reach), reach) / 3.0);
        (DdBall::exact(y) + u).widened(add_up(tail, self.rad))
    }

    /// atan2(self, x) = arg(x + i·self); unbounded where the point's ball
    /// meets the branch cut (x ≤ 0, y = 0) or the origin, as [`Ball::atan2`].
    #[inline(never)]
    pub fn atan2(self, x: DdBall) -> DdBall {
        let y = self;
        let exact_zero = |b: &DdBall| b.hi == 0.0 && b.lo == 0.0 && b.rad == 0.0;
        if exact_zero(&y) && x.is_certainly_positive() {
            return DdBall::exact(0.0);
        }
        if x.is_certainly_positive() {
            return (y / x).atan();
        }
        let half_pi = DdBall::new(PI.0 / 2.0, PI.1 / 2.0, PI.2 / 2.0);
        if y.is_certainly_positive() {
            return half_pi - (x / y).atan();
        }
        if y.is_certainly_negative() {
            return -half_pi - (x / y).atan();
        }
        if x.is_certainly_negative() && exact_zero(&y) {
            return DdBall::pi();
        }
        DdBall::from_ball(y.to_ball().atan2(x.to_ball()))
    }

    /// xⁿ by repeated squaring.
    #[inline(never)]
    pub fn powi(self, n: i32) -> DdBall {
        if n < 0 {
            return self.powi(n.saturating_neg()).recip();
        }
        squarings(self, n as u32, DdBall::exact(1.0))
    }
}

impl From<f64> for DdBall {
    fn from(x: f64) -> DdBall {
        DdBall::exact(x)
    }
}

impl fmt::Display for DdBall {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({} + {:e}) ± {:.1e}", self.hi, self.lo, self.rad)
    }
}

impl PartialEq for DdBall {
    fn eq(&self, other: &DdBall) -> bool {
        self.hi == other.hi && self.lo == other.lo && self.rad == other.rad
    }
}

impl PartialOrd for DdBall {
    /// By midpoint (as [`Ball`]); `None` for equal midpoints with different
    /// radii.
    fn partial_cmp(&self, other: &DdBall) -> Option<std::cmp::Ordering> {
        match (self.hi, self.lo).partial_cmp(&(other.hi, other.lo)) {
            Some(std::cmp::Ordering::Equal) if self.rad != other.rad => None,
            o => o,
        }
    }
}

impl Neg for DdBall {
    type Output = DdBall;
    #[inline(never)]
    fn neg(self) -> DdBall {
        DdBall {
            hi: -self.hi,
            lo: -self.lo,
            rad: self.rad,
        }
    }
}

impl Add for DdBall {
    type Output = DdBall;
    /// (a + b) + (c + d) = s + e + t + f exactly (two TwoSums); e + t = g + h
    /// exactly; the two roundings of h + f and g + (h + f) are bounded.
    #[inline(never)]
    fn add(self, b: DdBall) -> DdBall {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (g, h) = two_sum(e, t);
        let hf = h + f;
        let w = g + hf;
        let own = add_up(sum_error(h, f, hf), sum_error(g, hf, w));
        DdBall::new(s, w, add_up(add_up(self.rad, b.rad), own))
    }
}

impl Sub for DdBall {
    type Output = DdBall;
    #[inline(never)]
    fn sub(self, b: DdBall) -> DdBall {
        self + (-b)
    }
}

impl Mul for DdBall {
    type Output = DdBall;
    /// (a + b)(c + d) = p + e + ad + bc + bd with p + e = ac exactly (FMA);
    /// ad, bc and their sums rounded (bounded), bd bounded by |b||d|.
    #[inline(never)]
    fn mul(self, o: DdBall) -> DdBall {
        let (a, b, c, d) = (self.hi, self.lo, o.hi, o.lo);
        let p = a * c;
        let e = a.mul_add(c, -p);
        // The residual is exact unless it underflows.
        let e_error = if a != 0.0 && c != 0.0 && p.abs() < 1e-290 {
            TINY
        } else {
            0.0
        };
        let ad = a * d;
        let bc = b * c;
        let cross = ad + bc;
        let w = e + cross;
        let own = [
            e_error,
            product_error(a, d, ad),
            product_error(b, c, bc),
            sum_error(ad, bc, cross),
            sum_error(e, cross, w),
            mul_up(b.abs(), d.abs()),
        ]
        .into_iter()
        .fold(0.0, add_up);
        let spread = if self.rad == 0.0 && o.rad == 0.0 {
            0.0
        } else {
            let ma = add_up(a.abs(), b.abs());
            let mb = add_up(c.abs(), d.abs());
            add_up(
                add_up(mul_up(ma, o.rad), mul_up(self.rad, mb)),
                mul_up(self.rad, o.rad),
            )
        };
        DdBall::new(p, w, add_up(own, spread))
    }
}

impl Div for DdBall {
    type Output = DdBall;
    /// q from two double divisions, checked by the exact midpoints' residual:
    /// |a/b − q| = |a − q b|/|b|; the radii add (r_a + |q| r_b)/(|b| − r_b).
    #[inline(never)]
    fn div(self, o: DdBall) -> DdBall {
        let floor = down(down(o.hi.abs() - o.lo.abs()) - o.rad);
        if !positive(floor) {
            return DdBall::new(self.hi / o.hi, 0.0, f64::INFINITY);
        }
        let (a, b) = (self.center(), o.center());
        let q1 = self.hi / o.hi;
        let r1 = a - DdBall::exact(q1) * b;
        let q = DdBall::new(q1, r1.hi / o.hi, 0.0);
        let residual = a - q * b;
        let floor_mid = down(o.hi.abs() - o.lo.abs());
        let own = if residual.hi == 0.0 && residual.lo == 0.0 && residual.rad == 0.0 {
            0.0
        } else {
            up(residual.mag_upper() / floor_mid)
        };
        let spread = if self.rad == 0.0 && o.rad == 0.0 {
            0.0
        } else {
            up(add_up(self.rad, mul_up(q.mag_upper(), o.rad)) / floor)
        };
        q.widened(add_up(own, spread))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;
    use num_rational::BigRational;

    fn exact(x: f64) -> BigRational {
        BigRational::from_float(x).unwrap()
    }

    fn int(n: i64) -> BigRational {
        BigRational::from_integer(BigInt::from(n))
    }

    fn midpoint(b: &DdBall) -> BigRational {
        exact(b.hi) + exact(b.lo)
    }

    /// Whether the exact rational `q` lies in `b`.
    fn holds(b: &DdBall, q: &BigRational) -> bool {
        let d = q - midpoint(b);
        let d = if d < int(0) { -d } else { d };
        d <= exact(b.rad)
    }

    /// The four operations at every corner of the operands' balls, against
    /// exact rationals; exact operands give radii below 16u² |result|.
    #[test]
    fn the_four_operations_enclose_the_exact_results() {
        let mut s = sailstab_testkit::Stream::new(20261222);
        for i in 0..3000i32 {
            let scale = 10f64.powi(i % 13 - 6);
            let a = s.signed() * scale;
            let b = s.signed() / scale + 1e-3;
            let (x0, y0) = (
                DdBall::new(a, a * U * s.signed(), 0.0),
                DdBall::new(b, b * U * s.signed(), 0.0),
            );
            let (ra, rb) = if i % 2 == 0 {
                (0.0, 0.0)
            } else {
                (1e-30 * a.abs(), 3e-31)
            };
            let (x, y) = (x0.widened(ra), y0.widened(rb));
            for (ea, eb) in [(-1, -1), (-1, 1), (1, -1), (1, 1), (0, 0)] {
                let qa = midpoint(&x) + exact(ra) * int(ea);
                let qb = midpoint(&y) + exact(rb) * int(eb);
                assert!(holds(&(x + y), &(&qa + &qb)), "{x} + {y}");
                assert!(holds(&(x - y), &(&qa - &qb)), "{x} - {y}");
                assert!(holds(&(x * y), &(&qa * &qb)), "{x} * {y}");
                assert!(holds(&(x / y), &(&qa / &qb)), "{x} / {y}");
            }
            if i % 2 == 0 {
                let tight = |r: DdBall, v: f64| r.rad <= 16.0 * U * U * v.abs().max(1e-300);
                assert!(tight(x * y, a * b), "{}", x * y);
                assert!(tight(x / y, a / b), "{}", x / y);
                assert!(tight(x + y, a.abs() + b.abs()), "{}", x + y);
            }
        }
    }

    /// Decimal numerals against their exact rationals.
    #[test]
    fn decimals_are_enclosed_exactly_enough() {
        for (text, digits, power) in [
            (
                "-0.00288892442487123476314253821143",
                -288892442487123476314253821143i128,
                -32,
            ),
            (
                "4.02448400888172126044934114159",
                402448400888172126044934114159,
                -29,
            ),
            ("1.5e-5", 15, -6),
            ("2.5E3", 25, 2),
            ("120", 12, 1),
        ] {
            let b = DdBall::from_decimal(text).unwrap();
            let q = if power < 0 {
                BigRational::new(BigInt::from(digits), BigInt::from(10).pow((-power) as u32))
            } else {
                BigRational::from_integer(BigInt::from(digits) * BigInt::from(10).pow(power as u32))
            };
            assert!(holds(&b, &q), "{text}: {b}");
            assert!(b.rad <= 1e-31 * b.hi.abs(), "{text}: {b}");
        }
        for bad in [
            "",
            ".",
            "1.2.3",
            "0x10",
            "1e",
            "--1",
            "1234567890123456789012345678901234",
        ] {
            assert!(DdBall::from_decimal(bad).is_none(), "{bad}");
        }
        assert_eq!(DdBall::from_decimal("-0.000").unwrap(), DdBall::exact(0.0));
    }

    /// Σ c_n xⁿ/n! in rationals, 60 terms (|x| ≤ 3: the rest < 1e-50).
    fn taylor(x: &BigRational, c: &dyn Fn(usize) -> Option<i64>) -> BigRational {
        let mut sum = int(0);
        let mut power = int(1);
        let mut factorial = int(1);
        for n in 0..60 {
            if n > 0 {
                power *= x;
                factorial *= int(n as i64);
            }
            if let Some(k) = c(n) {
                sum += int(k) * &power / &factorial;
            }
        }
        sum
    }

    fn sin_q(x: &BigRational) -> BigRational {
        taylor(x, &|n| {
            (n % 2 == 1).then_some(if n % 4 == 1 { 1 } else { -1 })
        })
    }

    fn cos_q(x: &BigRational) -> BigRational {
        taylor(x, &|n| {
            (n % 2 == 0).then_some(if n % 4 == 0 { 1 } else { -1 })
        })
    }

    fn ends(b: &DdBall) -> (BigRational, BigRational) {
        (midpoint(b) - exact(b.rad), midpoint(b) + exact(b.rad))
    }

    /// sin, cos, exp against rational Taylor sums; √, ln and atan by their
    /// inverses at the ball's ends (rational squares, exp and tan sums); π
    /// and ln 2 against 45 digits. Radii below 1e-30 of the values (exp 1e-29).
    #[test]
    fn functions_enclose_high_precision_values() {
        let pi: BigRational = "31415926535897932384626433832795028841971694"
            .parse::<BigInt>()
            .map(|n| BigRational::new(n, BigInt::from(10).pow(43)))
            .unwrap();
        assert!(holds(&DdBall::pi(), &pi));
        let ln2 = BigRational::new(
            "693147180559945309417232121458176568075500134"
                .parse()
                .unwrap(),
            BigInt::from(10).pow(45),
        );
        assert!(holds(&DdBall::new(LN2.0, LN2.1, LN2.2), &ln2));
        for x in [0.3, -0.7, 1e-5, 0.999, -0.123456789, 2.5, -2.9] {
            let q = exact(x);
            let (s, c) = DdBall::exact(x).sin_cos();
            assert!(
                holds(&s, &sin_q(&q)) && holds(&c, &cos_q(&q)),
                "{x}: {s} {c}"
            );
            assert!(s.rad < 1e-30 && c.rad < 1e-30, "{s} {c}");
            let e = DdBall::exact(x).exp();
            assert!(holds(&e, &taylor(&q, &|_| Some(1))), "{x}: {e}");
            assert!(e.rad < 1e-29 * e.hi, "{e}");
            let r = DdBall::exact(x.abs()).sqrt();
            let (lo, hi) = ends(&r);
            let q_abs = exact(x.abs());
            assert!(&lo * &lo <= q_abs && &hi * &hi >= q_abs, "{x}: {r}");
            assert!(r.rad < 1e-30, "{r}");
            let l = DdBall::exact(x.abs()).ln();
            let (lo, hi) = ends(&l);
            // e^v = (e^{v/16})¹⁶: |v/16| < 1 keeps the 60 terms exact enough.
            let exp_q = |v: &BigRational| taylor(&(v / int(16)), &|_| Some(1)).pow(16);
            assert!(exp_q(&lo) <= q_abs && exp_q(&hi) >= q_abs, "{x}: {l}");
            assert!(l.rad < 1e-30, "{l}");
            let a = DdBall::exact(x).atan();
            let (lo, hi) = ends(&a);
            let tan_q = |v: &BigRational| sin_q(v) / cos_q(v);
            assert!(tan_q(&lo) <= q && tan_q(&hi) >= q, "{x}: {a}");
            assert!(a.rad < 1e-30, "{a}");
        }
        // Beyond one period, and larger exponents through squaring.
        for x in [7.0, -12.5, 40.0] {
            let (s, c) = DdBall::exact(x).sin_cos();
            let (s2, c2) = (DdBall::exact(x / 4.0)).sin_cos();
            // sin x = 2 sin(x/2) cos(x/2), twice: a consistency check.
            let (s1, c1) = (DdBall::exact(2.0) * s2 * c2, c2 * c2 - s2 * s2);
            let s_x = DdBall::exact(2.0) * s1 * c1;
            assert!((s - s_x).mag_lower() == 0.0 && s.rad < 1e-29, "{s} {s_x}");
            assert!(c.rad < 1e-29, "{c}");
        }
        let e = DdBall::exact(30.0).exp();
        let e3 = DdBall::exact(10.0).exp().powi(3);
        assert!(
            (e - e3).mag_lower() == 0.0 && e.rad < 1e-29 * e.hi,
            "{e} {e3}"
        );
        // atan2 by quadrant: arg(−1 + i) = 3π/4.
        let a = DdBall::exact(1.0).atan2(DdBall::exact(-1.0));
        assert!(holds(&a, &(pi.clone() * int(3) / int(4))), "{a}");
        // The radius grows by |f′| times the input radius.
        let (s, _) = DdBall::new(0.5, 0.0, 1e-20).sin_cos();
        assert!(s.rad >= 0.5f64.cos() * 1e-20 && s.rad <= 1.1e-20);
        assert!(DdBall::new(-1.0, 0.0, 2.0).sqrt().rad.is_infinite());
        assert!(DdBall::new(0.0, 0.0, 1e-300).ln().rad.is_infinite());
        assert!((DdBall::exact(1.0) / DdBall::new(0.0, 0.0, 1e-3))
            .rad
            .is_infinite());
    }
}
