//! Minimum-cost assignment (Kuhn–Munkres, the O(n³) potentials form of
//! Jonker–Volgenant as in e-maxx), for the small square cost matrices of
//! branch tracking.

/// `assignment[i]` = column given to row i, minimising Σ `cost[i][assignment[i]]`.
/// `cost` is row-major n × n with finite entries.
///
/// ```
/// use sailstab_trace::hungarian::assign;
/// let cost = [4.0, 1.0, 3.0, 2.0, 0.0, 5.0, 3.0, 2.0, 2.0];
/// assert_eq!(assign(&cost, 3), vec![1, 0, 2]);
/// ```
pub fn assign(cost: &[f64], n: usize) -> Vec<usize> {
    assert_eq!(cost.len(), n * n, "assign needs an n × n cost matrix");
    // 1-based arrays with a sentinel column 0, as in the classic formulation.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = cost[(i0 - 1) * n + (j - 1)] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut assignment = vec![0; n];
    for j in 1..=n {
        if p[j] > 0 {
            assignment[p[j] - 1] = j - 1;
        }
    }
    assignment
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force_on_small_matrices() {
        let mut s = sailstab_testkit::Stream::new(0x1234_5678_9ABC_DEF1);
        let mut next = || s.unit();
        for n in 1..=6 {
            for _ in 0..50 {
                let cost: Vec<f64> = (0..n * n).map(|_| next()).collect();
                let a = assign(&cost, n);
                let total = |perm: &[usize]| {
                    perm.iter()
                        .enumerate()
                        .map(|(i, &j)| cost[i * n + j])
                        .sum::<f64>()
                };
                let mut best = f64::INFINITY;
                permutations(n, &mut |perm| best = best.min(total(perm)));
                assert!((total(&a) - best).abs() < 1e-12, "n = {n}");
            }
        }
    }

    fn permutations(n: usize, f: &mut dyn FnMut(&[usize])) {
        fn rec(k: usize, perm: &mut Vec<usize>, f: &mut dyn FnMut(&[usize])) {
            if k == perm.len() {
                f(perm);
                return;
            }
            for i in k..perm.len() {
                perm.swap(k, i);
                rec(k + 1, perm, f);
                perm.swap(k, i);
            }
        }
        rec(0, &mut (0..n).collect(), f);
    }
}
