//! The PNG backend: plotters' bitmap backend with the text of μ̄ fixed.
//!
//! plotters' bitmap text (ab_glyph) draws a combining mark at the pen
//! position after its base letter, where it extends over the next
//! character: "μ̄(S_x)" came out as "μ(̄S_x)" in every PNG title and legend
//! (issue 27). The SVG is drawn by the viewer's own text engine, which
//! attaches the mark to the letter before it, so only the PNG's text is
//! changed: each combining mark is put before its base letter, where the
//! bitmap text draws it over that letter.

use plotters::backend::DrawingBackend;
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// The combining marks the figures' texts use (the macron of μ̄, M̄_z).
const MARKS: [char; 1] = ['\u{0304}'];

/// `text` with every combining mark of [`MARKS`] moved before the
/// character it follows (the order the bitmap text draws it in place).
pub(super) fn bitmap_text(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(|c| MARKS.contains(&c)) {
        return text.into();
    }
    let mut out: Vec<char> = Vec::with_capacity(text.len());
    for c in text.chars() {
        match out.pop() {
            Some(base) if MARKS.contains(&c) => {
                out.push(c);
                out.push(base);
            }
            Some(prev) => {
                out.push(prev);
                out.push(c);
            }
            None => out.push(c),
        }
    }
    out.into_iter().collect::<String>().into()
}

/// [`BitMapBackend`] with [`bitmap_text`] applied to every text it draws
/// or measures; everything else passed through as it is.
pub(crate) struct Png<'a>(pub BitMapBackend<'a>);

impl<'a> Png<'a> {
    /// An RGB buffer of `size` (width, height) pixels, as
    /// [`BitMapBackend::with_buffer`].
    pub(crate) fn with_buffer(buf: &'a mut [u8], size: (u32, u32)) -> Self {
        Png(BitMapBackend::with_buffer(buf, size))
    }
}

impl DrawingBackend for Png<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }
    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_text(&bitmap_text(text), style, pos)
    }
    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.0.estimate_text_size(&bitmap_text(text), style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_combining_mark_moves_before_its_letter() {
        assert_eq!(bitmap_text("μ\u{0304}(S_x)"), "\u{0304}μ(S_x)");
        assert_eq!(
            bitmap_text("RMS(μ\u{0304} − μ_x), M\u{0304}_z"),
            "RMS(\u{0304}μ − μ_x), \u{0304}M_z"
        );
        assert_eq!(bitmap_text("plain μ_x"), "plain μ_x");
    }

    /// The dark pixels `(x, y)` of `text` drawn at 40 px into a PNG buffer.
    fn ink(text: &str) -> Vec<(usize, usize)> {
        super::super::register_font();
        let (w, h) = (200u32, 80u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        {
            let root = Png::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            root.draw(&Text::new(text, (10, 10), ("sans-serif", 40)))
                .unwrap();
            root.present().unwrap();
        }
        let mut out = Vec::new();
        for y in 0..h as usize {
            for x in 0..w as usize {
                if rgb[(y * w as usize + x) * 3] < 128 {
                    out.push((x, y));
                }
            }
        }
        out
    }

    /// In the PNG the macron of "μ̄a" lies over the μ, not over the "a"
    /// after it (as plotters' bitmap text drew it without [`bitmap_text`]).
    #[test]
    fn the_macron_is_drawn_over_its_letter() {
        // the top of the lower-case letters and the columns of "μ" alone
        let top = ink("μa").iter().map(|p| p.1).min().unwrap();
        let mu = ink("μ");
        let (left, right) = (
            mu.iter().map(|p| p.0).min().unwrap(),
            mu.iter().map(|p| p.0).max().unwrap(),
        );
        // the macron: the ink of "μ̄a" above that top
        let bar: Vec<usize> = ink("μ\u{0304}a")
            .iter()
            .filter(|p| p.1 + 2 < top)
            .map(|p| p.0)
            .collect();
        assert!(!bar.is_empty(), "a macron is drawn above the letters");
        let centre = bar.iter().sum::<usize>() as f64 / bar.len() as f64;
        assert!(
            (left as f64..=right as f64).contains(&centre),
            "the macron's centre {centre} is over the μ ({left}..{right})"
        );
    }
}
