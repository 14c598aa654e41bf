//! A drawing backend that rasterises each distinct label once per figure.
//!
//! plotters draws text by laying out and rasterising every glyph outline at every call, which
//! was the largest part of drawing a figure: a page of 18 panels repeats its tick labels, axis
//! names and reference labels dozens of times. The font rasterises a string at an integer
//! origin, so its coverage is the same wherever the string is placed: [`TextCache`] keeps the
//! pixels of each (string, font, size, style, colour, rotation) and its layout box, and replays
//! them through the wrapped backend exactly as plotters' own `draw_text` does (same anchor
//! offsets, rotation and clipping), so the image is the same, pixel for pixel.

use std::collections::HashMap;

use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontStyle,
    FontTransform,
};

/// What a label's pixels depend on besides its text.
#[derive(Clone, Copy, PartialEq)]
struct Look {
    style: u8,
    size_bits: u64,
    rgb: (u8, u8, u8),
    alpha_bits: u64,
    rotation: u8,
}

impl Look {
    fn of<S: BackendTextStyle>(style: &S) -> Self {
        let color = style.color();
        Self {
            style: match style.style() {
                FontStyle::Normal => 0,
                FontStyle::Italic => 1,
                FontStyle::Oblique => 2,
                FontStyle::Bold => 3,
            },
            size_bits: style.size().to_bits(),
            rgb: color.rgb,
            alpha_bits: color.alpha.to_bits(),
            rotation: match style.transform() {
                FontTransform::None => 0,
                FontTransform::Rotate90 => 1,
                FontTransform::Rotate180 => 2,
                FontTransform::Rotate270 => 3,
            },
        }
    }
}

/// A rasterised label: its font family and look, its layout box and its pixels relative to
/// the origin `(0, 0)`.
struct Label {
    family: String,
    look: Look,
    layout: ((i32, i32), (i32, i32)),
    pixels: Vec<(i32, i32, BackendColor)>,
}

/// `inner` with a per-backend cache of rasterised labels (see the module docs).
pub(super) struct TextCache<B> {
    inner: B,
    /// Per text, its renderings (a handful: the same text in another size or colour).
    labels: HashMap<String, Vec<Label>>,
}

impl<B: DrawingBackend> TextCache<B> {
    pub(super) fn new(inner: B) -> Self {
        Self {
            inner,
            labels: HashMap::new(),
        }
    }
}

/// The cached label for `text` in `style`, rasterised on first use (a lookup allocates
/// nothing).
fn label<'m, S: BackendTextStyle, E: std::error::Error + Send + Sync>(
    labels: &'m mut HashMap<String, Vec<Label>>,
    text: &str,
    style: &S,
) -> Result<&'m Label, DrawingErrorKind<E>> {
    let look = Look::of(style);
    let family = style.family();
    let found = labels.get(text).and_then(|v| {
        v.iter()
            .position(|l| l.look == look && l.family == family.as_str())
    });
    if let Some(i) = found {
        return Ok(&labels[text][i]);
    }
    let font_error = |e| DrawingErrorKind::FontError(Box::new(e));
    let layout = style.layout_box(text).map_err(font_error)?;
    let mut pixels = Vec::new();
    style
        .draw(text, (0, 0), |x, y, c| {
            // A pixel of no coverage leaves the image as it is (the bitmap backend returns at
            // alpha ≤ 0): not kept.
            if c.alpha > 0.0 {
                pixels.push((x, y, c));
            }
            Ok::<(), DrawingErrorKind<E>>(())
        })
        .map_err(font_error)??;
    let renderings = labels.entry(text.to_string()).or_default();
    renderings.push(Label {
        family: family.as_str().to_string(),
        look,
        layout,
        pixels,
    });
    Ok(renderings.last().expect("just pushed"))
}

impl<B: DrawingBackend> DrawingBackend for TextCache<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }

    /// plotters' `draw_text` (anchor, rotation, clipping to the image) over the cached pixels.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (w, h) = self.inner.get_size();
        let anchor = style.anchor();
        let trans = style.transform();
        let label = label(&mut self.labels, text, style)?;
        let ((min_x, min_y), (max_x, max_y)) = label.layout;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        for &(x, y, color) in &label.pixels {
            let (x, y) = trans.transform(x + dx - min_x, y + dy - min_y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                self.inner.draw_pixel((x, y), color)?;
            }
        }
        Ok(())
    }
}
