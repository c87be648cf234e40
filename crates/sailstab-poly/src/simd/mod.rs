//! The SIMD layer every fast kernel goes through: the one degree cap
//! [`MAX_DEGREE`] of the lane forms, rows of [`WIDTH`] polynomials
//! ([`Batch`], one polynomial per lane), and blocks of [`LANES`] complex
//! points of one polynomial ([`Blocks`]), shared by Aberth's iteration
//! ([`crate::roots::aberth`]), the inclusion radii
//! ([`crate::roots::inclusion`]) and the Routh tables
//! ([`crate::verdict::routh`]). Every function here is written for one lane and
//! `#[inline(always)]`, so that it is vectorised across the block inside the
//! caller's `pulp` dispatch (one AVX-512 register, or two AVX2 registers,
//! per block). No reassociation, and no fused multiply–adds except in
//! [`horner_fused`] (Aberth's iteration): each lane computes the same bits on
//! every instruction set, and [`horner_value`] (the radii's evaluation) the
//! bits of the scalar code.

use num_complex::Complex64;

mod batch;
pub use batch::Batch;

/// Largest degree a batch holds.
pub const MAX_DEGREE: usize = 32;

/// Polynomials per row: two AVX-512 registers (four AVX2) per operation.
pub const WIDTH: usize = 16;

/// One value per polynomial of a batch.
pub type Row = [f64; WIDTH];
/// One flag per polynomial of a batch (all bits set for true).
pub type RowMask = [u64; WIDTH];

/// Per-root values of one polynomial, on the stack up to degree 8.
pub type Points<T> = smallvec::SmallVec<[T; 8]>;

/// Points per block.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lane = [f64; LANES];
/// One flag per lane, all bits set for true (the form a vector comparison
/// produces, so that flags stay in vector registers).
pub type Mask = [u64; LANES];

/// A lane flag: all bits set for true, none for false.
#[inline(always)]
pub fn flag(c: bool) -> u64 {
    u64::from(c).wrapping_neg()
}

/// `a` where the flag is set, `b` elsewhere (a blend).
#[inline(always)]
pub fn select(m: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// Whether every flag of the block is set.
#[inline(always)]
pub fn all<const W: usize>(m: &[u64; W]) -> bool {
    m.iter().fold(u64::MAX, |acc, &x| acc & x) != 0
}

/// Whether any flag of the block is set.
#[inline(always)]
pub fn any<const W: usize>(m: &[u64; W]) -> bool {
    m.iter().fold(0, |acc, &x| acc | x) != 0
}

/// Most blocks: degrees above `MAX_BLOCKS · LANES` = [`MAX_DEGREE`] use the
/// scalar forms.
pub const MAX_BLOCKS: usize = MAX_DEGREE / LANES;
const _: () = assert!(MAX_BLOCKS * LANES == MAX_DEGREE);

/// Points in blocks of real and imaginary parts, on the stack; the unused
/// lanes hold 0.
pub struct Blocks {
    pub re: [Lane; MAX_BLOCKS],
    pub im: [Lane; MAX_BLOCKS],
    /// Blocks in use.
    pub count: usize,
}

impl Blocks {
    /// The points `z` (at most `MAX_BLOCKS · LANES` of them) in blocks.
    #[inline(always)]
    pub fn new(z: &[Complex64]) -> Blocks {
        let mut blocks = Blocks {
            re: [[0.0; LANES]; MAX_BLOCKS],
            im: [[0.0; LANES]; MAX_BLOCKS],
            count: z.len().div_ceil(LANES).min(MAX_BLOCKS),
        };
        for (k, zk) in z.iter().enumerate().take(MAX_BLOCKS * LANES) {
            blocks.re[k / LANES][k % LANES] = zk.re;
            blocks.im[k / LANES][k % LANES] = zk.im;
        }
        blocks
    }

    /// Point k.
    #[inline(always)]
    pub fn get(&self, k: usize) -> (f64, f64) {
        (self.re[k / LANES][k % LANES], self.im[k / LANES][k % LANES])
    }
}

/// p(z), p′(z) (complex Horner) and the bound sums Σ|a_i||z|^{n−i}, lane
/// by lane.
pub struct Horner<const W: usize = LANES> {
    pub pr: [f64; W],
    pub pi: [f64; W],
    pub dr: [f64; W],
    pub di: [f64; W],
    pub bound: [f64; W],
}

/// A coefficient as the lanes see it: one number for every lane (one
/// polynomial at points in lanes), or one per lane (a polynomial per lane).
pub trait Coefficient: Copy {
    fn lane(&self, l: usize) -> f64;
}

impl Coefficient for f64 {
    #[inline(always)]
    fn lane(&self, _: usize) -> f64 {
        *self
    }
}

impl<const W: usize> Coefficient for [f64; W] {
    #[inline(always)]
    fn lane(&self, l: usize) -> f64 {
        self[l]
    }
}

/// Horner's recurrence before its first step (p = a₀, p′ = 0, the bound
/// sum |a₀|), and |z| by lane as `modulus` computes it.
#[inline(always)]
fn horner_start<const W: usize, C: Coefficient>(
    a0: &C,
    zr: &[f64; W],
    zi: &[f64; W],
    modulus: impl Fn(f64, f64) -> f64,
) -> (Horner<W>, [f64; W]) {
    let h = Horner {
        pr: std::array::from_fn(|l| a0.lane(l)),
        pi: [0.0; W],
        dr: [0.0; W],
        di: [0.0; W],
        bound: std::array::from_fn(|l| a0.lane(l).abs()),
    };
    (h, std::array::from_fn(|l| modulus(zr[l], zi[l])))
}

/// [`Horner`] without the derivative (`dr`, `di` stay 0) for the
/// descending coefficients `a` at the points (zr, zi): p(z) and the bound
/// sums, unfused, bit for bit [`crate::poly::Poly::eval_with_bound`]'s
/// (the radii's evaluation).
#[inline(always)]
pub fn horner_value<const W: usize, C: Coefficient>(
    a: &[C],
    zr: &[f64; W],
    zi: &[f64; W],
) -> Horner<W> {
    let (mut h, r) = horner_start(&a[0], zr, zi, |x, y| (x * x + y * y).sqrt());
    for c in &a[1..] {
        for l in 0..W {
            let (x, y) = (zr[l], zi[l]);
            let (pr, pi) = (h.pr[l], h.pi[l]);
            h.pr[l] = pr * x - pi * y + c.lane(l);
            h.pi[l] = pr * y + pi * x;
            h.bound[l] = h.bound[l] * r[l] + c.lane(l).abs();
        }
    }
    h
}

/// [`Horner`] (p, p′ and the bound sums) for Aberth's iteration, with
/// fused multiply–adds (`f64::mul_add`, one rounding each): about half the
/// operations of an unfused Horner step. Every lane still computes the same
/// bits on every instruction set (a fused multiply–add is exactly
/// specified; without FMA hardware it is a slower library call), but not
/// the bits of [`crate::poly::Poly::eval_all`]. The stopping test's error bound
/// ([`crate::poly::gamma`]`(4n + 4)` times the bound sum) covers it: a
/// fused step rounds at most as often as the unfused one.
#[inline(always)]
pub fn horner_fused<const W: usize, C: Coefficient>(
    a: &[C],
    zr: &[f64; W],
    zi: &[f64; W],
) -> Horner<W> {
    let (mut h, r) = horner_start(&a[0], zr, zi, |x, y| x.mul_add(x, y * y).sqrt());
    for c in &a[1..] {
        for l in 0..W {
            let (x, y) = (zr[l], zi[l]);
            let (pr, pi) = (h.pr[l], h.pi[l]);
            let (dr, di) = (h.dr[l], h.di[l]);
            h.dr[l] = dr.mul_add(x, (-di).mul_add(y, pr));
            h.di[l] = dr.mul_add(y, di.mul_add(x, pi));
            h.pr[l] = pr.mul_add(x, (-pi).mul_add(y, c.lane(l)));
            h.pi[l] = pr.mul_add(y, pi * x);
            h.bound[l] = h.bound[l].mul_add(r[l], c.lane(l).abs());
        }
    }
    h
}
