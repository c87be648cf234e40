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

/// At most about four points per pixel column of `bins`: in each run of
/// consecutive points that falls in one column, its first, lowest, highest
/// and last, in their order (the curve's envelope kept; the raw curve
/// would be drawn as a staircase of overlapping segments).
pub fn decimate(x: &[f64], y: &[f64], bins: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 4 * bins.max(1) {
        return x.iter().copied().zip(y.iter().copied()).take(n).collect();
    }
    let (x0, x1) = (x[0], x[n - 1]);
    let width = (x1 - x0) / bins as f64;
    let mut out = Vec::with_capacity(4 * bins + 4);
    let mut start = 0;
    while start < n {
        let b = ((x[start] - x0) / width).floor();
        let mut end = start + 1;
        while end < n && ((x[end] - x0) / width).floor() == b {
            end += 1;
        }
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if y[i] < y[lo] {
                lo = i;
            }
            if y[i] > y[hi] {
                hi = i;
            }
        }
        let mut idx = [start, lo, hi, end - 1];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last {
                out.push((x[i], y[i]));
                last = i;
            }
        }
        start = end;
    }
    out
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

impl ValueFormatter<f64> for XAxis {
    /// Decades on a log axis as powers of ten (10⁻⁴), else [`tick`].
    fn format_ext(&self, value: &f64) -> String {
        if self.log && *value > 0.0 {
            let e = value.log10();
            if (e - e.round()).abs() < 1e-9 {
                return format!("10{}", crate::symlog::superscript(e.round() as i32));
            }
            let d = e.floor();
            let m = value / 10f64.powf(d);
            if (m - m.round()).abs() < 1e-9 && !(-2.0..=3.0).contains(&d) {
                return format!("{}×10{}", m.round(), crate::symlog::superscript(d as i32));
            }
        }
        tick(*value)
    }
}

/// One curve of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub y: Vec<f64>,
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
        let label = (FONT, 15).into_font();
        for (k, (p, cell)) in self.panels.iter().zip(&cells).enumerate() {
            let last_row = k / cols == rows - 1 || k + cols >= self.panels.len();
            let (y0, y1) =
                bounds(p.curves.iter().flat_map(|c| c.y.iter().copied())).unwrap_or((0.0, 1.0));
            let pad = 0.06 * (y1 - y0);
            let mut chart = ChartBuilder::on(cell)
                .margin(8)
                .x_label_area_size(if last_row { 40 } else { 18 })
                .y_label_area_size(70)
                .build_cartesian_2d(
                    XAxis::new(x0, x1, self.log_x),
                    XAxis::new(y0 - pad, y1 + pad, false),
                )
                .map_err(PlotError::draw)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(&p.y_label)
                .axis_desc_style(label.clone())
                .label_style(ticks.clone())
                .y_labels(6)
                .light_line_style(WHITE)
                .bold_line_style(BLACK.mix(0.08));
            if last_row {
                mesh.x_desc(&self.x_label);
            } else {
                mesh.x_label_formatter(&|_| String::new());
            }
            mesh.draw().map_err(PlotError::draw)?;
            for (j, c) in p.curves.iter().enumerate() {
                let colour = PALETTE[j % PALETTE.len()];
                let points = decimate(&self.x, &c.y, cell.dim_in_pixel().0 as usize);
                chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map_err(PlotError::draw)?
                    .label(c.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
            }
            if p.curves.len() > 1 {
                crate::legend(&mut chart, SeriesLabelPosition::UpperRight, ticks.clone())?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_envelope_and_the_ends() {
        let x: Vec<f64> = (0..100_000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|t| (7.0 * t).sin() * (-t / 30.0).exp())
            .collect();
        let d = decimate(&x, &y, 500);
        assert!(d.len() <= 4 * 501);
        assert_eq!(d[0], (x[0], y[0]));
        assert_eq!(*d.last().unwrap(), (x[99_999], y[99_999]));
        let max = y.iter().copied().fold(f64::MIN, f64::max);
        assert!(d.iter().any(|p| p.1 == max));
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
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
