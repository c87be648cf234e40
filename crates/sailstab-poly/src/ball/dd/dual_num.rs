//! num-dual's `DualNum` for [`DdBall`]: square root, exponential,
//! logarithm, sine, cosine and arctangent at double-double precision
//! (the parent module), the functions built from them by composition, and
//! the rest through [`Ball`] (rigorous, at double precision).

use super::{DdBall, U};
use crate::ball::{up, Ball, TINY};
use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
use std::iter::{Product, Sum};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Rem, RemAssign, Sub, SubAssign};

impl Rem for DdBall {
    type Output = DdBall;
    /// a − q b with q = trunc(a/b) where the quotient's ball lies between
    /// two integers; unbounded where it reaches one.
    fn rem(self, b: DdBall) -> DdBall {
        let (lo, hi) = (self / b).to_ball().bounds();
        let q = (self / b).mid().trunc();
        if !(lo.trunc() == q && hi.trunc() == q) {
            return DdBall::new(self.mid() % b.mid(), 0.0, f64::INFINITY);
        }
        self - DdBall::exact(q) * b
    }
}

crate::ball::plumbing!(DdBall);

impl Num for DdBall {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    /// The parsed double, with half an ulp for its rounding.
    fn from_str_radix(s: &str, radix: u32) -> Result<DdBall, Self::FromStrRadixErr> {
        let x = <f64 as Num>::from_str_radix(s, radix)?;
        Ok(DdBall::new(x, 0.0, up(x.abs() * U) + TINY))
    }
}

impl Signed for DdBall {
    fn abs(&self) -> DdBall {
        if self.is_certainly_positive() || self.hi == 0.0 && self.lo == 0.0 && self.rad == 0.0 {
            *self
        } else if self.is_certainly_negative() {
            -*self
        } else {
            // [0, max |x|].
            let top = self.mag_upper();
            DdBall::new(0.5 * top, 0.0, 0.5 * top)
        }
    }
    fn abs_sub(&self, other: &DdBall) -> DdBall {
        if self.mid() > other.mid() {
            *self - *other
        } else {
            DdBall::zero()
        }
    }
    fn signum(&self) -> DdBall {
        DdBall::exact(self.hi.signum())
    }
    fn is_positive(&self) -> bool {
        self.hi > 0.0
    }
    fn is_negative(&self) -> bool {
        self.hi < 0.0
    }
}

impl FromPrimitive for DdBall {
    /// Exact: n = h + l with h = n rounded and l = n − h (both doubles).
    fn from_i64(n: i64) -> Option<DdBall> {
        let h = n as f64;
        let l = (i128::from(n) - h as i128) as f64;
        Some(DdBall::new(h, l, 0.0))
    }
    fn from_u64(n: u64) -> Option<DdBall> {
        let h = n as f64;
        let l = (i128::from(n) - h as i128) as f64;
        Some(DdBall::new(h, l, 0.0))
    }
    fn from_f64(x: f64) -> Option<DdBall> {
        Some(DdBall::exact(x))
    }
}

/// A function evaluated through [`Ball`].
fn via_ball(x: &DdBall, f: impl Fn(Ball) -> Ball) -> DdBall {
    DdBall::from_ball(f(x.to_ball()))
}

/// ln 2 as a ball.
fn ln2() -> DdBall {
    DdBall::exact(2.0).ln()
}

impl DualNum for DdBall {
    type Primitive = f64;
    const NDERIV: usize = 0;
    type InnerDual = DdBall;

    fn from_re(re: DdBall) -> DdBall {
        re
    }
    fn scale(self, factor: &DdBall) -> DdBall {
        self * *factor
    }
    fn recip(&self) -> DdBall {
        DdBall::recip(*self)
    }
    fn powi(&self, n: i32) -> DdBall {
        DdBall::powi(*self, n)
    }
    /// Integer exponents by [`DdBall::powi`], others as exp(n ln x).
    fn powf(&self, n: f64) -> DdBall {
        if n.fract() == 0.0 && n.abs() <= f64::from(i32::MAX) {
            DdBall::powi(*self, n as i32)
        } else {
            (self.ln() * DdBall::exact(n)).exp()
        }
    }
    fn sqrt(&self) -> DdBall {
        DdBall::sqrt(*self)
    }
    fn cbrt(&self) -> DdBall {
        via_ball(self, |b| DualNum::cbrt(&b))
    }
    fn exp(&self) -> DdBall {
        DdBall::exp(*self)
    }
    fn exp2(&self) -> DdBall {
        (*self * ln2()).exp()
    }
    fn exp_m1(&self) -> DdBall {
        via_ball(self, |b| DualNum::exp_m1(&b))
    }
    fn ln(&self) -> DdBall {
        DdBall::ln(*self)
    }
    fn log(&self, base: f64) -> DdBall {
        self.ln() / DdBall::exact(base).ln()
    }
    fn log2(&self) -> DdBall {
        self.ln() / ln2()
    }
    fn log10(&self) -> DdBall {
        self.ln() / DdBall::exact(10.0).ln()
    }
    fn ln_1p(&self) -> DdBall {
        via_ball(self, |b| DualNum::ln_1p(&b))
    }
    fn sin(&self) -> DdBall {
        self.sin_cos().0
    }
    fn cos(&self) -> DdBall {
        self.sin_cos().1
    }
    fn tan(&self) -> DdBall {
        let (s, c) = DdBall::sin_cos(*self);
        s / c
    }
    fn sin_cos(&self) -> (DdBall, DdBall) {
        DdBall::sin_cos(*self)
    }
    /// atan2(x, √(1 − x²)).
    fn asin(&self) -> DdBall {
        let c = (DdBall::one() - *self * *self).sqrt();
        self.atan2(c)
    }
    /// atan2(√(1 − x²), x).
    fn acos(&self) -> DdBall {
        let s = (DdBall::one() - *self * *self).sqrt();
        s.atan2(*self)
    }
    fn atan(&self) -> DdBall {
        DdBall::atan(*self)
    }
    fn atan2(&self, other: DdBall) -> DdBall {
        DdBall::atan2(*self, other)
    }
    fn sinh(&self) -> DdBall {
        let e = self.exp();
        (e - e.recip()) / DdBall::exact(2.0)
    }
    fn cosh(&self) -> DdBall {
        let e = self.exp();
        (e + e.recip()) / DdBall::exact(2.0)
    }
    fn tanh(&self) -> DdBall {
        via_ball(self, |b| DualNum::tanh(&b))
    }
    fn asinh(&self) -> DdBall {
        via_ball(self, |b| DualNum::asinh(&b))
    }
    fn acosh(&self) -> DdBall {
        via_ball(self, |b| DualNum::acosh(&b))
    }
    fn atanh(&self) -> DdBall {
        via_ball(self, |b| DualNum::atanh(&b))
    }
    fn sph_j0(&self) -> DdBall {
        via_ball(self, |b| DualNum::sph_j0(&b))
    }
    fn sph_j1(&self) -> DdBall {
        via_ball(self, |b| DualNum::sph_j1(&b))
    }
    fn sph_j2(&self) -> DdBall {
        via_ball(self, |b| DualNum::sph_j2(&b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use num_dual::{jacobian, DualSVec};

    /// A Jacobian through num-dual in double-double balls encloses the one
    /// in double balls, with radii below 1e-13 of theirs.
    #[test]
    fn a_jacobian_in_double_double_balls_holds_the_ball_jacobian() {
        fn f<D: DualNum<Primitive = f64> + Copy>(v: [D; 2]) -> [D; 2] {
            let [x, y] = v;
            let (s, c) = y.sin_cos();
            [
                x * x * s + (x * 0.5).exp(),
                (x * c).atan2(y + 2.0) / (x + 3.0).sqrt() + (x * x + 1.0).ln(),
            ]
        }
        let gb = |v: SVector<DualSVec<Ball, 2>, 2>| SVector::from(f([v[0], v[1]]));
        let gd = |v: SVector<DualSVec<DdBall, 2>, 2>| SVector::from(f([v[0], v[1]]));
        let (_, jb) = jacobian(gb, &SVector::from([Ball::exact(0.3), Ball::exact(-0.4)]));
        let (_, jd) = jacobian(
            gd,
            &SVector::from([DdBall::exact(0.3), DdBall::exact(-0.4)]),
        );
        for r in 0..2 {
            for c in 0..2 {
                let (b, d) = (jb[(r, c)], jd[(r, c)]);
                assert!(d.rad() < 1e-13 * b.rad().max(1e-16), "{d} vs {b}");
                let meet = (DdBall::from_ball(b) - d).mag_lower();
                assert_eq!(meet, 0.0, "{d} outside {b}");
            }
        }
    }
}
