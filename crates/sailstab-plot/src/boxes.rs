//! Figs. 6–7: box-and-whisker panels, one row per quantity and one column
//! per varied parameter, the parameter's index 1…N along each horizontal
//! axis: a bull's-eye at the median, a thick box from the 25th to the 75th
//! percentile, thin whiskers from the 5th to the 95th (drawn here:
//! plotters' `Boxplot` puts its whiskers at 1.5 IQR).

use crate::{Figure, PlotError, FONT, PALETTE};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One box: its position's index (1…N) and percentiles 5, 25, 50, 75, 95.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxStat {
    pub index: usize,
    pub p: [f64; 5],
}

/// The grid: `cells[row][column]` holds that panel's boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxFigure {
    pub rows: Vec<String>,
    pub columns: Vec<String>,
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
                    if b.p.iter().any(|v| !v.is_finite()) {
                        return Err(PlotError::Data(format!(
                            "{r}, {c}: a percentile is not finite"
                        )));
                    }
                    if b.p.windows(2).any(|w| w[0] > w[1]) {
                        return Err(PlotError::Data(format!(
                            "{r}, {c}: percentiles out of order at index {}",
                            b.index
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
}

impl Figure for BoxFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let panels = area.split_evenly((self.rows.len(), self.columns.len()));
        let ticks = (FONT, 12).into_font();
        let n_max = self
            .cells
            .iter()
            .flatten()
            .flatten()
            .map(|b| b.index)
            .max()
            .unwrap_or(1);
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
            } else {
                (0.0, 1.0)
            };
            for (c, boxes) in row.iter().enumerate() {
                let cell = &panels[r * self.columns.len() + c];
                let first_col = c == 0;
                let last_row = r + 1 == self.rows.len();
                let mut chart = ChartBuilder::on(cell)
                    .margin(5)
                    .caption_if(r == 0, &self.columns[c])
                    .x_label_area_size(if last_row { 34 } else { 16 })
                    .y_label_area_size(if first_col { 66 } else { 40 })
                    .build_cartesian_2d(
                        0.4..(n_max as f64 + 0.6),
                        crate::series::XAxis::new(lo, hi, false),
                    )
                    .map_err(PlotError::draw)?;
                let mut mesh = chart.configure_mesh();
                mesh.label_style(ticks.clone())
                    .x_labels(n_max)
                    .x_label_formatter(&|v| format!("{}", v.round() as i64))
                    .y_labels(5)
                    .light_line_style(WHITE)
                    .bold_line_style(BLACK.mix(0.08));
                mesh.draw().map_err(PlotError::draw)?;
                crate::text::axis_labels(
                    cell,
                    &chart.plotting_area().get_pixel_range(),
                    (
                        last_row.then_some("index"),
                        first_col.then_some(self.rows[r].as_str()),
                    ),
                    (56, 26),
                )?;
                let colour = PALETTE[c % PALETTE.len()];
                for b in boxes {
                    let x = b.index as f64;
                    let thin = colour.stroke_width(1);
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, b.p[0]), (x, b.p[1])], thin),
                            PathElement::new(vec![(x, b.p[3]), (x, b.p[4])], thin),
                        ])
                        .map_err(PlotError::draw)?;
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.12, b.p[1]), (x + 0.12, b.p[3])],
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

/// `caption` only where asked.
trait CaptionIf<'a, 'b, DB: DrawingBackend> {
    fn caption_if(&mut self, on: bool, text: &str) -> &mut Self;
}

impl<'a, 'b, DB: DrawingBackend> CaptionIf<'a, 'b, DB> for ChartBuilder<'a, 'b, DB> {
    fn caption_if(&mut self, on: bool, text: &str) -> &mut Self {
        if on {
            self.caption(text, (FONT, 15).into_font())
        } else {
            self
        }
    }
}
