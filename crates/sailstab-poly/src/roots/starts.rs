//! Starting points from the Newton polygon of the coefficient moduli, for
//! one polynomial ([`initial_points`]) or for many of one degree in SIMD
//! lanes ([`initial_points_batch`], bit for bit the same points).

use crate::poly::Poly;
use crate::simd::flag;
use crate::simd::{Row, RowMask, WIDTH};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Starting points from the Newton polygon (Bini 1996, §3): for each edge
/// of the upper convex hull of (i, log|a_i|) (ascending powers) from i to j,
/// j − i points evenly spaced on the circle of radius (|a_i|/|a_j|)^{1/(j−i)},
/// rotated by 2πi/n + σ (σ = 0.7). The logarithms, and the powers of two
/// back from them, are taken to within 0.09 (binary exponent plus the
/// mantissa's linear part) and the rotations from
/// a table: starting radii need no more, and the start costs no more than a
/// sweep.
pub fn initial_points(p: &Poly) -> Vec<Complex64> {
    let mut z = vec![Complex64::new(0.0, 0.0); p.degree()];
    initial_points_into(p, &mut z);
    z
}

/// [`initial_points`] into `z` (n points).
pub(crate) fn initial_points_into(p: &Poly, z: &mut [Complex64]) {
    let n = p.degree();
    // Scratch on the stack for the usual degrees.
    if n < LANE_DEGREES {
        let (mut logs, mut hull) = ([0.0; LANE_DEGREES], [0; LANE_DEGREES]);
        newton_polygon_points(p, &mut logs[..=n], &mut hull[..=n], z)
    } else {
        newton_polygon_points(p, &mut vec![0.0; n + 1], &mut vec![0; n + 1], z)
    }
}

/// [`initial_points`] into `z`, with scratch space for n + 1 logarithms and
/// hull indices.
fn newton_polygon_points(p: &Poly, logs: &mut [f64], hull: &mut [usize], z: &mut [Complex64]) {
    let a = p.coeffs();
    let n = p.degree();
    // Ascending index i ↔ coefficient of z^i is a[n − i].
    for (i, l) in logs.iter_mut().enumerate() {
        *l = rough_log2(a[n - i].abs());
    }
    let hull = upper_hull(logs, hull);
    for w in hull.windows(2) {
        let (i, j) = (w[0], w[1]);
        let m = j - i;
        let u = rough_exp2((logs[i] - logs[j]) / m as f64);
        let first = SIGMA * unit_root(n, i) * u;
        for (t, zt) in z[i..j].iter_mut().enumerate() {
            *zt = first * unit_root(m, t);
        }
    }
}

/// e^{iσ}, σ = 0.7: the rotation of the first point of every circle.
const SIGMA: Complex64 = Complex64::new(0.764_842_187_284_488_5, 0.644_217_687_237_691);

/// [`initial_points_into`] for many polynomials (coefficients `a[i]`, all
/// of degree n ≥ 1 with nonzero leading and constant coefficients): their
/// points one after another into `z` (n each). Sixteen at a time in SIMD
/// lanes, with the arithmetic of the one-polynomial form, so that every
/// point is bit for bit what [`initial_points`] gives (tested); a
/// polynomial with a subnormal coefficient or a radius outside the normal
/// range goes through the one-polynomial form.
pub(crate) fn initial_points_batch(a: &[&Poly], z: &mut [Complex64]) {
    let Some(n) = a.first().map(|p| p.degree()) else {
        return;
    };
    let mut rows = Rows::new();
    for (chunk, z) in a.chunks(WIDTH).zip(z.chunks_mut(WIDTH * n)) {
        let rare = if (1..LANE_DEGREES).contains(&n) && chunk.iter().all(|p| p.degree() == n) {
            pulp::Arch::new().dispatch(Starts {
                a: chunk,
                n,
                z,
                rows: &mut rows,
            })
        } else {
            [u64::MAX; WIDTH]
        };
        for ((p, z), &rare) in chunk.iter().zip(z.chunks_mut(n)).zip(&rare) {
            if rare != 0 {
                initial_points_into(p, z);
            }
        }
    }
}

/// Degrees below this have the lanes' form (the unit roots' table).
const LANE_DEGREES: usize = crate::simd::MAX_DEGREE;

/// The lanes' working rows, for any degree below [`LANE_DEGREES`]: set up
/// once for all the chunks of polynomials, not cleared between chunks.
struct Rows {
    /// The log-moduli and the hull vertex flags (n + 1 rows in use).
    v: [Row; LANE_DEGREES + 1],
    vertex: [RowMask; LANE_DEGREES + 1],
    /// The next vertex after k and its value, and the points (n rows in
    /// use).
    next: [[usize; WIDTH]; LANE_DEGREES],
    next_v: [Row; LANE_DEGREES],
    re: [Row; LANE_DEGREES],
    im: [Row; LANE_DEGREES],
}

impl Rows {
    fn new() -> Rows {
        Rows {
            v: [[0.0; WIDTH]; LANE_DEGREES + 1],
            vertex: [[0; WIDTH]; LANE_DEGREES + 1],
            next: [[0; WIDTH]; LANE_DEGREES],
            next_v: [[0.0; WIDTH]; LANE_DEGREES],
            re: [[0.0; WIDTH]; LANE_DEGREES],
            im: [[0.0; WIDTH]; LANE_DEGREES],
        }
    }
}

/// The lanes' starts as a `pulp` operation; the lanes left to the
/// one-polynomial form.
struct Starts<'a> {
    a: &'a [&'a Poly],
    n: usize,
    z: &'a mut [Complex64],
    rows: &'a mut Rows,
}

impl pulp::WithSimd for Starts<'_> {
    type Output = RowMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowMask {
        let (n, rows) = (self.n, self.rows);
        let mut rare = [0; WIDTH];
        rough_logs_in_lanes(self.a, &mut rows.v[..=n], &mut rare);
        let v = &rows.v[..=n];
        for (b, vertex) in rows.vertex.iter_mut().enumerate().take(n + 1) {
            let (into, out) = slopes_in_lanes(b, v);
            for l in 0..WIDTH {
                vertex[l] = flag(is_vertex(b, n, v[b][l], into[l], out[l]));
            }
        }
        edges_in_lanes(n, rows, self.z, self.a.len(), &mut rare);
        rare
    }
}

/// [`slopes_at`] in every lane (the same arithmetic).
#[inline(always)]
fn slopes_in_lanes(b: usize, v: &[Row]) -> (Row, Row) {
    let vb = v[b];
    let end = chord_end;
    let mut into = [f64::INFINITY; WIDTH];
    for (a, va) in v.iter().enumerate().take(b) {
        let inv = inverse(b - a);
        for l in 0..WIDTH {
            let slope = (vb[l] - end(va[l])) * inv;
            into[l] = if slope < into[l] { slope } else { into[l] };
        }
    }
    let mut out = [f64::NEG_INFINITY; WIDTH];
    for (c, vc) in v.iter().enumerate().skip(b + 1) {
        let inv = inverse(c - b);
        for l in 0..WIDTH {
            let slope = (end(vc[l]) - vb[l]) * inv;
            out[l] = if slope > out[l] { slope } else { out[l] };
        }
    }
    (into, out)
}

/// v[i] = [`rough_log2`] of |coefficient of z^i| in every lane (unused
/// lanes repeat lane 0); lanes with a subnormal coefficient are flagged.
/// (The moduli are gathered into rows first, so that the logarithms are
/// taken a row at a time.)
#[inline(always)]
fn rough_logs_in_lanes(a: &[&Poly], v: &mut [Row], rare: &mut RowMask) {
    let n = v.len() - 1;
    for l in 0..WIDTH {
        let c = a[if l < a.len() { l } else { 0 }].coeffs();
        for (i, vi) in v.iter_mut().enumerate() {
            vi[l] = c[n - i].abs();
        }
    }
    for vi in v.iter_mut() {
        for l in 0..WIDTH {
            let x = vi[l];
            let normal = x >= f64::MIN_POSITIVE;
            rare[l] |= flag(x != 0.0 && !normal);
            vi[l] = if x == 0.0 {
                f64::NEG_INFINITY
            } else {
                rough_log2_normal(x)
            };
        }
    }
}

/// The points of every lane from its hull vertices: root k lies on the
/// edge from the last vertex i ≤ k to the next vertex j > k, as in
/// [`newton_polygon_points`]. Lanes whose radius leaves the normal range
/// are flagged.
#[inline(always)]
fn edges_in_lanes(
    n: usize,
    rows: &mut Rows,
    z: &mut [Complex64],
    count: usize,
    rare: &mut RowMask,
) {
    let Rows {
        v,
        vertex,
        next,
        next_v,
        re: zr,
        im: zi,
    } = rows;
    // The next vertex after each k (and its value), from the right.
    let (mut j, mut vj) = ([n; WIDTH], v[n]);
    for k in (0..n).rev() {
        (next[k], next_v[k]) = (j, vj);
        for l in 0..WIDTH {
            let on = vertex[k][l] != 0;
            j[l] = if on { k } else { j[l] };
            vj[l] = if on { v[k][l] } else { vj[l] };
        }
    }
    let roots = unit_roots();
    let (mut i, mut vi) = ([0usize; WIDTH], v[0]);
    for k in 0..n {
        for l in 0..WIDTH {
            let on = vertex[k][l] != 0;
            i[l] = if on { k } else { i[l] };
            vi[l] = if on { v[k][l] } else { vi[l] };
        }
        for l in 0..WIDTH {
            let m = next[k][l] - i[l];
            let x = (vi[l] - next_v[k][l]) / m as f64;
            let normal = (-1020.0..1020.0).contains(&x);
            rare[l] |= flag(!normal);
            // (A flagged lane's value is of no use: any normal x will do.)
            let u = rough_exp2_normal(if normal { x } else { 0.0 });
            // SIGMA · e^{2πi·i/n} · u · e^{2πi(k − i)/m}, in the order of
            // the one-polynomial form.
            let (ar, ai) = roots.get(n, i[l]);
            let (sr, si) = (SIGMA.re * ar - SIGMA.im * ai, SIGMA.re * ai + SIGMA.im * ar);
            let (fr, fi) = (sr * u, si * u);
            let (br, bi) = roots.get(m, k - i[l]);
            zr[k][l] = fr * br - fi * bi;
            zi[k][l] = fr * bi + fi * br;
        }
    }
    for l in 0..count {
        for k in 0..n {
            z[l * n + k] = Complex64::new(zr[k][l], zi[k][l]);
        }
    }
}

/// log₂ x to within 0.09 for finite x > 0 (exponent plus mantissa − 1),
/// exact for powers of two; −∞ at 0.
fn rough_log2(x: f64) -> f64 {
    if x < f64::MIN_POSITIVE {
        return x.log2();
    }
    rough_log2_normal(x)
}

/// [`rough_log2`] for a normal x > 0.
#[inline(always)]
fn rough_log2_normal(x: f64) -> f64 {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as f64 - 1023.0;
    let mantissa = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
    exponent + (mantissa - 1.0)
}

/// 2^x to within 0.09 in log₂ (the inverse of [`rough_log2`]: exponent
/// from the integer part, mantissa 1 + the fractional part), exact at
/// integers; 2^x by the library outside the normal range.
fn rough_exp2(x: f64) -> f64 {
    if !(-1020.0..1020.0).contains(&x) {
        return x.exp2();
    }
    rough_exp2_normal(x)
}

/// [`rough_exp2`] for |x| < 1020.
#[inline(always)]
fn rough_exp2_normal(x: f64) -> f64 {
    // ⌊x⌋ without a library call or a conversion (|x| < 1020 here): x +
    // 1.5·2⁵² is rounded to an integer, exactly, and holds it in its low
    // bits. (Conversions to integers were not vectorised in the lanes.)
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    let t = (x + MAGIC) - MAGIC;
    let e = if t > x { t - 1.0 } else { t };
    let mantissa = 1.0 + (x - e);
    // Adding e to the exponent field (two's complement: e may be negative).
    let e_bits = (e + MAGIC).to_bits().wrapping_sub(MAGIC.to_bits());
    f64::from_bits(mantissa.to_bits().wrapping_add(e_bits << 52))
}

/// e^{2πik/m}, from a table for m ≤ 32 (each point is then independent of
/// the others: no chain of rotations).
fn unit_root(m: usize, k: usize) -> Complex64 {
    if m <= LANE_DEGREES && k < m {
        let (re, im) = unit_roots().get(m, k);
        Complex64::new(re, im)
    } else {
        unit_root_beyond_table(m, k)
    }
}

/// The table of [`unit_root`]: e^{2πik/m} for k < m ≤ 32, real and
/// imaginary parts apart at index 32m + k (a power-of-two length, so that
/// a masked index needs no bounds check and the lanes' look-ups can be
/// vector gathers).
struct UnitRoots {
    re: [f64; UNIT_ROOTS_LEN],
    im: [f64; UNIT_ROOTS_LEN],
}

/// Length of the tables of [`UnitRoots`] (33 · 32 entries used).
const UNIT_ROOTS_LEN: usize = ((LANE_DEGREES + 1) * LANE_DEGREES).next_power_of_two();

impl UnitRoots {
    /// e^{2πik/m} for m ≤ 32, k < 32 (k ≥ m: e^{2πik/m} too; m = 0: 1).
    #[inline(always)]
    fn get(&self, m: usize, k: usize) -> (f64, f64) {
        let at = (LANE_DEGREES * m + k) & (UNIT_ROOTS_LEN - 1);
        (self.re[at], self.im[at])
    }
}

fn unit_roots() -> &'static UnitRoots {
    static TABLE: std::sync::OnceLock<UnitRoots> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = UnitRoots {
            re: [0.0; UNIT_ROOTS_LEN],
            im: [0.0; UNIT_ROOTS_LEN],
        };
        for m in 0..=LANE_DEGREES {
            for k in 0..LANE_DEGREES {
                let r = Complex64::from_polar(1.0, 2.0 * PI * k as f64 / m.max(1) as f64);
                (t.re[32 * m + k], t.im[32 * m + k]) = (r.re, r.im);
            }
        }
        t
    })
}

/// e^{2πik/m} beyond the table, kept out of line so that the table's
/// callers carry no trigonometric call.
#[cold]
#[inline(never)]
fn unit_root_beyond_table(m: usize, k: usize) -> Complex64 {
    Complex64::from_polar(1.0, 2.0 * PI * k as f64 / m as f64)
}

/// Indices of the upper convex hull of the points (i, v[i]) with finite v[i],
/// from the first to the last (both always finite: a₀ ≠ 0 and aₙ ≠ 0 here):
/// the b with [`is_vertex`].
fn upper_hull<'h>(v: &[f64], hull: &'h mut [usize]) -> &'h [usize] {
    let n = v.len() - 1;
    // Points with v = −∞ (zero coefficients) end no chord: their slopes
    // are NaN, which no comparison takes.
    let mut ends = [0.0; LANE_DEGREES + 1];
    let ends: &mut [f64] = if n <= LANE_DEGREES {
        &mut ends[..=n]
    } else {
        &mut vec![0.0; n + 1]
    };
    for (e, &x) in ends.iter_mut().zip(v) {
        *e = chord_end(x);
    }
    let mut len = 0;
    for (b, &vb) in v.iter().enumerate() {
        let (into, out) = slopes_at(b, ends, vb);
        hull[len] = b;
        len += usize::from(is_vertex(b, n, vb, into, out));
    }
    &hull[..len]
}

/// A point's value as the end of a chord: NaN for v = −∞ (a zero
/// coefficient), so that its slopes are NaN and no comparison takes them.
#[inline(always)]
fn chord_end(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        f64::NAN
    }
}

/// The least slope into point b from a point before it, and the greatest
/// out of it to a point after it, of the points (i, v(i)) with chord ends
/// `ends` ([`chord_end`]; `vb` = v(b)). Slope (a, b) is (v_b − v_a)·(1/(b −
/// a)) with 1/k from a table, in every lane of [`initial_points_batch`]
/// too; minimum and maximum are exact in any order.
#[inline(always)]
fn slopes_at(b: usize, ends: &[f64], vb: f64) -> (f64, f64) {
    let mut into = f64::INFINITY;
    for (a, &va) in ends[..b].iter().enumerate() {
        let slope = (vb - va) * inverse(b - a);
        into = if slope < into { slope } else { into };
    }
    let mut out = f64::NEG_INFINITY;
    for (c, &vc) in ends.iter().enumerate().skip(b + 1) {
        let slope = (vc - vb) * inverse(c - b);
        out = if slope > out { slope } else { out };
    }
    (into, out)
}

/// Whether point b (value `vb`, slopes [`slopes_at`]) is a vertex of the
/// upper hull: it lies strictly above every chord from a point a < b to a
/// point c > b, i.e. slope(a, b) > slope(b, c) for all such a and c, i.e.
/// the least slope in exceeds the greatest out. The ends are vertices.
/// (Tested for every b without a branch on the data: a monotone chain's
/// pops are mispredicted branches, and this form runs in SIMD lanes.)
#[inline(always)]
fn is_vertex(b: usize, n: usize, vb: f64, into: f64, out: f64) -> bool {
    vb.is_finite() && (b == 0 || b == n || into > out)
}

/// 1/k, from a table for k ≤ 32.
#[inline(always)]
fn inverse(k: usize) -> f64 {
    INVERSE.get(k).copied().unwrap_or(1.0 / k as f64)
}

/// 1/k for k = 1, …, 32 (entry 0 unused).
const INVERSE: [f64; 33] = {
    let mut t = [1.0; 33];
    let mut k = 1;
    while k < 33 {
        t[k] = 1.0 / k as f64;
        k += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_give_the_one_polynomial_points() {
        // Random coefficients over wide ranges, zero coefficients (points
        // off the hull), a subnormal one (left to the one-polynomial form),
        // degrees 1 to 33 (the lanes stop below 32).
        let mut s = sailstab_testkit::Stream::new(71);
        for n in 1..=33 {
            let polys: Vec<Poly> = (0..37)
                .map(|i| {
                    let mut c: Vec<f64> = (0..=n)
                        .map(|_| s.signed() * 10f64.powi((8.0 * s.signed()) as i32))
                        .collect();
                    if i % 3 == 0 && n > 2 {
                        c[1 + i % (n - 1)] = 0.0;
                    }
                    if i == 5 {
                        c[n / 2] = 1e-310;
                    }
                    c[0] = if c[0] == 0.0 { 1.0 } else { c[0] };
                    c[n] = if c[n] == 0.0 { 1.0 } else { c[n] };
                    Poly::new(&c).unwrap()
                })
                .collect();
            let refs: Vec<&Poly> = polys.iter().collect();
            let mut z = vec![Complex64::new(0.0, 0.0); polys.len() * n];
            initial_points_batch(&refs, &mut z);
            // Bit for bit (extreme ranges give the same NaNs in both forms).
            let bits = |z: &[Complex64]| -> Vec<(u64, u64)> {
                z.iter().map(|z| (z.re.to_bits(), z.im.to_bits())).collect()
            };
            for (p, z) in polys.iter().zip(z.chunks(n)) {
                assert_eq!(bits(z), bits(&initial_points(p)), "{:?}", p.coeffs());
            }
        }
    }

    /// The upper hull by Andrew's monotone chain (the form used before).
    fn monotone_chain(v: &[f64]) -> Vec<usize> {
        let mut hull: Vec<usize> = Vec::new();
        for (i, &vi) in v.iter().enumerate().filter(|(_, x)| x.is_finite()) {
            while let [.., a, b] = hull[..] {
                let cross = (b - a) as f64 * (vi - v[a]) - (i - a) as f64 * (v[b] - v[a]);
                if cross < 0.0 {
                    break;
                }
                hull.pop();
            }
            hull.push(i);
        }
        hull
    }

    #[test]
    fn the_hull_is_the_monotone_chains() {
        let mut s = sailstab_testkit::Stream::new(73);
        for n in 1..=40 {
            for _ in 0..50 {
                let v: Vec<f64> = (0..=n)
                    .map(|i| {
                        let x = 20.0 * s.signed();
                        if i > 0 && i < n && x > 15.0 {
                            f64::NEG_INFINITY
                        } else {
                            x
                        }
                    })
                    .collect();
                let mut hull = vec![0; n + 1];
                assert_eq!(
                    upper_hull(&v, &mut hull),
                    monotone_chain(&v).as_slice(),
                    "{v:?}"
                );
            }
        }
    }

    #[test]
    fn the_hull_skips_points_below_it_and_zero_coefficients() {
        // Ascending log-moduli: 0, −∞ (a zero), 3, 1, 2, 0.
        let v = [0.0, f64::NEG_INFINITY, 3.0, 1.0, 2.0, 0.0];
        let mut hull = [0; 6];
        assert_eq!(upper_hull(&v, &mut hull), &[0, 2, 4, 5]);
        // Collinear points are not vertices.
        let v = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(upper_hull(&v, &mut [0; 4]), &[0, 3]);
    }

    #[test]
    fn newton_polygon_radii_follow_the_root_magnitudes() {
        // (z − 1e-3)(z − 1)(z − 1e3): start radii near 1e-3, 1, 1e3.
        let p = Poly::new(&[1.0, -1001.001, 1001.001, -1.0]).unwrap();
        let mut r: Vec<f64> = initial_points(&p).iter().map(|z| z.norm()).collect();
        r.sort_by(f64::total_cmp);
        for (got, want) in r.iter().zip([1e-3, 1.0, 1e3]) {
            assert!((got / want).ln().abs() < 0.1, "{got} vs {want}");
        }
    }

    #[test]
    fn rough_exponentials_are_within_their_bound() {
        // Normal results only: 2^x for |x| < 1020.
        for k in -3960..3960 {
            let x = k as f64 * 0.2571;
            let got = rough_exp2(x);
            assert!((got.log2() - x).abs() <= 0.09, "{x}: {got}");
            assert!((rough_log2(got) - x).abs() <= 1e-12, "{x}");
        }
        assert_eq!(rough_exp2(3.0), 8.0);
        assert_eq!(rough_exp2(-2.0), 0.25);
    }
}
