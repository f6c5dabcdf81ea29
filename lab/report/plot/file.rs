//! Writing a PNG atomically: drawn into a temporary file beside the target
//! ([`crate::files::AtomicFile`]), synced, renamed.

use std::error::Error as StdError;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::font::fonts_registered;
use super::PlotError;
use crate::files::AtomicFile;

/// Draws with `draw` onto a `size` bitmap and writes it as a PNG at `path` atomically (a
/// temporary file beside it, renamed over it; removed on failure), with the bundled font
/// registered. Errors name the path: [`PlotError::Font`], `Draw` (from `draw`) or `Write`.
pub(crate) fn render_png_atomic(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), Box<dyn StdError + Send + Sync>>,
) -> Result<(), PlotError> {
    if !fonts_registered() {
        return Err(PlotError::Font {
            path: path.to_path_buf(),
        });
    }
    let write = |source: Box<dyn StdError + Send + Sync>| PlotError::Write {
        path: path.to_path_buf(),
        source,
    };
    // The encoder picks the format by the extension: the temporary name ends in `.png`
    // whatever the target's is.
    let file = AtomicFile::with_suffix(path, ".tmp.png").map_err(|e| write(Box::new(e)))?;
    {
        // plotters opens the temporary file by name and writes the PNG into it on `present`.
        let root = BitMapBackend::new(file.temp_path(), size).into_drawing_area();
        draw(&root).map_err(|source| PlotError::Draw {
            path: path.to_path_buf(),
            source,
        })?;
        root.present().map_err(|e| write(Box::new(e)))?;
    }
    // Dropped on an error above, `file` removes the temporary file.
    file.commit().map_err(|e| write(Box::new(e)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::plot::tests::temp_dir;

    fn names(d: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    /// A symlink at the figure's path is replaced by the figure, never written through: what it
    /// pointed to keeps its bytes.
    #[test]
    fn a_symlink_at_the_figure_is_replaced_not_followed() {
        let scratch = temp_dir("symlink");
        let dir = scratch.path();
        let outside = dir.join("outside.txt");
        std::fs::write(&outside, "keep").unwrap();
        let path = dir.join("fig.png");
        std::os::unix::fs::symlink(&outside, &path).unwrap();
        render_png_atomic(&path, (10, 10), |root| {
            root.fill(&WHITE)?;
            Ok(())
        })
        .unwrap();
        assert!(!std::fs::symlink_metadata(&path).unwrap().is_symlink());
        assert!(std::fs::read(&path).unwrap().starts_with(b"\x89PNG"));
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep");
        assert_eq!(names(dir), ["fig.png", "outside.txt"]);
    }

    /// A drawing that fails part way leaves the previous figure and no temporary file.
    #[test]
    fn a_failed_drawing_leaves_the_old_figure_and_no_temporary() {
        let scratch = temp_dir("failed");
        let dir = scratch.path();
        let path = dir.join("fig.png");
        std::fs::write(&path, "old").unwrap();
        let e = render_png_atomic(&path, (10, 10), |root| {
            root.fill(&WHITE)?;
            Err("broken part way".into())
        })
        .unwrap_err();
        assert!(matches!(e, PlotError::Draw { .. }), "{e}");
        assert!(e.to_string().contains("fig.png"), "{e}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(names(dir), ["fig.png"]);
    }
}
