//! The PNG: the figure's SVG rasterised by resvg (strokes, joins, dashes, clip paths and text
//! as an SVG viewer draws them), with the embedded DejaVu Sans as its only font, then written
//! as 8-bit RGB (the figure is opaque: its background is white).

use std::sync::OnceLock;

use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg::{self, fontdb};

use super::text::font_data;

/// The font resolver of the rasteriser: a database holding DejaVu Sans regular and bold (the
/// bytes embedded in the binary, never a system font), which also answers `sans-serif`.
fn fonts() -> &'static usvg::FontdbResolver {
    static FONTS: OnceLock<usvg::FontdbResolver> = OnceLock::new();
    FONTS.get_or_init(|| {
        usvg::FontdbResolver::new(|| {
            let mut db = fontdb::Database::new();
            for bold in [false, true] {
                db.load_font_source(fontdb::Source::Binary(std::sync::Arc::new(font_data(bold))));
            }
            db.set_sans_serif_family("DejaVu Sans");
            db.set_serif_family("DejaVu Sans");
            db
        })
    })
}

/// The pixels of `svg` at `(width, height)`, as rows of RGB bytes.
pub(super) fn rasterise(svg: &str, (width, height): (u32, u32)) -> Result<Vec<u8>, String> {
    let options = usvg::Options::default();
    let resolvers = usvg::Resolvers {
        font: fonts(),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &options, &resolvers).map_err(|e| e.to_string())?;
    let mut pixmap = Pixmap::new(width, height)
        .ok_or_else(|| format!("cannot make an image of {width} × {height} pixels"))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(&tree, Transform::identity(), &mut pixmap.as_mut());
    // Opaque everywhere (white underneath): the premultiplied RGBA is the RGB.
    Ok(pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect())
}

/// `rgb` (rows of `width` pixels) encoded as a PNG.
pub(super) fn encode(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}
