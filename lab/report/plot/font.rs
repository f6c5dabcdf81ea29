//! The bundled DejaVu Sans: registration with plotters, text styles and text measurement.

use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::register_font;

/// Font family name under which the bundled DejaVu Sans is registered (used for all text).
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// Register DejaVu Sans (regular and bold) once per process; `false` if that failed.
///
/// It is also registered as `sans-serif`, plotters' default family, so no text can fall back to
/// an unregistered font.
pub(super) fn fonts_registered() -> bool {
    static OK: OnceLock<bool> = OnceLock::new();
    *OK.get_or_init(|| {
        [FONT_FAMILY, "sans-serif"].iter().all(|family| {
            register_font(family, FontStyle::Normal, dejavu::sans::regular()).is_ok()
                && register_font(family, FontStyle::Bold, dejavu::sans::bold()).is_ok()
        })
    })
}

/// Regular text of `size` pixels, black.
pub(crate) fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&BLACK)
}

/// Bold text of `size` pixels, black.
pub(crate) fn bold_font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size, FontStyle::Bold)
        .into_font()
        .color(&BLACK)
}

/// Width in pixels of `text`, measured with the font, or estimated if that fails.
pub(super) fn text_width(style: &TextStyle, text: &str, size: f64) -> u32 {
    style
        .font
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or((text.chars().count() as f64 * size * 0.62) as u32)
}
