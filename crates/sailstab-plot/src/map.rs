//! A stability map: the spectral abscissa on a grid of two parameters as a
//! heat map in a diverging colour map symmetric about 0 (blue: stable, red:
//! unstable; |v| on a symmetric log scale, [`ColourScale`], so that −10⁻⁴
//! beside +10⁻¹ still shows), a colour bar with its decades labelled, the
//! stability boundary (the abscissa's zero contour, [`crate::contour`])
//! and boundary curves (the printed φ_min and k_min) drawn over it.

use crate::series::XAxis;
use crate::symlog::SymLog;
use crate::{finite, Figure, PlotError, FONT};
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

/// The most decades of |v| below the largest that the colour scale spans
/// (below its threshold it is linear to 0).
pub const DECADES: i32 = 6;

/// The colour scale of a map: symmetric about 0 out to `extent` (the
/// largest |v|), on the symmetric log scale [`SymLog`] with `threshold`
/// a power of ten, so that its ticks are the decades ±10ᵏ and 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourScale {
    pub extent: f64,
    pub threshold: f64,
}

impl ColourScale {
    /// The scale of `values` (finite ones; ±1 where all are 0): the
    /// threshold is the decade of the smallest tenth of the non-zero |v|
    /// (so that nine cells in ten are coloured by their decade), between
    /// one and [`DECADES`] decades below the extent's.
    pub fn of<'a>(values: impl IntoIterator<Item = &'a f64>) -> ColourScale {
        let mut a: Vec<f64> = values
            .into_iter()
            .filter(|v| v.is_finite() && **v != 0.0)
            .map(|v| v.abs())
            .collect();
        a.sort_by(f64::total_cmp);
        let extent = a.last().copied().unwrap_or(1.0);
        let top = extent.log10().floor() as i32;
        let low = a
            .get(a.len() / 10)
            .map_or(top - 3, |q| q.log10().floor() as i32);
        let threshold = 10f64.powi(low.clamp(top - DECADES, top - 1));
        ColourScale { extent, threshold }
    }

    /// The colour bar's axis.
    pub fn axis(&self) -> SymLog {
        SymLog {
            lo: -self.extent,
            hi: self.extent,
            threshold: self.threshold,
        }
    }

    /// Where `v` lies on the scale, −1 (−extent) … 1 (extent).
    pub fn fraction(&self, v: f64) -> f64 {
        let a = self.axis();
        (a.transform(v) / a.transform(self.extent)).clamp(-1.0, 1.0)
    }

    /// The value at fraction `s` ∈ [−1, 1] (the inverse of [`Self::fraction`]).
    pub fn value(&self, s: f64) -> f64 {
        let top = self.axis().transform(self.extent);
        s.signum() * self.threshold * (10f64.powf(s.abs() * top) - 1.0)
    }

    /// The colour of `v`: white at 0, deep blue at −extent, deep red at
    /// +extent, in [`LEVELS`] steps a side (any v ≠ 0 at least one step
    /// away from white).
    pub fn colour(&self, v: f64) -> RGBColor {
        let f = self.fraction(v);
        let end = if v < 0.0 { BLUE } else { RED };
        let end = (end.0 as f64, end.1 as f64, end.2 as f64);
        let t = if v == 0.0 {
            0.0
        } else {
            ((f.abs() * LEVELS).ceil() / LEVELS).min(1.0)
        };
        let mix = |e: f64| (247.0 + (e - 247.0) * t).round() as u8;
        RGBColor(mix(end.0), mix(end.1), mix(end.2))
    }
}

/// The colour scale's ends: stable (max Re λ < 0) and unstable.
const BLUE: RGBColor = RGBColor(33, 102, 172);
const RED: RGBColor = RGBColor(178, 24, 43);

/// The legend entry of the cells that could not be computed.
const MISSING: &str = "not computed";

/// A line within [`EDGE`] pixels of a side of the frame, where the frame
/// would hide it: moved to that distance inside, and the side named (for
/// its legend entry). `x`, `y`: the axes and their lengths in pixels.
fn off_the_edge(
    pts: &[(f64, f64)],
    (x, x_px): (&XAxis, f64),
    (y, y_px): (&XAxis, f64),
) -> (Vec<(f64, f64)>, Option<&'static str>) {
    let near = |axis: &XAxis, px: f64, v: &dyn Fn(&(f64, f64)) -> f64| -> Option<f64> {
        let t: Vec<f64> = pts.iter().map(|p| axis.fraction(v(p))).collect();
        let d = EDGE / px;
        if t.iter().all(|t| *t < d) {
            Some(d)
        } else if t.iter().all(|t| *t > 1.0 - d) {
            Some(1.0 - d)
        } else {
            None
        }
    };
    if let Some(t) = near(y, y_px, &|p| p.1) {
        let v = y.at_fraction(t);
        let side = if t < 0.5 { "lower" } else { "upper" };
        return (pts.iter().map(|p| (p.0, v)).collect(), Some(side));
    }
    if let Some(t) = near(x, x_px, &|p| p.0) {
        let v = x.at_fraction(t);
        let side = if t < 0.5 { "left" } else { "right" };
        return (pts.iter().map(|p| (v, p.1)).collect(), Some(side));
    }
    (pts.to_vec(), None)
}

/// How far inside the frame, in pixels, a line along its edge is drawn.
const EDGE: f64 = 3.0;

/// The stability boundary's legend entry.
const BOUNDARY: &str = "stability boundary (max Re λ = 0)";

/// The grey of a point that could not be computed.
pub const NOT_COMPUTED: RGBColor = RGBColor(170, 170, 170);

/// A cell's colour: `scale`'s, or [`NOT_COMPUTED`] at NaN.
fn cell_colour(v: f64, scale: &ColourScale) -> RGBColor {
    if v.is_nan() {
        NOT_COMPUTED
    } else {
        scale.colour(v)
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
        let scale = ColourScale::of(self.values.iter().flatten());
        let ticks = (FONT, 13).into_font();
        let mut chart = ChartBuilder::on(&main)
            .margin(10)
            .x_label_area_size(44)
            .y_label_area_size(66)
            .build_cartesian_2d(
                XAxis::new(xe[0], xe[xe.len() - 1], self.log_x),
                XAxis::new(ye[0], ye[ye.len() - 1], self.log_y),
            )
            .map_err(PlotError::draw)?;
        crate::inspect::note_region(chart.plotting_area().get_pixel_range());
        chart
            .configure_mesh()
            .label_style(ticks.clone())
            .disable_mesh()
            .draw()
            .map_err(PlotError::draw)?;
        crate::text::axis_labels(
            &main,
            &chart.plotting_area().get_pixel_range(),
            (Some(&self.x_label), Some(&self.y_label)),
            (56, 34),
        )?;
        // Cells, a row's runs of one colour drawn as one rectangle.
        let mut rects = Vec::new();
        for (j, row) in self.values.iter().enumerate() {
            let mut i = 0;
            while i < row.len() {
                let c = cell_colour(row[i], &scale);
                let mut k = i + 1;
                while k < row.len() && cell_colour(row[k], &scale) == c {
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
        // Cells that could not be computed are grey, and the legend says so.
        let missing = self.values.iter().flatten().any(|v| v.is_nan());
        if missing {
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(PlotError::draw)?
                .label(MISSING)
                .legend(|(x, y)| {
                    Rectangle::new([(x + 4, y - 5), (x + 16, y + 5)], NOT_COMPUTED.filled())
                });
        }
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
                .label(BOUNDARY)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], band));
        }
        // Only boundaries with a line to draw get a legend entry.
        let drawn: Vec<(&Boundary, Vec<(f64, f64)>)> = self
            .boundaries
            .iter()
            .map(|b| {
                let pts: Vec<(f64, f64)> = b
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                (b, pts)
            })
            .filter(|(_, pts)| pts.len() >= 2)
            .collect();
        let (xa, ya) = (
            XAxis::new(xe[0], xe[xe.len() - 1], self.log_x),
            XAxis::new(ye[0], ye[ye.len() - 1], self.log_y),
        );
        let (px, py) = chart.plotting_area().get_pixel_range();
        let span = |r: &std::ops::Range<i32>| (r.end - r.start).max(1) as f64;
        for (k, (b, pts)) in drawn.iter().enumerate() {
            let colour = [RGBColor(0, 0, 0), RGBColor(60, 60, 60)][k % 2];
            let style = colour.stroke_width(2);
            let (pts, edge) = off_the_edge(pts, (&xa, span(&px)), (&ya, span(&py)));
            let s = if k % 2 == 0 {
                chart.draw_series(LineSeries::new(pts, style))
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))
            }
            .map_err(PlotError::draw)?;
            let dashed = k % 2 == 1;
            let label = match (edge, b.label.strip_suffix(')')) {
                (Some(e), Some(open)) => format!("{open}, on the {e} edge)"),
                (Some(e), None) => format!("{} (on the {e} edge)", b.label),
                (None, _) => b.label.clone(),
            };
            s.label(crate::text::unicode(&label)).legend(move |(x, y)| {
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
                .label(crate::text::unicode(&m.label))
                .legend(move |(x, y)| EmptyElement::at((x + 10, y)) + star(7, colour));
        }
        let mut names: Vec<String> = Vec::new();
        if missing {
            names.push(MISSING.into());
        }
        if !self.contour.is_empty() {
            names.push(BOUNDARY.into());
        }
        names.extend(drawn.iter().map(|(b, _)| crate::text::unicode(&b.label)));
        names.extend(self.marks.iter().map(|m| crate::text::unicode(&m.label)));
        if !names.is_empty() {
            crate::legend(
                &mut chart,
                SeriesLabelPosition::UpperRight,
                ticks.clone(),
                &names,
            )?;
        }
        // The colour bar: the scale from −extent to +extent, its decades
        // and 0 labelled.
        let mut bar_chart = ChartBuilder::on(&bar)
            .margin_top(24)
            .margin_bottom(54)
            .margin_right(8)
            .y_label_area_size(0)
            .right_y_label_area_size(62)
            .build_cartesian_2d(0.0..1.0, scale.axis())
            .map_err(PlotError::draw)?;
        crate::inspect::note_region(bar_chart.plotting_area().get_pixel_range());
        let steps = 200;
        bar_chart
            .draw_series((0..steps).map(|k| {
                let s0 = -1.0 + 2.0 * k as f64 / steps as f64;
                let s1 = s0 + 2.0 / steps as f64;
                let v = scale.value(0.5 * (s0 + s1));
                Rectangle::new(
                    [(0.0, scale.value(s0)), (1.0, scale.value(s1))],
                    scale.colour(v).filled(),
                )
            }))
            .map_err(PlotError::draw)?;
        bar_chart
            .configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .label_style(ticks.clone())
            .draw()
            .map_err(PlotError::draw)?;
        // The bar's label, reading upwards right of its ticks.
        let (bx, by) = bar_chart.plotting_area().get_pixel_range();
        let base = bar.get_base_pixel();
        crate::text::draw_label(
            &bar,
            &self.value_label,
            crate::text::LABEL,
            (bx.end - base.0 + 52, (by.start + by.end) / 2 - base.1),
            true,
            &BLACK,
        )?;
        // Which end is which: unstable above (max Re λ > 0), stable below.
        let small = crate::text::LABEL - 3.0;
        let centre = (bx.start + bx.end) / 2 - base.0;
        for (text, y, colour) in [
            ("unstable", by.start - base.1 - 12, RED),
            ("stable", by.end - base.1 + 12, BLUE),
        ] {
            let (w, _) = crate::text::label_size(&bar, text, small)?;
            // Kept inside the bar's own area on its left edge.
            let x = centre.max(w as i32 / 2 + 2);
            crate::text::draw_label(&bar, text, small, (x, y), false, &colour)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// k_min at k/k_min = 1 on an axis from 1: drawn 3 pixels inside and
    /// named; a line inside the frame stays where it is.
    #[test]
    fn a_line_on_the_frame_is_moved_inside_and_named() {
        let (x, y) = (XAxis::new(0.9, 1.3, false), XAxis::new(1.0, 5.0, false));
        let pts = [(0.9, 1.0), (1.3, 1.0)];
        let (moved, side) = off_the_edge(&pts, (&x, 700.0), (&y, 600.0));
        assert_eq!(side, Some("lower"));
        let v = 1.0 + 4.0 * 3.0 / 600.0;
        assert!(moved.iter().all(|p| (p.1 - v).abs() < 1e-12), "{moved:?}");
        assert_eq!((moved[0].0, moved[1].0), (0.9, 1.3));
        let right = [(1.3, 1.0), (1.3, 5.0)];
        assert_eq!(
            off_the_edge(&right, (&x, 700.0), (&y, 600.0)).1,
            Some("right")
        );
        let inside = [(0.9, 2.0), (1.3, 2.0)];
        assert_eq!(
            off_the_edge(&inside, (&x, 700.0), (&y, 600.0)),
            (inside.to_vec(), None)
        );
    }

    #[test]
    fn the_colour_scale_is_symmetric_and_shows_small_values() {
        let s = ColourScale::of(&[-1e-4, 0.0, 0.2, f64::NAN]);
        assert_eq!(s.extent, 0.2);
        assert_eq!(s.threshold, 1e-4, "the smallest tenth's decade");
        let wide = ColourScale::of(&[1e-12, -3.0]);
        assert_eq!(wide.threshold, 1e-6, "at most six decades");
        assert_eq!(s.fraction(0.2), 1.0);
        assert_eq!(s.fraction(-0.2), -1.0);
        assert_eq!(s.fraction(-0.05), -s.fraction(0.05));
        // −10⁻⁴ beside +0.2 is blue, not white; a decade more, a clear blue.
        let c = s.colour(-1e-4);
        assert!(c.2 > c.0 && c != RGBColor(247, 247, 247), "{c:?}");
        let c = s.colour(-1e-3);
        assert!(c.0 < 200 && c.2 > c.0, "{c:?}");
        assert_eq!(s.colour(0.0), RGBColor(247, 247, 247));
        for f in [-1.0, -0.3, 0.0, 0.01, 0.7, 1.0] {
            assert!((s.fraction(s.value(f)) - f).abs() < 1e-12, "{f}");
        }
    }
}
