//! Branch tracking along a one-parameter sweep.
//!
//! Each label follows one continuous eigenvalue: from its last two positions
//! the next one is predicted linearly in the swept parameter, and the new
//! roots are assigned to the labels by minimum total squared distance
//! ([`crate::hungarian::assign`]). Where the assignment is ambiguous (some
//! label's assigned root is not clearly nearer than the next-nearest one:
//! near-crossings, exceptional points), the step is halved and tracked through
//! the midpoint, up to `max_refinements` times; midpoints are not reported.
//!
//! Labels follow the paper's convention: at the first point the roots are
//! ordered by real part, largest (slowest decay) first, a conjugate pair with
//! its positive imaginary part first, so λ₁,₂ is the slowest-decaying pair.
//!
//! At an exceptional point distance cannot decide: a conjugate pair's two
//! predictions are exactly as far from each of the two real roots it splits
//! into (and two real predictions from each root of the conjugate pair they
//! merge into), so the rounding of the root finder would pick the labels.
//! The convention there, applied at the step that crosses it: the label of
//! the pair's upper (positive imaginary part) member takes the larger real
//! root, and, where two real branches merge, the branch with the larger
//! real part takes the upper root. Sweeps of any step size then label
//! alike.

use crate::hungarian::assign;
use num_complex::Complex64;

/// Settings of the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackParams {
    /// Largest number of step halvings at an ambiguous assignment.
    pub max_refinements: usize,
    /// An assignment is clear when each label's distance to its root is at
    /// most this fraction of its distance to the next-nearest root.
    pub clear_ratio: f64,
}

impl Default for TrackParams {
    fn default() -> Self {
        TrackParams {
            max_refinements: 12,
            clear_ratio: 0.5,
        }
    }
}

/// The tracked branches.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    /// The swept values, as given.
    pub values: Vec<f64>,
    /// `branches[b][i]`: branch b at `values[i]`.
    pub branches: Vec<Vec<Complex64>>,
    /// Steps that needed refinement, and those still ambiguous at the limit
    /// (a genuine double root: an exceptional point or a coalescence).
    pub refined_steps: usize,
    pub unresolved_steps: usize,
}

/// Orders roots by the paper's labelling convention: by real part,
/// largest first, a conjugate pair together (the larger |Im| first where
/// real parts tie, as on the axis of an undamped sail), its positive
/// imaginary part first.
pub fn paper_order(roots: &mut [Complex64]) {
    roots.sort_by(|a, b| {
        (b.re.total_cmp(&a.re))
            .then(b.im.abs().total_cmp(&a.im.abs()))
            .then(b.im.total_cmp(&a.im))
    });
}

/// Tracks the roots returned by `roots_at(value, start)` over `values`;
/// `start` is the predicted position of every label (a warm start for the
/// root finder). Every call must return the same number of roots.
pub fn track<E>(
    values: &[f64],
    mut roots_at: impl FnMut(f64, Option<&[Complex64]>) -> Result<Vec<Complex64>, E>,
    params: &TrackParams,
) -> Result<Tracked, E> {
    let mut out = Tracked {
        values: values.to_vec(),
        branches: Vec::new(),
        refined_steps: 0,
        unresolved_steps: 0,
    };
    let Some(&v0) = values.first() else {
        return Ok(out);
    };
    let mut first = roots_at(v0, None)?;
    paper_order(&mut first);
    let n = first.len();
    out.branches = (0..n)
        .map(|b| {
            let mut branch = Vec::with_capacity(values.len());
            branch.push(first[b]);
            branch
        })
        .collect();
    // (value, positions) of the last two accepted points, for prediction.
    let mut last = (v0, first);
    let mut before: Option<(f64, Vec<Complex64>)> = None;
    for &v in &values[1..] {
        let (next, refined, unresolved) = step(
            &mut roots_at,
            &last,
            before.as_ref(),
            v,
            params,
            params.max_refinements,
        )?;
        out.refined_steps += refined as usize;
        out.unresolved_steps += unresolved as usize;
        for (branch, z) in out.branches.iter_mut().zip(&next) {
            branch.push(*z);
        }
        before = Some(std::mem::replace(&mut last, (v, next)));
    }
    Ok(out)
}

/// [`track`] in `chunks` independent pieces run in parallel (rayon), stitched
/// at their ends: consecutive pieces share their boundary value, where the
/// roots are computed twice from the same polynomial, so the later piece's
/// labels are matched to the earlier piece's by assignment at that point and
/// its branches permuted accordingly. `roots_at` must be callable from
/// several threads. With `chunks ≤ 1` this is [`track`].
pub fn track_parallel<E: Send>(
    values: &[f64],
    roots_at: impl Fn(f64, Option<&[Complex64]>) -> Result<Vec<Complex64>, E> + Sync,
    params: &TrackParams,
    chunks: usize,
) -> Result<Tracked, E> {
    use rayon::prelude::*;
    let n = values.len();
    let chunks = chunks.clamp(1, (n / 64).max(1));
    if chunks == 1 {
        return track(values, &roots_at, params);
    }
    let bounds: Vec<(usize, usize)> = (0..chunks)
        .map(|c| (c * (n - 1) / chunks, (c + 1) * (n - 1) / chunks))
        .collect();
    let pieces: Vec<Result<(Tracked, usize), E>> = bounds
        .par_iter()
        .map(|&(a, b)| {
            let from = lead_in(a);
            track(&values[from..=b], &roots_at, params).map(|t| (t, a - from))
        })
        .collect();
    stitch(pieces)
}

/// Where a piece starting at index `a` begins to be tracked: one value
/// early, except at the start of the sweep. A piece's first step has no
/// history to predict from (every label is predicted where it was), so at
/// a crossing between its first two values it could swap labels; the
/// lead-in value is left out after tracking, and the stitch at the shared
/// value `a` (where the roots are distinct) matches the labels by position
/// whatever the first step did.
fn lead_in(a: usize) -> usize {
    a.saturating_sub(1)
}

/// Consecutive pieces (sharing their boundary values) into one tracking:
/// at each shared value the later piece's labels are matched to the
/// earlier piece's by assignment and its branches permuted accordingly.
/// Each piece comes with its count of lead-in values to leave out
/// ([`lead_in`]); its value shared with the piece before is the one after
/// them.
fn stitch<E>(pieces: Vec<Result<(Tracked, usize), E>>) -> Result<Tracked, E> {
    let pieces: Vec<(Tracked, usize)> = pieces.into_iter().collect::<Result<_, E>>()?;
    let total: usize = pieces.iter().map(|(t, skip)| t.values.len() - skip).sum();
    let mut pieces = pieces.into_iter();
    let Some((mut acc, skip)) = pieces.next() else {
        return Ok(Tracked {
            values: Vec::new(),
            branches: Vec::new(),
            refined_steps: 0,
            unresolved_steps: 0,
        });
    };
    // (The first piece starts the sweep: no lead-in.)
    acc.values.drain(..skip);
    let more = total.saturating_sub(acc.values.len());
    acc.values.reserve(more);
    for b in &mut acc.branches {
        b.drain(..skip);
        b.reserve(more);
    }
    for (piece, skip) in pieces {
        let ends: Vec<Complex64> = acc.branches.iter().map(|b| b[b.len() - 1]).collect();
        let starts: Vec<Complex64> = piece.branches.iter().map(|b| b[skip]).collect();
        let m = ends.len();
        let cost: Vec<f64> = (0..m * m)
            .map(|ij| (ends[ij / m] - starts[ij % m]).norm_sqr())
            .collect();
        let perm = assign(&cost, m);
        for (branch, &j) in acc.branches.iter_mut().zip(&perm) {
            branch.extend_from_slice(&piece.branches[j][skip + 1..]);
        }
        acc.values.extend_from_slice(&piece.values[skip + 1..]);
        acc.refined_steps += piece.refined_steps;
        acc.unresolved_steps += piece.unresolved_steps;
    }
    Ok(acc)
}

/// Linear prediction of every label at `v`.
fn predict(
    last: &(f64, Vec<Complex64>),
    before: Option<&(f64, Vec<Complex64>)>,
    v: f64,
) -> Vec<Complex64> {
    match before {
        Some((vb, zb)) if *vb != last.0 => {
            let t = (v - last.0) / (last.0 - vb);
            last.1
                .iter()
                .zip(zb)
                .map(|(a, b)| a + (a - b) * t)
                .collect()
        }
        _ => last.1.clone(),
    }
}

/// One step to `v`: assignment, and refinement through the midpoint when the
/// assignment is not clear. Returns the labelled roots and whether refinement
/// was needed / did not resolve.
fn step<E>(
    roots_at: &mut impl FnMut(f64, Option<&[Complex64]>) -> Result<Vec<Complex64>, E>,
    last: &(f64, Vec<Complex64>),
    before: Option<&(f64, Vec<Complex64>)>,
    v: f64,
    params: &TrackParams,
    depth: usize,
) -> Result<(Vec<Complex64>, bool, bool), E> {
    let pred = predict(last, before, v);
    let roots = roots_at(v, Some(&pred))?;
    let (mut labelled, clear) = assign_labels(&pred, roots, params.clear_ratio);
    break_exceptional_ties(&last.1, &mut labelled);
    if clear || depth == 0 {
        return Ok((labelled, false, !clear));
    }
    let mid = 0.5 * (last.0 + v);
    let (at_mid, _, unresolved_mid) = step(roots_at, last, before, mid, params, depth - 1)?;
    let mid_point = (mid, at_mid);
    let (at_v, _, unresolved) = step(roots_at, &mid_point, Some(last), v, params, depth - 1)?;
    Ok((at_v, true, unresolved || unresolved_mid))
}

/// Applies the module's convention at exceptional points to the labelled
/// roots `z`, given each label's last accepted position `last`: two labels
/// that were an exact conjugate pair and now hold two real roots (a split)
/// give the larger root to the label that was the upper member; two labels
/// that were real and now hold an exact conjugate pair (a merge) give the
/// upper root to the label that was larger.
fn break_exceptional_ties(last: &[Complex64], z: &mut [Complex64]) {
    let n = last.len();
    // Nothing to do unless some label changed between real and non-real.
    if last
        .iter()
        .zip(z.iter())
        .all(|(a, b)| (a.im == 0.0) == (b.im == 0.0))
    {
        return;
    }
    for i in 0..n {
        for j in i + 1..n {
            let split =
                last[i].im != 0.0 && last[i] == last[j].conj() && z[i].im == 0.0 && z[j].im == 0.0;
            let merge =
                last[i].im == 0.0 && last[j].im == 0.0 && z[i].im != 0.0 && z[i] == z[j].conj();
            let wrong = if split {
                (last[i].im > 0.0) != (z[i].re > z[j].re)
            } else {
                merge && (last[i].re > last[j].re) != (z[i].im > 0.0)
            };
            if wrong {
                z.swap(i, j);
            }
        }
    }
}

/// Whether each root i is the nearest root to prediction i (`None` if
/// not), and then whether every label's root is at most `ratio` times as
/// far as the next-nearest root. This runs at every point of a sweep, so
/// the usual case goes first, without a branch: every prediction far
/// closer to its root than the roots are to each other. With
/// d = max |p_i − r_i| and s = min |r_i − r_j|, the triangle inequality
/// gives |p_i − r_j| ≥ s − d, so d(1 + ratio) ≤ ratio·s makes every label
/// clear, and (ratio ≤ 1) its root the nearest.
fn identity_is_nearest(pred: &[Complex64], roots: &[Complex64], ratio: f64) -> Option<bool> {
    let mut d2 = 0.0f64;
    for (p, r) in pred.iter().zip(roots) {
        let own = (p - r).norm_sqr();
        d2 = if own > d2 { own } else { d2 };
    }
    let mut s2 = f64::INFINITY;
    for (k, r) in roots.iter().enumerate() {
        for q in &roots[..k] {
            let d = (r - q).norm_sqr();
            s2 = if d < s2 { d } else { s2 };
        }
    }
    if ratio <= 1.0 && d2 * (1.0 + ratio) * (1.0 + ratio) <= ratio * ratio * s2 {
        return Some(true);
    }
    let mut clear = true;
    for (i, p) in pred.iter().enumerate() {
        let own = (p - roots[i]).norm_sqr();
        let mut other = f64::INFINITY;
        for (j, r) in roots.iter().enumerate() {
            let d = (p - r).norm_sqr();
            if j != i && d < other {
                other = d;
            }
        }
        if own > other || own.is_nan() {
            return None;
        }
        clear &= own <= ratio * ratio * other;
    }
    Some(clear)
}

/// Assigns `roots` to the predicted positions; `clear` when every label's
/// root is at most `ratio` times as far as the next-nearest root.
fn assign_labels(pred: &[Complex64], roots: Vec<Complex64>, ratio: f64) -> (Vec<Complex64>, bool) {
    let n = pred.len();
    // Identity fast path: a root finder warm-started from the predictions
    // returns root i nearest label i; then nothing moves.
    if let Some(clear) = identity_is_nearest(pred, &roots, ratio) {
        return (roots, clear);
    }
    // Fast path, one pass per label: its nearest and second-nearest root.
    // When the nearest roots are distinct they are the unique optimal
    // assignment, and the assignment is clear when each nearest is well
    // ahead of the second.
    let mut nearest = Vec::with_capacity(n);
    let mut clear = true;
    for p in pred {
        let (mut best, mut d1, mut d2) = (0, f64::INFINITY, f64::INFINITY);
        for (j, r) in roots.iter().enumerate() {
            let d = (p - r).norm_sqr();
            if d < d1 {
                (best, d2, d1) = (j, d1, d);
            } else if d < d2 {
                d2 = d;
            }
        }
        clear &= d1 <= ratio * ratio * d2;
        nearest.push(best);
    }
    let distinct = (1..n).all(|i| !nearest[..i].contains(&nearest[i]));
    if distinct {
        return (nearest.iter().map(|&j| roots[j]).collect(), clear);
    }
    let cost: Vec<f64> = (0..n * n)
        .map(|ij| (pred[ij / n] - roots[ij % n]).norm_sqr())
        .collect();
    let a = assign(&cost, n);
    let mut clear = true;
    for i in 0..n {
        let d = cost[i * n + a[i]];
        let second = (0..n)
            .filter(|&j| j != a[i])
            .map(|j| cost[i * n + j])
            .fold(f64::INFINITY, f64::min);
        if d > ratio * ratio * second {
            clear = false;
        }
    }
    ((0..n).map(|i| roots[a[i]]).collect(), clear)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_follow_crossing_branches() {
        // Two real roots crossing linearly: z = ±(v − 0.5). Sorting by value
        // would swap them at v = 0.5; tracking must not.
        let values: Vec<f64> = (0..=20).map(|i| i as f64 / 20.0).collect();
        let t = track(
            &values,
            |v, _| -> Result<Vec<Complex64>, ()> {
                let mut r = vec![Complex64::new(v - 0.5, 0.0), Complex64::new(0.5 - v, 0.0)];
                paper_order(&mut r); // the root finder's own order carries no label
                Ok(r)
            },
            &TrackParams::default(),
        )
        .unwrap();
        // Branch 0 starts at +0.5 (largest real part) and must end at −0.5.
        assert_eq!(t.branches[0][0].re, 0.5);
        assert!(
            (t.branches[0][20].re + 0.5).abs() < 1e-15,
            "{:?}",
            t.branches[0]
        );
        assert!(t.branches[1]
            .iter()
            .zip(&values)
            .all(|(z, v)| (z.re - (v - 0.5)).abs() < 1e-15));
    }

    #[test]
    fn the_quick_clear_test_agrees_with_the_pairwise_one() {
        // Random predictions near random roots, some far off: the answer
        // must be the brute-force one (nearest for every label, and clear
        // when every own distance is within the ratio of every other).
        let mut s = sailstab_testkit::Stream::new(5);
        for _ in 0..2000 {
            let n = 1 + (s.unit() * 7.0) as usize;
            let roots: Vec<Complex64> = (0..n)
                .map(|_| Complex64::new(s.signed(), s.signed()))
                .collect();
            let off = 10f64.powf(-6.0 * s.unit());
            let pred: Vec<Complex64> = roots
                .iter()
                .map(|r| r + Complex64::new(s.signed(), s.signed()) * off)
                .collect();
            for ratio in [0.5, 1.0, 2.0] {
                let d = |i: usize, j: usize| (pred[i] - roots[j]).norm_sqr();
                let nearest = (0..n).all(|i| (0..n).all(|j| d(i, i) <= d(i, j)));
                let clear =
                    (0..n).all(|i| (0..n).all(|j| j == i || d(i, i) <= ratio * ratio * d(i, j)));
                let want = nearest.then_some(clear);
                assert_eq!(
                    identity_is_nearest(&pred, &roots, ratio),
                    want,
                    "{pred:?} {roots:?} {ratio}"
                );
            }
        }
    }

    #[test]
    fn exceptional_points_follow_the_convention() {
        let c = |re, im| Complex64::new(re, im);
        // A pair −1 ± 0.1i splitting into −0.9 and −1.1, the roots in
        // either order: the upper label gets −0.9.
        for roots in [[c(-1.1, 0.0), c(-0.9, 0.0)], [c(-0.9, 0.0), c(-1.1, 0.0)]] {
            let mut z = roots;
            break_exceptional_ties(&[c(-1.0, -0.1), c(-1.0, 0.1)], &mut z);
            assert_eq!(z, [c(-1.1, 0.0), c(-0.9, 0.0)]);
        }
        // Reals −0.9 and −1.1 merging into −1 ± 0.1i: −0.9 gets the upper.
        let mut z = [c(-1.0, 0.1), c(-1.0, -0.1)];
        break_exceptional_ties(&[c(-1.1, 0.0), c(-0.9, 0.0)], &mut z);
        assert_eq!(z, [c(-1.0, -0.1), c(-1.0, 0.1)]);
        // Anything else is left alone.
        let mut z = [c(-1.0, 0.2), c(-2.0, 0.0)];
        break_exceptional_ties(&[c(-1.0, 0.1), c(-2.0, 0.0)], &mut z);
        assert_eq!(z, [c(-1.0, 0.2), c(-2.0, 0.0)]);
    }

    #[test]
    fn a_crossing_next_to_a_piece_boundary_keeps_its_labels() {
        // ±(v − 0.5) crossing between values 499 and 500 of 1000; of four
        // pieces one starts at 499, and a piece's first step has no history.
        let values: Vec<f64> = (0..=999).map(|i| i as f64 / 999.0).collect();
        let at = |v: f64, _: Option<&[Complex64]>| -> Result<Vec<Complex64>, ()> {
            Ok(vec![
                Complex64::new(v - 0.5, 0.0),
                Complex64::new(0.5 - v, 0.0),
            ])
        };
        let serial = track(&values, at, &TrackParams::default()).unwrap();
        let parallel = track_parallel(&values, at, &TrackParams::default(), 4).unwrap();
        assert_eq!(serial.branches, parallel.branches);
        assert_eq!(serial.branches[0][999].re, -0.5);
    }

    #[test]
    fn parallel_pieces_stitch_to_the_serial_result() {
        let values: Vec<f64> = (0..=1000).map(|i| i as f64 / 1000.0).collect();
        let roots = |v: f64, _: Option<&[Complex64]>| -> Result<Vec<Complex64>, ()> {
            // A pair that is complex for v < 0.3, real after (an exceptional
            // point at v = 0.3), and a root crossing it at v = 0.7.
            let d = v - 0.3;
            let mut r = if d < 0.0 {
                vec![
                    Complex64::new(-1.0, (-d).sqrt()),
                    Complex64::new(-1.0, -(-d).sqrt()),
                ]
            } else {
                vec![
                    Complex64::new(-1.0 + d.sqrt(), 0.0),
                    Complex64::new(-1.0 - d.sqrt(), 0.0),
                ]
            };
            r.push(Complex64::new(-1.4 + v, 0.0));
            paper_order(&mut r);
            Ok(r)
        };
        let serial = track(&values, roots, &TrackParams::default()).unwrap();
        let parallel = track_parallel(&values, roots, &TrackParams::default(), 7).unwrap();
        assert_eq!(serial.values, parallel.values);
        assert_eq!(serial.branches, parallel.branches);
    }
}
