//! [`find_roots_batch`]: the roots of many polynomials, sixteen of one
//! degree at a time in SIMD lanes. The input goes in blocks; a block's
//! polynomials form queues by degree ([`crate::roots::aberth::batch`] iterates
//! each queue, refilling lanes as polynomials finish), and the converged
//! ones are finished sixteen at a time in the lanes too (module
//! `settle`). Anything else goes one at a time through [`find_roots`].

use super::aberth::batch;
use super::settle::{in_lane_order, settle};
use super::{find_roots, finish, symmetrize, Kernel, Method, Roots};
use crate::error::PolyError;
use crate::poly::Poly;
use crate::roots::aberth::{initial_points_batch, Outcome, LANE_SWEEPS};
use crate::roots::inclusion::inclusion_radii;
use crate::roots::RootParams;
use crate::simd::{Batch, Points, MAX_DEGREE, WIDTH};
use num_complex::Complex64;

/// [`find_roots`] for many polynomials: the same guarantee and the same
/// contract for each, computed sixteen polynomials at a time in SIMD lanes
/// (module `aberth::batch`, one polynomial per lane, Gauss–Seidel order)
/// where polynomials share a degree ≤ [`MAX_DEGREE`], have p(0) ≠ 0 and start within
/// the lanes' range. Any other polynomial, and any the batch does not
/// settle, goes through [`find_roots`]. The approximations can differ from
/// [`find_roots`]'s in the last bits (another iteration order); the discs
/// are guaranteed either way.
///
/// ```
/// use sailstab_poly::{poly::Poly, roots::{RootParams, find_roots_batch}};
/// let polys: Vec<Poly> = (1..=10)
///     .map(|c| Poly::new(&[1.0, 0.0, c as f64]).unwrap())
///     .collect();
/// let roots = find_roots_batch(&polys, &RootParams::default());
/// // λ² + c: roots ±i√c.
/// for (c, r) in (1..=10).zip(&roots) {
///     let r = r.as_ref().unwrap();
///     assert!((r.roots[0].im - (c as f64).sqrt()).abs() <= r.roots[0].radius);
/// }
/// ```
pub fn find_roots_batch(polys: &[Poly], params: &RootParams) -> Vec<Result<Roots, PolyError>> {
    // The lanes know only exact coefficients: polynomials with error
    // bounds go one at a time.
    if params.kernel == Kernel::Reference || polys.iter().any(|p| !p.is_exact()) {
        return polys.iter().map(|p| find_roots(p, params)).collect();
    }
    // Blocks small enough for the working set (starts, approximations,
    // results) to stay in cache.
    let mut out = Vec::with_capacity(polys.len());
    for block in polys.chunks(BATCH_BLOCK) {
        out.extend(find_roots_block(block, params));
    }
    out
}

/// Polynomials per block of [`find_roots_batch`].
const BATCH_BLOCK: usize = 256;

/// [`find_roots_batch`] on one block.
fn find_roots_block(polys: &[Poly], params: &RootParams) -> Vec<Result<Roots, PolyError>> {
    Queues::new(polys).solve(polys, params)
}

/// The polynomials of a block that the lanes take, by degree, with their
/// Newton-polygon starts.
struct Queues {
    /// Degrees in order of first appearance (usually one).
    by_degree: Vec<Queue>,
    /// The others.
    alone: Vec<usize>,
}

/// The polynomials of one degree n that the lanes take: their indices, and
/// their starts one after another (n each, in the same order).
struct Queue {
    n: usize,
    polys: Vec<usize>,
    starts: Vec<Complex64>,
}

impl Queues {
    /// The queues of `polys`.
    fn new(polys: &[Poly]) -> Queues {
        let mut q = Queues {
            by_degree: Vec::new(),
            alone: Vec::new(),
        };
        for (i, p) in polys.iter().enumerate() {
            let n = p.degree();
            if (1..=MAX_DEGREE).contains(&n) && p.coeffs()[n] != 0.0 {
                match q.by_degree.iter_mut().find(|g| g.n == n) {
                    Some(g) => g.polys.push(i),
                    None => q.by_degree.push(Queue {
                        n,
                        polys: vec![i],
                        starts: Vec::new(),
                    }),
                }
            } else {
                q.alone.push(i);
            }
        }
        for g in &mut q.by_degree {
            g.start(polys, &mut q.alone);
        }
        q.by_degree.retain(|g| !g.polys.is_empty());
        q
    }

    /// The roots of all of `polys`: through [`find_roots`] for those the
    /// lanes do not take or do not settle, through [`finish_chunk`] for each
    /// chunk of at most [`WIDTH`] converged ones of a degree.
    fn solve(&self, polys: &[Poly], params: &RootParams) -> Vec<Result<Roots, PolyError>> {
        let alone = |i: usize| find_roots(&polys[i], params);
        let mut out: Vec<Option<Result<Roots, PolyError>>> = polys.iter().map(|_| None).collect();
        for &i in &self.alone {
            out[i] = Some(alone(i));
        }
        for g in &self.by_degree {
            let (settled, z, unsettled) = g.iterate(polys, params);
            for i in unsettled {
                out[i] = Some(alone(i));
            }
            // One batch for all the chunks, refilled for each.
            let mut b = None;
            for (chunk, z) in settled.chunks(WIDTH).zip(z.chunks(WIDTH * g.n)) {
                finish_chunk(polys, chunk, z, &mut b, &mut out);
            }
        }
        // Every entry is filled by now; alone would be the answer anyway.
        out.into_iter()
            .enumerate()
            .map(|(i, r)| r.unwrap_or_else(|| alone(i)))
            .collect()
    }
}

impl Queue {
    /// The Newton-polygon starts, [`WIDTH`] polynomials at a time in lanes,
    /// written in place; the polynomials outside the lanes' range conditions
    /// leave the queue for `alone`.
    fn start(&mut self, polys: &[Poly], alone: &mut Vec<usize>) {
        let n = self.n;
        let refs: Vec<&Poly> = self.polys.iter().map(|&i| &polys[i]).collect();
        self.starts = vec![Complex64::new(0.0, 0.0); refs.len() * n];
        initial_points_batch(&refs, &mut self.starts);
        let a: Vec<&[f64]> = refs.iter().map(|p| p.coeffs()).collect();
        let fits = batch::fits_all(&a, &self.starts);
        // Keep those that fit, moving their starts down over the others'.
        let mut kept = 0;
        for (q, &fits) in fits.iter().enumerate() {
            let i = self.polys[q];
            if fits {
                self.polys[kept] = i;
                if kept != q {
                    self.starts.copy_within(q * n..(q + 1) * n, kept * n);
                }
                kept += 1;
            } else {
                alone.push(i);
            }
        }
        self.polys.truncate(kept);
        self.starts.truncate(kept * n);
    }

    /// The lanes' iteration over the queue: the converged polynomials
    /// (index, sweeps) with their approximations one after another, and the
    /// others.
    fn iterate(
        &self,
        polys: &[Poly],
        params: &RootParams,
    ) -> (Vec<(usize, usize)>, Vec<Complex64>, Vec<usize>) {
        let n = self.n;
        let a: Vec<&[f64]> = self.polys.iter().map(|&i| polys[i].coeffs()).collect();
        let z: Vec<&[Complex64]> = self.starts.chunks(n).collect();
        let mut settled: Vec<(usize, usize)> = Vec::with_capacity(self.polys.len());
        let mut approximations: Vec<Complex64> = Vec::with_capacity(self.starts.len());
        let mut unsettled: Vec<usize> = Vec::new();
        let sweeps = params.max_iterations.min(LANE_SWEEPS);
        let ran = batch::iterate_queue(&a, &z, sweeps, |q, outcome, roots| match outcome {
            Outcome::Converged(sweeps) => {
                settled.push((self.polys[q], sweeps));
                approximations.extend_from_slice(roots);
            }
            _ => unsettled.push(self.polys[q]),
        });
        if ran.is_none() {
            settled.clear();
            approximations.clear();
            unsettled = self.polys.clone();
        }
        (settled, approximations, unsettled)
    }
}

/// The finished roots of converged polynomials (index, sweeps; at most
/// [`WIDTH`], degree n) from their approximations `z` (n each, one after
/// another): in lanes where the usual case holds, by the scalar forms
/// elsewhere. `batch` holds the lanes (made at the first chunk, refilled
/// at the others).
fn finish_chunk(
    polys: &[Poly],
    chunk: &[(usize, usize)],
    z: &[Complex64],
    batch: &mut Option<Batch>,
    out: &mut [Option<Result<Roots, PolyError>>],
) {
    let n = z.len() / chunk.len();
    let a: smallvec::SmallVec<[&[f64]; WIDTH]> =
        chunk.iter().map(|&(i, _)| polys[i].coeffs()).collect();
    let zs: smallvec::SmallVec<[&[Complex64]; WIDTH]> = z.chunks(n).collect();
    let filled = match batch {
        Some(b) => b.refill(&a, &zs),
        None => {
            *batch = Batch::new(&a, &zs);
            batch.is_some()
        }
    };
    let finished = batch.as_mut().filter(|_| filled).map(|b| (settle(b), &*b));
    for (l, &(i, sweeps)) in chunk.iter().enumerate() {
        out[i] = Some(match &finished {
            Some((settled, b)) if settled.usual[l] != 0 => Ok(Roots {
                roots: in_lane_order(b, settled, l),
                method: Method::Aberth,
                iterations: sweeps,
            }),
            _ => finish_alone(&polys[i], zs[l], sweeps),
        });
    }
}

/// What [`super::find_roots`] does after a converged iteration, from the
/// approximations `z`: symmetrize, radii, clusters, order.
fn finish_alone(p: &Poly, z: &[Complex64], sweeps: usize) -> Result<Roots, PolyError> {
    let mut z: Points<Complex64> = z.iter().copied().collect();
    symmetrize(&mut z);
    let mut r: Points<f64> = inclusion_radii(p, &z).into_iter().collect();
    finish(p, 0, &z, &mut r, Method::Aberth, sweeps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::from_roots;

    /// What the scalar forms make of each polynomial's converged iteration.
    fn scalar_finish(polys: &[Poly]) -> Vec<Option<Roots>> {
        polys
            .iter()
            .map(|p| {
                let z = crate::roots::aberth::initial_points(p);
                let mut got = None;
                batch::iterate_queue(&[p.coeffs()], &[&z], LANE_SWEEPS, |_, o, roots| {
                    if let Outcome::Converged(s) = o {
                        got = finish_alone(p, roots, s).ok();
                    }
                });
                got
            })
            .collect()
    }

    /// Random polynomials, and products with double, close and near-real
    /// roots (the scalar forms' share of the lanes).
    fn mixed(count: usize) -> Vec<Poly> {
        let mut s = sailstab_testkit::Stream::new(61);
        (0..count)
            .map(|i| {
                let n = 2 + i % 7;
                let c = match i % 5 {
                    0 | 1 => (0..=n).map(|_| s.signed()).collect(),
                    2 => {
                        let x = s.signed();
                        from_roots(&[x, x, s.signed()], &[Complex64::new(s.signed(), 0.5)])
                    }
                    3 => from_roots(&[s.signed()], &[Complex64::new(s.signed(), 1e-12)]),
                    _ => {
                        let x: Vec<f64> = (0..n).map(|_| 2.0 * s.signed()).collect();
                        from_roots(&x, &[])
                    }
                };
                Poly::new(&c).unwrap()
            })
            .collect()
    }

    #[test]
    fn each_lane_finishes_as_the_scalar_forms_do() {
        let polys = mixed(500);
        let want = scalar_finish(&polys);
        let got = find_roots_batch(&polys, &RootParams::default());
        let mut compared = 0;
        for ((p, w), g) in polys.iter().zip(&want).zip(&got) {
            if let Some(w) = w {
                assert_eq!(Some(w), g.as_ref().ok(), "{:?}", p.coeffs());
                compared += 1;
            }
        }
        assert!(compared > 450, "{compared}");
    }

    #[test]
    fn polynomials_the_lanes_refuse_leave_the_others_in_place() {
        // Every third polynomial is out of the lanes' range (Horner sums
        // beyond 1e140): it goes alone, and the queue's starts close up
        // behind it. Each result is the polynomial's result on its own.
        let polys: Vec<Poly> = mixed(120)
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                if i % 3 == 1 {
                    let mut c = p.coeffs().to_vec();
                    c[1] = 1e150;
                    Poly::new(&c).unwrap()
                } else {
                    p
                }
            })
            .collect();
        let fits = |p: &Poly| batch::fits(p.coeffs(), &crate::roots::aberth::initial_points(p));
        let refused = polys.iter().filter(|p| !fits(p)).count();
        assert!((40..60).contains(&refused), "{refused}");
        let together = find_roots_batch(&polys, &RootParams::default());
        for (p, got) in polys.iter().zip(&together) {
            let alone = find_roots_batch(std::slice::from_ref(p), &RootParams::default());
            assert_eq!(got, &alone[0], "{:?}", p.coeffs());
        }
    }

    #[test]
    fn the_lanes_take_the_usual_case_and_leave_the_rest() {
        let polys: Vec<Poly> = mixed(500).into_iter().filter(|p| p.degree() == 5).collect();
        let (mut usual, mut rest) = (0, 0);
        for chunk in polys.chunks(WIDTH) {
            let a: Vec<&[f64]> = chunk.iter().map(|p| p.coeffs()).collect();
            let starts: Vec<Vec<Complex64>> = chunk
                .iter()
                .map(crate::roots::aberth::initial_points)
                .collect();
            let z: Vec<&[Complex64]> = starts.iter().map(|z| z.as_slice()).collect();
            let mut approximations = vec![Vec::new(); chunk.len()];
            batch::iterate_queue(&a, &z, LANE_SWEEPS, |q, _, r| {
                approximations[q] = r.to_vec()
            });
            let z: Vec<&[Complex64]> = approximations.iter().map(|z| z.as_slice()).collect();
            let mut b = Batch::new(&a, &z).unwrap();
            let s = settle(&mut b);
            for l in 0..chunk.len() {
                if s.usual[l] != 0 {
                    usual += 1;
                } else {
                    rest += 1;
                }
            }
        }
        assert!(usual > 20 && rest > 5, "{usual} usual, {rest} not");
    }
}
