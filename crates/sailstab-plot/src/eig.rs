//! Fig. 3: the real parts (top, on a bi-symmetric log axis, [`SymLog`]) and
//! imaginary parts (bottom) of the tracked eigenvalue branches against a
//! parameter, one column per parameter set, one colour and line style per
//! conjugate pair (λ1,2, λ3,4, λ5,6 as the paper labels them), the sweep's
//! events marked by vertical lines.

use crate::symlog::SymLog;
use crate::{bounds, finite, tick, Figure, PlotError, FONT, PALETTE};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One tracked branch: its label and Re, Im at every x.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    pub label: String,
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

/// An event along the sweep: where, and its kind (`exceptional_point`,
/// `coalescence`, `stability_change`).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub x: f64,
    pub kind: String,
}

/// One column: a parameter set's sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct EigColumn {
    pub title: String,
    pub x: Vec<f64>,
    pub branches: Vec<Branch>,
    pub events: Vec<Event>,
}

/// The figure: columns side by side, sharing the axes' labels.
#[derive(Debug, Clone, PartialEq)]
pub struct EigFigure {
    pub columns: Vec<EigColumn>,
    pub x_label: String,
    pub log_x: bool,
    pub re_label: String,
    pub im_label: String,
}

impl EigFigure {
    /// Checks the data: at least one column, each with x values and
    /// branches of the same length, the x values finite, the branches'
    /// finite or NaN (a point not computed: a gap in the curve); a log
    /// axis needs positive x.
    pub fn validate(&self) -> Result<(), PlotError> {
        if self.columns.is_empty() {
            return Err(PlotError::Data("no columns to draw".into()));
        }
        for c in &self.columns {
            finite(&format!("{}: x", c.title), &c.x)?;
            if c.x.len() < 2 {
                return Err(PlotError::Data(format!(
                    "{}: {} point(s): a curve needs at least 2",
                    c.title,
                    c.x.len()
                )));
            }
            if self.log_x && c.x.iter().any(|x| *x <= 0.0) {
                return Err(PlotError::Data(format!(
                    "{}: a logarithmic x axis needs positive values",
                    c.title
                )));
            }
            if c.branches.is_empty() {
                return Err(PlotError::Data(format!("{}: no branches", c.title)));
            }
            for b in &c.branches {
                if b.re.len() != c.x.len() || b.im.len() != c.x.len() {
                    return Err(PlotError::Data(format!(
                        "{}: branch {} has {} values for {} x values",
                        c.title,
                        b.label,
                        b.re.len(),
                        c.x.len()
                    )));
                }
                for v in [&b.re, &b.im] {
                    if let Some(x) = v.iter().find(|x| x.is_infinite()) {
                        return Err(PlotError::Data(format!(
                            "{}: {}: a value is {x}",
                            c.title, b.label
                        )));
                    }
                }
                if b.re.iter().all(|x| x.is_nan()) {
                    return Err(PlotError::Data(format!(
                        "{}: {}: no point was computed",
                        c.title, b.label
                    )));
                }
            }
        }
        Ok(())
    }

    /// The linear threshold of the real parts' axis: the smallest nonzero
    /// |Re λ| of all columns, but at least 10⁻⁶ of the largest, rounded
    /// down to a power of ten.
    pub fn threshold(&self) -> f64 {
        let all = self
            .columns
            .iter()
            .flat_map(|c| c.branches.iter().flat_map(|b| b.re.iter().map(|v| v.abs())));
        let (mut small, mut big) = (f64::INFINITY, 0.0f64);
        for v in all {
            if v > 0.0 {
                small = small.min(v);
            }
            big = big.max(v);
        }
        if big == 0.0 {
            return 1.0;
        }
        let t = small.max(big * 1e-6);
        10f64.powf(t.log10().floor())
    }
}

/// The label of branch pair `k` from its members' labels ("λ1", "λ2" →
/// "λ1,2").
fn pair_label(a: &str, b: Option<&str>) -> String {
    let tidy = |s: &str| s.replace("lambda", "λ");
    match b {
        Some(b) => {
            let (a, b) = (tidy(a), tidy(b));
            let digits: String = b.chars().skip_while(|c| !c.is_ascii_digit()).collect();
            format!("{a}, λ{digits}")
        }
        None => tidy(a),
    }
}

impl Figure for EigFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        let t = self.threshold();
        let columns = area.split_evenly((1, self.columns.len()));
        let lettered = self.columns.len() > 1;
        for (k, (c, col_area)) in self.columns.iter().zip(&columns).enumerate() {
            // The title, wrapped to the column at its clauses, centred
            // over it; the paper's column letters where there are several.
            let title = TextStyle::from((FONT, 17).into_font());
            let (w, h) = col_area.dim_in_pixel();
            let text = crate::text::unicode(&c.title);
            let text = if lettered {
                format!("({}) {text}", (b'a' + (k % 26) as u8) as char)
            } else {
                text
            };
            let lines = crate::wrap(&text, w.saturating_sub(16), |t| {
                col_area.estimate_text_size(t, &title).map_or(0, |s| s.0)
            });
            let head = 6 + 22 * lines.len() as u32;
            let (heading, body) = col_area.split_vertically(head.min(h / 4));
            for (j, line) in lines.iter().enumerate() {
                heading
                    .draw_text(
                        line,
                        &title.pos(Pos::new(HPos::Center, VPos::Top)),
                        (w as i32 / 2, 6 + 22 * j as i32),
                    )
                    .map_err(PlotError::draw)?;
            }
            let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
            let (x0, x1) = bounds(c.x.iter().copied()).unwrap_or((0.0, 1.0));
            let (re_lo, re_hi) =
                bounds(c.branches.iter().flat_map(|b| b.re.iter().copied())).unwrap_or((-1.0, 0.0));
            let re_axis = SymLog {
                lo: re_lo.min(-t) * 1.15,
                hi: if re_hi > 0.0 { re_hi * 1.15 } else { t * 0.5 },
                threshold: t,
            };
            let (im_lo, im_hi) =
                bounds(c.branches.iter().flat_map(|b| b.im.iter().copied())).unwrap_or((-1.0, 1.0));
            let pad = 0.05 * (im_hi - im_lo);
            let im_range = (im_lo - pad)..(im_hi + pad);
            let ticks = (FONT, 13).into_font();
            // Top: real parts.
            let mut chart = ChartBuilder::on(&top)
                .margin(8)
                .margin_right(18)
                .x_label_area_size(22)
                .y_label_area_size(62)
                .build_cartesian_2d(crate::series::XAxis::new(x0, x1, self.log_x), re_axis)
                .map_err(PlotError::draw)?;
            crate::inspect::note_region(chart.plotting_area().get_pixel_range());
            chart
                .configure_mesh()
                .label_style(ticks.clone())
                .x_label_formatter(&|_| String::new())
                .light_line_style(WHITE)
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(PlotError::draw)?;
            crate::text::axis_labels(
                &top,
                &chart.plotting_area().get_pixel_range(),
                (None, Some(&self.re_label)),
                (52, 0),
            )?;
            draw_events(&mut chart, c, (re_axis.lo, re_axis.hi))?;
            draw_pairs(&mut chart, c, |b| &b.re, true)?;
            let names: Vec<String> = c
                .branches
                .chunks(2)
                .map(|p| {
                    crate::text::unicode(&pair_label(
                        &p[0].label,
                        p.get(1).map(|b| b.label.as_str()),
                    ))
                })
                .collect();
            crate::legend(
                &mut chart,
                SeriesLabelPosition::LowerLeft,
                ticks.clone(),
                &names,
            )?;
            // Bottom: imaginary parts.
            let mut chart = ChartBuilder::on(&bottom)
                .margin(8)
                .margin_right(18)
                .x_label_area_size(44)
                .y_label_area_size(62)
                .build_cartesian_2d(
                    crate::series::XAxis::new(x0, x1, self.log_x),
                    im_range.clone(),
                )
                .map_err(PlotError::draw)?;
            crate::inspect::note_region(chart.plotting_area().get_pixel_range());
            chart
                .configure_mesh()
                .label_style(ticks.clone())
                .y_label_formatter(&|v| tick(*v))
                .light_line_style(WHITE)
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(PlotError::draw)?;
            crate::text::axis_labels(
                &bottom,
                &chart.plotting_area().get_pixel_range(),
                (Some(&self.x_label), Some(&self.im_label)),
                (52, 34),
            )?;
            draw_events(&mut chart, c, (im_range.start, im_range.end))?;
            draw_pairs(&mut chart, c, |b| &b.im, false)?;
        }
        Ok(())
    }
}

/// The branches, a colour and line style per conjugate pair (consecutive
/// branches), labelled in the legend once per pair where `legend`.
fn draw_pairs<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<DB, Cartesian2d<crate::series::XAxis, Y>>,
    c: &EigColumn,
    part: impl Fn(&Branch) -> &Vec<f64>,
    legend: bool,
) -> Result<(), PlotError> {
    for (k, pair) in c.branches.chunks(2).enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let name = pair_label(&pair[0].label, pair.get(1).map(|b| b.label.as_str()));
        for (m, b) in pair.iter().enumerate() {
            let points: Vec<(f64, f64)> =
                c.x.iter().copied().zip(part(b).iter().copied()).collect();
            let style = colour.stroke_width(2);
            // Each run of computed points its own curve: a point not
            // computed (NaN) is a gap.
            let runs: Vec<Vec<(f64, f64)>> = points
                .split(|p| p.1.is_nan())
                .filter(|r| !r.is_empty())
                .map(<[(f64, f64)]>::to_vec)
                .collect();
            for (r, run) in runs.into_iter().enumerate() {
                let series = match k % 3 {
                    0 => chart.draw_series(LineSeries::new(run, style)),
                    1 => chart.draw_series(DashedLineSeries::new(run, 9, 5, style)),
                    _ => chart.draw_series(DashedLineSeries::new(run, 3, 4, style)),
                }
                .map_err(PlotError::draw)?;
                if legend && m == 0 && r == 0 {
                    let dash = k % 3;
                    series
                        .label(crate::text::unicode(&name))
                        .legend(move |(x, y)| {
                            let s = colour.stroke_width(2);
                            match dash {
                                0 => PathElement::new(vec![(x, y), (x + 22, y)], s),
                                _ => PathElement::new(vec![(x, y), (x + 8, y)], s),
                            }
                        });
                }
            }
        }
    }
    Ok(())
}

/// Vertical lines at the events, labelled EP, C or S at the top.
fn draw_events<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<DB, Cartesian2d<crate::series::XAxis, Y>>,
    c: &EigColumn,
    (lo, hi): (f64, f64),
) -> Result<(), PlotError> {
    for e in &c.events {
        let (mark, colour) = match e.kind.as_str() {
            "exceptional_point" => ("EP", RGBColor(120, 0, 0)),
            "coalescence" => ("C", RGBColor(0, 70, 120)),
            _ => ("S", RGBColor(90, 90, 90)),
        };
        chart
            .draw_series(DashedLineSeries::new(
                vec![(e.x, lo), (e.x, hi)],
                4,
                4,
                colour.mix(0.6).stroke_width(1),
            ))
            .map_err(PlotError::draw)?;
        chart
            .draw_series(std::iter::once(Text::new(
                mark.to_string(),
                (e.x, hi),
                (FONT, 12).into_font().color(&colour),
            )))
            .map_err(PlotError::draw)?;
    }
    Ok(())
}
