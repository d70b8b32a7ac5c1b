//! PNG output: the SVG rasterised with resvg, using a font embedded in the binary so the
//! result needs no system fonts and is the same on every machine.

use std::sync::{Arc, OnceLock};

/// DejaVu Sans (Bitstream Vera licence, see `static/fonts/LICENSE`).
static FONT: &[u8] = include_bytes!("../../static/fonts/DejaVuSans.ttf");

/// Why an SVG could not be rasterised.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    #[error("the SVG could not be read: {0}")]
    Svg(String),
    #[error("the image is too large to allocate")]
    Size,
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    static DB: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// Rasterises an SVG document to PNG bytes at its own size.
///
/// # Errors
/// When the SVG is invalid or the image cannot be allocated or encoded.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, PngError> {
    let options = resvg::usvg::Options {
        fontdb: fonts(),
        font_family: "DejaVu Sans".into(),
        ..resvg::usvg::Options::default()
    };
    let tree =
        resvg::usvg::Tree::from_str(svg, &options).map_err(|e| PngError::Svg(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or(PngError::Size)?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| PngError::Encode(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_text_and_lines_into_a_png_of_the_svgs_size() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="120" height="40"><rect width="100%" height="100%" fill="#fff"/><text x="4" y="28" font-size="20" fill="#000">z_s [m]</text></svg>"##;
        let png = svg_to_png(svg).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let width = u32::from_be_bytes([png[16], png[17], png[18], png[19]]);
        let height = u32::from_be_bytes([png[20], png[21], png[22], png[23]]);
        assert_eq!((width, height), (120, 40));
        // Text was drawn: the image is not a blank white page.
        let blank = svg_to_png(r##"<svg xmlns="http://www.w3.org/2000/svg" width="120" height="40"><rect width="100%" height="100%" fill="#fff"/></svg>"##).unwrap();
        assert!(png.len() > blank.len() + 100);
    }
}
