//! The paper's figures drawn from data (plotters, pure Rust): eigenvalues
//! against a parameter (Fig. 3, [`eig`]), stability maps ([`map`]), time
//! series (Figs. 4–5, [`series`]) and box-and-whisker panels (Figs. 6–7,
//! [`boxes`]), as SVG or PNG bytes. Takes numbers, knows no sail; text is
//! set in DejaVu Sans, embedded, so no system font is needed.

pub mod boxes;
pub mod contour;
pub mod eig;
pub mod inspect;
pub mod map;
pub mod series;
pub mod symlog;
pub mod text;

use plotters::prelude::*;
use std::sync::OnceLock;
use thiserror::Error;

/// The embedded font (DejaVu Sans; its licence is `fonts/DejaVuSans-LICENSE.txt`).
static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";

/// Why a figure could not be drawn.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The data do not make the figure (empty, non-finite, mismatched).
    #[error("{0}")]
    Data(String),
    /// The drawing itself failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}

impl PlotError {
    fn draw(e: impl std::fmt::Display) -> PlotError {
        PlotError::Draw(e.to_string())
    }
}

/// The image formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    Svg,
    Png,
}

impl ImageFormat {
    /// The format a file name's extension names (`.svg`, `.png`, any case).
    pub fn from_path(path: &std::path::Path) -> Option<ImageFormat> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "svg" => Some(ImageFormat::Svg),
            "png" => Some(ImageFormat::Png),
            _ => None,
        }
    }
}

/// Size and format of a figure, and its one-line caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub format: ImageFormat,
    pub caption: String,
}

/// Registers the embedded font once per process.
pub(crate) fn fonts() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Italic, DEJAVU_SANS).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Draw("the embedded font did not load".into()))
    }
}

/// A figure: something that draws itself on any backend's area.
pub trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>;
}

/// Draws `figure` on a white canvas of `frame`'s size, the caption along
/// the bottom, and returns the encoded image.
pub fn render(frame: &Frame, figure: &impl Figure) -> Result<Vec<u8>, PlotError> {
    fonts()?;
    if frame.width < 200 || frame.height < 150 || frame.width > 20_000 || frame.height > 20_000 {
        return Err(PlotError::Data(format!(
            "{}×{} pixels: width and height must be between 200×150 and 20000×20000",
            frame.width, frame.height
        )));
    }
    let size = (frame.width, frame.height);
    match frame.format {
        ImageFormat::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                draw_framed(&root, frame, figure)?;
            }
            Ok(text.into_bytes())
        }
        ImageFormat::Png => {
            let mut pixels = vec![255u8; frame.width as usize * frame.height as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
                draw_framed(&root, frame, figure)?;
            }
            // 8-bit RGB, fast compression, adaptive filters.
            let mut png = Vec::new();
            let mut encoder = png::Encoder::new(&mut png, frame.width, frame.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_compression(png::Compression::Fast);
            encoder.set_filter(png::FilterType::Sub);
            encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
            encoder
                .write_header()
                .and_then(|mut w| w.write_image_data(&pixels))
                .map_err(PlotError::draw)?;
            Ok(png)
        }
    }
}

pub(crate) fn draw_framed<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    frame: &Frame,
    figure: &impl Figure,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(PlotError::draw)?;
    let style = TextStyle::from((FONT, 14).into_font()).color(&RGBColor(64, 64, 64));
    let lines = wrap(&frame.caption, frame.width.saturating_sub(24), |t| {
        root.estimate_text_size(t, &style).map_or(0, |s| s.0)
    });
    let (body, foot) =
        root.split_vertically(frame.height.saturating_sub(8 + 18 * lines.len() as u32));
    figure.draw(&body)?;
    for (k, line) in lines.iter().enumerate() {
        foot.draw_text(line, &style, (12, 4 + 18 * k as i32))
            .map_err(PlotError::draw)?;
    }
    root.present().map_err(PlotError::draw)
}

/// `text` in lines no wider than `width` pixels (by `measure`), broken
/// after "; " or ", " where it can be, else after a space; a word wider
/// than the line stands alone.
pub fn wrap(text: &str, width: u32, measure: impl Fn(&str) -> u32) -> Vec<String> {
    let mut pieces: Vec<&str> = Vec::new();
    let mut start = 0;
    for (i, c) in text.char_indices() {
        if c == ' ' {
            pieces.push(&text[start..=i]);
            start = i + 1;
        }
    }
    pieces.push(&text[start..]);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for p in pieces {
        let candidate = format!("{line}{p}");
        if !line.is_empty() && measure(candidate.trim_end()) > width {
            // Break at the last "; " or ", " of the line if it has one.
            let cut = line
                .rfind("; ")
                .or_else(|| line.rfind(", "))
                .map(|k| k + 2)
                .filter(|k| *k < line.len());
            match cut {
                Some(k) => {
                    let rest = line.split_off(k);
                    lines.push(line.trim_end().to_string());
                    line = format!("{rest}{p}");
                }
                None => {
                    lines.push(line.trim_end().to_string());
                    line = p.to_string();
                }
            }
        } else {
            line = candidate;
        }
    }
    if !line.trim().is_empty() || lines.is_empty() {
        lines.push(line.trim_end().to_string());
    }
    lines
}

/// The legend of `chart`'s labelled series at `position`: a light box, as
/// every figure draws it.
/// The chart's legend of `labels` (its series' labels) at `position`,
/// when it fits inside the plotting area; a panel too small for it (a
/// narrow image of many columns) goes without, rather than let it spill
/// over the panel's frame.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font: FontDesc<'_>,
    labels: &[String],
) -> Result<(), PlotError> {
    let area = chart.plotting_area();
    let (w, h) = area.dim_in_pixel();
    let size = font.get_size();
    let mut widest = 0;
    for l in labels {
        let (lw, _) = area
            .estimate_text_size(l, &TextStyle::from(font.clone()))
            .map_err(PlotError::draw)?;
        widest = widest.max(lw);
    }
    // plotters' legend: a swatch and gap of about 40 px before the text,
    // a row of the font's size plus 5 px per entry, 10 px of margin.
    let need_w = widest + 40 + 20;
    let need_h = labels.len() as u32 * (size as u32 + 5) + 20;
    if need_w > w || need_h > h {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(font)
        .draw()
        .map_err(PlotError::draw)
}

/// The colours of the series, told apart also in grey: a qualitative
/// palette (Okabe and Ito's, for colour-blind readers).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Checks that every value is finite and the slice is not empty.
pub(crate) fn finite(name: &str, v: &[f64]) -> Result<(), PlotError> {
    if v.is_empty() {
        return Err(PlotError::Data(format!("{name}: no values")));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(PlotError::Data(format!("{name}: a value is {x}")));
    }
    Ok(())
}

/// The smallest and largest of `v` (finite ones), widened where equal.
pub(crate) fn bounds(v: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.into_iter().filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi {
        return None;
    }
    if lo == hi {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return Some((lo - d, hi + d));
    }
    Some((lo, hi))
}

/// A negative number's sign as the minus sign (U+2212), as print has it,
/// not the hyphen.
fn minus(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) => format!("−{rest}"),
        None => s,
    }
}

/// A tick label: a short decimal or, for very large or small numbers,
/// m×10ⁿ (2.5×10⁵), never the programmer's 2.5e5; a negative number with
/// the minus sign (−0.02).
pub fn tick(v: f64) -> String {
    minus(tick_ascii(v))
}

fn tick_ascii(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.1e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.strip_suffix(".0").unwrap_or(m);
        let e: i32 = e.parse().unwrap_or(0);
        format!("{m}×10{}", symlog::superscript(e))
    }
}

/// `v` to `digits` significant figures, as [`tick`] writes numbers (276,
/// 0.0424, 1.05×10⁻⁹, −2.50): a divisor a reader can check.
pub fn significant(v: f64, digits: usize) -> String {
    minus(significant_ascii(v, digits))
}

fn significant_ascii(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return tick_ascii(v);
    }
    let digits = digits.max(1);
    let e = v.abs().log10().floor() as i32;
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        let s = format!("{v:.decimals$}");
        // Rounding may carry into a new digit (9.996 → 10.00): one fewer.
        let s = if s
            .trim_start_matches('-')
            .replace('.', "")
            .trim_start_matches('0')
            .len()
            > digits
            && decimals > 0
        {
            format!("{v:.prec$}", prec = decimals - 1)
        } else {
            s
        };
        s
    } else {
        let s = format!("{v:.prec$e}", prec = digits - 1);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let e: i32 = e.parse().unwrap_or(0);
        format!("{m}×10{}", symlog::superscript(e))
    }
}

#[cfg(test)]
mod tests {
    use super::{significant, tick, wrap};

    #[test]
    fn divisors_read_to_three_figures() {
        assert_eq!(significant(276.0326, 3), "276");
        assert_eq!(significant(0.042412, 3), "0.0424");
        assert_eq!(significant(1.046e-9, 3), "1.05×10⁻⁹");
        assert_eq!(significant(5.149e-11, 3), "5.15×10⁻¹¹");
        assert_eq!(significant(9.996, 3), "10.0");
        assert_eq!(significant(-2.5, 3), "−2.50");
        assert_eq!(significant(12345.0, 3), "1.23×10⁴");
    }

    #[test]
    fn captions_wrap_at_their_clauses() {
        let m = |t: &str| 10 * t.chars().count() as u32;
        let l = wrap("MM sail: a = 1, b = 2; start: x=0.5; completed", 250, m);
        assert!(l.iter().all(|x| m(x) <= 250), "{l:?}");
        assert_eq!(
            l.join(" "),
            "MM sail: a = 1, b = 2; start: x=0.5; completed"
        );
        assert_eq!(l[0], "MM sail: a = 1, b = 2;");
        assert_eq!(wrap("short", 250, m), vec!["short"]);
    }

    #[test]
    fn ticks_read_as_a_paper_prints_them() {
        assert_eq!(tick(250_000.0), "2.5×10⁵");
        assert_eq!(tick(-1e-5), "−1×10⁻⁵");
        assert_eq!(tick(-0.0201), "−0.0201");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(1000.0), "1000");
        assert_eq!(tick(0.0), "0");
    }
}
