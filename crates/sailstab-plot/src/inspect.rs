//! A figure drawn onto a recording backend instead of an image, to check
//! its layout: where each text lands (its glyphs' box, anchored and
//! rotated as the SVG and bitmap backends place it), and where each drawn
//! pixel of a data colour lands against the regions the figure drew its
//! data in (each chart's plotting area, and its legend's strip).
//!
//! Only for checks: [`crate::render`] draws the same figure for real.

use crate::{Figure, Frame, PlotError, PALETTE};
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind, FontTransform,
};
use std::cell::RefCell;
use std::ops::Range;

/// A rectangle in pixels: `x.start..x.end` by `y.start..y.end`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rect {
    pub x: Range<i32>,
    pub y: Range<i32>,
}

impl Rect {
    fn contains(&self, (x, y): BackendCoord, slack: i32) -> bool {
        x >= self.x.start - slack
            && x < self.x.end + slack
            && y >= self.y.start - slack
            && y < self.y.end + slack
    }
}

/// What a figure drew: each text with its box, the regions it drew data
/// in, and the pixels of data colours drawn outside every region or
/// outside the image.
#[derive(Debug, Clone, Default)]
pub struct Layout {
    pub size: (u32, u32),
    pub texts: Vec<(String, Rect)>,
    pub regions: Vec<Rect>,
    data_pixels: Vec<BackendCoord>,
    pub outside_image: usize,
    /// The first few of them.
    pub outside_examples: Vec<BackendCoord>,
}

impl Layout {
    /// The texts whose box does not lie inside the image.
    pub fn clipped_texts(&self) -> Vec<&(String, Rect)> {
        let (w, h) = (self.size.0 as i32, self.size.1 as i32);
        self.texts
            .iter()
            .filter(|(_, r)| r.x.start < 0 || r.y.start < 0 || r.x.end > w || r.y.end > h)
            .collect()
    }

    /// The data pixels (drawn in a palette colour other than black) that
    /// lie more than `slack` pixels outside every region.
    pub fn strays(&self, slack: i32) -> Vec<BackendCoord> {
        self.data_pixels
            .iter()
            .copied()
            .filter(|p| !self.regions.iter().any(|r| r.contains(*p, slack)))
            .collect()
    }

    /// How many data pixels were drawn.
    pub fn data_pixels(&self) -> usize {
        self.data_pixels.len()
    }
}

thread_local! {
    static REGIONS: RefCell<Option<Vec<Rect>>> = const { RefCell::new(None) };
}

/// Notes a region data may be drawn in (a chart's plotting area, as
/// `get_pixel_range` gives it), while a figure is inspected.
pub(crate) fn note_region((x, y): (Range<i32>, Range<i32>)) {
    REGIONS.with(|r| {
        if let Some(v) = r.borrow_mut().as_mut() {
            v.push(Rect { x, y });
        }
    });
}

struct Recorder {
    layout: Layout,
    data: Vec<(u8, u8, u8)>,
}

impl DrawingBackend for Recorder {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.layout.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        c: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let (w, h) = self.layout.size;
        // White beyond the edge is the background's fill (plotters fills
        // an area's closed rectangle, one pixel past each far edge).
        let outside = p.0 < 0 || p.1 < 0 || p.0 >= w as i32 || p.1 >= h as i32;
        if outside && c.rgb != (255, 255, 255) {
            self.layout.outside_image += 1;
            if self.layout.outside_examples.len() < 8 {
                self.layout.outside_examples.push(p);
            }
        }
        if c.alpha > 0.0 && self.data.contains(&c.rgb) {
            self.layout.data_pixels.push(p);
        }
        Ok(())
    }

    /// The text's box, placed as plotters' default `draw_text` places its
    /// glyphs (anchor, then rotation about the anchor point).
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if text.trim().is_empty() || style.color().alpha == 0.0 {
            return Ok(());
        }
        let ((x0, y0), (x1, y1)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (x1 - x0, y1 - y0);
        let dx = match style.anchor().h_pos {
            plotters_backend::text_anchor::HPos::Left => 0,
            plotters_backend::text_anchor::HPos::Right => -width,
            plotters_backend::text_anchor::HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            plotters_backend::text_anchor::VPos::Top => 0,
            plotters_backend::text_anchor::VPos::Center => -height / 2,
            plotters_backend::text_anchor::VPos::Bottom => -height,
        };
        let t: FontTransform = style.transform();
        let corners = [
            (dx, dy),
            (dx + width, dy),
            (dx, dy + height),
            (dx + width, dy + height),
        ]
        .map(|(x, y)| {
            let (x, y) = t.transform(x, y);
            (pos.0 + x, pos.1 + y)
        });
        let xs = corners.map(|c| c.0);
        let ys = corners.map(|c| c.1);
        let r = Rect {
            x: *xs.iter().min().unwrap_or(&0)..*xs.iter().max().unwrap_or(&0),
            y: *ys.iter().min().unwrap_or(&0)..*ys.iter().max().unwrap_or(&0),
        };
        self.layout.texts.push((text.to_string(), r));
        Ok(())
    }
}

/// Draws `figure` as [`crate::render`] would at `frame`'s size (caption
/// included) and returns its layout.
pub fn inspect(frame: &Frame, figure: &impl Figure) -> Result<Layout, PlotError> {
    crate::fonts()?;
    let data = PALETTE
        .iter()
        .filter(|c| **c != RGBColor(0, 0, 0))
        .map(|c| (c.0, c.1, c.2))
        .collect();
    let recorder = Recorder {
        layout: Layout {
            size: (frame.width, frame.height),
            ..Layout::default()
        },
        data,
    };
    REGIONS.with(|r| *r.borrow_mut() = Some(Vec::new()));
    let cell = std::rc::Rc::new(RefCell::new(recorder));
    let drawn = {
        let root = DrawingArea::from(&cell);
        crate::draw_framed(&root, frame, figure)
    };
    let regions = REGIONS.with(|r| r.borrow_mut().take()).unwrap_or_default();
    drawn?;
    let mut layout = std::mem::take(&mut cell.borrow_mut().layout);
    layout.regions = regions;
    Ok(layout)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::coord::Shift;

    /// A text across the right edge and a data line leaving its panel.
    struct Careless;

    impl Figure for Careless {
        fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
            let (w, _) = area.dim_in_pixel();
            let style = TextStyle::from((crate::FONT, 14).into_font());
            area.draw_text("too far right", &style, (w as i32 - 20, 10))
                .map_err(PlotError::draw)?;
            area.draw_text("inside", &style, (10, 10))
                .map_err(PlotError::draw)?;
            note_region((10..60, 10..60));
            area.draw(&PathElement::new(
                vec![(20, 20), (100, 20)],
                PALETTE[0].stroke_width(1),
            ))
            .map_err(PlotError::draw)
        }
    }

    #[test]
    fn a_clipped_text_and_a_stray_line_are_found() {
        let frame = Frame {
            width: 300,
            height: 200,
            format: crate::ImageFormat::Png,
            caption: String::new(),
        };
        let l = inspect(&frame, &Careless).unwrap();
        let clipped: Vec<&str> = l.clipped_texts().iter().map(|t| t.0.as_str()).collect();
        assert_eq!(clipped, ["too far right"]);
        assert_eq!(
            l.regions,
            [Rect {
                x: 10..60,
                y: 10..60
            }]
        );
        // The line's pixels from x = 63 (past the 3 px slack) to 100.
        let strays = l.strays(3);
        assert!(
            !strays.is_empty() && strays.iter().all(|p| p.0 >= 63 && p.1 == 20),
            "{strays:?}"
        );
        assert!(l.data_pixels() >= 80);
        // No regions noted outside an inspection.
        note_region((0..1, 0..1));
        assert!(REGIONS.with(|r| r.borrow().is_none()));
    }
}
