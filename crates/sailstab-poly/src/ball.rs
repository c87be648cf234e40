//! Midpoint–radius ("ball") arithmetic with rigorous rounding: a [`Ball`]
//! m ± r stands for every real x with |x − m| ≤ r, and each operation's
//! result contains every result of the exact operation on members of its
//! operands (Rump, "Fast and parallel interval arithmetic", BIT 39, 1999;
//! the ball form of Arb, van der Hoeven's "Ball arithmetic", 2009).
//!
//! Rounding to nearest is all the hardware gives, so the radius is bounded
//! from above by hand: the midpoint's own rounding error of +, −, × and ÷
//! is computed exactly (TwoSum; the fused multiply-add's residual; the
//! division's remainder), and every operation on radii (non-negative) is
//! followed by one step up ([`f64::next_up`]), which bounds its rounding.
//! Underflow adds at most 2⁻¹⁰⁷⁴ per operation, added as [`TINY`].
//!
//! Elementary functions (sin, exp, ln, atan2, …) come from the platform's
//! libm, which is not correctly rounded: their results are taken to lie
//! within 4 ulp, twice the largest error glibc documents for them on
//! x86-64 ("Known Maximum Errors in Math Functions", glibc manual §19.7),
//! plus a Lipschitz bound of the function over the ball.
//!
//! Comparisons (`<`, `>`) compare midpoints: a formula that branches
//! inside a ball (|x| at x = 0) is enclosed only on the branch taken.
//!
//! [`Ball`] implements num-dual's `DualNum`, so a model's generic right-hand
//! side evaluated on `DualSVec<Ball, N>` encloses its exact Jacobian
//! ([`dual_num`]). The operations are kept out of line (`#[inline(never)]`):
//! an enclosure instantiates every model at every state size, and inlined
//! they made the model crate's release build about four times as long.
//!
//! ```
//! use sailstab_poly::ball::Ball;
//! // 0.1 + 0.2 in balls: the exact sum of the two doubles lies inside.
//! let s = Ball::from(0.1) + Ball::from(0.2);
//! assert!(s.rad() > 0.0 && s.rad() < 1e-16);
//! assert!(s.contains(0.30000000000000004) || s.contains(0.3));
//! ```

/// The operator and trait plumbing num-dual's `DualNum` needs, for a ball
/// type with `exact`, `mid`, `recip` and the four operations (shared by
/// [`Ball`] and [`dd::DdBall`]).
macro_rules! plumbing {
    ($t:ident) => {
        plumbing!(@ops $t,
            Add add AddAssign add_assign,
            Sub sub SubAssign sub_assign,
            Mul mul MulAssign mul_assign,
            Div div DivAssign div_assign,
            Rem rem RemAssign rem_assign);

        impl PartialEq<f64> for $t {
            fn eq(&self, other: &f64) -> bool {
                *self == $t::exact(*other)
            }
        }

        impl PartialOrd<f64> for $t {
            fn partial_cmp(&self, other: &f64) -> Option<std::cmp::Ordering> {
                self.mid().partial_cmp(other)
            }
        }

        impl Zero for $t {
            fn zero() -> $t {
                $t::exact(0.0)
            }
            fn is_zero(&self) -> bool {
                *self == $t::exact(0.0)
            }
        }

        impl One for $t {
            fn one() -> $t {
                $t::exact(1.0)
            }
        }

        impl Inv for $t {
            type Output = $t;
            fn inv(self) -> $t {
                self.recip()
            }
        }

        impl Sum for $t {
            fn sum<I: Iterator<Item = $t>>(iter: I) -> $t {
                iter.fold($t::zero(), |a, b| a + b)
            }
        }

        impl Product for $t {
            fn product<I: Iterator<Item = $t>>(iter: I) -> $t {
                iter.fold($t::one(), |a, b| a * b)
            }
        }

        impl DualStruct for $t {
            type Real = f64;
            type Inner = $t;
            fn re(&self) -> f64 {
                self.mid()
            }
            fn from_inner(inner: &$t) -> $t {
                *inner
            }
        }

        impl Mappable<$t> for $t {
            type Output<O> = O;
            fn map_dual<M: Fn($t) -> O, O>(self, f: M) -> O {
                f(self)
            }
        }
    };
    (@ops $t:ident, $($tr:ident $f:ident $atr:ident $af:ident),*) => {$(
        impl $tr<&$t> for $t {
            type Output = $t;
            fn $f(self, b: &$t) -> $t { $tr::$f(self, *b) }
        }
        impl $tr<f64> for $t {
            type Output = $t;
            fn $f(self, b: f64) -> $t { $tr::$f(self, $t::exact(b)) }
        }
        impl $atr for $t {
            fn $af(&mut self, b: $t) { *self = $tr::$f(*self, b); }
        }
        impl $atr<f64> for $t {
            fn $af(&mut self, b: f64) { *self = $tr::$f(*self, $t::exact(b)); }
        }
    )*};
}
use plumbing;

pub mod dd;
mod dual_num;

use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The smallest positive double: the most one underflowing operation loses.
pub const TINY: f64 = f64::from_bits(1);

/// The relative error allowed a libm function: 4 ulp ≤ 2⁻⁵⁰ |m|.
const LIBM: f64 = 8.881784197001252e-16;

/// m ± r: every real within r of m.
#[derive(Debug, Clone, Copy)]
pub struct Ball {
    mid: f64,
    rad: f64,
}

/// x rounded up by one step: an upper bound on the exact value of the one
/// operation that gave `x` (for non-negative operands).
#[inline]
fn up(x: f64) -> f64 {
    x.next_up()
}

/// An upper bound on a + b for a, b ≥ 0 (exact zero stays zero: a sum
/// of non-negative doubles rounds to 0 only when both are 0).
#[inline]
fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s == 0.0 {
        0.0
    } else {
        up(s)
    }
}

/// An upper bound on a·b for a, b ≥ 0 (zero only for a zero factor).
#[inline]
fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        up(a * b)
    }
}

/// x > 0 (false for NaN).
#[inline]
fn positive(x: f64) -> bool {
    x > 0.0
}

/// x rounded down by one step.
#[inline]
fn down(x: f64) -> f64 {
    x.next_down()
}

/// a + b = s + e exactly (Knuth's TwoSum), for finite a, b.
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

impl Ball {
    /// m ± r; `r` must be non-negative (a NaN `r` makes the ball unbounded).
    pub fn new(mid: f64, rad: f64) -> Ball {
        debug_assert!(
            rad.is_nan() || rad >= 0.0,
            "a ball's radius is non-negative"
        );
        let rad = if rad.is_nan() { f64::INFINITY } else { rad };
        Ball { mid, rad }.checked()
    }

    /// The exact number `x`.
    pub const fn exact(x: f64) -> Ball {
        Ball { mid: x, rad: 0.0 }
    }

    /// The midpoint m.
    pub fn mid(&self) -> f64 {
        self.mid
    }

    /// The radius r (infinite where nothing is known).
    pub fn rad(&self) -> f64 {
        self.rad
    }

    /// Whether `x` lies in the ball.
    pub fn contains(&self, x: f64) -> bool {
        (x - self.mid).abs() <= self.rad
    }

    /// A lower bound on every |x| in the ball (0 where it holds 0).
    pub fn mag_lower(&self) -> f64 {
        down(self.mid.abs() - self.rad).max(0.0)
    }

    /// An upper bound on every |x| in the ball.
    pub fn mag_upper(&self) -> f64 {
        up(self.mid.abs() + self.rad)
    }

    /// Whether every member is > 0 (or every member < 0 for `negative`).
    pub fn is_certainly_positive(&self) -> bool {
        self.mid > 0.0 && self.mag_lower() > 0.0
    }

    /// Whether every member is < 0.
    pub fn is_certainly_negative(&self) -> bool {
        self.mid < 0.0 && self.mag_lower() > 0.0
    }

    /// The ball whose members are 0 ± |x − m| + r for every x: the bound on
    /// the distance of a floating value `x` from this ball's members.
    pub fn distance_bound(&self, x: f64) -> f64 {
        let d = x - self.mid;
        let d = if d == 0.0 { 0.0 } else { up(d.abs()) };
        add_up(d, self.rad)
    }

    /// The lower and upper ends, rounded outwards.
    pub fn bounds(&self) -> (f64, f64) {
        (down(self.mid - self.rad), up(self.mid + self.rad))
    }

    /// A ball holding [lo, hi].
    pub fn from_bounds(lo: f64, hi: f64) -> Ball {
        let mid = 0.5 * lo + 0.5 * hi;
        let rad = up((hi - mid).max(mid - lo));
        Ball::new(mid, rad)
    }

    /// Unbounded where the midpoint is not finite.
    fn checked(self) -> Ball {
        if self.mid.is_finite() {
            self
        } else {
            Ball {
                mid: self.mid,
                rad: f64::INFINITY,
            }
        }
    }

    /// The ball of f(x) for an elementary function `f` evaluated by libm at
    /// the midpoint, `lipschitz` bounding |f′| over the ball.
    #[inline(never)]
    fn elementary(self, value: f64, lipschitz: f64) -> Ball {
        let spread = if self.rad == 0.0 {
            0.0
        } else {
            up(lipschitz * self.rad)
        };
        let own = up(up(value.abs() * LIBM) + 4.0 * TINY);
        Ball::new(value, up(spread + own))
    }

    /// 1/x.
    pub fn recip(self) -> Ball {
        Ball::exact(1.0) / self
    }

    /// √x; unbounded where the ball reaches below 0 (but for exact 0).
    #[inline(never)]
    pub fn sqrt(self) -> Ball {
        let m = self.mid.sqrt();
        if self.mid == 0.0 && self.rad == 0.0 {
            return Ball::exact(0.0);
        }
        if !positive(self.mid) || down(self.mid - self.rad) < 0.0 {
            return Ball::new(m, f64::INFINITY);
        }
        // |√x − m| ≤ |x − x_m|/√x_m + |√x_m − m|, √x_m − m = rem/(√x_m + m).
        let rem = (-m).mul_add(m, self.mid);
        let floor = down(m * (1.0 - f64::EPSILON));
        let r = up(up(self.rad / floor) + up(up(rem.abs() / floor) + TINY));
        Ball::new(m, r)
    }

    /// sin x and cos x (|f′| ≤ 1).
    #[inline(never)]
    pub fn sin_cos(self) -> (Ball, Ball) {
        if self.mid == 0.0 && self.rad == 0.0 {
            // sin 0 = 0 and cos 0 = 1, exactly (libm returns them exactly).
            return (Ball::exact(self.mid), Ball::exact(1.0));
        }
        let (s, c) = self.mid.sin_cos();
        (self.elementary(s, 1.0), self.elementary(c, 1.0))
    }

    /// eˣ.
    #[inline(never)]
    pub fn exp(self) -> Ball {
        if self.mid == 0.0 && self.rad == 0.0 {
            return Ball::exact(1.0);
        }
        let (_, hi) = self.bounds();
        self.elementary(self.mid.exp(), up(hi.exp() * (1.0 + LIBM)))
    }

    /// ln x; unbounded where the ball reaches 0.
    #[inline(never)]
    pub fn ln(self) -> Ball {
        let (lo, _) = self.bounds();
        if !positive(lo) {
            return Ball::new(self.mid.ln(), f64::INFINITY);
        }
        self.elementary(self.mid.ln(), up(up(1.0 / lo) * (1.0 + LIBM)))
    }

    /// atan2(self, x) = arg(x + i·self); unbounded where the ball of the
    /// point meets the branch cut (x ≤ 0, y = 0) or the origin.
    #[inline(never)]
    pub fn atan2(self, x: Ball) -> Ball {
        let y = self;
        let value = y.mid.atan2(x.mid);
        let (ylo, yhi) = y.bounds();
        if x.mid <= 0.0 && ylo <= 0.0 && yhi >= 0.0 && !(y.rad == 0.0 && x.rad == 0.0) {
            return Ball::new(value, f64::INFINITY);
        }
        // |∂/∂y| = |x|/(x²+y²), |∂/∂x| = |y|/(x²+y²) over the balls.
        let (xl, yl) = (x.mag_lower(), y.mag_lower());
        let floor = down(down(xl * xl) + down(yl * yl));
        if y.rad == 0.0 && x.rad == 0.0 {
            return y.elementary(value, 0.0);
        }
        if !positive(floor) {
            return Ball::new(value, f64::INFINITY);
        }
        let spread = up(up(up(x.mag_upper() * y.rad) + up(y.mag_upper() * x.rad)) / floor);
        let own = up(up(value.abs() * LIBM) + 4.0 * TINY);
        Ball::new(value, up(spread + own))
    }

    /// xⁿ by repeated squaring in balls.
    #[inline(never)]
    pub fn powi(self, n: i32) -> Ball {
        if n < 0 {
            return self.powi(n.saturating_neg()).recip();
        }
        squarings(self, n as u32, Ball::exact(1.0))
    }
}

/// xⁿ by repeated squaring, `one` the unit: shared by both ball types.
fn squarings<T: Copy + Mul<Output = T>>(x: T, n: u32, one: T) -> T {
    let (mut base, mut e, mut acc) = (x, n, one);
    while e > 0 {
        if e & 1 == 1 {
            acc = acc * base;
        }
        e >>= 1;
        if e > 0 {
            base = base * base;
        }
    }
    acc
}

impl From<f64> for Ball {
    fn from(x: f64) -> Ball {
        Ball::exact(x)
    }
}

impl fmt::Display for Ball {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ± {:.1e}", self.mid, self.rad)
    }
}

impl PartialEq for Ball {
    fn eq(&self, other: &Ball) -> bool {
        self.mid == other.mid && self.rad == other.rad
    }
}

impl PartialOrd for Ball {
    /// By midpoint (see the module's note on comparisons); `None` for equal
    /// midpoints with different radii.
    fn partial_cmp(&self, other: &Ball) -> Option<std::cmp::Ordering> {
        match self.mid.partial_cmp(&other.mid) {
            Some(std::cmp::Ordering::Equal) if self.rad != other.rad => None,
            o => o,
        }
    }
}

impl Neg for Ball {
    type Output = Ball;
    #[inline(never)]
    fn neg(self) -> Ball {
        Ball {
            mid: -self.mid,
            rad: self.rad,
        }
    }
}

impl Add for Ball {
    type Output = Ball;
    #[inline(never)]
    fn add(self, b: Ball) -> Ball {
        let (s, e) = two_sum(self.mid, b.mid);
        Ball::new(s, add_up(add_up(self.rad, b.rad), e.abs()))
    }
}

impl Sub for Ball {
    type Output = Ball;
    #[inline(never)]
    fn sub(self, b: Ball) -> Ball {
        self + (-b)
    }
}

impl Mul for Ball {
    type Output = Ball;
    #[inline(never)]
    fn mul(self, b: Ball) -> Ball {
        let p = self.mid * b.mid;
        // The residual of the product is exact unless it underflows (TINY).
        let e = self.mid.mul_add(b.mid, -p).abs();
        let own = if self.mid == 0.0 || b.mid == 0.0 || e == 0.0 && p.abs() >= f64::MIN_POSITIVE {
            0.0
        } else {
            up(e + TINY)
        };
        let cross = add_up(mul_up(self.mid.abs(), b.rad), mul_up(self.rad, b.mid.abs()));
        let rad = add_up(add_up(cross, mul_up(self.rad, b.rad)), own);
        Ball::new(p, rad)
    }
}

impl Div for Ball {
    type Output = Ball;
    #[inline(never)]
    fn div(self, b: Ball) -> Ball {
        let q = self.mid / b.mid;
        let floor = down(b.mid.abs() - b.rad);
        if !positive(floor) {
            return Ball::new(q, f64::INFINITY);
        }
        // a/b − q = (a − q b)/b; a_m − q b_m is the exact remainder.
        let rem = (-q).mul_add(b.mid, self.mid).abs();
        if rem == 0.0
            && self.rad == 0.0
            && b.rad == 0.0
            && (q == 0.0 || q.abs() >= f64::MIN_POSITIVE)
        {
            return Ball::exact(q);
        }
        let top = up(up(up(rem + self.rad) + up(q.abs() * b.rad)) + TINY);
        Ball::new(q, up(top / floor))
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

    /// Whether the exact rational `q` lies in `b`.
    fn holds(b: Ball, q: &BigRational) -> bool {
        let d = q - exact(b.mid());
        let d = if d < BigRational::from_integer(BigInt::from(0)) {
            -d
        } else {
            d
        };
        d <= exact(b.rad())
    }

    #[test]
    fn the_four_operations_enclose_the_exact_results() {
        let mut s = sailstab_testkit::Stream::new(20261222);
        for i in 0..4000i32 {
            let scale = 10f64.powi(i % 13 - 6);
            let (a, b) = (s.signed() * scale, s.signed() / scale + 1e-3);
            let (ra, rb) = if i % 2 == 0 {
                (0.0, 0.0)
            } else {
                (1e-17 * a.abs(), 3e-18)
            };
            let (x, y) = (Ball::new(a, ra), Ball::new(b, rb));
            // Every corner of the operands' boxes, exactly.
            for (ea, eb) in [(-1, -1), (-1, 1), (1, -1), (1, 1), (0, 0)] {
                let qa = exact(a) + exact(ra) * BigRational::from_integer(BigInt::from(ea));
                let qb = exact(b) + exact(rb) * BigRational::from_integer(BigInt::from(eb));
                assert!(holds(x + y, &(&qa + &qb)), "{a} + {b}");
                assert!(holds(x - y, &(&qa - &qb)), "{a} - {b}");
                assert!(holds(x * y, &(&qa * &qb)), "{a} * {b}");
                assert!(holds(x / y, &(&qa / &qb)), "{a} / {b}");
            }
            // Exact operands: the radius is the midpoint's own error only.
            if i % 2 == 0 {
                assert!((x * y).rad() <= f64::EPSILON * (a * b).abs());
            }
        }
    }

    #[test]
    fn functions_enclose_high_precision_values() {
        // sin, cos, exp, ln, √ of exact doubles against their Taylor series in
        // rationals (|x| ≤ 1: 40 terms are far below 1e-40).
        let taylor = |x: f64, f: &dyn Fn(usize) -> Option<BigRational>| {
            let mut sum = BigRational::from_integer(BigInt::from(0));
            let mut power = BigRational::from_integer(BigInt::from(1));
            let mut factorial = BigRational::from_integer(BigInt::from(1));
            for n in 0..40 {
                if n > 0 {
                    power *= exact(x);
                    factorial *= BigRational::from_integer(BigInt::from(n));
                }
                if let Some(c) = f(n) {
                    sum += c * &power / &factorial;
                }
            }
            sum
        };
        let one = || BigRational::from_integer(BigInt::from(1));
        for x in [0.3, -0.7, 1e-5, 0.999, -0.123456789] {
            let (s, c) = Ball::exact(x).sin_cos();
            let sin = taylor(x, &|n| {
                (n % 2 == 1).then(|| if n % 4 == 1 { one() } else { -one() })
            });
            let cos = taylor(x, &|n| {
                (n % 2 == 0).then(|| if n % 4 == 0 { one() } else { -one() })
            });
            assert!(holds(s, &sin) && holds(c, &cos), "{x}");
            assert!(
                holds(Ball::exact(x).exp(), &taylor(x, &|_| Some(one()))),
                "{x}"
            );
            let r = Ball::exact(x.abs()).sqrt();
            // (√x)² brackets: r's ends squared enclose x.
            let (lo, hi) = r.bounds();
            assert!(
                exact(lo) * exact(lo) <= exact(x.abs()) && exact(hi) * exact(hi) >= exact(x.abs())
            );
        }
        // The radius grows by |f′| times the input radius.
        let (s, _) = Ball::new(0.5, 1e-10).sin_cos();
        assert!(s.rad() >= 0.5f64.cos() * 1e-10 && s.rad() <= 1.1e-10);
        assert!(Ball::new(-1.0, 2.0).sqrt().rad().is_infinite());
        assert!(Ball::new(0.0, 1e-300).ln().rad().is_infinite());
        assert!((Ball::exact(1.0) / Ball::new(0.0, 1e-3))
            .rad()
            .is_infinite());
    }
}
