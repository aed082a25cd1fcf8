//! Sizes, colours and fonts shared by the figures, and the title every figure starts with.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Result, drawing, one_line};

/// The family name the bundled font is registered under (plotters' default family).
pub(crate) const FONT_FAMILY: &str = "sans-serif";

pub(crate) const TITLE_SIZE: u32 = 24;
pub(crate) const DESC_SIZE: u32 = 17;
pub(crate) const TICK_SIZE: u32 = 14;
pub(crate) const LEGEND_SIZE: u32 = 15;

pub(crate) const LINE_CHART_SIZE: (u32, u32) = (900, 600);
pub(crate) const HEAT_MAP_SIZE: (u32, u32) = (900, 600);
pub(crate) const TIME_SERIES_WIDTH: u32 = 900;
pub(crate) const PANEL_HEIGHT: u32 = 220;
pub(crate) const TITLE_HEIGHT: u32 = 40;
pub(crate) const TIME_AXIS_HEIGHT: u32 = 50;
/// Keeps the image (and its memory) bounded.
pub(crate) const MAX_PANELS: usize = 24;

/// Tableau 10: distinct, colour-blind friendly line colours.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Black text of `size` pixels in the bundled font.
pub(crate) fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, size).into_font()).color(&BLACK)
}

/// Draws `text` in `style` turned a quarter turn anticlockwise, read from bottom to top (as
/// plotters draws the left y axis label), centred on `(x, y)` of `area`.
pub(crate) fn draw_upward_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: TextStyle<'_>,
    (x, y): (i32, i32),
) -> Result<()> {
    let style = style
        .transform(FontTransform::Rotate270)
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(text.to_string(), (x, y), style))
        .map_err(drawing)
}

/// Fills `root` white and draws `title` at its top; returns the area below the title.
pub(crate) fn start<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>> {
    root.fill(&WHITE).map_err(drawing)?;
    let title = one_line(title);
    if title.is_empty() {
        return Ok(root.clone());
    }
    root.titled(&title, font(TITLE_SIZE)).map_err(drawing)
}
