//! Curves against a shared horizontal axis in stacked panels: Fig. 4 (every
//! element of q and q̇ against t) and Fig. 5 (r_H and W_Γ against t); and
//! the horizontal axis every figure shares, linear or logarithmic
//! ([`XAxis`]).

use crate::{bounds, finite, tick, Figure, PlotError, FONT, PALETTE};
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

/// A horizontal axis from `lo` to `hi`, linear or in log₁₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XAxis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl XAxis {
    pub fn new(lo: f64, hi: f64, log: bool) -> XAxis {
        XAxis { lo, hi, log }
    }

    fn f(&self, v: f64) -> f64 {
        if self.log {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    }

    /// Where `v` lies along the axis, 0 at `lo` and 1 at `hi`.
    pub fn fraction(&self, v: f64) -> f64 {
        (self.f(v) - self.f(self.lo)) / (self.f(self.hi) - self.f(self.lo))
    }

    /// The value at fraction `t` of the axis (the inverse of
    /// [`Self::fraction`]).
    pub fn at_fraction(&self, t: f64) -> f64 {
        let u = self.f(self.lo) + t * (self.f(self.hi) - self.f(self.lo));
        if self.log {
            10f64.powf(u)
        } else {
            u
        }
    }

    /// Ticks: decades on a log axis (with 2 and 5 between when there are
    /// few), round steps of 1, 2 or 5 times a power of ten on a linear one.
    pub fn ticks(&self, max: usize) -> Vec<f64> {
        if self.log {
            let (a, b) = (
                self.lo.log10().ceil() as i32,
                self.hi.log10().floor() as i32,
            );
            let mut t: Vec<f64> = (a..=b).map(|e| 10f64.powi(e)).collect();
            if t.len() < 3 {
                t = (a - 1..=b)
                    .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
                    .filter(|v| *v >= self.lo * 0.999_999 && *v <= self.hi * 1.000_001)
                    .collect();
            }
            if t.len() > max.max(2) {
                let step = t.len().div_ceil(max.max(2));
                t = t.into_iter().step_by(step).collect();
            }
            t
        } else {
            nice_ticks(self.lo, self.hi, max.clamp(2, 12))
        }
    }
}

/// Round ticks between `lo` and `hi`, at most about `max` of them.
pub fn nice_ticks(lo: f64, hi: f64, max: usize) -> Vec<f64> {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 {
        return vec![lo];
    }
    let raw = span / max as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= max as f64)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| if k == 0 { 0.0 } else { k as f64 * step })
        .collect()
}

impl Ranged for XAxis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = (self.f(self.lo), self.f(self.hi));
        let t = (self.f(*value) - a) / (b - a);
        limit.0 + (t * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        self.ticks(hint.max_num_points().min(10))
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl XAxis {
    /// A tick's label, in one style along the axis: on a log axis of
    /// decades alone, powers of ten (10⁻⁴, 10⁻³); where 2 and 5 stand
    /// between the decades, plain decimals if every tick reads as one
    /// (1, 2, 5, 10, 20), else m×10ⁿ throughout (10⁻³, 2×10⁻³, 5×10⁻³);
    /// on a linear axis [`tick`].
    pub fn label(&self, value: f64) -> String {
        if !(self.log && value > 0.0) {
            return tick(value);
        }
        let ticks = self.ticks(10);
        let decade = |v: f64| (v.log10() - v.log10().round()).abs() < 1e-9;
        let decimal = |v: f64| (1e-3..1e4).contains(&v);
        if !ticks.iter().all(|&t| decade(t)) && ticks.iter().all(|&t| decimal(t)) {
            return tick(value);
        }
        let d = value.log10().floor();
        let m = value / 10f64.powf(d);
        if decade(value) {
            let e = value.log10().round() as i32;
            format!("10{}", crate::symlog::superscript(e))
        } else if (m - m.round()).abs() < 1e-9 {
            format!("{}×10{}", m.round(), crate::symlog::superscript(d as i32))
        } else {
            tick(value)
        }
    }
}

impl ValueFormatter<f64> for XAxis {
    /// [`XAxis::label`].
    fn format_ext(&self, value: &f64) -> String {
        self.label(*value)
    }
}

/// One curve of a panel: its samples, and where the run's own solution is
/// known between them, its range in fine time bins.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub y: Vec<f64>,
    pub bins: Option<Bins>,
}

/// A curve's least and greatest value in each of `lo.len()` equal bins of
/// [x0, x1] (from a run's dense output: what happens between samples).
#[derive(Debug, Clone, PartialEq)]
pub struct Bins {
    pub x0: f64,
    pub x1: f64,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// The range of `y` in each of `columns` equal columns of [x0, x1] (NaN
/// where a column holds nothing): from `bins`, every bin that overlaps a
/// column, where there are bins; else from the samples joined by straight
/// lines (the samples in the column and the lines' values at its edges).
/// A pixel column drawn from its range shows an oscillation finer than a
/// pixel as the band it fills, and a resolved curve as a line.
pub fn column_ranges(
    x: &[f64],
    y: &[f64],
    bins: Option<&Bins>,
    (x0, x1): (f64, f64),
    columns: usize,
) -> Vec<(f64, f64)> {
    let mut r = vec![(f64::INFINITY, f64::NEG_INFINITY); columns];
    let width = (x1 - x0) / columns as f64;
    let col = |t: f64| (((t - x0) / width).floor().max(0.0) as usize).min(columns - 1);
    let mut take = |j: usize, v: f64| {
        r[j].0 = r[j].0.min(v);
        r[j].1 = r[j].1.max(v);
    };
    // The last column that holds points strictly before `t`.
    let before = |t: f64| ((((t - x0) / width).ceil() as i64 - 1).max(0) as usize).min(columns - 1);
    match bins {
        Some(b) => {
            let w = (b.x1 - b.x0) / b.lo.len() as f64;
            for (i, (&lo, &hi)) in b.lo.iter().zip(&b.hi).enumerate() {
                let (a, e) = (b.x0 + w * i as f64, b.x0 + w * (i + 1) as f64);
                for j in col(a)..=before(e).max(col(a)) {
                    take(j, lo);
                    take(j, hi);
                }
            }
        }
        None => {
            let n = x.len().min(y.len());
            if n == 1 {
                take(col(x[0]), y[0]);
            }
            // Each line between samples at its ends within each column.
            for k in 1..n {
                let (ta, tb) = (x[k - 1], x[k]);
                if tb < ta {
                    continue;
                }
                let at = |t: f64| {
                    if tb > ta {
                        y[k - 1] + (y[k] - y[k - 1]) * (t - ta) / (tb - ta)
                    } else {
                        y[k]
                    }
                };
                for j in col(ta)..=col(tb) {
                    let a = x0 + width * j as f64;
                    let (ca, cb) = (ta.max(a), tb.min(a + width));
                    if ca <= cb {
                        take(j, at(ca));
                        take(j, at(cb));
                    }
                }
            }
        }
    }
    r.into_iter()
        .map(|(lo, hi)| {
            if lo > hi {
                (f64::NAN, f64::NAN)
            } else {
                (lo, hi)
            }
        })
        .collect()
}

/// One panel: its vertical axis label and its curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub y_label: String,
    pub curves: Vec<Curve>,
}

/// Panels in a grid of `columns` columns, filled row by row, sharing the
/// horizontal axis `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelsFigure {
    pub x: Vec<f64>,
    pub x_label: String,
    pub log_x: bool,
    pub panels: Vec<Panel>,
    pub columns: usize,
}

impl PanelsFigure {
    pub fn validate(&self) -> Result<(), PlotError> {
        finite("t", &self.x)?;
        if self.x.len() < 2 {
            return Err(PlotError::Data(format!(
                "{} sample(s): a curve needs at least 2",
                self.x.len()
            )));
        }
        if self.panels.is_empty() {
            return Err(PlotError::Data("no panels to draw".into()));
        }
        for p in &self.panels {
            if p.curves.is_empty() {
                return Err(PlotError::Data(format!("{}: no curves", p.y_label)));
            }
            for c in &p.curves {
                if c.y.len() != self.x.len() {
                    return Err(PlotError::Data(format!(
                        "{}: {} values for {} times",
                        c.label,
                        c.y.len(),
                        self.x.len()
                    )));
                }
                finite(&c.label, &c.y)?;
            }
        }
        Ok(())
    }
}

impl Figure for PanelsFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols);
        let cells = area.split_evenly((rows, cols));
        let (x0, x1) = bounds(self.x.iter().copied()).unwrap_or((0.0, 1.0));
        let ticks = (FONT, 13).into_font();
        for (k, (p, cell)) in self.panels.iter().zip(&cells).enumerate() {
            let last_row = k / cols == rows - 1 || k + cols >= self.panels.len();
            let (y0, y1) = bounds(p.curves.iter().flat_map(|c| match &c.bins {
                Some(b) => b.lo.iter().chain(&b.hi).copied().collect::<Vec<_>>(),
                None => c.y.clone(),
            }))
            .unwrap_or((0.0, 1.0));
            let pad = 0.06 * (y1 - y0);
            let mut chart = ChartBuilder::on(cell)
                .margin(8)
                .margin_right(24)
                .x_label_area_size(if last_row { 40 } else { 18 })
                .y_label_area_size(82)
                .build_cartesian_2d(
                    XAxis::new(x0, x1, self.log_x),
                    XAxis::new(y0 - pad, y1 + pad, false),
                )
                .map_err(PlotError::draw)?;
            crate::inspect::note_region(chart.plotting_area().get_pixel_range());
            let mut mesh = chart.configure_mesh();
            mesh.label_style(ticks.clone())
                .y_labels(6)
                .light_line_style(WHITE)
                .bold_line_style(BLACK.mix(0.08));
            if !last_row {
                mesh.x_label_formatter(&|_| String::new());
            }
            mesh.draw().map_err(PlotError::draw)?;
            crate::text::axis_labels(
                cell,
                &chart.plotting_area().get_pixel_range(),
                (last_row.then_some(self.x_label.as_str()), Some(&p.y_label)),
                (72, 31),
            )?;
            let (w, h) = chart.plotting_area().dim_in_pixel();
            let (w, h) = (w.max(1) as usize, h.max(1) as f64);
            let dy = (y1 - y0 + 2.0 * pad) / h;
            for (j, c) in p.curves.iter().enumerate() {
                let colour = PALETTE[j % PALETTE.len()];
                // Each pixel column its range, half a pixel more each way
                // (a flat stretch is a line two pixels tall), and each run
                // of columns one outline.
                let ranges = column_ranges(&self.x, &c.y, c.bins.as_ref(), (x0, x1), w);
                let marks = band_outlines(&ranges, (x0, x1), 0.5 * dy)
                    .into_iter()
                    .map(move |outline| Polygon::new(outline, colour.filled()));
                chart
                    .draw_series(marks)
                    .map_err(PlotError::draw)?
                    .label(c.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
            }
            if p.curves.len() > 1 {
                let names: Vec<String> = p.curves.iter().map(|c| c.label.clone()).collect();
                crate::legend(
                    &mut chart,
                    SeriesLabelPosition::UpperRight,
                    ticks.clone(),
                    &names,
                )?;
            }
        }
        Ok(())
    }
}

/// The outlines of a curve drawn from its pixel columns' ranges (as
/// [`column_ranges`] gives them, NaN where a column holds nothing, across
/// [x0, x1]): each column's range widened by `pad` each way, 2 columns
/// wide so that neighbours join, and each run of columns that hold
/// something as one outline: a staircase along its top, left to right,
/// and back along its bottom (one path in an SVG, not a rectangle per
/// pixel).
pub fn band_outlines(
    ranges: &[(f64, f64)],
    (x0, x1): (f64, f64),
    pad: f64,
) -> Vec<Vec<(f64, f64)>> {
    let w = ranges.len();
    if w == 0 {
        return Vec::new();
    }
    let dx = (x1 - x0) / w as f64;
    let held = |j: usize| ranges.get(j).filter(|r| r.0.is_finite() && r.1.is_finite());
    // Column j is covered by its own mark and by its left neighbour's.
    let cover = |j: usize| -> Option<(f64, f64)> {
        let own = held(j);
        let left = j.checked_sub(1).and_then(held);
        match (own, left) {
            (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
            (Some(a), None) | (None, Some(a)) => Some(*a),
            (None, None) => None,
        }
    };
    let mut out = Vec::new();
    let mut j = 0;
    while j < w {
        if cover(j).is_none() {
            j += 1;
            continue;
        }
        let start = j;
        while j < w && cover(j).is_some() {
            j += 1;
        }
        let columns: Vec<(f64, f64, f64, f64)> = (start..j)
            .filter_map(|k| {
                let (lo, hi) = cover(k)?;
                let a = x0 + dx * k as f64;
                Some((a, (a + dx).min(x1), lo - pad, hi + pad))
            })
            .collect();
        let mut outline = Vec::with_capacity(4 * columns.len());
        for &(a, b, _, hi) in &columns {
            outline.push((a, hi));
            outline.push((b, hi));
        }
        for &(a, b, lo, _) in columns.iter().rev() {
            outline.push((b, lo));
            outline.push((a, lo));
        }
        out.push(outline);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two runs of columns (a gap between) are two outlines; each column
    /// spans its own range and its left neighbour's, widened by the pad.
    #[test]
    fn a_band_is_one_outline_per_run_of_columns() {
        let nan = f64::NAN;
        let ranges = [(0.0, 1.0), (1.0, 3.0), (nan, nan), (nan, nan), (5.0, 6.0)];
        let o = band_outlines(&ranges, (0.0, 5.0), 0.5);
        assert_eq!(o.len(), 2, "{o:?}");
        // Columns 0..=2 (column 2 is column 1's mark's right half).
        assert_eq!(
            o[0],
            vec![
                (0.0, 1.5),
                (1.0, 1.5),
                (1.0, 3.5),
                (2.0, 3.5),
                (2.0, 3.5),
                (3.0, 3.5),
                (3.0, 0.5),
                (2.0, 0.5),
                (2.0, -0.5),
                (1.0, -0.5),
                (1.0, -0.5),
                (0.0, -0.5),
            ]
        );
        assert_eq!(o[1], vec![(4.0, 6.5), (5.0, 6.5), (5.0, 4.5), (4.0, 4.5)]);
        assert!(band_outlines(&[(nan, nan)], (0.0, 1.0), 0.1).is_empty());
    }

    #[test]
    fn a_column_range_holds_the_lines_between_samples_or_the_bins() {
        // Samples 0, 10, 0 at t = 0, 1, 2 in 4 columns: the line rises
        // through columns 0 and 1 (5 at their edge) and falls through 2, 3.
        let r = column_ranges(&[0.0, 1.0, 2.0], &[0.0, 10.0, 0.0], None, (0.0, 2.0), 4);
        assert_eq!(r, vec![(0.0, 5.0), (5.0, 10.0), (5.0, 10.0), (0.0, 5.0)]);
        // 10⁵ samples of a fast sine in 50 columns: each column spans ±1.
        let x: Vec<f64> = (0..100_000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = x.iter().map(|t| (37.0 * t).sin()).collect();
        let r = column_ranges(&x, &y, None, (0.0, x[99_999]), 50);
        assert!(
            r.iter().all(|(lo, hi)| *lo < -0.999 && *hi > 0.999),
            "{r:?}"
        );
        // Bins: a column gathers every bin that overlaps it (not those that
        // only touch its edge).
        let bins = Bins {
            x0: 0.0,
            x1: 1.0,
            lo: vec![0.0, 1.0, 2.0, 3.0],
            hi: vec![0.5, 1.5, 2.5, 3.5],
        };
        let r = column_ranges(&[], &[], Some(&bins), (0.0, 1.0), 2);
        assert_eq!(r, vec![(0.0, 1.5), (2.0, 3.5)]);
    }

    /// One style along an axis: "10⁰, 2, 5, 10¹, 20" and "2×10⁻³ … 0.02,
    /// 10⁻¹" mixed powers and decimals.
    #[test]
    fn a_log_axis_labels_its_ticks_in_one_style() {
        let labels = |lo: f64, hi: f64| -> Vec<String> {
            let a = XAxis::new(lo, hi, true);
            a.ticks(10).into_iter().map(|t| a.label(t)).collect()
        };
        assert_eq!(labels(1.0, 30.0), ["1", "2", "5", "10", "20"]);
        assert_eq!(
            labels(2e-3, 0.3),
            ["0.002", "0.005", "0.01", "0.02", "0.05", "0.1", "0.2"]
        );
        assert_eq!(
            labels(2e-4, 0.03),
            [
                "2×10⁻⁴",
                "5×10⁻⁴",
                "10⁻³",
                "2×10⁻³",
                "5×10⁻³",
                "10⁻²",
                "2×10⁻²"
            ]
        );
        assert_eq!(labels(1e-4, 1.0), ["10⁻⁴", "10⁻³", "10⁻²", "10⁻¹", "10⁰"]);
        assert_eq!(XAxis::new(-1.0, 1.0, false).label(-0.5), "−0.5");
    }

    #[test]
    fn ticks_are_round_and_zero_is_zero() {
        let t = nice_ticks(-0.45, 0.45, 6);
        assert!(t.contains(&0.0), "{t:?}");
        assert_eq!(
            nice_ticks(0.0, 1000.0, 5),
            vec![0.0, 200.0, 400.0, 600.0, 800.0, 1000.0]
        );
    }
}
