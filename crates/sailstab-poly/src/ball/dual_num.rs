//! num-dual's `DualNum` for [`Ball`]: the operator and trait plumbing a
//! generic model needs, each function enclosed as in the parent module
//! (a composition of enclosed operations, or libm with a Lipschitz bound).

use super::{down, positive, up, Ball, LIBM, TINY};
use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
use std::iter::{Product, Sum};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Rem, RemAssign, Sub, SubAssign};

impl Rem for Ball {
    type Output = Ball;
    /// a − q b with q = trunc(a/b) where the quotient's ball lies between
    /// two integers; unbounded where it reaches one.
    fn rem(self, b: Ball) -> Ball {
        let quotient = self / b;
        let (lo, hi) = quotient.bounds();
        let q = quotient.mid().trunc();
        let same = lo.trunc() == q && hi.trunc() == q;
        if !same {
            return Ball::new(self.mid() % b.mid(), f64::INFINITY);
        }
        self - Ball::exact(q) * b
    }
}

super::plumbing!(Ball);

impl Num for Ball {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    /// The parsed double, with half an ulp for its rounding.
    fn from_str_radix(s: &str, radix: u32) -> Result<Ball, Self::FromStrRadixErr> {
        let x = <f64 as Num>::from_str_radix(s, radix)?;
        Ok(Ball::new(x, up(x.abs() * f64::EPSILON) + TINY))
    }
}

impl Signed for Ball {
    fn abs(&self) -> Ball {
        if self.mid.abs() > self.rad {
            Ball::new(self.mid.abs(), self.rad)
        } else {
            // [0, |m| + r].
            let top = up(self.mid.abs() + self.rad);
            Ball::new(0.5 * top, 0.5 * top)
        }
    }
    fn abs_sub(&self, other: &Ball) -> Ball {
        if self.mid > other.mid {
            *self - *other
        } else {
            Ball::zero()
        }
    }
    fn signum(&self) -> Ball {
        Ball::exact(self.mid.signum())
    }
    fn is_positive(&self) -> bool {
        self.mid > 0.0
    }
    fn is_negative(&self) -> bool {
        self.mid < 0.0
    }
}

/// An integer as a ball: exact where the double holds it.
fn integer(n: f64, exact: bool) -> Ball {
    if exact {
        Ball::exact(n)
    } else {
        Ball::new(n, up(n.abs() * f64::EPSILON))
    }
}

impl FromPrimitive for Ball {
    fn from_i64(n: i64) -> Option<Ball> {
        let x = n as f64;
        Some(integer(x, x as i64 == n && x < 2f64.powi(63)))
    }
    fn from_u64(n: u64) -> Option<Ball> {
        let x = n as f64;
        Some(integer(x, x as u64 == n && x < 2f64.powi(64)))
    }
    fn from_f64(x: f64) -> Option<Ball> {
        Some(Ball::exact(x))
    }
}

/// The larger of |lo| and |hi|: max |x| over the ball.
fn reach(x: &Ball) -> f64 {
    x.mag_upper()
}

impl DualNum for Ball {
    type Primitive = f64;
    const NDERIV: usize = 0;
    type InnerDual = Ball;

    fn from_re(re: Ball) -> Ball {
        re
    }
    fn scale(self, factor: &Ball) -> Ball {
        self * *factor
    }
    fn recip(&self) -> Ball {
        Ball::recip(*self)
    }
    fn powi(&self, n: i32) -> Ball {
        Ball::powi(*self, n)
    }
    /// Integer exponents by [`Ball::powi`], others as exp(n ln x).
    fn powf(&self, n: f64) -> Ball {
        if n.fract() == 0.0 && n.abs() <= f64::from(i32::MAX) {
            Ball::powi(*self, n as i32)
        } else {
            (self.ln() * Ball::exact(n)).exp()
        }
    }
    fn sqrt(&self) -> Ball {
        Ball::sqrt(*self)
    }
    /// |f′| = 1/(3 x^{2/3}) ≤ 1/(3 lo^{2/3}); unbounded where the ball holds 0.
    fn cbrt(&self) -> Ball {
        let value = self.mid.cbrt();
        if self.rad == 0.0 {
            return self.elementary(value, 0.0);
        }
        let lo = self.mag_lower();
        if !positive(lo) {
            return Ball::new(value, f64::INFINITY);
        }
        let floor = down(down(lo.cbrt() * (1.0 - LIBM)).powi(2) * 3.0 * (1.0 - LIBM));
        self.elementary(value, up(1.0 / floor))
    }
    fn exp(&self) -> Ball {
        Ball::exp(*self)
    }
    fn exp2(&self) -> Ball {
        (*self * ln2()).exp()
    }
    fn exp_m1(&self) -> Ball {
        let (_, hi) = self.bounds();
        self.elementary(self.mid.exp_m1(), up(hi.exp() * (1.0 + LIBM)))
    }
    fn ln(&self) -> Ball {
        Ball::ln(*self)
    }
    fn log(&self, base: f64) -> Ball {
        self.ln() / Ball::exact(base).ln()
    }
    fn log2(&self) -> Ball {
        self.ln() / ln2()
    }
    fn log10(&self) -> Ball {
        self.ln() / Ball::exact(10.0).ln()
    }
    fn ln_1p(&self) -> Ball {
        let (lo, _) = self.bounds();
        let floor = down(1.0 + lo);
        if !positive(floor) {
            return Ball::new(self.mid.ln_1p(), f64::INFINITY);
        }
        self.elementary(self.mid.ln_1p(), up(up(1.0 / floor) * (1.0 + LIBM)))
    }
    fn sin(&self) -> Ball {
        self.sin_cos().0
    }
    fn cos(&self) -> Ball {
        self.sin_cos().1
    }
    fn tan(&self) -> Ball {
        let (s, c) = Ball::sin_cos(*self);
        s / c
    }
    fn sin_cos(&self) -> (Ball, Ball) {
        Ball::sin_cos(*self)
    }
    /// |f′| = 1/√(1 − x²) over the ball; unbounded where it reaches ±1.
    fn asin(&self) -> Ball {
        self.elementary(self.mid.asin(), arc_lipschitz(self))
    }
    fn acos(&self) -> Ball {
        self.elementary(self.mid.acos(), arc_lipschitz(self))
    }
    fn atan(&self) -> Ball {
        self.elementary(self.mid.atan(), 1.0)
    }
    fn atan2(&self, other: Ball) -> Ball {
        Ball::atan2(*self, other)
    }
    fn sinh(&self) -> Ball {
        self.elementary(self.mid.sinh(), up(reach(self).cosh() * (1.0 + LIBM)))
    }
    fn cosh(&self) -> Ball {
        self.elementary(self.mid.cosh(), up(reach(self).cosh() * (1.0 + LIBM)))
    }
    fn tanh(&self) -> Ball {
        self.elementary(self.mid.tanh(), 1.0)
    }
    fn asinh(&self) -> Ball {
        self.elementary(self.mid.asinh(), 1.0)
    }
    /// |f′| = 1/√(x² − 1); unbounded where the ball reaches 1.
    fn acosh(&self) -> Ball {
        let (lo, _) = self.bounds();
        let t = down(down(lo * lo) - 1.0);
        let value = self.mid.acosh();
        if !(lo > 1.0 && t > 0.0) {
            let lipschitz = if self.rad == 0.0 { 0.0 } else { f64::INFINITY };
            return self.elementary(value, lipschitz);
        }
        self.elementary(value, up(1.0 / down(t.sqrt() * (1.0 - LIBM))))
    }
    /// |f′| = 1/(1 − x²); unbounded where the ball reaches ±1.
    fn atanh(&self) -> Ball {
        let m = reach(self);
        let t = down(1.0 - up(m * m));
        if !positive(t) {
            return Ball::new(self.mid.atanh(), f64::INFINITY);
        }
        self.elementary(self.mid.atanh(), up(1.0 / t))
    }
    fn sph_j0(&self) -> Ball {
        if self.mag_upper() < 1e-3 {
            // 1 − x²/6 + R, |R| ≤ x⁴/120.
            let x2 = *self * *self;
            let tail = up(up(x2.mag_upper() * x2.mag_upper()) / 120.0);
            let v = Ball::one() - x2 / Ball::exact(6.0);
            Ball::new(v.mid, up(v.rad + tail))
        } else {
            self.sin() / *self
        }
    }
    fn sph_j1(&self) -> Ball {
        if self.mag_upper() < 1e-3 {
            // x/3 − x³/30 + R, |R| ≤ |x|⁵/840.
            let x = *self;
            let x3 = x * x * x;
            let tail = up(x.mag_upper().powi(5) / 800.0);
            let v = x / Ball::exact(3.0) - x3 / Ball::exact(30.0);
            Ball::new(v.mid, up(v.rad + tail))
        } else {
            let (s, c) = Ball::sin_cos(*self);
            let r = self.recip();
            (s * r - c) * r
        }
    }
    fn sph_j2(&self) -> Ball {
        if self.mag_upper() < 1e-3 {
            // x²/15 − x⁴/210 + R, |R| ≤ x⁶/7560.
            let x2 = *self * *self;
            let tail = up(x2.mag_upper().powi(3) / 7000.0);
            let v = x2 / Ball::exact(15.0) - x2 * x2 / Ball::exact(210.0);
            Ball::new(v.mid, up(v.rad + tail))
        } else {
            let (s, c) = Ball::sin_cos(*self);
            let x2 = *self * *self;
            ((Ball::exact(3.0) - x2) * s - Ball::exact(3.0) * *self * c) / (*self * x2)
        }
    }
}

/// ln 2 as a ball.
fn ln2() -> Ball {
    Ball::exact(2.0).ln()
}

/// max 1/√(1 − x²) over the ball, or ∞ where it reaches ±1.
fn arc_lipschitz(x: &Ball) -> f64 {
    if x.rad == 0.0 {
        return 0.0;
    }
    let m = reach(x);
    let t = down(1.0 - up(m * m));
    if !positive(t) {
        return f64::INFINITY;
    }
    up(1.0 / down(t.sqrt() * (1.0 - LIBM)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use num_dual::{jacobian, DualSVec};

    /// A Jacobian through num-dual in balls encloses the f64 one, with radii
    /// at rounding level.
    #[test]
    fn a_jacobian_in_balls_holds_the_f64_jacobian() {
        fn f<D: DualNum<Primitive = f64> + Copy>(v: [D; 2]) -> [D; 2] {
            let [x, y] = v;
            let (s, c) = y.sin_cos();
            [
                x * x * s + (x * 0.5).exp(),
                (x * c).atan2(y + 2.0) / (x + 3.0).sqrt(),
            ]
        }
        let g64 = |v: SVector<DualSVec<f64, 2>, 2>| SVector::from(f([v[0], v[1]]));
        let gb = |v: SVector<DualSVec<Ball, 2>, 2>| SVector::from(f([v[0], v[1]]));
        let (_, j64) = jacobian(g64, &SVector::from([0.3, -0.4]));
        let (_, jb) = jacobian(gb, &SVector::from([Ball::exact(0.3), Ball::exact(-0.4)]));
        for r in 0..2 {
            for c in 0..2 {
                let b = jb[(r, c)];
                assert!(b.rad() < 1e-14, "{b}");
                assert!(
                    (b.mid() - j64[(r, c)]).abs() <= b.rad() + 1e-16,
                    "{b} vs {}",
                    j64[(r, c)]
                );
            }
        }
    }
}
