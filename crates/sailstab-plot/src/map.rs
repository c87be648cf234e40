//! A stability map: the spectral abscissa on a grid of two parameters as a
//! heat map in a diverging colour map centred on 0 (blue: stable, red:
//! unstable; each side scaled to its own extreme, so a small negative
//! abscissa beside a large positive one still shows), a colour bar, the
//! stability boundary (the abscissa's zero contour, [`crate::contour`])
//! and boundary curves (the printed φ_min and k_min) drawn over it.

use crate::series::{nice_ticks, XAxis};
use crate::{finite, tick, Figure, PlotError, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A curve drawn over the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A point marked on the map (an optimum), with its legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

/// The map: `values[j][i]` at (xs[i], ys[j]).
#[derive(Debug, Clone, PartialEq)]
pub struct MapFigure {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub value_label: String,
    pub boundaries: Vec<Boundary>,
    pub marks: Vec<Mark>,
    /// The stability boundary: segments of the abscissa's zero contour.
    pub contour: Vec<[(f64, f64); 2]>,
}

/// Colour levels on each side of zero: few enough that rows of cells merge
/// into runs (a 500 × 500 map's SVG stays small), many enough that no band
/// shows.
pub const LEVELS: f64 = 64.0;

/// The diverging colour of `v` for the extremes `neg` < 0 < `pos`:
/// white at 0, deep blue at `neg`, deep red at `pos` (square-root scaled,
/// in [`LEVELS`] steps; any v ≠ 0 at least one step away from white).
pub fn diverging(v: f64, neg: f64, pos: f64) -> RGBColor {
    let (t, end) = if v < 0.0 {
        ((v / neg).clamp(0.0, 1.0), (33.0, 102.0, 172.0))
    } else {
        ((v / pos).clamp(0.0, 1.0), (178.0, 24.0, 43.0))
    };
    let t = if v == 0.0 {
        0.0
    } else {
        ((t.sqrt() * LEVELS).ceil() / LEVELS).min(1.0)
    };
    let mix = |e: f64| (247.0 + (e - 247.0) * t).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

/// The grey of a point that could not be computed.
pub const NOT_COMPUTED: RGBColor = RGBColor(170, 170, 170);

/// A cell's colour: [`diverging`], or [`NOT_COMPUTED`] at NaN.
fn cell_colour(v: f64, neg: f64, pos: f64) -> RGBColor {
    if v.is_nan() {
        NOT_COMPUTED
    } else {
        diverging(v, neg, pos)
    }
}

impl MapFigure {
    pub fn validate(&self) -> Result<(), PlotError> {
        finite("x", &self.xs)?;
        finite("y", &self.ys)?;
        if self.values.len() != self.ys.len()
            || self.values.iter().any(|r| r.len() != self.xs.len())
        {
            return Err(PlotError::Data(format!(
                "the grid is not {} × {}",
                self.xs.len(),
                self.ys.len()
            )));
        }
        // NaN: a point not computed (drawn grey); ±∞ is refused.
        for r in &self.values {
            if let Some(v) = r.iter().find(|v| v.is_infinite()) {
                return Err(PlotError::Data(format!(
                    "{}: {v} is not finite",
                    self.value_label
                )));
            }
        }
        for m in &self.marks {
            finite("mark", &[m.x, m.y])?;
        }
        for (log, v, n) in [(self.log_x, &self.xs, "x"), (self.log_y, &self.ys, "y")] {
            if log && v.iter().any(|x| *x <= 0.0) {
                return Err(PlotError::Data(format!(
                    "a logarithmic {n} axis needs positive values"
                )));
            }
        }
        Ok(())
    }

    /// Cell edges halfway between grid values (in the axis' own scale).
    fn edges(v: &[f64], log: bool) -> Vec<f64> {
        let f = |x: f64| if log { x.log10() } else { x };
        let g = |x: f64| if log { 10f64.powf(x) } else { x };
        if v.len() == 1 {
            let d = if log {
                0.05
            } else {
                0.05 * v[0].abs().max(1.0)
            };
            return vec![g(f(v[0]) - d), g(f(v[0]) + d)];
        }
        let mut e = Vec::with_capacity(v.len() + 1);
        e.push(g(f(v[0]) - 0.5 * (f(v[1]) - f(v[0]))));
        for w in v.windows(2) {
            e.push(g(0.5 * (f(w[0]) + f(w[1]))));
        }
        let n = v.len();
        e.push(g(f(v[n - 1]) + 0.5 * (f(v[n - 1]) - f(v[n - 2]))));
        e
    }
}

impl Figure for MapFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w.saturating_sub(110));
        let xe = Self::edges(&self.xs, self.log_x);
        let ye = Self::edges(&self.ys, self.log_y);
        let neg = self.values.iter().flatten().fold(0.0f64, |a, v| a.min(*v));
        let pos = self.values.iter().flatten().fold(0.0f64, |a, v| a.max(*v));
        let (neg, pos) = (
            if neg < 0.0 { neg } else { -1.0 },
            if pos > 0.0 { pos } else { 1.0 },
        );
        let ticks = (FONT, 13).into_font();
        let label = (FONT, 15).into_font();
        let mut chart = ChartBuilder::on(&main)
            .margin(10)
            .x_label_area_size(44)
            .y_label_area_size(66)
            .build_cartesian_2d(
                XAxis::new(xe[0], xe[xe.len() - 1], self.log_x),
                XAxis::new(ye[0], ye[ye.len() - 1], self.log_y),
            )
            .map_err(PlotError::draw)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style(label.clone())
            .label_style(ticks.clone())
            .disable_mesh()
            .draw()
            .map_err(PlotError::draw)?;
        // Cells, a row's runs of one colour drawn as one rectangle.
        let mut rects = Vec::new();
        for (j, row) in self.values.iter().enumerate() {
            let mut i = 0;
            while i < row.len() {
                let c = cell_colour(row[i], neg, pos);
                let mut k = i + 1;
                while k < row.len() && cell_colour(row[k], neg, pos) == c {
                    k += 1;
                }
                rects.push(Rectangle::new(
                    [(xe[i], ye[j]), (xe[k], ye[j + 1])],
                    c.filled(),
                ));
                i = k;
            }
        }
        chart.draw_series(rects).map_err(PlotError::draw)?;
        // The stability boundary: a wide orange band (seen on blue, red and
        // white), under the printed boundaries, which then show inside it
        // where they agree.
        if !self.contour.is_empty() {
            let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
            let band = RGBColor(230, 159, 0).stroke_width(6);
            chart
                .draw_series(
                    self.contour
                        .iter()
                        .filter(|s| s.iter().all(finite))
                        .map(|s| PathElement::new(s.to_vec(), band)),
                )
                .map_err(PlotError::draw)?
                .label("stability boundary (max Re λ = 0)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], band));
        }
        for (k, b) in self.boundaries.iter().enumerate() {
            let colour = [RGBColor(0, 0, 0), RGBColor(60, 60, 60)][k % 2];
            let style = colour.stroke_width(2);
            let pts: Vec<(f64, f64)> = b
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let s = if k % 2 == 0 {
                chart.draw_series(LineSeries::new(pts, style))
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))
            }
            .map_err(PlotError::draw)?;
            let dashed = k % 2 == 1;
            s.label(b.label.clone()).legend(move |(x, y)| {
                let end = if dashed { x + 9 } else { x + 22 };
                PathElement::new(vec![(x, y), (end, y)], colour.stroke_width(2))
            });
        }
        // Marks: white-edged stars of five points over the cells, black and
        // then the palette's from its second (orange: seen on blue and red).
        for (k, m) in self.marks.iter().enumerate() {
            let colour = if k == 0 {
                BLACK
            } else {
                crate::PALETTE[k % crate::PALETTE.len()]
            };
            let star = |size: i32, c: RGBColor| {
                let pts: Vec<(i32, i32)> = (0..11)
                    .map(|k| {
                        let r = if k % 2 == 0 { size } else { size * 2 / 5 };
                        let a = std::f64::consts::PI * (0.5 + 0.2 * k as f64);
                        (
                            (r as f64 * a.cos()).round() as i32,
                            -(r as f64 * a.sin()).round() as i32,
                        )
                    })
                    .collect();
                Polygon::new(pts, c.filled())
            };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((m.x, m.y)) + star(11, WHITE) + star(8, colour),
                ))
                .map_err(PlotError::draw)?
                .label(m.label.clone())
                .legend(move |(x, y)| EmptyElement::at((x + 10, y)) + star(7, colour));
        }
        if !self.boundaries.is_empty() || !self.marks.is_empty() || !self.contour.is_empty() {
            crate::legend(&mut chart, SeriesLabelPosition::UpperRight, ticks.clone())?;
        }
        // The colour bar: lower half neg…0, upper half 0…pos.
        // Round values on each side, placed where the bar shows them.
        let mut marks: Vec<f64> = nice_ticks(neg, 0.0, 4)
            .into_iter()
            .map(|v| -v / neg)
            .chain(nice_ticks(0.0, pos, 4).into_iter().map(|v| v / pos))
            .collect();
        marks.sort_by(f64::total_cmp);
        marks.dedup();
        let mut bar_chart = ChartBuilder::on(&bar)
            .margin_top(10)
            .margin_bottom(54)
            .margin_right(8)
            .y_label_area_size(0)
            .right_y_label_area_size(62)
            .build_cartesian_2d(0.0..1.0, BarAxis { marks, neg, pos })
            .map_err(PlotError::draw)?;
        let steps = 200;
        bar_chart
            .draw_series((0..steps).map(|k| {
                let s = -1.0 + 2.0 * (k as f64 + 0.5) / steps as f64;
                let v = if s < 0.0 { -s * neg } else { s * pos };
                let y0 = -1.0 + 2.0 * k as f64 / steps as f64;
                Rectangle::new(
                    [(0.0, y0), (1.0, y0 + 2.0 / steps as f64)],
                    diverging(v, neg, pos).filled(),
                )
            }))
            .map_err(PlotError::draw)?;
        bar_chart
            .configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .label_style(ticks.clone())
            .y_desc(&self.value_label)
            .axis_desc_style(label.clone())
            .draw()
            .map_err(PlotError::draw)?;
        Ok(())
    }
}

/// The colour bar's axis: s ∈ [−1, 1], s < 0 showing s·|neg|, s > 0
/// showing s·pos, with round values of each side as its ticks.
struct BarAxis {
    marks: Vec<f64>,
    neg: f64,
    pos: f64,
}

impl plotters::coord::ranged1d::Ranged for BarAxis {
    type FormatOption = plotters::coord::ranged1d::NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = (value + 1.0) / 2.0;
        limit.0 + (f * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        self.marks.clone()
    }

    fn range(&self) -> std::ops::Range<f64> {
        -1.0..1.0
    }
}

impl plotters::coord::ranged1d::ValueFormatter<f64> for BarAxis {
    fn format_ext(&self, s: &f64) -> String {
        tick(if *s < 0.0 {
            -s * self.neg
        } else {
            s * self.pos
        })
    }
}
