//! The zero contour of a field on a grid, by marching squares: in each
//! cell whose corners' signs differ, the crossings on its edges are
//! joined by segments (two where the cell is a saddle, paired by the sign
//! of the corners' mean). Where the field is known between grid points a
//! caller's `refine` locates each crossing on its edge (bisection on the
//! spectral abscissa); else it is interpolated linearly along the edge.
//! A cell with a corner that is not finite (a point not computed) gets no
//! segment.

/// A grid point: its indices (i along x, j along y).
pub type Node = (usize, usize);

/// The zero contour of `values[j][i]` (at x index i, y index j) as
/// segments between edge crossings; `crossing(a, b, va, vb)` gives the
/// crossing's position on the edge from node a to node b (the field's
/// values va, vb of opposite signs there). "Negative" is v < 0; zero
/// counts with the positive side.
pub fn zero_segments<P: Copy>(
    values: &[Vec<f64>],
    mut crossing: impl FnMut(Node, Node, f64, f64) -> P,
) -> Vec<[P; 2]> {
    let mut out = Vec::new();
    let ny = values.len();
    if ny < 2 {
        return out;
    }
    let nx = values[0].len();
    let neg = |v: f64| v < 0.0;
    for j in 0..ny - 1 {
        for i in 0..nx.saturating_sub(1) {
            // Counter-clockwise from (i, j).
            let corners: [Node; 4] = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v: [f64; 4] = corners.map(|(a, b)| values[b][a]);
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            // The crossed edges, in order round the cell.
            let mut hits: Vec<P> = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if neg(v[a]) != neg(v[b]) {
                    hits.push(crossing(corners[a], corners[b], v[a], v[b]));
                }
            }
            match hits.len() {
                2 => out.push([hits[0], hits[1]]),
                4 => {
                    // A saddle: corners 0 and 2 share a sign, 1 and 3 the
                    // other. Where the mean has corner 0's sign, 0's side
                    // joins across: the segments cut off corners 1 and 3.
                    let mean = 0.25 * v.iter().sum::<f64>();
                    if neg(mean) == neg(v[0]) {
                        out.push([hits[0], hits[1]]);
                        out.push([hits[2], hits[3]]);
                    } else {
                        out.push([hits[3], hits[0]]);
                        out.push([hits[1], hits[2]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The zero of f between a and b, where f(a) and f(b) differ in sign, by
/// bisection to `tol` of |b − a| (the field's own values: exact where the
/// sign is).
pub fn bisect(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let neg_a = f(a) < 0.0;
    let width = (b - a).abs();
    while (b - a).abs() > tol * width {
        let m = 0.5 * (a + b);
        let fm = f(m);
        if !fm.is_finite() {
            break;
        }
        if (fm < 0.0) == neg_a {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| -1.0 + 2.0 * k as f64 / (n - 1) as f64)
            .collect()
    }

    /// The circle x² + y² = r²: refined by bisection on the field, every
    /// segment's ends lie on it to 1e-9; linearly interpolated, to the
    /// grid's O(h²); every cell it crosses has one segment.
    #[test]
    fn a_circle_is_traced() {
        let (xs, ys) = (grid(41), grid(41));
        let r = 0.63;
        let f = |x: f64, y: f64| x * x + y * y - r * r;
        let values: Vec<Vec<f64>> = ys
            .iter()
            .map(|&y| xs.iter().map(|&x| f(x, y)).collect())
            .collect();
        let exact = |a: Node, b: Node, _: f64, _: f64| {
            if a.1 == b.1 {
                let y = ys[a.1];
                (bisect(|x| f(x, y), xs[a.0], xs[b.0], 1e-12), y)
            } else {
                let x = xs[a.0];
                (x, bisect(|y| f(x, y), ys[a.1], ys[b.1], 1e-12))
            }
        };
        let segments = zero_segments(&values, exact);
        assert!(segments.len() > 40, "{}", segments.len());
        for s in &segments {
            for p in s {
                let d = (p.0 * p.0 + p.1 * p.1).sqrt() - r;
                assert!(d.abs() < 1e-9, "{p:?}: {d}");
            }
        }
        let linear = |a: Node, b: Node, va: f64, vb: f64| {
            let t = va / (va - vb);
            (
                xs[a.0] + t * (xs[b.0] - xs[a.0]),
                ys[a.1] + t * (ys[b.1] - ys[a.1]),
            )
        };
        let h = 2.0 / 40.0;
        for s in zero_segments(&values, linear) {
            for p in s {
                let d = (p.0 * p.0 + p.1 * p.1).sqrt() - r;
                assert!(d.abs() < h * h, "{p:?}: {d}");
            }
        }
    }

    /// A saddle cell gets two segments; a cell with a NaN corner none.
    #[test]
    fn saddles_and_holes() {
        let values = vec![vec![-1.0, 1.0], vec![1.0, -1.0]];
        let mid =
            |a: Node, b: Node, _: f64, _: f64| (0.5 * (a.0 + b.0) as f64, 0.5 * (a.1 + b.1) as f64);
        assert_eq!(zero_segments(&values, mid).len(), 2);
        let values = vec![vec![-1.0, f64::NAN], vec![1.0, 1.0]];
        assert!(zero_segments(&values, mid).is_empty());
    }
}
