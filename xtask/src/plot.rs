//! Figures as SVG and PNG, with an embedded font (DejaVu Sans) so the images do not depend on the machine's
//! fonts. Each chart is written atomically (temporary name, then rename).

use std::path::Path;

use plotters::{
    coord::Shift,
    prelude::*,
    style::{register_font, FontStyle},
};

use crate::{error::XtaskError, output::write_atomic};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The colours used for successive series (colour-blind friendly, Okabe-Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Draw {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Markers only.
    Markers,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points; non-finite points are skipped (they break the line).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Line or markers.
    pub draw: Draw,
}

/// One panel.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the panel.
    pub title: String,
    /// x-axis label with units.
    pub x_label: String,
    /// y-axis label with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Horizontal shaded bands (y0, y1, label), e.g. the lysis tension range.
    pub bands: Vec<(f64, f64, String)>,
    /// Reverse the x axis (cooling runs from right to left).
    pub x_reversed: bool,
    /// Fixed y range; computed from the data if `None`.
    pub y_range: Option<(f64, f64)>,
    /// Prefer the lower right corner for the legend instead of the upper right. The legend goes to
    /// the preferred corner unless another corner covers fewer of the curves ([`legend_corner`]).
    pub legend_lower_right: bool,
    /// A field drawn as cells coloured by level, under the series.
    pub heatmap: Option<Heatmap>,
}

/// A scalar field on a rectangular grid, drawn as cells coloured by discrete levels (filled contour bands).
#[derive(Debug, Clone, Default)]
pub struct Heatmap {
    /// Cell centres along x (increasing).
    pub x: Vec<f64>,
    /// Cell centres along y (increasing).
    pub y: Vec<f64>,
    /// `values[i][j]` at (x[i], y[j]); `None` cells are left blank.
    pub values: Vec<Vec<Option<f64>>>,
    /// Level boundaries (increasing); band k is [levels[k-1], levels[k]).
    pub levels: Vec<f64>,
    /// Unit for the legend labels.
    pub unit: String,
}

impl Heatmap {
    fn band(&self, v: f64) -> usize {
        self.levels.partition_point(|&l| l <= v)
    }

    fn color(&self, band: usize) -> RGBColor {
        // Red (low) to yellow to green (high), as the paper's Figure 2 tension contours.
        let n = self.levels.len().max(1) as f64;
        let t = band as f64 / n;
        let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
        if t < 0.5 {
            let u = t / 0.5;
            RGBColor(
                lerp(215.0, 250.0, u),
                lerp(48.0, 220.0, u),
                lerp(39.0, 80.0, u),
            )
        } else {
            let u = (t - 0.5) / 0.5;
            RGBColor(
                lerp(250.0, 26.0, u),
                lerp(220.0, 150.0, u),
                lerp(80.0, 65.0, u),
            )
        }
    }

    fn edges(c: &[f64]) -> Vec<f64> {
        let n = c.len();
        let mut e = Vec::with_capacity(n + 1);
        if n == 1 {
            return vec![c[0] - 0.5, c[0] + 0.5];
        }
        e.push(c[0] - 0.5 * (c[1] - c[0]));
        for w in c.windows(2) {
            e.push(0.5 * (w[0] + w[1]));
        }
        e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
        e
    }
}

/// A figure of one or more panels side by side, with an optional note under them.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// The panels, left to right.
    pub panels: Vec<Chart>,
    /// A line of text at the bottom (e.g. "reduced resolution").
    pub note: String,
}

/// Registers the embedded font with plotters (once).
pub fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; failing to parse it is a build defect caught by the figure tests.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PANEL_W: u32 = 640;
const PANEL_H: u32 = 480;
const NOTE_H: u32 = 36;

/// Average advance of a character of the 16 px note font (DejaVu Sans), used to wrap notes.
const NOTE_CHAR_W: u32 = 8;
/// Height of one wrapped note line.
const NOTE_LINE_H: u32 = 20;

/// Splits `text` at spaces into lines of at most `width` characters (a longer word gets a line of its own).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

impl Figure {
    fn note_lines(&self) -> Vec<String> {
        let n = self.panels.len().max(1) as u32;
        wrap(&self.note, ((PANEL_W * n - 24) / NOTE_CHAR_W) as usize)
    }

    fn note_height(&self) -> u32 {
        match self.note_lines().len() {
            0 => 0,
            k => NOTE_H + (k as u32 - 1) * NOTE_LINE_H,
        }
    }

    fn size(&self) -> (u32, u32) {
        let n = self.panels.len().max(1) as u32;
        (PANEL_W * n, PANEL_H + self.note_height())
    }

    /// Writes `stem.svg` and `stem.png`.
    pub fn save(&self, stem: &Path) -> Result<(), XtaskError> {
        ensure_font();
        let size = self.size();
        let err = |path: &Path, e: String| XtaskError::Io {
            path: path.display().to_string(),
            message: format!("cannot draw the figure: {e}"),
        };
        let svg_path = stem.with_extension("svg");
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            self.draw(&root).map_err(|e| err(&svg_path, e))?;
            root.present().map_err(|e| err(&svg_path, e.to_string()))?;
        }
        write_atomic(&svg_path, svg.as_bytes())?;
        let png_path = stem.with_extension("png");
        let tmp = stem.with_extension(format!("tmp-{}.png", std::process::id()));
        {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            self.draw(&root).map_err(|e| err(&png_path, e))?;
            root.present().map_err(|e| err(&png_path, e.to_string()))?;
        }
        std::fs::rename(&tmp, &png_path).map_err(|e| err(&png_path, e.to_string()))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (plots, note) = if self.note.is_empty() {
            (root.clone(), None)
        } else {
            let (a, b) = root.split_vertically(PANEL_H);
            (a, Some(b))
        };
        let areas = plots.split_evenly((1, self.panels.len().max(1)));
        for (chart, area) in self.panels.iter().zip(areas.iter()) {
            chart.draw(area)?;
        }
        if let Some(n) = note {
            let font = ("sans-serif", 16).into_font().color(&RGBColor(90, 90, 90));
            for (k, line) in self.note_lines().iter().enumerate() {
                n.draw_text(line, &font, (12, 8 + (k as u32 * NOTE_LINE_H) as i32))
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    }
}

fn bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() {
        let pad = if hi > lo {
            0.04 * (hi - lo)
        } else {
            0.5 * lo.abs().max(1.0)
        };
        Some((lo - pad, hi + pad))
    } else {
        None
    }
}

/// A band level for a legend: four significant digits, written in the shortest form (1.2999999999999998 → "1.3",
/// 1.48e-4 → "0.000148").
pub fn legend_number(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let rounded: f64 = format!("{v:.3e}").parse().unwrap_or(v);
    rounded.to_string()
}

/// A corner of the plotting area for the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Corner {
    UpperRight,
    LowerRight,
    MiddleRight,
    UpperLeft,
    LowerLeft,
    MiddleLeft,
}

/// The place whose legend box (a fraction `w` × `h` of the plotting area) covers the fewest sample
/// points of the curves, the preferred places first on a tie: `preferred`, then the other right
/// corner, the middle of the right side, then the left side likewise. Curves are sampled along their segments (20 points each) in the
/// area's unit square (x0..x1 × y0..y1, x reversed if `x_reversed`), so a straight line through
/// the box counts as well as its end points.
pub(crate) fn legend_corner(
    series: &[Series],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    x_reversed: bool,
    (w, h): (f64, f64),
    preferred: Corner,
) -> Corner {
    let (sx, sy) = (x1 - x0, y1 - y0);
    if !(sx.abs() > 0.0 && sy.abs() > 0.0) {
        return preferred;
    }
    let unit = |(x, y): (f64, f64)| {
        let u = (x - x0) / sx;
        (if x_reversed { 1.0 - u } else { u }, (y - y0) / sy)
    };
    let mut samples = Vec::new();
    for s in series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(unit)
            .collect();
        samples.extend(pts.iter().copied());
        if s.draw != Draw::Markers {
            for seg in pts.windows(2) {
                let ((a, b), (c, d)) = (seg[0], seg[1]);
                samples.extend((1..20).map(|k| {
                    let t = k as f64 / 20.0;
                    (a + t * (c - a), b + t * (d - b))
                }));
            }
        }
    }
    let inside = |corner: Corner| {
        // Which side, and the box's vertical extent: at the top, at the bottom, or centred.
        let top = (1.0 - h, 1.0);
        let bottom = (0.0, h);
        let middle = (0.5 - 0.5 * h, 0.5 + 0.5 * h);
        let (right, (v0, v1)) = match corner {
            Corner::UpperRight => (true, top),
            Corner::LowerRight => (true, bottom),
            Corner::MiddleRight => (true, middle),
            Corner::UpperLeft => (false, top),
            Corner::LowerLeft => (false, bottom),
            Corner::MiddleLeft => (false, middle),
        };
        samples
            .iter()
            .filter(|&&(u, v)| {
                let in_u = if right { u >= 1.0 - w } else { u <= w };
                in_u && (v0..=v1).contains(&v) && (0.0..=1.0).contains(&u)
            })
            .count()
    };
    use Corner::*;
    let order = match preferred {
        LowerRight => [
            LowerRight,
            UpperRight,
            MiddleRight,
            UpperLeft,
            LowerLeft,
            MiddleLeft,
        ],
        UpperLeft => [
            UpperLeft,
            LowerLeft,
            MiddleLeft,
            UpperRight,
            LowerRight,
            MiddleRight,
        ],
        LowerLeft => [
            LowerLeft,
            UpperLeft,
            MiddleLeft,
            LowerRight,
            UpperRight,
            MiddleRight,
        ],
        MiddleLeft => [
            MiddleLeft,
            UpperLeft,
            LowerLeft,
            UpperRight,
            LowerRight,
            MiddleRight,
        ],
        MiddleRight => [
            MiddleRight,
            UpperRight,
            LowerRight,
            UpperLeft,
            LowerLeft,
            MiddleLeft,
        ],
        UpperRight => [
            UpperRight,
            LowerRight,
            MiddleRight,
            UpperLeft,
            LowerLeft,
            MiddleLeft,
        ],
    };
    // The first corner with the fewest covered samples (min_by_key keeps the first minimum).
    order
        .into_iter()
        .min_by_key(|&c| inside(c))
        .unwrap_or(preferred)
}

impl Chart {
    /// The number of legend entries and the longest label (in characters).
    fn legend_entries(&self) -> (usize, usize) {
        let mut labels: Vec<usize> = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| s.label.chars().count())
            .collect();
        labels.extend(self.bands.iter().map(|b| b.2.chars().count()));
        if let Some(h) = &self.heatmap {
            // One entry per band, "a-b unit".
            labels.extend((0..=h.levels.len()).map(|_| 12 + h.unit.chars().count()));
        }
        (labels.len(), labels.into_iter().max().unwrap_or(0))
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let heat_edges = self
            .heatmap
            .as_ref()
            .filter(|h| !h.x.is_empty() && !h.y.is_empty())
            .map(|h| (Heatmap::edges(&h.x), Heatmap::edges(&h.y)));
        let ((x0, x1), (y0, y1)) = self.axis_ranges(heat_edges.as_ref());
        let x_range = if self.x_reversed { x1..x0 } else { x0..x1 };
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x_range, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        if let (Some(h), Some((ex, ey))) = (&self.heatmap, &heat_edges) {
            draw_heatmap(&mut chart, h, ex, ey)?;
        }
        for (b0, b1, label) in &self.bands {
            let fill = RGBColor(200, 200, 200).mix(0.45);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, *b0), (x1, *b1)],
                    fill.filled(),
                )))
                .map_err(e)?
                .label(label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], fill.filled()));
        }
        for s in &self.series {
            draw_series(&mut chart, s)?;
        }
        let corner = self.legend_place(chart.plotting_area().dim_in_pixel(), (x0, x1), (y0, y1));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .position(match corner {
                Corner::UpperRight => SeriesLabelPosition::UpperRight,
                Corner::LowerRight => SeriesLabelPosition::LowerRight,
                Corner::MiddleRight => SeriesLabelPosition::MiddleRight,
                Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
                Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
                Corner::MiddleLeft => SeriesLabelPosition::MiddleLeft,
            })
            .draw()
            .map_err(e)?;
        Ok(())
    }

    /// The x and y ranges of the plotting area: the heatmap's cell edges, the fixed `y_range`, or the data (and
    /// the bands) with a margin.
    fn axis_ranges(&self, heat_edges: Option<&(Vec<f64>, Vec<f64>)>) -> ((f64, f64), (f64, f64)) {
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let (x0, x1) = match heat_edges {
            Some((ex, _)) => (ex[0], ex[ex.len() - 1]),
            None => bounds(all().map(|p| p.0)).unwrap_or((0.0, 1.0)),
        };
        let y = match (heat_edges, self.y_range) {
            (_, Some(r)) => r,
            (Some((_, ey)), None) => (ey[0], ey[ey.len() - 1]),
            (None, None) => bounds(
                all()
                    .map(|p| p.1)
                    .chain(self.bands.iter().flat_map(|b| [b.0, b.1])),
            )
            .unwrap_or((0.0, 1.0)),
        };
        ((x0, x1), y)
    }

    /// Where the legend goes in a plotting area of `(pw, ph)` pixels: the preferred corner for a heatmap, else the
    /// place whose box covers the fewest curve samples ([`legend_corner`]).
    fn legend_place(&self, (pw, ph): (u32, u32), xs: (f64, f64), ys: (f64, f64)) -> Corner {
        // The legend box: 14 px labels (about 8 px per character), an 18 px key, 20 px per entry.
        let preferred = if self.legend_lower_right {
            Corner::LowerRight
        } else {
            Corner::UpperRight
        };
        if self.heatmap.is_some() {
            preferred
        } else {
            let (entries, chars) = self.legend_entries();
            let box_w = (8.0 * chars as f64 + 45.0) / f64::from(pw.max(1));
            let box_h = (20.0 * entries as f64 + 14.0) / f64::from(ph.max(1));
            legend_corner(
                &self.series,
                xs,
                ys,
                self.x_reversed,
                (box_w, box_h),
                preferred,
            )
        }
    }
}

/// The chart type of every panel: f64 × f64.
type Panel2d<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The cells of a heatmap (cell edges `ex` × `ey`) and one legend entry per band, highest first.
fn draw_heatmap<'a, DB: DrawingBackend + 'a>(
    chart: &mut Panel2d<'a, DB>,
    h: &Heatmap,
    ex: &[f64],
    ey: &[f64],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut cells = Vec::new();
    for (i, col) in h.values.iter().enumerate() {
        for (j, v) in col.iter().enumerate() {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                let c = h.color(h.band(v));
                cells.push(Rectangle::new(
                    [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                    c.filled(),
                ));
            }
        }
    }
    chart.draw_series(cells).map_err(e)?;
    // One legend entry per band, highest first.
    for k in (0..=h.levels.len()).rev() {
        let label = match k {
            0 => format!("< {} {}", legend_number(h.levels[0]), h.unit),
            k if k == h.levels.len() => {
                format!(">= {} {}", legend_number(h.levels[k - 1]), h.unit)
            }
            k => format!(
                "{}-{} {}",
                legend_number(h.levels[k - 1]),
                legend_number(h.levels[k]),
                h.unit
            ),
        };
        let c = h.color(k);
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], c.filled()));
    }
    Ok(())
}

/// One series, split at non-finite points so that gaps stay gaps; its legend entry on the first run.
fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Panel2d<'a, DB>,
    s: &Series,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let color = s.color;
    // Split at non-finite points so that gaps stay gaps.
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in &s.points {
        if x.is_finite() && y.is_finite() {
            runs.last_mut().expect("runs is never empty").push((x, y));
        } else if !runs.last().expect("runs is never empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    let mut first = true;
    for run in runs.into_iter().filter(|r| !r.is_empty()) {
        let anno = match s.draw {
            Draw::Line => chart
                .draw_series(LineSeries::new(run, color.stroke_width(2)))
                .map_err(e)?,
            Draw::Dashed => chart
                .draw_series(DashedLineSeries::new(run, 8, 5, color.stroke_width(2)))
                .map_err(e)?,
            Draw::Markers => chart
                .draw_series(run.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                .map_err(e)?,
        };
        if first && !s.label.is_empty() {
            let draw = s.draw;
            anno.label(s.label.as_str())
                .legend(move |(x, y)| match draw {
                    Draw::Markers => Circle::new((x + 9, y), 4, color.filled()).into_dyn(),
                    _ => PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                        .into_dyn(),
                });
            first = false;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{legend_corner, legend_number, Corner, Draw, Series};
    use plotters::style::RGBColor;

    fn line(points: Vec<(f64, f64)>) -> Series {
        Series {
            label: "curve".into(),
            points,
            color: RGBColor(0, 0, 0),
            draw: Draw::Line,
        }
    }

    #[test]
    fn the_legend_moves_off_the_curves() {
        let (x, y, size) = ((0.0, 1.0), (0.0, 1.0), (0.3, 0.2));
        // A horizontal line along the top (Figure 4's line-energy-dominated totals): the upper
        // corners are covered, so the legend goes to the lower right.
        let top = [line(vec![(0.0, 0.95), (1.0, 0.95)])];
        assert_eq!(
            legend_corner(&top, x, y, false, size, Corner::UpperRight),
            Corner::LowerRight
        );
        // Two end points outside the box but the segment through it still counts.
        let bottom = [line(vec![(0.0, 0.05), (1.0, 0.05)])];
        assert_eq!(
            legend_corner(&bottom, x, y, false, size, Corner::LowerRight),
            Corner::UpperRight
        );
        // Nothing in the way: the preferred corner.
        let middle = [line(vec![(0.0, 0.5), (1.0, 0.5)])];
        assert_eq!(
            legend_corner(&middle, x, y, false, size, Corner::LowerRight),
            Corner::LowerRight
        );
        // A rising diagonal covers the lower left and upper right corners; a reversed x axis
        // mirrors it onto the other two.
        let diagonal = [line(vec![(0.0, 0.0), (1.0, 1.0)])];
        assert_eq!(
            legend_corner(&diagonal, x, y, false, size, Corner::UpperRight),
            Corner::LowerRight
        );
        assert_eq!(
            legend_corner(&diagonal, x, y, true, size, Corner::LowerRight),
            Corner::UpperRight
        );
        // Lines along the top and the bottom (every corner covered): the middle of the right side.
        let both = [top[0].clone(), bottom[0].clone()];
        assert_eq!(
            legend_corner(&both, x, y, false, size, Corner::UpperRight),
            Corner::MiddleRight
        );
        // A degenerate range keeps the preferred corner.
        assert_eq!(
            legend_corner(&top, (1.0, 1.0), y, false, size, Corner::UpperRight),
            Corner::UpperRight
        );
    }

    #[test]
    fn notes_wrap_at_spaces_within_the_width() {
        let text = "quick profile: t/R = 1e-3, error bars from coarse meshes; the energy axis stops at twice the median";
        let lines = super::wrap(text, 30);
        assert!(lines.len() > 2, "{lines:?}");
        assert!(lines.iter().all(|l| l.chars().count() <= 30), "{lines:?}");
        assert_eq!(lines.join(" "), text);
        assert!(super::wrap("", 30).is_empty());
    }

    #[test]
    fn legend_numbers_are_short() {
        assert_eq!(legend_number(1.2999999999999998), "1.3");
        assert_eq!(legend_number(1.5499999999999998), "1.55");
        assert_eq!(legend_number(25.0), "25");
        assert_eq!(legend_number(1.4826e-4), "0.0001483");
        assert_eq!(legend_number(-0.5), "-0.5");
    }
}
