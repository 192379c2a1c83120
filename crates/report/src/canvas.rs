//! A small RGB raster with the drawing the map figures need (rectangles,
//! thick and dashed lines, bitmap text) and PNG encoding.

use crate::ReportError;
use crate::font::{ADVANCE, GLYPH_H, GLYPH_W, glyph, text_width};

/// An RGB colour.
pub(crate) type Rgb = [u8; 3];

pub(crate) const WHITE: Rgb = [255, 255, 255];
pub(crate) const BLACK: Rgb = [0, 0, 0];
pub(crate) const GREY: Rgb = [120, 120, 120];
pub(crate) const LIGHT_GREY: Rgb = [225, 225, 225];
/// Colour of "before correction" in every chart.
pub(crate) const BEFORE: Rgb = [200, 40, 30];
/// Colour of "after correction" in every chart.
pub(crate) const AFTER: Rgb = [30, 80, 200];

/// An opaque RGB image, row-major, top row first.
#[derive(Debug, Clone)]
pub(crate) struct Canvas {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pixels: Vec<Rgb>,
}

impl Canvas {
    /// A canvas filled with `background`.
    pub(crate) fn new(width: usize, height: usize, background: Rgb) -> Self {
        Self {
            width,
            height,
            pixels: vec![background; width * height],
        }
    }

    /// Sets one pixel (ignored outside the canvas).
    pub(crate) fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// Fills the rectangle `[x, x + w) × [y, y + h)`.
    pub(crate) fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.set(xx, yy, c);
            }
        }
    }

    /// Outlines the rectangle `[x, x + w) × [y, y + h)` one pixel wide.
    pub(crate) fn rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        self.fill_rect(x, y, w, 1, c);
        self.fill_rect(x, y + h - 1, w, 1, c);
        self.fill_rect(x, y, 1, h, c);
        self.fill_rect(x + w - 1, y, 1, h, c);
    }

    /// A line of `thickness` pixels; with `dash = Some((on, off))` dashed
    /// (lengths in pixels, the pattern continuing from `phase`). Returns the
    /// phase at the end, so polylines keep their dash pattern.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn line(
        &mut self,
        (x0, y0): (f64, f64),
        (x1, y1): (f64, f64),
        c: Rgb,
        thickness: f64,
        dash: Option<(f64, f64)>,
        phase: f64,
    ) -> f64 {
        let len = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
        let steps = (len * 2.0).ceil().max(1.0) as usize;
        let r = (thickness / 2.0).max(0.5);
        let ri = r.ceil() as i64;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            if let Some((on, off)) = dash {
                let p = (phase + t * len) % (on + off);
                if p >= on {
                    continue;
                }
            }
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            for dy in -ri..=ri {
                for dx in -ri..=ri {
                    let (px, py) = (x.round() as i64 + dx, y.round() as i64 + dy);
                    let d2 = (px as f64 - x).powi(2) + (py as f64 - y).powi(2);
                    if d2 <= r * r + 0.25 {
                        self.set(px, py, c);
                    }
                }
            }
        }
        phase + len
    }

    /// Draws `text` with its top-left corner at (x, y), each font pixel
    /// `scale` × `scale` image pixels.
    pub(crate) fn text(&mut self, x: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let s = scale.max(1) as i64;
        for (k, ch) in text.chars().enumerate() {
            let g = glyph(ch);
            let ox = x + (k * ADVANCE) as i64 * s;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..GLYPH_W {
                    if bits & (1 << (GLYPH_W - 1 - col)) != 0 {
                        self.fill_rect(ox + col as i64 * s, y + row as i64 * s, s, s, c);
                    }
                }
            }
        }
    }

    /// Draws `text` centred horizontally on `cx`.
    pub(crate) fn text_centred(&mut self, cx: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let w = (text_width(text) * scale) as i64;
        self.text(cx - w / 2, y, text, scale, c);
    }

    /// Draws `text` ending at `right`.
    pub(crate) fn text_right(&mut self, right: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let w = (text_width(text) * scale) as i64;
        self.text(right - w, y, text, scale, c);
    }

    /// Copies `other` with its top-left corner at (x, y).
    pub(crate) fn blit(&mut self, other: &Canvas, x: i64, y: i64) {
        for yy in 0..other.height {
            for xx in 0..other.width {
                self.set(x + xx as i64, y + yy as i64, other.pixels[yy * other.width + xx]);
            }
        }
    }

    /// Encodes as an 8-bit RGB PNG.
    pub(crate) fn to_png(&self) -> Result<Vec<u8>, ReportError> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(|e| ReportError::Image(e.to_string()))?;
            let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
            writer
                .write_image_data(&data)
                .map_err(|e| ReportError::Image(e.to_string()))?;
            writer.finish().map_err(|e| ReportError::Image(e.to_string()))?;
        }
        Ok(out)
    }
}

/// Height in image pixels of one line of text at `scale`.
pub(crate) fn text_height(scale: usize) -> usize {
    GLYPH_H * scale
}

/// Width in image pixels of `text` at `scale`.
pub(crate) fn text_px(text: &str, scale: usize) -> usize {
    text_width(text) * scale
}
