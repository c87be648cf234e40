//! Labels with subscripts, set as a paper prints them: `k_min`, `r_H`,
//! `W_Γ`, `Δt_x`. plotters draws plain strings, so a label is split into
//! runs ([`runs`]) and each drawn in its own size and place
//! ([`draw_label`]); where plotters draws the text itself (legends, ticks)
//! [`unicode`] writes the subscript in Unicode's subscript letters where
//! it has them (ₘᵢₙ, ₓ: DejaVu Sans carries them; it has no capital ones).
//!
//! Markup: `_` then `{…}`, or `_` then a run of letters and digits, is a
//! subscript (one level: an underscore inside braces is dropped); `\_` is
//! an underscore.

use crate::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A label's piece: its text and whether it is a subscript.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Run {
    pub text: String,
    pub sub: bool,
}

/// The runs of `label` (adjacent normal text merged).
pub fn runs(label: &str) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    let mut push = |text: String, sub: bool| {
        if text.is_empty() {
            return;
        }
        match out.last_mut() {
            Some(r) if r.sub == sub && !sub => r.text.push_str(&text),
            _ => out.push(Run { text, sub }),
        }
    };
    let chars: Vec<char> = label.chars().collect();
    let mut normal = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '\\' && chars.get(i + 1) == Some(&'_') {
            normal.push('_');
            i += 2;
            continue;
        }
        if c == '_' && i > 0 {
            let (text, next) = if chars.get(i + 1) == Some(&'{') {
                match chars[i + 2..].iter().position(|&c| c == '}') {
                    // No second level: an underscore inside is dropped.
                    Some(k) => (
                        chars[i + 2..i + 2 + k]
                            .iter()
                            .filter(|c| **c != '_')
                            .collect(),
                        i + 3 + k,
                    ),
                    None => (String::new(), i),
                }
            } else {
                let k = chars[i + 1..]
                    .iter()
                    .take_while(|c| c.is_alphanumeric())
                    .count();
                (
                    chars[i + 1..i + 1 + k].iter().collect::<String>(),
                    i + 1 + k,
                )
            };
            if !text.is_empty() {
                push(std::mem::take(&mut normal), false);
                push(text, true);
                i = next;
                continue;
            }
        }
        normal.push(c);
        i += 1;
    }
    push(normal, false);
    out
}

/// The Unicode subscript of `c`, where there is one.
fn subscript(c: char) -> Option<char> {
    let s = match c {
        '0'..='9' => char::from_u32(0x2080 + (c as u32 - '0' as u32))?,
        'a' => 'ₐ',
        'e' => 'ₑ',
        'h' => 'ₕ',
        'i' => 'ᵢ',
        'j' => 'ⱼ',
        'k' => 'ₖ',
        'l' => 'ₗ',
        'm' => 'ₘ',
        'n' => 'ₙ',
        'o' => 'ₒ',
        'p' => 'ₚ',
        'r' => 'ᵣ',
        's' => 'ₛ',
        't' => 'ₜ',
        'u' => 'ᵤ',
        'v' => 'ᵥ',
        'x' => 'ₓ',
        'β' => 'ᵦ',
        'γ' => 'ᵧ',
        _ => return None,
    };
    Some(s)
}

/// `label` as one string: each subscript in Unicode's subscript letters
/// where every letter of it has one, else in plain letters after its base
/// (`r_H` → `rH`); the markup is never shown.
pub fn unicode(label: &str) -> String {
    runs(label)
        .into_iter()
        .map(|r| {
            if !r.sub {
                return r.text;
            }
            r.text
                .chars()
                .map(subscript)
                .collect::<Option<String>>()
                .unwrap_or(r.text)
        })
        .collect()
}

/// A subscript's size and drop, as fractions of the font size.
const SUB_SIZE: f64 = 0.72;
const SUB_DROP: f64 = 0.28;

/// The width and height in pixels of `label` set at `size`.
pub fn label_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    size: f64,
) -> Result<(u32, u32), PlotError> {
    let mut w = 0;
    for r in runs(label) {
        let s = if r.sub { size * SUB_SIZE } else { size };
        let (rw, _) = area
            .estimate_text_size(&r.text, &TextStyle::from((crate::FONT, s).into_font()))
            .map_err(PlotError::draw)?;
        w += rw;
    }
    Ok((w, (size * (1.0 + SUB_DROP)).ceil() as u32))
}

/// Draws `label` centred on `centre` in `colour`, horizontally or
/// (`vertical`) reading upwards, as y axis labels do.
pub fn draw_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    size: f64,
    centre: (i32, i32),
    vertical: bool,
    colour: &RGBColor,
) -> Result<(), PlotError> {
    let (total, _) = label_size(area, label, size)?;
    let mut along = -(total as i32) / 2;
    for r in runs(label) {
        let s = if r.sub { size * SUB_SIZE } else { size };
        let drop = if r.sub {
            (size * SUB_DROP).round() as i32
        } else {
            0
        };
        let font = (crate::FONT, s).into_font();
        let (w, _) = area
            .estimate_text_size(&r.text, &TextStyle::from(font.clone()))
            .map_err(PlotError::draw)?;
        let style = if vertical {
            TextStyle::from(font.transform(FontTransform::Rotate270))
        } else {
            TextStyle::from(font)
        }
        .color(colour)
        .pos(Pos::new(HPos::Left, VPos::Center));
        let at = if vertical {
            (centre.0 + drop, centre.1 - along)
        } else {
            (centre.0 + along, centre.1 + drop)
        };
        area.draw_text(&r.text, &style, at)
            .map_err(PlotError::draw)?;
        along += w as i32;
    }
    Ok(())
}

/// A chart's axis descriptions, typeset: `x` centred `below` pixels under
/// the plotting area `plot` (absolute pixel ranges, as
/// `chart.plotting_area().get_pixel_range()` gives them), `y` reading
/// upwards centred `left` pixels left of it, on `area` (the chart's own).
pub fn axis_labels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &(std::ops::Range<i32>, std::ops::Range<i32>),
    (x, y): (Option<&str>, Option<&str>),
    (left, below): (i32, i32),
) -> Result<(), PlotError> {
    let base = area.get_base_pixel();
    let (xr, yr) = plot;
    if let Some(x) = x {
        let centre = ((xr.start + xr.end) / 2 - base.0, yr.end - base.1 + below);
        draw_label(area, x, LABEL, centre, false, &BLACK)?;
    }
    if let Some(y) = y {
        let centre = (xr.start - base.0 - left, (yr.start + yr.end) / 2 - base.1);
        draw_label(area, y, LABEL, centre, true, &BLACK)?;
    }
    Ok(())
}

/// The size of axis descriptions.
pub const LABEL: f64 = 15.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn r(text: &str, sub: bool) -> Run {
        Run {
            text: text.into(),
            sub,
        }
    }

    #[test]
    fn subscripts_are_read_from_the_markup() {
        assert_eq!(
            runs("r_H = W_Γ/E_L"),
            vec![
                r("r", false),
                r("H", true),
                r(" = W", false),
                r("Γ", true),
                r("/E", false),
                r("L", true)
            ]
        );
        assert_eq!(runs("k/k_min"), vec![r("k/k", false), r("min", true)]);
        assert_eq!(runs("Δt_{r_H}")[1], r("rH", true), "one level");
        assert_eq!(runs("a\\_b"), vec![r("a_b", false)]);
        assert_eq!(runs("_x"), vec![r("_x", false)], "nothing to attach to");
    }

    #[test]
    fn unicode_subscripts_where_the_font_has_them() {
        assert_eq!(unicode("φ_min (printed)"), "φₘᵢₙ (printed)");
        assert_eq!(unicode("Δt_x"), "Δtₓ");
        assert_eq!(unicode("r_H"), "rH");
    }
}
