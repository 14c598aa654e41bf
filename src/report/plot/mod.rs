//! Declarative line plots rendered to PNG or SVG with `plotters`.
//!
//! A [`Figure`] is a title and a grid of [`Panel`]s; each panel has line [`Series`], optional
//! horizontal [`Band`]s drawn in a strip below the curves (e.g. normative EMG on/off intervals),
//! reference lines and an optional log-y axis. Rendering never panics on data: NaN and infinite
//! values (and non-positive values on a log axis) leave gaps, empty or constant data get a padded
//! range, and long texts are shortened with an ellipsis to fit. Text uses the embedded DejaVu
//! Sans font (registered once), so no system font is needed.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::OnceLock;

mod spec;
mod text_cache;

use text_cache::TextCache;

pub use spec::*;

const FONT: &str = "sans-serif";

/// The largest image side rendered, px: figures with more panels are split into pages by
/// their writers.
pub const MAX_SIDE_PX: u32 = 3000;

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dash {
    Solid,
    /// Dash and gap lengths, px.
    Pattern(u32, u32),
}

/// Line pattern of the `k`-th series: the palette's ten colours solid, then dashed, dotted and
/// long-dashed, so up to 40 series differ in colour or pattern.
fn dash_of(k: usize, dashed: bool) -> Dash {
    if dashed {
        return Dash::Pattern(8, 5);
    }
    match (k / PALETTE.len()) % 4 {
        0 => Dash::Solid,
        1 => Dash::Pattern(8, 5),
        2 => Dash::Pattern(2, 4),
        _ => Dash::Pattern(16, 5),
    }
}

/// A legend entry drawn beside the curves.
enum Entry {
    Line {
        label: String,
        rgb: Rgb,
        width: u32,
        dash: Dash,
    },
    Block {
        label: String,
        rgb: Rgb,
    },
}

impl Entry {
    fn label(&self) -> &str {
        match self {
            Entry::Line { label, .. } | Entry::Block { label, .. } => label,
        }
    }
}

/// Registers DejaVu Sans as plotters' `sans-serif` once per process.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Renders `figure` as a PNG of `size = (width, height)` pixels at `path`.
///
/// The image is drawn into memory and encoded with the `png` crate's fast settings (the `Sub`
/// filter on every row, fast deflate): the pixels are those `plotters` draws, but encoding
/// takes a small part of the time of the adaptive filter and default deflate level that
/// `plotters` saves with (which were over half the time of rendering a figure).
pub fn render_png(
    figure: &Figure,
    path: impl AsRef<Path>,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let path = path.as_ref();
    check(figure, size)?;
    let mut rgb = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = TextCache::new(BitMapBackend::with_buffer(&mut rgb, size)).into_drawing_area();
        draw_and_present(&root, figure, size, path)?;
    }
    write_png(path, &rgb, size)
}

/// Encodes 8-bit RGB pixels (rows top to bottom) as the PNG file `path`.
fn write_png(path: &Path, rgb: &[u8], (width, height): (u32, u32)) -> Result<(), PlotError> {
    let file = std::fs::File::create(path).map_err(|e| backend(path, e))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::NonAdaptive);
    let mut writer = encoder.write_header().map_err(|e| backend(path, e))?;
    writer.write_image_data(rgb).map_err(|e| backend(path, e))?;
    writer.finish().map_err(|e| backend(path, e))
}

/// Renders `figure` as an SVG of `size = (width, height)` pixels at `path`.
pub fn render_svg(
    figure: &Figure,
    path: impl AsRef<Path>,
    size: (u32, u32),
) -> Result<(), PlotError> {
    render_file(figure, path.as_ref(), size, SVGBackend::new)
}

/// Renders `figure` as an SVG document in memory.
pub fn render_svg_string(figure: &Figure, size: (u32, u32)) -> Result<String, PlotError> {
    check(figure, size)?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        draw_and_present(&root, figure, size, Path::new("<memory>"))?;
    }
    Ok(out)
}

/// Renders `figure` into the file `path` through the backend `open(path, size)` makes.
fn render_file<'p, DB: DrawingBackend>(
    figure: &Figure,
    path: &'p Path,
    size: (u32, u32),
    open: impl FnOnce(&'p Path, (u32, u32)) -> DB,
) -> Result<(), PlotError> {
    check(figure, size)?;
    draw_and_present(&open(path, size).into_drawing_area(), figure, size, path)
}

/// Draws `figure` on any backend's `root` and flushes it (`path` names it in errors).
fn draw_and_present<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    size: (u32, u32),
    path: &Path,
) -> Result<(), PlotError> {
    draw_figure(root, figure, size, path)?;
    root.present().map_err(|e| backend(path, e))
}

fn backend<E: std::fmt::Display>(path: &Path, e: E) -> PlotError {
    PlotError::Backend {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn check(figure: &Figure, (width, height): (u32, u32)) -> Result<(), PlotError> {
    ensure_font()?;
    let (rows, cols) = (figure.rows.max(1), figure.cols.max(1));
    let capacity = figure.rows * figure.cols;
    if figure.panels.len() > capacity {
        return Err(PlotError::Layout {
            title: figure.title.clone(),
            rows: figure.rows,
            cols: figure.cols,
            capacity,
            panels: figure.panels.len(),
        });
    }
    if width < 160 * cols as u32 || height < 120 * rows as u32 + 30 {
        return Err(PlotError::Size { width, height });
    }
    if width > MAX_SIDE_PX || height > MAX_SIDE_PX {
        return Err(PlotError::TooLarge { width, height });
    }
    for p in &figure.panels {
        for s in &p.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    panel: p.title.clone(),
                    series: s.label.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
        }
        for b in &p.bands {
            if !(b.x0.is_finite() && b.x1.is_finite() && b.x0 <= b.x1) {
                return Err(PlotError::Band {
                    panel: p.title.clone(),
                    band: b.label.clone(),
                    x0: b.x0,
                    x1: b.x1,
                });
            }
        }
    }
    Ok(())
}

/// Font sizes (px) for a panel of the given height.
struct Fonts {
    title: u32,
    axis: u32,
    tick: u32,
    legend: u32,
}

fn fonts(panel_w: u32, panel_h: u32) -> Fonts {
    let s = (panel_h.min(panel_w * 3 / 4) as f64 / 380.0).clamp(0.75, 1.6);
    // Even sizes: plotters places each glyph at size / 2 above its baseline, truncated to a
    // pixel, so an odd size raises small glyphs by a pixel (a decimal point reads "1·5").
    let px = |v: f64| ((v * s / 2.0).round() as u32 * 2).max(8);
    Fonts {
        title: px(19.0),
        axis: px(16.0),
        tick: px(14.0),
        legend: px(14.0),
    }
}

/// `text` shortened with "…" so that it is at most `max_px` wide in `style`.
fn fit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle<'_>,
    max_px: u32,
) -> String {
    let width = |t: &str| area.estimate_text_size(t, style).map(|s| s.0).unwrap_or(0);
    if width(text) <= max_px {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut lo, mut hi) = (0usize, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let candidate: String = chars[..mid].iter().collect::<String>() + "…";
        if width(&candidate) <= max_px {
            lo = mid
        } else {
            hi = mid - 1
        }
    }
    chars[..lo].iter().collect::<String>() + "…"
}

/// `text` at the largest even font size from `size` down to 70 % of it that fits in `max_px`,
/// shortened with "…" only if even that does not fit. Returns the text and the size.
fn fit_shrink<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: u32,
    max_px: u32,
) -> (String, u32) {
    let min = ((size as f64 * 0.7 / 2.0).round() as u32 * 2).max(8);
    let mut s = size;
    while s > min {
        let style = TextStyle::from((FONT, s).into_font());
        let w = area
            .estimate_text_size(text, &style)
            .map(|d| d.0)
            .unwrap_or(0);
        if w <= max_px {
            return (text.to_string(), s);
        }
        s -= 2;
    }
    let style = TextStyle::from((FONT, min).into_font());
    (fit(area, text, &style, max_px), min)
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    (width, height): (u32, u32),
    path: &Path,
) -> Result<(), PlotError> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| backend(path, e);
    root.fill(&WHITE).map_err(err)?;
    let (rows, cols) = (figure.rows.max(1), figure.cols.max(1));
    let panel_h = height / rows as u32;
    let panel_w = width / cols as u32;
    let f = fonts(panel_w, panel_h);
    let body = if figure.title.is_empty() {
        root.clone()
    } else {
        let size = ((f.title as f64 * 1.25 / 2.0).round() as u32) * 2;
        let (title, size) = fit_shrink(root, &figure.title, size, width.saturating_sub(20));
        let style = TextStyle::from((FONT, size).into_font()).color(&BLACK);
        root.titled(&title, style).map_err(err)?
    };
    let cells = body.split_evenly((rows, cols));
    for (panel, cell) in figure.panels.iter().zip(cells.iter()) {
        draw_panel(cell, panel, &f).map_err(err)?;
    }
    Ok(())
}

/// Finite (x, y) runs of a series after the axis transform; a non-finite point ends a run.
fn segments(s: &Series, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut run = Vec::new();
    for (&x, &y) in s.x.iter().zip(&s.y) {
        let y = if log_y {
            if y > 0.0 { y.log10() } else { f64::NAN }
        } else {
            y
        };
        if x.is_finite() && y.is_finite() {
            run.push((x, y));
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// `(lo, hi)` padded by 5 %, or around a constant, or `(0, 1)` without data.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let tiny = 1e-9 * lo.abs().max(hi.abs());
    if span <= tiny {
        let pad = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn colour(rgb: Rgb) -> RGBColor {
    RGBColor(rgb.0, rgb.1, rgb.2)
}

/// Tick label: plain for moderate magnitudes, scientific otherwise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.to_string() }
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    f: &Fonts,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let segs: Vec<Vec<Vec<(f64, f64)>>> = panel
        .series
        .iter()
        .map(|s| segments(s, panel.log_y))
        .collect();
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in segs.iter().flatten().flatten() {
        x_lo = x_lo.min(x);
        x_hi = x_hi.max(x);
        y_lo = y_lo.min(y);
        y_hi = y_hi.max(y);
    }
    for b in &panel.bands {
        x_lo = x_lo.min(b.x0);
        x_hi = x_hi.max(b.x1);
    }
    for l in panel.v_lines.iter().filter(|l| l.value.is_finite()) {
        x_lo = x_lo.min(l.value);
        x_hi = x_hi.max(l.value);
    }
    for l in &panel.h_lines {
        let v = if panel.log_y {
            l.value.log10()
        } else {
            l.value
        };
        if v.is_finite() {
            y_lo = y_lo.min(v);
            y_hi = y_hi.max(v);
        }
    }
    let has_data = segs.iter().any(|s| !s.is_empty());
    let markers = panel.series.iter().any(|s| s.style.markers);
    let (x0, x1) = if x_lo.is_finite() && (x_lo == x_hi || markers) {
        padded(x_lo, x_hi)
    } else if x_lo.is_finite() {
        (x_lo, x_hi)
    } else {
        (0.0, 1.0)
    };
    let (mut y0, y1) = padded(y_lo, y_hi);
    // Band strip below the curves: one row is 7 % of the curve range.
    let band_rows = panel.bands.iter().map(|b| b.row + 1).max().unwrap_or(0);
    let row_h = 0.07 * (y1 - y0);
    let strip_top = y0;
    y0 -= row_h * band_rows as f64;

    // Legend entries: bands (one per distinct label), then labelled series. The legend is
    // drawn beside the curves, never over them.
    let mut band_labels: Vec<&str> = Vec::new();
    for b in &panel.bands {
        if !band_labels.contains(&b.label.as_str()) {
            band_labels.push(&b.label);
        }
    }
    let mut entries: Vec<Entry> = Vec::new();
    for (k, label) in band_labels.iter().enumerate() {
        if !label.is_empty() {
            entries.push(Entry::Block {
                label: label.to_string(),
                rgb: PALETTE[(panel.series.len() + k) % PALETTE.len()],
            });
        }
    }
    for (k, (s, runs)) in panel.series.iter().zip(&segs).enumerate() {
        if s.label.is_empty() {
            continue;
        }
        let label = if runs.is_empty() {
            format!("{} (no finite data)", s.label)
        } else {
            s.label.clone()
        };
        entries.push(Entry::Line {
            label,
            rgb: s.style.colour.unwrap_or(PALETTE[k % PALETTE.len()]),
            width: s.style.width.max(1),
            dash: dash_of(k, s.style.dashed),
        });
    }
    let (full_w, _) = area.dim_in_pixel();
    let legend_style = TextStyle::from((FONT, f.legend).into_font()).color(&BLACK);
    let (area, legend_area) = if entries.is_empty() {
        (area.clone(), None)
    } else {
        let widest = entries
            .iter()
            .map(|e| {
                area.estimate_text_size(e.label(), &legend_style)
                    .map(|d| d.0)
                    .unwrap_or(0)
            })
            .max()
            .unwrap_or(0);
        let lw = (widest + 44).min(full_w * 2 / 5);
        let (plot, legend) = area.split_horizontally(full_w - lw);
        (plot, Some(legend))
    };
    let area = &area;
    let (w, _h) = area.dim_in_pixel();
    let (title, title_size) = fit_shrink(area, &panel.title, f.title, w.saturating_sub(20));
    let title_style = TextStyle::from((FONT, title_size).into_font()).color(&BLACK);
    // Axis labels shrink (to 70 %) before they are shortened; both axes share one size.
    let (_, ph) = area.dim_in_pixel();
    let (x_label, x_size) = fit_shrink(area, &panel.x_label, f.axis, w.saturating_sub(100));
    let (y_label, y_size) = fit_shrink(area, &panel.y_label, f.axis, ph.saturating_sub(90));
    let axis_style = TextStyle::from((FONT, x_size.min(y_size)).into_font());

    let mut chart = ChartBuilder::on(area)
        .caption(&title, title_style)
        .margin(8)
        .margin_right(16)
        .x_label_area_size(f.tick * 2 + f.axis + 10)
        .y_label_area_size(f.tick * 4 + f.axis + 14)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let log_y = panel.log_y;
    let y_fmt = move |v: &f64| {
        if *v < strip_top - 1e-12 * (y1 - y0).abs() {
            String::new()
        } else if log_y {
            let p = 10f64.powf(*v);
            if y1 - strip_top >= 2.0 {
                format!("{p:.0e}").replace("e0", "")
            } else {
                format!("{p:.2e}")
            }
        } else {
            tick(*v)
        }
    };
    let x_fmt = |v: &f64| tick(*v);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(axis_style.clone())
        .label_style((FONT, f.tick))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels(6)
        .y_labels(6)
        .max_light_lines(2)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()?;

    let grey = RGBColor(120, 120, 120);
    let ref_style = ShapeStyle::from(&grey).stroke_width(1);
    let label_style = TextStyle::from((FONT, f.tick).into_font()).color(&grey);
    for l in &panel.h_lines {
        let v = if log_y { l.value.log10() } else { l.value };
        if !v.is_finite() {
            continue;
        }
        chart.draw_series(DashedLineSeries::new(
            vec![(x0, v), (x1, v)],
            6,
            4,
            ref_style,
        ))?;
        if !l.label.is_empty() {
            chart.draw_series(std::iter::once(Text::new(
                l.label.clone(),
                (x0 + 0.01 * (x1 - x0), v + 0.01 * (y1 - y0)),
                label_style
                    .clone()
                    .pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Bottom,
                    )),
            )))?;
        }
    }
    for l in &panel.v_lines {
        if !l.value.is_finite() {
            continue;
        }
        chart.draw_series(DashedLineSeries::new(
            vec![(l.value, y0), (l.value, y1)],
            6,
            4,
            ref_style,
        ))?;
        if !l.label.is_empty() {
            chart.draw_series(std::iter::once(Text::new(
                l.label.clone(),
                (l.value + 0.01 * (x1 - x0), y1 - 0.02 * (y1 - y0)),
                label_style.clone(),
            )))?;
        }
    }

    // Bands: colour per distinct label, after the series colours.
    for (k, label) in band_labels.iter().enumerate() {
        let rgb = PALETTE[(panel.series.len() + k) % PALETTE.len()];
        let fill = colour(rgb).mix(0.75).filled();
        let rects: Vec<_> = panel
            .bands
            .iter()
            .filter(|b| b.label == *label)
            .map(|b| {
                let top = strip_top - row_h * b.row as f64 - 0.15 * row_h;
                let bottom = strip_top - row_h * (b.row + 1) as f64 + 0.15 * row_h;
                Rectangle::new([(b.x0, top), (b.x1, bottom)], fill)
            })
            .collect();
        chart.draw_series(rects)?;
    }

    for (k, (s, runs)) in panel.series.iter().zip(&segs).enumerate() {
        let rgb = s.style.colour.unwrap_or(PALETTE[k % PALETTE.len()]);
        let style = ShapeStyle::from(&colour(rgb)).stroke_width(s.style.width.max(1));
        for run in runs {
            match dash_of(k, s.style.dashed) {
                Dash::Solid => {
                    chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
                }
                Dash::Pattern(d, g) => {
                    chart.draw_series(DashedLineSeries::new(run.iter().copied(), d, g, style))?;
                }
            }
            if s.style.markers || run.len() == 1 {
                chart.draw_series(run.iter().map(|&p| Circle::new(p, 3, style.filled())))?;
            }
        }
    }
    if !has_data && panel.bands.is_empty() {
        chart.draw_series(std::iter::once(Text::new(
            "no finite data",
            (x0 + 0.4 * (x1 - x0), y0 + 0.5 * (y1 - y0)),
            TextStyle::from((FONT, f.axis).into_font()).color(&grey),
        )))?;
    }
    if let Some(legend) = legend_area {
        draw_legend(&legend, &entries, &legend_style, f.legend)?;
    }
    Ok(())
}

/// Draws the legend entries top-down in `area` (beside the curves); entries that do not fit
/// are summarised in a last line.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    style: &TextStyle<'_>,
    size: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let line_h = (size as f64 * 1.45).round() as i32;
    let top = (size as i32) * 2 + 10;
    let fits = ((h as i32 - top - 8) / line_h).max(1) as usize;
    let shown = if entries.len() > fits {
        fits.saturating_sub(1)
    } else {
        entries.len()
    };
    let text_w = w.saturating_sub(40);
    for (i, e) in entries.iter().take(shown).enumerate() {
        let y = top + i as i32 * line_h;
        match e {
            Entry::Line {
                rgb, width, dash, ..
            } => {
                let st = ShapeStyle::from(&colour(*rgb)).stroke_width(*width);
                match dash {
                    Dash::Solid => area.draw(&PathElement::new(vec![(6, y), (30, y)], st))?,
                    Dash::Pattern(d, g) => {
                        let mut x = 6i32;
                        while x < 30 {
                            let x1 = (x + *d as i32).min(30);
                            area.draw(&PathElement::new(vec![(x, y), (x1, y)], st))?;
                            x = x1 + *g as i32;
                        }
                    }
                }
            }
            Entry::Block { rgb, .. } => area.draw(&Rectangle::new(
                [(6, y - 5), (30, y + 5)],
                colour(*rgb).mix(0.75).filled(),
            ))?,
        }
        let label = fit(area, e.label(), style, text_w);
        area.draw(&Text::new(
            label,
            (36, y),
            style.clone().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))?;
    }
    if shown < entries.len() {
        let y = top + shown as i32 * line_h;
        area.draw(&Text::new(
            format!("… and {} more", entries.len() - shown),
            (6, y),
            style.clone().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))?;
    }
    Ok(())
}
