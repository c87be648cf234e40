//! Figs. 6–7: box-and-whisker panels, one row per quantity and one column
//! per varied parameter, each box at its parameter's value along the
//! column's horizontal axis (log₁₀ for Γ, as the paper's column (e)): a
//! bull's-eye at the median, a thick box from the 25th to the 75th
//! percentile, thin whiskers from the 5th to the 95th (drawn here:
//! plotters' `Boxplot` puts its whiskers at 1.5 IQR). A legend along the
//! top says so.

use crate::series::XAxis;
use crate::text::{axis_labels, draw_label, label_size, LABEL};
use crate::{Figure, PlotError, FONT, PALETTE};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One box: its parameter value and percentiles 5, 25, 50, 75, 95.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxStat {
    pub x: f64,
    pub p: [f64; 5],
}

/// One column: the varied parameter's symbol (typeset markup, `φ/φ_min`)
/// and whether its axis is logarithmic.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxColumn {
    pub symbol: String,
    pub log: bool,
}

/// The grid: `cells[row][column]` holds that panel's boxes; `rows` are the
/// rows' descriptions (typeset markup).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxFigure {
    pub rows: Vec<String>,
    pub columns: Vec<BoxColumn>,
    pub cells: Vec<Vec<Vec<BoxStat>>>,
}

impl BoxFigure {
    pub fn validate(&self) -> Result<(), PlotError> {
        if self.rows.is_empty() || self.columns.is_empty() {
            return Err(PlotError::Data("no rows or no columns to draw".into()));
        }
        if self.cells.len() != self.rows.len()
            || self.cells.iter().any(|r| r.len() != self.columns.len())
        {
            return Err(PlotError::Data("the panels do not fill the grid".into()));
        }
        for (r, row) in self.rows.iter().zip(&self.cells) {
            for (c, boxes) in self.columns.iter().zip(row) {
                for b in boxes {
                    if b.p.iter().any(|v| !v.is_finite()) || !b.x.is_finite() {
                        return Err(PlotError::Data(format!(
                            "{r}, {}: a percentile or a value is not finite",
                            c.symbol
                        )));
                    }
                    if c.log && b.x <= 0.0 {
                        return Err(PlotError::Data(format!(
                            "{r}, {}: {} on a log axis",
                            c.symbol, b.x
                        )));
                    }
                    if b.p.windows(2).any(|w| w[0] > w[1]) {
                        return Err(PlotError::Data(format!(
                            "{r}, {}: percentiles out of order at {}",
                            c.symbol, b.x
                        )));
                    }
                }
            }
        }
        if self.cells.iter().flatten().all(|b| b.is_empty()) {
            return Err(PlotError::Data("no boxes: every group is empty".into()));
        }
        Ok(())
    }

    /// Column `c`'s horizontal axis: its values' span, padded by a box's
    /// width each side (in log₁₀ on a log axis), and the half-width of a
    /// box in the axis' own units (a third of the closest spacing).
    fn axis(&self, c: usize) -> (XAxis, f64) {
        let log = self.columns[c].log;
        let u = |x: f64| if log { x.log10() } else { x };
        let mut xs: Vec<f64> = self
            .cells
            .iter()
            .flat_map(|row| row[c].iter().map(|b| u(b.x)))
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let (lo, hi) = match (xs.first(), xs.last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => (0.0, 1.0),
        };
        let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
        let gap = xs.windows(2).map(|w| w[1] - w[0]).fold(span, f64::min);
        let half = (gap / 3.0).min(span / 12.0);
        let (lo, hi) = (
            lo - 2.0 * half.max(span * 0.02),
            hi + 2.0 * half.max(span * 0.02),
        );
        let back = |v: f64| if log { 10f64.powf(v) } else { v };
        (XAxis::new(back(lo), back(hi), log), half)
    }
}

/// The legend's entries: a sample bull's-eye, box and whisker, each with
/// what it marks.
const ENTRIES: [&str; 3] = [
    "median (bull's-eye)",
    "25th–75th percentile (box)",
    "5th–95th percentile (whiskers)",
];
const LEGEND_ROW: i32 = 24;
const LEGEND_SIZE: f64 = LABEL - 2.0;

/// Where each legend entry goes on an image `width` pixels wide: its
/// sample's left edge and row, wrapping to a new row when the next entry
/// would pass the right edge.
fn legend_places<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    width: i32,
) -> Result<Vec<(i32, i32, u32)>, PlotError> {
    let mut out = Vec::new();
    let (mut x, mut row) = (16, 0);
    for text in ENTRIES {
        let (w, _) = label_size(area, text, LEGEND_SIZE)?;
        let need = 18 + w as i32;
        if x > 16 && x + need > width - 8 {
            x = 16;
            row += 1;
        }
        out.push((x, row, w));
        x += need + 28;
    }
    Ok(out)
}

/// The legend's height on `area` (its rows, and margins above and below).
fn legend_height<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Result<u32, PlotError> {
    let width = area.dim_in_pixel().0 as i32;
    let rows = legend_places(area, width)?
        .iter()
        .map(|p| p.1)
        .max()
        .unwrap_or(0)
        + 1;
    Ok((rows * LEGEND_ROW + 6) as u32)
}

fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
    crate::inspect::note_region(area.get_pixel_range());
    let colour = PALETTE[0];
    let width = area.dim_in_pixel().0 as i32;
    for (k, (text, (x, row, w))) in ENTRIES.iter().zip(legend_places(area, width)?).enumerate() {
        let y = LEGEND_ROW / 2 + 3 + row * LEGEND_ROW;
        match k {
            0 => {
                area.draw(&Circle::new((x + 6, y), 5, WHITE.filled()))
                    .and_then(|_| area.draw(&Circle::new((x + 6, y), 5, BLACK.stroke_width(1))))
                    .and_then(|_| area.draw(&Circle::new((x + 6, y), 2, BLACK.filled())))
                    .map_err(PlotError::draw)?;
            }
            1 => area
                .draw(&Rectangle::new(
                    [(x + 3, y - 8), (x + 9, y + 8)],
                    colour.filled(),
                ))
                .map_err(PlotError::draw)?,
            _ => area
                .draw(&PathElement::new(
                    vec![(x + 6, y - 10), (x + 6, y + 10)],
                    colour.stroke_width(1),
                ))
                .map_err(PlotError::draw)?,
        }
        draw_label(
            area,
            text,
            LEGEND_SIZE,
            (x + 18 + w as i32 / 2, y),
            false,
            &BLACK,
        )?;
    }
    Ok(())
}

impl Figure for BoxFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let (top, body) = area.split_vertically(legend_height(area)?);
        legend(&top)?;
        let panels = body.split_evenly((self.rows.len(), self.columns.len()));
        let ticks = (FONT, 12).into_font();
        let axes: Vec<(XAxis, f64)> = (0..self.columns.len()).map(|c| self.axis(c)).collect();
        for (r, row) in self.cells.iter().enumerate() {
            // One vertical range per row, as the paper's rows share theirs.
            let lo = row
                .iter()
                .flatten()
                .map(|b| b.p[0])
                .fold(f64::INFINITY, f64::min);
            let hi = row
                .iter()
                .flatten()
                .map(|b| b.p[4])
                .fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = if lo.is_finite() && hi > lo {
                let pad = 0.06 * (hi - lo);
                (lo - pad, hi + pad)
            } else if lo.is_finite() {
                (
                    lo - 0.5 * lo.abs().max(1e-300),
                    hi + 0.5 * hi.abs().max(1e-300),
                )
            } else {
                (0.0, 1.0)
            };
            for (c, boxes) in row.iter().enumerate() {
                let cell = &panels[r * self.columns.len() + c];
                let first_col = c == 0;
                let last_row = r + 1 == self.rows.len();
                let (x_axis, half) = axes[c];
                let mut chart = ChartBuilder::on(cell)
                    .margin(5)
                    .margin_right(12)
                    .margin_top(if r == 0 { 24 } else { 5 })
                    .x_label_area_size(if last_row { 40 } else { 18 })
                    .y_label_area_size(if first_col { 70 } else { 12 })
                    .build_cartesian_2d(x_axis, XAxis::new(lo, hi, false))
                    .map_err(PlotError::draw)?;
                crate::inspect::note_region(chart.plotting_area().get_pixel_range());
                // Ticks about 40 px apart; the rows share their vertical
                // range, so only the first column labels it.
                let plot_w = chart.plotting_area().dim_in_pixel().0 as usize;
                let mut mesh = chart.configure_mesh();
                mesh.label_style(ticks.clone())
                    .x_labels((plot_w / 40).clamp(2, 8))
                    .x_label_formatter(&|v| crate::tick(*v))
                    .y_labels(5)
                    .light_line_style(WHITE)
                    .bold_line_style(BLACK.mix(0.08));
                if first_col {
                    mesh.y_label_formatter(&|v| crate::tick(*v));
                } else {
                    mesh.y_label_formatter(&|_| String::new());
                }
                mesh.draw().map_err(PlotError::draw)?;
                let plot = chart.plotting_area().get_pixel_range();
                axis_labels(
                    cell,
                    &plot,
                    (
                        last_row.then_some(self.columns[c].symbol.as_str()),
                        first_col.then_some(self.rows[r].as_str()),
                    ),
                    (58, 30),
                )?;
                if r == 0 {
                    // The paper's column letters over each column.
                    let base = cell.get_base_pixel();
                    let title = format!(
                        "({}) {}",
                        (b'a' + (c % 26) as u8) as char,
                        self.columns[c].symbol
                    );
                    let centre = ((plot.0.start + plot.0.end) / 2 - base.0, 12);
                    draw_label(cell, &title, LABEL, centre, false, &BLACK)?;
                }
                let colour = PALETTE[c % PALETTE.len()];
                let log = self.columns[c].log;
                let side = |x: f64, d: f64| {
                    if log {
                        x * 10f64.powf(d)
                    } else {
                        x + d
                    }
                };
                for b in boxes {
                    let x = b.x;
                    let thin = colour.stroke_width(1);
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, b.p[0]), (x, b.p[1])], thin),
                            PathElement::new(vec![(x, b.p[3]), (x, b.p[4])], thin),
                        ])
                        .map_err(PlotError::draw)?;
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [
                                (side(x, -half * 0.5), b.p[1]),
                                (side(x, half * 0.5), b.p[3]),
                            ],
                            colour.filled(),
                        )))
                        .map_err(PlotError::draw)?;
                    chart
                        .draw_series([
                            Circle::new((x, b.p[2]), 5, WHITE.filled()),
                            Circle::new((x, b.p[2]), 5, BLACK.stroke_width(1)),
                            Circle::new((x, b.p[2]), 2, BLACK.filled()),
                        ])
                        .map_err(PlotError::draw)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure(xs: &[f64], log: bool) -> BoxFigure {
        BoxFigure {
            rows: vec!["Δt_x".into()],
            columns: vec![BoxColumn {
                symbol: "Γ".into(),
                log,
            }],
            cells: vec![vec![xs
                .iter()
                .map(|x| BoxStat {
                    x: *x,
                    p: [1.0, 2.0, 3.0, 4.0, 5.0],
                })
                .collect()]],
        }
    }

    #[test]
    fn a_log_column_spans_its_values_in_decades() {
        let xs: Vec<f64> = (0..7).map(|k| 0.01 * 10f64.powf(k as f64 / 6.0)).collect();
        let (axis, half) = figure(&xs, true).axis(0);
        assert!(axis.log && axis.lo < 0.01 && axis.hi > 0.1);
        // Padded by the same factor each side, in log₁₀.
        let (l, h) = ((0.01 / axis.lo).log10(), (axis.hi / 0.1).log10());
        assert!((l - h).abs() < 1e-12, "{l} {h}");
        assert!(
            (half - (1.0 / 18.0)).abs() < 1e-12,
            "a third of 1/6 decade: {half}"
        );
    }

    #[test]
    fn boxes_off_a_log_axis_are_refused() {
        let f = figure(&[0.0, 0.1], true);
        assert!(matches!(f.validate(), Err(PlotError::Data(m)) if m.contains("log axis")));
        assert!(figure(&[0.0, 0.1], false).validate().is_ok());
    }
}
