//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong while building textures, rendering or exporting images.
///
/// Every public function that takes caller data returns one of these instead of panicking; a
/// failed call leaves its output buffer untouched.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RenderError {
    /// An image buffer does not hold `width * height * 3` bytes.
    #[error(
        "image buffer has {actual} bytes but a {width}x{height} RGB8 image needs {expected} (width * height * 3)"
    )]
    BufferSize {
        /// Image width in pixels.
        width: u32,
        /// Image height in pixels.
        height: u32,
        /// The number of bytes needed.
        expected: usize,
        /// The number of bytes given.
        actual: usize,
    },
    /// A quad names a texture that its scene does not hold (for instance an id from another scene).
    #[error("quad {quad} uses texture id {id}, but the scene holds only {count} texture(s)")]
    BadTextureId {
        /// Index of the offending quad in [`Scene::quads`](crate::Scene::quads).
        quad: usize,
        /// The texture id used.
        id: u32,
        /// How many textures the scene holds.
        count: usize,
    },
    /// A texture's texel count does not match its size, or its size is zero.
    #[error(
        "texture {id} is {width}x{height} but holds {texels} texels (it needs width * height > 0 texels)"
    )]
    BadTexture {
        /// The texture id (its index in the scene), or 0 for a texture not yet in a scene.
        id: u32,
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// Number of texels present.
        texels: usize,
    },
    /// A texture would be larger than [`MAX_TEXTURE_TEXELS`](crate::MAX_TEXTURE_TEXELS).
    #[error("texture of {width}x{height} texels is too large (at most {max} texels)")]
    TextureTooLarge {
        /// Requested width.
        width: u64,
        /// Requested height.
        height: u64,
        /// The limit.
        max: u64,
    },
    /// [`Texture::text`](crate::Texture::text) met a character its font does not have.
    #[error(
        "the built-in font has no glyph for {ch:?} (character {index} of the text); it has A-Z, a-z (drawn as capitals), 0-9, space and - . : ! ?"
    )]
    UnknownGlyph {
        /// The character.
        ch: char,
        /// Its position in the text, counted in characters from 0.
        index: usize,
    },
    /// [`Texture::text`](crate::Texture::text) was given an empty text.
    #[error("cannot make a text texture from an empty text")]
    EmptyText,
    /// [`Texture::text`](crate::Texture::text) was given scale 0.
    #[error("text scale must be at least 1 texel per font pixel, got 0")]
    ZeroScale,
    /// A quad has a corner that is NaN or infinite.
    #[error("quad {quad} has a corner that is not finite: {corner:?}")]
    NonFiniteGeometry {
        /// Index of the offending quad.
        quad: usize,
        /// The corner.
        corner: [f32; 3],
    },
    /// The camera cannot be used (non-finite pose, or field of view outside (0°, 180°)).
    #[error("invalid camera: {0}")]
    InvalidCamera(String),
    /// The top view rectangle is empty or not finite.
    #[error("invalid top view: {0}")]
    InvalidView(String),
    /// PNG encoding failed.
    #[cfg(feature = "png")]
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
    /// Writing a PNG file failed.
    #[cfg(feature = "png")]
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file that could not be written.
        path: std::path::PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Checks that `len` bytes hold a `width` × `height` RGB8 image.
pub(crate) fn check_rgb_len(width: u32, height: u32, len: usize) -> Result<(), RenderError> {
    let expected = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(3));
    match expected {
        Some(expected) if expected == len => Ok(()),
        expected => Err(RenderError::BufferSize {
            width,
            height,
            expected: expected.unwrap_or(usize::MAX),
            actual: len,
        }),
    }
}
