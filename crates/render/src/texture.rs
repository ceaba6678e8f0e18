//! Textures and the built-in 5×7 bitmap font.

use crate::{RenderError, Rgb};

/// The most texels one texture may hold (4096 × 4096).
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 24;

/// Glyph width in font pixels.
pub const GLYPH_WIDTH: u32 = 5;
/// Glyph height in font pixels.
pub const GLYPH_HEIGHT: u32 = 7;
/// Blank font pixels around the whole text (each side) and between two glyphs.
pub const TEXT_MARGIN: u32 = 1;

/// A small RGB image mapped onto quads; nearest-neighbour lookup, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Texture {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width * height` texels, row-major, top row first.
    pub texels: Vec<Rgb>,
}

impl Texture {
    /// A texture from its texels, checking that there are `width * height > 0` of them.
    pub fn new(width: u32, height: u32, texels: Vec<Rgb>) -> Result<Texture, RenderError> {
        let t = Texture {
            width,
            height,
            texels,
        };
        t.check(0)?;
        Ok(t)
    }

    /// Renders `text` with the built-in 5×7 font: `foreground` glyph pixels on `background`,
    /// each font pixel `scale` × `scale` texels, with [`TEXT_MARGIN`] blank font pixels around
    /// the text and between glyphs. The texture is `(6·n + 1)·scale` wide and `9·scale` high
    /// for `n` characters.
    ///
    /// The font has `A`–`Z`, `0`–`9`, space and `- . : ! ?`; lower-case letters are drawn as
    /// capitals. Any other character, an empty text or `scale == 0` is an error.
    ///
    /// ```
    /// use siams_render::Texture;
    /// let t = Texture::text("LE", [0, 0, 0], [255, 255, 255], 2)?;
    /// assert_eq!((t.width, t.height), (26, 18));
    /// assert!(Texture::text("L€", [0, 0, 0], [255, 255, 255], 1).is_err());
    /// # Ok::<(), siams_render::RenderError>(())
    /// ```
    pub fn text(
        text: &str,
        foreground: Rgb,
        background: Rgb,
        scale: u32,
    ) -> Result<Texture, RenderError> {
        if scale == 0 {
            return Err(RenderError::ZeroScale);
        }
        let mut n: u64 = 0;
        for (index, ch) in text.chars().enumerate() {
            if glyph(ch).is_none() {
                return Err(RenderError::UnknownGlyph { ch, index });
            }
            n += 1;
        }
        if n == 0 {
            return Err(RenderError::EmptyText);
        }
        let cells_w = n * u64::from(GLYPH_WIDTH + TEXT_MARGIN) + u64::from(TEXT_MARGIN);
        let cells_h = u64::from(GLYPH_HEIGHT + 2 * TEXT_MARGIN);
        let width = cells_w.saturating_mul(u64::from(scale));
        let height = cells_h.saturating_mul(u64::from(scale));
        if width.saturating_mul(height) > MAX_TEXTURE_TEXELS {
            return Err(RenderError::TextureTooLarge {
                width,
                height,
                max: MAX_TEXTURE_TEXELS,
            });
        }
        let (w, h) = (width as u32, height as u32);
        let mut texels = vec![background; (width * height) as usize];
        for (i, ch) in text.chars().enumerate() {
            let rows = glyph(ch).unwrap_or([0; 7]);
            let x0 = (TEXT_MARGIN + i as u32 * (GLYPH_WIDTH + TEXT_MARGIN)) * scale;
            let y0 = TEXT_MARGIN * scale;
            for (gy, bits) in rows.iter().enumerate() {
                for gx in 0..GLYPH_WIDTH {
                    if bits & (1 << (GLYPH_WIDTH - 1 - gx)) == 0 {
                        continue;
                    }
                    for sy in 0..scale {
                        let ty = y0 + gy as u32 * scale + sy;
                        let row = (ty * w) as usize;
                        for sx in 0..scale {
                            let tx = x0 + gx * scale + sx;
                            texels[row + tx as usize] = foreground;
                        }
                    }
                }
            }
        }
        Ok(Texture {
            width: w,
            height: h,
            texels,
        })
    }

    /// The texel at column `x`, row `y` (row 0 at the top), or `None` outside the texture.
    pub fn texel(&self, x: u32, y: u32) -> Option<Rgb> {
        if x >= self.width || y >= self.height {
            return None;
        }
        self.texels
            .get(y as usize * self.width as usize + x as usize)
            .copied()
    }

    /// Checks the texel count; `id` only labels the error.
    pub(crate) fn check(&self, id: u32) -> Result<(), RenderError> {
        let n = u64::from(self.width) * u64::from(self.height);
        if n == 0 || n != self.texels.len() as u64 {
            return Err(RenderError::BadTexture {
                id,
                width: self.width,
                height: self.height,
                texels: self.texels.len(),
            });
        }
        if n > MAX_TEXTURE_TEXELS {
            return Err(RenderError::TextureTooLarge {
                width: u64::from(self.width),
                height: u64::from(self.height),
                max: MAX_TEXTURE_TEXELS,
            });
        }
        Ok(())
    }
}

/// The 5×7 glyph for `ch`: seven rows, top first, bit 4 the leftmost pixel.
pub fn glyph(ch: char) -> Option<[u8; 7]> {
    let g = match ch.to_ascii_uppercase() {
        'A' => [
            0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
        ],
        'B' => [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110,
        ],
        'C' => [
            0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110,
        ],
        'D' => [
            0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11110,
        ],
        'E' => [
            0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111,
        ],
        'F' => [
            0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000,
        ],
        'G' => [
            0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111,
        ],
        'H' => [
            0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
        ],
        'I' => [
            0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ],
        'J' => [
            0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100,
        ],
        'K' => [
            0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001,
        ],
        'L' => [
            0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111,
        ],
        'M' => [
            0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001,
        ],
        'N' => [
            0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001,
        ],
        'O' => [
            0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
        ],
        'P' => [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000,
        ],
        'Q' => [
            0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101,
        ],
        'R' => [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001,
        ],
        'S' => [
            0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110,
        ],
        'T' => [
            0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100,
        ],
        'U' => [
            0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
        ],
        'V' => [
            0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100,
        ],
        'W' => [
            0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010,
        ],
        'X' => [
            0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001,
        ],
        'Y' => [
            0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100,
        ],
        'Z' => [
            0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111,
        ],
        '0' => [
            0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110,
        ],
        '1' => [
            0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ],
        '2' => [
            0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111,
        ],
        '3' => [
            0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110,
        ],
        '4' => [
            0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010,
        ],
        '5' => [
            0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110,
        ],
        '6' => [
            0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110,
        ],
        '7' => [
            0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000,
        ],
        '8' => [
            0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110,
        ],
        '9' => [
            0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100,
        ],
        ' ' => [0; 7],
        '-' => [0, 0, 0, 0b11111, 0, 0, 0],
        '.' => [0, 0, 0, 0, 0, 0b01100, 0b01100],
        ':' => [0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0],
        '!' => [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0, 0b00100],
        '?' => [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0, 0b00100],
        _ => return None,
    };
    Some(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FG: Rgb = [10, 20, 30];
    const BG: Rgb = [200, 200, 200];

    #[test]
    fn text_size_and_glyph_pixels() {
        let t = Texture::text("LE", FG, BG, 3).unwrap();
        assert_eq!(t.width, 13 * 3);
        assert_eq!(t.height, 9 * 3);
        assert_eq!(t.texels.len(), (t.width * t.height) as usize);
        // The margin is background.
        assert_eq!(t.texel(0, 0), Some(BG));
        // L's vertical stroke: font column 0 of glyph 0 sits at cell x = 1.
        for gy in 0..7 {
            assert_eq!(t.texel(3 + 1, (1 + gy) * 3 + 1), Some(FG), "row {gy}");
        }
        // L's bottom bar spans the glyph; its top-right is empty.
        assert_eq!(t.texel(5 * 3 + 1, 7 * 3 + 1), Some(FG));
        assert_eq!(t.texel(5 * 3 + 1, 3 + 1), Some(BG));
        // E's top bar (glyph 1 starts at cell x = 7).
        for gx in 0..5 {
            assert_eq!(t.texel((7 + gx) * 3 + 1, 3 + 1), Some(FG));
        }
        assert_eq!(t.texel(t.width, 0), None);
    }

    #[test]
    fn lower_case_is_drawn_as_capitals() {
        assert_eq!(
            Texture::text("ri", FG, BG, 1).unwrap(),
            Texture::text("RI", FG, BG, 1).unwrap()
        );
    }

    #[test]
    fn whole_alphabet_and_digits_are_known() {
        for ch in ('A'..='Z').chain('0'..='9') {
            assert!(glyph(ch).is_some(), "{ch}");
            assert!(glyph(ch).unwrap().iter().any(|r| *r != 0), "{ch} is blank");
        }
        Texture::text("THE QUICK BROWN FOX 0123456789 -.:!?", FG, BG, 1).unwrap();
    }

    #[test]
    fn rejects_unknown_characters_empty_text_and_zero_scale() {
        match Texture::text("LE#", FG, BG, 1) {
            Err(RenderError::UnknownGlyph { ch: '#', index: 2 }) => {}
            other => panic!("expected UnknownGlyph, got {other:?}"),
        }
        assert!(matches!(
            Texture::text("é", FG, BG, 1),
            Err(RenderError::UnknownGlyph { ch: 'é', index: 0 })
        ));
        assert!(matches!(
            Texture::text("", FG, BG, 1),
            Err(RenderError::EmptyText)
        ));
        assert!(matches!(
            Texture::text("A", FG, BG, 0),
            Err(RenderError::ZeroScale)
        ));
        assert!(matches!(
            Texture::text("A", FG, BG, u32::MAX),
            Err(RenderError::TextureTooLarge { .. })
        ));
        let msg = Texture::text("a~", FG, BG, 1).unwrap_err().to_string();
        assert!(msg.contains("'~'"), "{msg}");
    }

    #[test]
    fn new_checks_texel_count() {
        assert!(Texture::new(2, 2, vec![FG; 4]).is_ok());
        assert!(matches!(
            Texture::new(2, 2, vec![FG; 3]),
            Err(RenderError::BadTexture { .. })
        ));
        assert!(Texture::new(0, 0, vec![]).is_err());
    }
}
