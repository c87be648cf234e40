//! A surface's optical response read from a table ([`Table`]): the force
//! factors (f_x, f_y) of a mirror over its angle of incidence ϑ, and
//! optionally over the wavelength λ, as RCWA and FDTD codes tabulate them
//! (`docs/designs.md`, "A sail from an RCWA table").
//!
//! The table is a CSV file with a header naming its columns: `angle`
//! (radians), `fx`, `fy`, and for a two-axis table `wavelength`; other
//! columns are ignored, blank lines and lines starting with `#` skipped.
//! A one-axis table's angles increase strictly (any spacing); a two-axis
//! table is a full grid in long format, one axis running inside the
//! other, each increasing strictly.
//!
//! Between the points the response is the not-a-knot cubic spline (the
//! one SciPy's `CubicSpline` makes by default): C² everywhere, with its
//! third derivative also continuous at the second and the last but one
//! point, so that near the ends it is as accurate as inside. Its error is
//! O(h⁴) in the values and O(h³) in the first derivative, which is what a
//! linearisation reads. Over two axes it is the tensor product of two such
//! splines (bicubic, C² in each variable): the one-axis spline along the
//! angle at every wavelength of the grid, then each of its polynomial
//! coefficients splined along the wavelength. Each cell holds its
//! polynomial Σ c_mn u^m w^n (u, w the distances from the cell's lower
//! corner), evaluated over any [`Scalar`], so that dual numbers read the
//! interpolant's exact derivatives.
//!
//! A read outside the table's range (or at a NaN) is NaN, never an
//! extrapolation; the design adds validity conditions that keep each
//! mirror's angle (and wavelength) inside, so that the commands name the
//! table when a state leaves it.

use sailstab_model::sail::{c, Scalar};

/// What is wrong with a table: its line (1-based; 0 for the file as a
/// whole) and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableError {
    pub line: usize,
    pub message: String,
}

impl std::fmt::Display for TableError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.line, self.message)
    }
}

impl std::error::Error for TableError {}

/// The fewest points an axis may have (the not-a-knot spline's four).
pub const MIN_POINTS: usize = 4;

/// The most rows a table may have (a 1000 × 1000 grid, and room).
pub const MAX_ROWS: usize = 4_000_000;

/// A tabulated optical response and its spline.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file as the design names it (messages name it so).
    pub origin: String,
    /// The angle grid, increasing.
    pub angles: Vec<f64>,
    /// The wavelength grid, increasing, for a two-axis table.
    pub wavelengths: Option<Vec<f64>>,
    /// The data rows read.
    pub rows: usize,
    /// The tabulated values, [fx, fy], angle-major: `values[c][i·nw + j]`
    /// at angle i and wavelength j (nw = 1 on one axis).
    values: [Vec<f64>; 2],
    /// Per component, per cell (i·(nw − 1) + j; one column on one axis):
    /// c[m][n] of Σ c_mn u^m w^n.
    cells: [Vec<[[f64; 4]; 4]>; 2],
}

/// The not-a-knot cubic spline through (x_i, y_i), n ≥ 4, x increasing:
/// per interval i the coefficients [a, b, c, d] of
/// a + b u + c u² + d u³, u = x − x_i.
pub fn not_a_knot(x: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = x.len();
    assert!(n >= MIN_POINTS && y.len() == n, "a spline needs 4 points");
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let s: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // The second derivatives M_1 … M_{n−2}: rows i = 1 … n−2 of
    // h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6(s_i − s_{i−1}),
    // with M_0 and M_{n−1} eliminated by the not-a-knot conditions
    // (M_1 − M_0)/h_0 = (M_2 − M_1)/h_1 and its mirror at the end.
    let m = n - 2;
    let (mut lower, mut diag, mut upper, mut rhs) =
        (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for r in 0..m {
        let i = r + 1;
        lower[r] = h[i - 1];
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        upper[r] = h[i];
        rhs[r] = 6.0 * (s[i] - s[i - 1]);
    }
    // M_0 = ((h_0 + h_1) M_1 − h_0 M_2)/h_1.
    let (h0, h1) = (h[0], h[1]);
    diag[0] += h0 * (h0 + h1) / h1;
    upper[0] -= h0 * h0 / h1;
    // M_{n−1} = ((h_{n−2} + h_{n−3}) M_{n−2} − h_{n−2} M_{n−3})/h_{n−3}.
    let (ha, hb) = (h[n - 2], h[n - 3]);
    diag[m - 1] += ha * (ha + hb) / hb;
    lower[m - 1] -= ha * ha / hb;
    // n = 4: one equation pair, both rows changed, the coupling counted
    // in both; the Thomas algorithm handles every m ≥ 2 (diagonally
    // dominant, no pivoting needed).
    for r in 1..m {
        let w = lower[r] / diag[r - 1];
        diag[r] -= w * upper[r - 1];
        rhs[r] -= w * rhs[r - 1];
    }
    let mut mm = vec![0.0; n];
    mm[m] = rhs[m - 1] / diag[m - 1];
    for r in (0..m - 1).rev() {
        mm[r + 1] = (rhs[r] - upper[r] * mm[r + 2]) / diag[r];
    }
    mm[0] = ((h0 + h1) * mm[1] - h0 * mm[2]) / h1;
    mm[n - 1] = ((ha + hb) * mm[n - 2] - ha * mm[n - 3]) / hb;
    (0..n - 1)
        .map(|i| {
            [
                y[i],
                s[i] - h[i] * (2.0 * mm[i] + mm[i + 1]) / 6.0,
                mm[i] / 2.0,
                (mm[i + 1] - mm[i]) / (6.0 * h[i]),
            ]
        })
        .collect()
}

/// How far past its ends a grid still holds a read, relative to its
/// range: the ends count as inside, to rounding (a parameter range that
/// ends at a table's last wavelength reads it there).
pub const EDGE: f64 = 1e-12;

/// The range [first − e, last + e] of `grid` that reads are taken in,
/// e = [`EDGE`] × (last − first).
pub fn read_range(grid: &[f64]) -> (f64, f64) {
    let (first, last) = (grid[0], grid[grid.len() - 1]);
    let e = EDGE * (last - first);
    (first - e, last + e)
}

/// The interval of `grid` that holds `x` (the first and last past the
/// ends, within [`read_range`]); `None` outside or at NaN.
fn interval(grid: &[f64], x: f64) -> Option<usize> {
    let (first, last) = read_range(grid);
    if !(x >= first && x <= last) {
        return None;
    }
    Some(
        grid.partition_point(|&g| g <= x)
            .saturating_sub(1)
            .min(grid.len() - 2),
    )
}

/// The falling factorial m (m − 1) … (m − d + 1).
fn falling(m: usize, d: u8) -> f64 {
    (0..d as usize).map(|k| (m - k) as f64).product()
}

/// Σ_{m ≥ d} coef[m] m!/(m − d)! u^(m − d), by Horner.
fn poly<S: Scalar>(coef: [f64; 4], d: u8, u: S) -> S {
    let mut acc: S = S::zero();
    for m in (d as usize..4).rev() {
        acc = acc * u + c::<S>(coef[m] * falling(m, d));
    }
    acc
}

/// A parsed row: its line and its values.
struct Row {
    line: usize,
    angle: f64,
    wavelength: Option<f64>,
    f: [f64; 2],
}

impl Table {
    /// Reads a table's CSV `text`; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Table, TableError> {
        let err = |line: usize, message: String| TableError { line, message };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| {
            err(
                0,
                "empty: a table needs a header (angle,fx,fy[,wavelength]) and rows".into(),
            )
        })?;
        let names: Vec<String> = header
            .split(',')
            .map(|h| h.trim().trim_matches('"').to_ascii_lowercase())
            .collect();
        let column = |name: &str| -> Result<Option<usize>, TableError> {
            let found: Vec<usize> = (0..names.len()).filter(|&i| names[i] == name).collect();
            match found.len() {
                0 => Ok(None),
                1 => Ok(Some(found[0])),
                _ => Err(err(header_line, format!("column '{name}' named twice"))),
            }
        };
        let need = |name: &str| -> Result<usize, TableError> {
            column(name)?.ok_or_else(|| {
                err(
                    header_line,
                    format!(
                        "no column '{name}' in the header '{header}': a table has the columns \
                         angle,fx,fy (and wavelength for two axes)"
                    ),
                )
            })
        };
        let (ia, ix, iy) = (need("angle")?, need("fx")?, need("fy")?);
        let iw = column("wavelength")?;
        let mut rows: Vec<Row> = Vec::new();
        for (line, l) in lines {
            if rows.len() >= MAX_ROWS {
                return Err(err(line, format!("more than {MAX_ROWS} rows")));
            }
            let fields: Vec<&str> = l.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(err(
                    line,
                    format!(
                        "{} fields where the header has {} columns",
                        fields.len(),
                        names.len()
                    ),
                ));
            }
            let number = |i: usize| -> Result<f64, TableError> {
                let v: f64 = fields[i].parse().map_err(|_| {
                    err(
                        line,
                        format!("{} = '{}' is not a number", names[i], fields[i]),
                    )
                })?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(err(line, format!("{} = {v} is not finite", names[i])))
                }
            };
            rows.push(Row {
                line,
                angle: number(ia)?,
                wavelength: iw.map(number).transpose()?,
                f: [number(ix)?, number(iy)?],
            });
        }
        let last_line = rows.last().map_or(header_line, |r| r.line);
        match iw {
            None => Table::one_axis(origin, &rows, last_line),
            Some(_) => Table::two_axes(origin, &rows, last_line),
        }
    }

    /// Reads the table at `path`; `origin` names it in messages.
    pub fn read(path: &std::path::Path, origin: &str) -> Result<Table, TableError> {
        let text = std::fs::read_to_string(path).map_err(|e| TableError {
            line: 0,
            message: format!("cannot read {}: {e}", path.display()),
        })?;
        Table::parse(&text, origin)
    }

    fn one_axis(origin: &str, rows: &[Row], last_line: usize) -> Result<Table, TableError> {
        if rows.len() < MIN_POINTS {
            return Err(TableError {
                line: last_line,
                message: format!(
                    "{} rows: a table needs at least {MIN_POINTS} angles",
                    rows.len()
                ),
            });
        }
        for w in rows.windows(2) {
            if w[1].angle <= w[0].angle {
                let what = if w[1].angle == w[0].angle {
                    "repeats"
                } else {
                    "is below"
                };
                return Err(TableError {
                    line: w[1].line,
                    message: format!(
                        "angle {} {what} the angle {} of line {}: the angles must increase \
                         strictly",
                        w[1].angle, w[0].angle, w[0].line
                    ),
                });
            }
        }
        let angles: Vec<f64> = rows.iter().map(|r| r.angle).collect();
        let values: [Vec<f64>; 2] = std::array::from_fn(|k| rows.iter().map(|r| r.f[k]).collect());
        let cells = std::array::from_fn(|k| {
            not_a_knot(&angles, &values[k])
                .into_iter()
                .map(|p| {
                    let mut cell = [[0.0; 4]; 4];
                    for (m, v) in p.into_iter().enumerate() {
                        cell[m][0] = v;
                    }
                    cell
                })
                .collect()
        });
        Ok(Table {
            origin: origin.into(),
            angles,
            wavelengths: None,
            rows: rows.len(),
            values,
            cells,
        })
    }

    fn two_axes(origin: &str, rows: &[Row], last_line: usize) -> Result<Table, TableError> {
        let fail = |line: usize, message: String| Err(TableError { line, message });
        if rows.len() < MIN_POINTS * MIN_POINTS {
            return fail(
                last_line,
                format!(
                    "{} rows: a two-axis table needs at least {MIN_POINTS} angles × \
                     {MIN_POINTS} wavelengths",
                    rows.len()
                ),
            );
        }
        let w = |r: &Row| r.wavelength.unwrap_or(f64::NAN);
        // Which axis runs inside: the one that changes between rows 1 and 2.
        let angle_inside = w(&rows[0]) == w(&rows[1]);
        type Axis = fn(&Row) -> f64;
        let (outer, inner): (Axis, Axis) = if angle_inside {
            (|r| r.wavelength.unwrap_or(f64::NAN), |r| r.angle)
        } else {
            (|r| r.angle, |r| r.wavelength.unwrap_or(f64::NAN))
        };
        let (inner_name, outer_name) = if angle_inside {
            ("angle", "wavelength")
        } else {
            ("wavelength", "angle")
        };
        let n_inner = rows
            .iter()
            .take_while(|r| outer(r) == outer(&rows[0]))
            .count();
        let inner_grid: Vec<f64> = rows[..n_inner].iter().map(inner).collect();
        let grid_rule = format!(
            "a two-axis table is a full grid, the {inner_name} running inside the {outer_name}, \
             each increasing strictly"
        );
        for (k, r) in rows.iter().enumerate() {
            let (block, at) = (k / n_inner, k % n_inner);
            let first = &rows[block * n_inner];
            if outer(r) != outer(first) {
                return fail(
                    r.line,
                    format!(
                        "{outer_name} {} where {} (of line {}) continues: the block of \
                         {n_inner} {inner_name}s is cut short ({grid_rule})",
                        outer(r),
                        outer(first),
                        first.line
                    ),
                );
            }
            if at == 0 && block > 0 && outer(r) <= outer(&rows[k - n_inner]) {
                return fail(
                    r.line,
                    format!(
                        "{outer_name} {} is not above the {} of line {} ({grid_rule})",
                        outer(r),
                        outer(&rows[k - n_inner]),
                        rows[k - n_inner].line
                    ),
                );
            }
            if inner(r) != inner_grid[at]
                || (block == 0 && at > 0 && inner(r) <= inner_grid[at - 1])
            {
                return fail(
                    r.line,
                    format!(
                        "{inner_name} {} where the grid's {inner_name} {} of line {} belongs \
                         ({grid_rule})",
                        inner(r),
                        inner_grid[at],
                        rows[at].line
                    ),
                );
            }
        }
        if !rows.len().is_multiple_of(n_inner) {
            return fail(
                last_line,
                format!(
                    "{} rows are not whole blocks of {n_inner} {inner_name}s: the grid is \
                     ragged ({grid_rule})",
                    rows.len()
                ),
            );
        }
        let n_outer = rows.len() / n_inner;
        let outer_grid: Vec<f64> = (0..n_outer).map(|b| outer(&rows[b * n_inner])).collect();
        let (angles, wavelengths) = if angle_inside {
            (inner_grid, outer_grid)
        } else {
            (outer_grid, inner_grid)
        };
        for (name, grid) in [("angle", &angles), ("wavelength", &wavelengths)] {
            if grid.len() < MIN_POINTS {
                return fail(
                    last_line,
                    format!(
                        "{} {name}s: a table needs at least {MIN_POINTS} on each axis",
                        grid.len()
                    ),
                );
            }
        }
        let (na, nw) = (angles.len(), wavelengths.len());
        let mut values: [Vec<f64>; 2] = [vec![0.0; na * nw], vec![0.0; na * nw]];
        for (k, r) in rows.iter().enumerate() {
            let (i, j) = if angle_inside {
                (k % n_inner, k / n_inner)
            } else {
                (k / n_inner, k % n_inner)
            };
            for (comp, v) in values.iter_mut().enumerate() {
                v[i * nw + j] = r.f[comp];
            }
        }
        let cells = std::array::from_fn(|comp| {
            // Along the angle at every wavelength: a[j][i] = [c_0 … c_3].
            let along: Vec<Vec<[f64; 4]>> = (0..nw)
                .map(|j| {
                    let y: Vec<f64> = (0..na).map(|i| values[comp][i * nw + j]).collect();
                    not_a_knot(&angles, &y)
                })
                .collect();
            let mut cells = vec![[[0.0; 4]; 4]; (na - 1) * (nw - 1)];
            for i in 0..na - 1 {
                for m in 0..4 {
                    let y: Vec<f64> = (0..nw).map(|j| along[j][i][m]).collect();
                    for (j, p) in not_a_knot(&wavelengths, &y).into_iter().enumerate() {
                        cells[i * (nw - 1) + j][m] = p;
                    }
                }
            }
            cells
        });
        Ok(Table {
            origin: origin.into(),
            angles,
            wavelengths: Some(wavelengths),
            rows: rows.len(),
            values,
            cells,
        })
    }

    /// Whether the table has a wavelength axis.
    pub fn has_wavelength(&self) -> bool {
        self.wavelengths.is_some()
    }

    /// ∂^da/∂ϑ^da ∂^dw/∂λ^dw of component `comp` (0: f_x, 1: f_y) of the
    /// interpolant at (ϑ, λ) (λ ignored on one axis, where any dw > 0 is
    /// 0); NaN outside the table.
    pub fn at<S: Scalar>(&self, comp: usize, da: u8, dw: u8, angle: S, wavelength: S) -> S {
        let Some(i) = interval(&self.angles, angle.re()) else {
            return c(f64::NAN);
        };
        let u = angle - c::<S>(self.angles[i]);
        let cells = &self.cells[comp];
        match &self.wavelengths {
            None => {
                if dw > 0 {
                    return S::zero();
                }
                poly(cells[i].map(|row| row[0]), da, u)
            }
            Some(grid) => {
                let Some(j) = interval(grid, wavelength.re()) else {
                    return c(f64::NAN);
                };
                let w = wavelength - c::<S>(grid[j]);
                let cell = &cells[i * (grid.len() - 1) + j];
                // Σ_m (∂^da u^m) Σ_n c_mn (∂^dw w^n).
                let mut acc: S = S::zero();
                for m in (da as usize..4).rev() {
                    acc = acc * u + poly(cell[m], dw, w) * c::<S>(falling(m, da));
                }
                acc
            }
        }
    }

    /// The value at grid point (angle i, wavelength j).
    pub fn value_at(&self, comp: usize, i: usize, j: usize) -> f64 {
        let nw = self.wavelengths.as_ref().map_or(1, Vec::len);
        self.values[comp][i * nw + j]
    }

    /// The range reads of the angle are taken in ([`read_range`]).
    pub fn angle_read_range(&self) -> (f64, f64) {
        read_range(&self.angles)
    }

    /// The range reads of the wavelength are taken in, on two axes.
    pub fn wavelength_read_range(&self) -> Option<(f64, f64)> {
        self.wavelengths.as_deref().map(read_range)
    }

    /// The table's [min, max] angles.
    pub fn angle_range(&self) -> (f64, f64) {
        (self.angles[0], self.angles[self.angles.len() - 1])
    }

    /// The table's [min, max] wavelengths, on two axes.
    pub fn wavelength_range(&self) -> Option<(f64, f64)> {
        self.wavelengths.as_ref().map(|g| (g[0], g[g.len() - 1]))
    }

    /// An estimate of the interpolation error: the spline of every other
    /// grid point (along each axis with at least 7 points) against the
    /// points it leaves out, the largest difference over both components.
    /// The full table's own error is about 1/16 of it (O(h⁴)).
    /// `None` where no axis has 7 points.
    pub fn half_resolution_error(&self) -> Option<f64> {
        let nw = self.wavelengths.as_ref().map_or(1, Vec::len);
        let keep = |n: usize| n >= 2 * MIN_POINTS - 1;
        let (na, thin_w) = (
            self.angles.len(),
            self.wavelengths.as_ref().is_some_and(|g| keep(g.len())),
        );
        if !keep(na) && !thin_w {
            return None;
        }
        let every_other = |n: usize, thin: bool| -> Vec<usize> {
            if thin {
                (0..n)
                    .step_by(2)
                    .chain(n.is_multiple_of(2).then_some(n - 1))
                    .collect()
            } else {
                (0..n).collect()
            }
        };
        let ia = every_other(na, keep(na));
        let iw = every_other(nw, thin_w);
        // The angle runs inside the wavelength.
        let mut text = String::from("angle,fx,fy,wavelength\n");
        for &j in &iw {
            for &i in &ia {
                let lambda = self.wavelengths.as_ref().map_or(0.0, |g| g[j]);
                text.push_str(&format!(
                    "{:e},{:e},{:e},{lambda:e}\n",
                    self.angles[i],
                    self.value_at(0, i, j),
                    self.value_at(1, i, j),
                ));
            }
        }
        if !self.has_wavelength() {
            text = text.replace(",wavelength", "").replace(",0e0\n", "\n");
        }
        let coarse = Table::parse(&text, "half").ok()?;
        let mut worst: f64 = 0.0;
        for i in 0..na {
            for j in 0..nw {
                if ia.contains(&i) && iw.contains(&j) {
                    continue;
                }
                let lambda = self.wavelengths.as_ref().map_or(0.0, |g| g[j]);
                for comp in 0..2 {
                    let v = coarse.at::<f64>(comp, 0, 0, self.angles[i], lambda);
                    worst = worst.max((v - self.value_at(comp, i, j)).abs());
                }
            }
        }
        Some(worst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;
    use sailstab_testkit::{assert_close, Stream};

    fn csv(rows: impl IntoIterator<Item = (f64, f64, f64)>) -> String {
        let mut t = String::from("angle,fx,fy\n");
        for (a, x, y) in rows {
            t.push_str(&format!("{a:e},{x:e},{y:e}\n"));
        }
        t
    }

    /// A cubic is its own not-a-knot spline, on any grid (exact up to
    /// rounding), with its derivatives.
    #[test]
    fn cubics_are_reproduced_exactly() {
        let p = |x: f64| 0.3 - 1.2 * x + 0.7 * x * x - 0.45 * x * x * x;
        let dp = |x: f64| -1.2 + 1.4 * x - 1.35 * x * x;
        let grid = [-0.9, -0.7, -0.2, 0.0, 0.15, 0.5, 0.55, 1.0];
        let t = Table::parse(&csv(grid.map(|a| (a, p(a), 2.0 * p(a)))), "cubic").unwrap();
        let mut s = Stream::new(5);
        for _ in 0..50 {
            let x = -0.9 + 1.9 * s.unit();
            assert_close!(t.at::<f64>(0, 0, 0, x, 0.0), p(x), 1e-14, 1.0);
            assert_close!(t.at::<f64>(1, 1, 0, x, 0.0), 2.0 * dp(x), 1e-13, 1.0);
            let d = t.at(0, 0, 0, Dual64::new(x, 1.0), Dual64::new(0.0, 0.0));
            assert_close!(d.eps, dp(x), 1e-13, 1.0);
        }
        // Four points: the one cubic through them.
        let t = Table::parse(&csv([0.0, 0.3, 0.4, 1.0].map(|a| (a, p(a), 0.0))), "four").unwrap();
        assert_close!(t.at::<f64>(0, 0, 0, 0.77, 0.0), p(0.77), 1e-14, 1.0);
    }

    /// The not-a-knot spline of a smooth function errs O(h⁴) in the value
    /// and O(h³) in the first derivative: halving the step divides the
    /// largest errors by about 16 and 8 (measured: > 12 and > 6).
    #[test]
    fn the_error_falls_with_the_fourth_and_third_power() {
        let f = |x: f64| x.cos().powi(3);
        let df = |x: f64| -3.0 * x.cos().powi(2) * x.sin();
        let errors = |n: usize| {
            let grid: Vec<f64> = (0..=n).map(|i| -1.0 + 2.0 * i as f64 / n as f64).collect();
            let t = Table::parse(&csv(grid.iter().map(|&a| (a, f(a), 0.0))), "f").unwrap();
            let (mut e0, mut e1): (f64, f64) = (0.0, 0.0);
            for k in 0..=2000 {
                let x = -1.0 + 2.0 * k as f64 / 2000.0;
                e0 = e0.max((t.at::<f64>(0, 0, 0, x, 0.0) - f(x)).abs());
                e1 = e1.max((t.at::<f64>(0, 1, 0, x, 0.0) - df(x)).abs());
            }
            (e0, e1)
        };
        let (a, b) = (errors(20), errors(40));
        assert!(a.0 / b.0 > 12.0, "{a:?} {b:?}");
        assert!(a.1 / b.1 > 6.0, "{a:?} {b:?}");
    }

    /// The bicubic spline reproduces a product of cubics exactly, its
    /// mixed derivatives too, and either axis order reads the same.
    #[test]
    fn two_axes_reproduce_bicubics_in_either_order() {
        let p = |a: f64, w: f64| {
            (1.0 + a - 0.5 * a.powi(3)) * (0.2 - w + 0.3 * w.powi(2) + 0.1 * w.powi(3))
        };
        let pa =
            |a: f64, w: f64| (1.0 - 1.5 * a * a) * (0.2 - w + 0.3 * w.powi(2) + 0.1 * w.powi(3));
        let paw = |a: f64, w: f64| (1.0 - 1.5 * a * a) * (-1.0 + 0.6 * w + 0.3 * w * w);
        let angles = [-0.5, -0.2, 0.0, 0.1, 0.4];
        let waves = [1.0, 1.1, 1.3, 1.35, 1.6, 2.0];
        let mut by_w = String::from("wavelength,angle,fx,fy,note\n");
        for w in waves {
            for a in angles {
                by_w.push_str(&format!("{w},{a},{},{},x\n", p(a, w), -p(a, w)));
            }
        }
        let mut by_a = String::from("angle,wavelength,fx,fy,note\n");
        for a in angles {
            for w in waves {
                by_a.push_str(&format!("{a},{w},{},{},x\n", p(a, w), -p(a, w)));
            }
        }
        let (t1, t2) = (
            Table::parse(&by_w, "w").unwrap(),
            Table::parse(&by_a, "a").unwrap(),
        );
        assert_eq!(t1.angles, angles.to_vec());
        assert_eq!(t1.wavelengths, Some(waves.to_vec()));
        let mut s = Stream::new(11);
        for _ in 0..40 {
            let (a, w) = (-0.5 + 0.9 * s.unit(), 1.0 + s.unit());
            for t in [&t1, &t2] {
                assert_close!(t.at::<f64>(0, 0, 0, a, w), p(a, w), 1e-13, 1.0);
                assert_close!(t.at::<f64>(1, 1, 0, a, w), -pa(a, w), 1e-12, 1.0);
                assert_close!(t.at::<f64>(0, 1, 1, a, w), paw(a, w), 1e-11, 1.0);
            }
        }
    }

    /// Outside the table (or at NaN) a read is NaN, never extrapolated
    /// (past the ends by more than [`EDGE`] of the range).
    #[test]
    fn reads_outside_are_nan() {
        let t = Table::parse(&csv((0..5).map(|i| (i as f64, 1.0, 2.0))), "t").unwrap();
        assert!(t.at::<f64>(0, 0, 0, -1e-9, 0.0).is_nan());
        assert!(t.at::<f64>(0, 0, 0, 4.0 + 1e-9, 0.0).is_nan());
        assert!(t.at::<f64>(0, 0, 0, f64::NAN, 0.0).is_nan());
        assert_eq!(t.at::<f64>(1, 0, 0, 4.0, 0.0), 2.0);
        assert_eq!(t.at::<f64>(1, 0, 0, 0.0, 0.0), 2.0);
        // The ends count as inside, to rounding.
        assert_eq!(t.at::<f64>(1, 0, 0, 4.0 + 1e-12, 0.0), 2.0);
        assert!(t.at::<f64>(1, 0, 0, 4.0 + 1e-11, 0.0).is_nan());
    }

    /// Each malformed table is refused at its line.
    #[test]
    fn malformed_tables_are_refused_at_their_line() {
        let good = "angle,fx,fy\n0,0,1\n0.1,0,1\n0.2,0,1\n0.3,0,1\n";
        assert!(Table::parse(good, "t").is_ok());
        for (text, line, says) in [
            ("", 0, "empty"),
            ("angle,fx\n0,1\n", 1, "no column 'fy'"),
            ("angle,fx,fy,fx\n", 1, "named twice"),
            ("angle,fx,fy\n0,0,1\n0.1,0\n", 3, "2 fields"),
            ("angle,fx,fy\n0,0,1\n0.1,zero,1\n", 3, "not a number"),
            ("angle,fx,fy\n0,0,1\n0.1,0,inf\n", 3, "not finite"),
            ("angle,fx,fy\n0,0,1\n0.1,0,NaN\n", 3, "not finite"),
            (
                "angle,fx,fy\n0,0,1\n0.2,0,1\n0.1,0,1\n0.3,0,1\n",
                4,
                "below",
            ),
            (
                "angle,fx,fy\n0,0,1\n0.1,0,1\n# c\n0.1,0,1\n0.3,0,1\n",
                5,
                "repeats",
            ),
            ("angle,fx,fy\n0,0,1\n0.1,0,1\n0.2,0,1\n", 4, "at least 4"),
        ] {
            let e = Table::parse(text, "t").unwrap_err();
            assert_eq!(e.line, line, "{text:?}: {e}");
            assert!(e.message.contains(says), "{text:?}: {e}");
        }
        // Two axes: ragged, a cut block, an unsorted block, too few.
        let grid = |skip: Option<usize>, swap: bool| {
            let mut t = String::from("angle,wavelength,fx,fy\n");
            let mut k = 0;
            for i in 0..5 {
                for j in 0..4 {
                    k += 1;
                    if Some(k) == skip {
                        continue;
                    }
                    let (a, w) = (
                        0.1 * i as f64,
                        if swap && k == 7 { 9.0 } else { 1.0 + j as f64 },
                    );
                    t.push_str(&format!("{a},{w},0,1\n"));
                }
            }
            t
        };
        assert!(Table::parse(&grid(None, false), "g").is_ok());
        let e = Table::parse(&grid(Some(20), false), "g").unwrap_err();
        assert!(e.message.contains("ragged"), "{e}");
        let e = Table::parse(&grid(Some(6), false), "g").unwrap_err();
        assert!(
            e.message.contains("belongs") || e.message.contains("cut short"),
            "{e}"
        );
        let e = Table::parse(&grid(None, true), "g").unwrap_err();
        assert_eq!(e.line, 8, "{e}");
        let e = Table::parse("angle,wavelength,fx,fy\n0,1,0,1\n0,2,0,1\n", "g").unwrap_err();
        assert!(e.message.contains("at least 4"), "{e}");
    }

    /// The half-resolution estimate is about 16× the table's own error.
    #[test]
    fn the_half_resolution_estimate_bounds_the_error() {
        let f = |x: f64| x.cos().powi(3);
        let grid: Vec<f64> = (0..=40).map(|i| -1.0 + 2.0 * i as f64 / 40.0).collect();
        let t = Table::parse(&csv(grid.iter().map(|&a| (a, f(a), 0.0))), "f").unwrap();
        let est = t.half_resolution_error().unwrap();
        let mut own: f64 = 0.0;
        for k in 0..=4000 {
            let x = -1.0 + 2.0 * k as f64 / 4000.0;
            own = own.max((t.at::<f64>(0, 0, 0, x, 0.0) - f(x)).abs());
        }
        assert!(est > own && est < 100.0 * own, "{est} {own}");
    }
}
