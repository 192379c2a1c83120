//! A small SVG writer for the charts: elements with attributes, text
//! escaped for XML, and numbers with fixed decimals, so that one chart is
//! always the same bytes.

use crate::canvas::Rgb;
use crate::html::escape;
use std::fmt::Write as _;

/// The fonts the charts ask for: ones with Greek letters and superscripts
/// (σ, ²) first, then the usual sans-serif fallbacks.
pub(crate) const FONT_FAMILY: &str = "DejaVu Sans, Liberation Sans, Arial, Helvetica, sans-serif";

/// An SVG document being written.
#[derive(Debug, Clone)]
pub(crate) struct Svg {
    out: String,
}

/// `v` with one decimal (a tenth of a pixel is finer than any screen
/// shows); non-finite as 0 and −0 as 0, so the bytes never depend on the
/// sign of a zero.
pub(crate) fn px(v: f64) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    let s = format!("{v:.1}");
    if s == "-0.0" { "0.0".into() } else { s }
}

/// `#rrggbb` of `c`.
pub(crate) fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

impl Svg {
    /// A document `width` × `height` pixels (its viewBox alike), with a
    /// `<title>` for screen readers and a white background.
    pub(crate) fn new(width: u32, height: u32, title: &str) -> Self {
        let mut out = String::new();
        let _ = write!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" width=\"{width}\" height=\"{height}\" \
             viewBox=\"0 0 {width} {height}\" role=\"img\" aria-label=\"{t}\" font-family=\"{FONT_FAMILY}\">\n\
             <title>{t}</title>\n<rect width=\"{width}\" height=\"{height}\" fill=\"#ffffff\"/>\n",
            t = escape(title)
        );
        Self { out }
    }

    fn attributes(&mut self, attrs: &[(&str, &str)]) {
        for (k, v) in attrs {
            let _ = write!(self.out, " {k}=\"{}\"", escape(v));
        }
    }

    /// An element without content: `<tag a="v" .../>`.
    pub(crate) fn empty(&mut self, tag: &str, attrs: &[(&str, &str)]) {
        let _ = write!(self.out, "<{tag}");
        self.attributes(attrs);
        self.out.push_str("/>\n");
    }

    /// Opens a group `<g ...>`.
    pub(crate) fn open_group(&mut self, attrs: &[(&str, &str)]) {
        self.out.push_str("<g");
        self.attributes(attrs);
        self.out.push_str(">\n");
    }

    /// Closes the innermost group.
    pub(crate) fn close_group(&mut self) {
        self.out.push_str("</g>\n");
    }

    /// A straight line.
    pub(crate) fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), attrs: &[(&str, &str)]) {
        let (x0, y0, x1, y1) = (px(x0), px(y0), px(x1), px(y1));
        let mut all: Vec<(&str, &str)> = vec![("x1", &x0), ("y1", &y0), ("x2", &x1), ("y2", &y1)];
        all.extend_from_slice(attrs);
        self.empty("line", &all);
    }

    /// A rectangle.
    pub(crate) fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, attrs: &[(&str, &str)]) {
        let (x, y, w, h) = (px(x), px(y), px(w.max(0.0)), px(h.max(0.0)));
        let mut all: Vec<(&str, &str)> = vec![("x", &x), ("y", &y), ("width", &w), ("height", &h)];
        all.extend_from_slice(attrs);
        self.empty("rect", &all);
    }

    /// Text with its anchor point at (x, y) (the baseline), escaped.
    pub(crate) fn text(&mut self, x: f64, y: f64, content: &str, attrs: &[(&str, &str)]) {
        let (x, y) = (px(x), px(y));
        self.out.push_str("<text");
        self.attributes(&[("x", &x), ("y", &y)]);
        self.attributes(attrs);
        let _ = writeln!(self.out, ">{}</text>", escape(content));
    }

    /// The finished document.
    pub(crate) fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }
}

/// Path data through `points`, a new subpath after each non-finite point,
/// so a gap in the data is a gap in the line.
pub(crate) fn path_data(points: impl IntoIterator<Item = (f64, f64)>) -> String {
    let mut d = String::new();
    let mut pen_down = false;
    for (x, y) in points {
        if !(x.is_finite() && y.is_finite()) {
            pen_down = false;
            continue;
        }
        if !d.is_empty() {
            d.push(' ');
        }
        d.push(if pen_down { 'L' } else { 'M' });
        let _ = write!(d, "{} {}", px(x), px(y));
        pen_down = true;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_paths_are_fixed() {
        assert_eq!(px(-0.01), "0.0");
        assert_eq!(px(f64::NAN), "0.0");
        assert_eq!(px(12.345), "12.3");
        assert_eq!(hex([200, 40, 30]), "#c8281e");
        let d = path_data([
            (0.0, 1.0),
            (2.0, 3.0),
            (f64::NAN, 0.0),
            (4.0, 5.0),
            (6.0, f64::INFINITY),
        ]);
        assert_eq!(d, "M0.0 1.0 L2.0 3.0 M4.0 5.0");
    }

    #[test]
    fn text_and_attributes_are_escaped() {
        let mut s = Svg::new(10, 20, "a <b> & \"c\"");
        s.text(1.0, 2.0, "x < y & z", &[("class", "t\"q")]);
        let doc = s.finish();
        assert!(doc.contains(">x &lt; y &amp; z</text>"), "{doc}");
        assert!(doc.contains("class=\"t&quot;q\""), "{doc}");
        assert!(doc.contains("<title>a &lt;b&gt; &amp; &quot;c&quot;</title>"), "{doc}");
        assert!(doc.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    }
}
