//! A small software renderer for triangulated surfaces (Figure S3): orthographic projection, painter's algorithm
//! (back to front), per-facet colour from a per-vertex field through a diverging colour map, Lambert shading, the
//! solid-fluid boundary drawn as a line, and a colour bar. Output as PNG and SVG through [`crate::plot`]'s backends.

use std::path::Path;

use nalgebra::{Rotation3, Vector3};
use plotters::{coord::Shift, prelude::*};

use crate::{error::XtaskError, output::write_atomic};

/// What to draw.
pub struct SurfacePicture<'a> {
    /// Vertex positions.
    pub positions: &'a [Vector3<f64>],
    /// Outward triangles.
    pub triangles: &'a [[u32; 3]],
    /// Per-vertex field (mean curvature, Gaussian curvature, ...).
    pub field: &'a [f64],
    /// Symmetric colour range: values are clamped to [−range, range].
    pub range: f64,
    /// Edges to draw on top (e.g. the solid-fluid boundary), as vertex pairs.
    pub lines: &'a [[u32; 2]],
    /// Title.
    pub title: String,
    /// Colour-bar label.
    pub field_label: String,
    /// Viewing direction: rotation applied before projecting onto the screen (x right, y up, z toward the viewer).
    pub view: Rotation3<f64>,
    /// Draw the facet edges.
    pub wireframe: bool,
}

const SIZE: (u32, u32) = (560, 620);

/// Blue (negative) - white - red (positive).
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s).round() as u8;
    if t < 0.0 {
        let s = -t;
        RGBColor(
            lerp(247.0, 33.0, s),
            lerp(247.0, 102.0, s),
            lerp(247.0, 172.0, s),
        )
    } else {
        RGBColor(
            lerp(247.0, 178.0, t),
            lerp(247.0, 24.0, t),
            lerp(247.0, 43.0, t),
        )
    }
}

/// Writes `stem.png` and `stem.svg` with the pictures side by side.
pub fn save_row(pictures: &[SurfacePicture], stem: &Path) -> Result<(), XtaskError> {
    let size = (SIZE.0 * pictures.len().max(1) as u32, SIZE.1);
    let err = |path: &Path, e: String| XtaskError::Io {
        path: path.display().to_string(),
        message: format!("cannot render: {e}"),
    };
    let svg_path = stem.with_extension("svg");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_all(pictures, &root).map_err(|e| err(&svg_path, e))?;
        root.present().map_err(|e| err(&svg_path, e.to_string()))?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;
    let png_path = stem.with_extension("png");
    let tmp = stem.with_extension(format!("tmp-{}.png", std::process::id()));
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        draw_all(pictures, &root).map_err(|e| err(&png_path, e))?;
        root.present().map_err(|e| err(&png_path, e.to_string()))?;
    }
    std::fs::rename(&tmp, &png_path).map_err(|e| err(&png_path, e.to_string()))
}

fn draw_all<DB: DrawingBackend>(
    pictures: &[SurfacePicture],
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let areas = root.split_evenly((1, pictures.len().max(1)));
    for (p, a) in pictures.iter().zip(areas.iter()) {
        p.draw(a)?;
    }
    Ok(())
}

impl SurfacePicture<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        crate::plot::ensure_font();
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        root.draw_text(
            &self.title,
            &("sans-serif", 18).into_font().color(&BLACK),
            (12, 8),
        )
        .map_err(e)?;
        let p: Vec<Vector3<f64>> = self.positions.iter().map(|x| self.view * x).collect();
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for q in &p {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let span = (hi.x - lo.x).max(hi.y - lo.y).max(1e-12);
        let (w, h) = (SIZE.0 as f64, SIZE.1 as f64 - 110.0);
        let scale = 0.92 * w.min(h) / span;
        let centre = 0.5 * (lo + hi);
        let screen = |q: &Vector3<f64>| -> (i32, i32) {
            (
                (0.5 * w + scale * (q.x - centre.x)).round() as i32,
                (40.0 + 0.5 * h - scale * (q.y - centre.y)).round() as i32,
            )
        };
        // Front-facing facets, back to front.
        let light = Vector3::new(-0.3, 0.4, 1.0).normalize();
        let mut facets: Vec<(f64, usize, f64)> = Vec::with_capacity(self.triangles.len());
        for (i, t) in self.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|v| p[v as usize]);
            let n = (b - a).cross(&(c - a));
            let norm = n.norm();
            if norm == 0.0 || n.z <= 0.0 {
                continue;
            }
            let depth = (a.z + b.z + c.z) / 3.0;
            facets.push((depth, i, (n / norm).dot(&light).max(0.0)));
        }
        facets.sort_by(|x, y| x.0.total_cmp(&y.0));
        let range = if self.range > 0.0 { self.range } else { 1.0 };
        for &(_, i, lambert) in &facets {
            let t = self.triangles[i];
            let value = t.iter().map(|&v| self.field[v as usize]).sum::<f64>() / 3.0;
            let base = diverging(value / range);
            let shade = 0.55 + 0.45 * lambert;
            let c = RGBColor(
                (base.0 as f64 * shade) as u8,
                (base.1 as f64 * shade) as u8,
                (base.2 as f64 * shade) as u8,
            );
            let pts: Vec<(i32, i32)> = t.iter().map(|&v| screen(&p[v as usize])).collect();
            if self.wireframe {
                let mut ring = pts.clone();
                ring.push(pts[0]);
                root.draw(&Polygon::new(pts, c.filled())).map_err(e)?;
                let edge = RGBColor(
                    (c.0 as f64 * 0.6) as u8,
                    (c.1 as f64 * 0.6) as u8,
                    (c.2 as f64 * 0.6) as u8,
                );
                root.draw(&PathElement::new(ring, edge.stroke_width(1)))
                    .map_err(e)?;
            } else {
                root.draw(&Polygon::new(pts, c.filled())).map_err(e)?;
            }
        }
        for l in self.lines {
            let (a, b) = (p[l[0] as usize], p[l[1] as usize]);
            // Draw only the boundary edges on the visible side.
            if a.z + b.z >= lo.z + hi.z - 1e-9 || self.lines.len() < 8 {
                root.draw(&PathElement::new(
                    vec![screen(&a), screen(&b)],
                    BLACK.stroke_width(2),
                ))
                .map_err(e)?;
            }
        }
        // Colour bar.
        let (bx, by, bw, bh) = (80, SIZE.1 as i32 - 60, SIZE.0 as i32 - 160, 16);
        for k in 0..bw {
            let t = 2.0 * k as f64 / (bw - 1) as f64 - 1.0;
            root.draw(&Rectangle::new(
                [(bx + k, by), (bx + k + 1, by + bh)],
                diverging(t).filled(),
            ))
            .map_err(e)?;
        }
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        root.draw_text(&format!("{:.3}", -range), &font, (bx - 10, by + bh + 4))
            .map_err(e)?;
        root.draw_text("0", &font, (bx + bw / 2 - 4, by + bh + 4))
            .map_err(e)?;
        root.draw_text(&format!("{:.3}", range), &font, (bx + bw - 30, by + bh + 4))
            .map_err(e)?;
        root.draw_text(&self.field_label, &font, (bx, by - 20))
            .map_err(e)?;
        Ok(())
    }
}
