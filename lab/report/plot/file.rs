//! Writing a PNG atomically: drawn into a temporary file beside the target, synced, renamed.

use std::error::Error as StdError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::font::fonts_registered;
use super::PlotError;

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
    let tmp = temp_path(path).ok_or_else(|| PlotError::Write {
        path: path.to_path_buf(),
        source: "the path has no file name".into(),
    })?;
    render_png_via(path, &tmp, size, draw)
}

/// [`render_png_atomic`] through the temporary file `tmp`.
fn render_png_via(
    path: &Path,
    tmp: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), Box<dyn StdError + Send + Sync>>,
) -> Result<(), PlotError> {
    // The temporary file is created here, exclusively (`create_new`): a file or symlink already
    // at that name is an error, never written through. plotters then writes into it.
    if let Err(e) = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
    {
        return Err(PlotError::Write {
            path: path.to_path_buf(),
            source: Box::new(e),
        });
    }
    let result = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        draw(&root).map_err(Fail::Draw)?;
        root.present().map_err(|e| Fail::Write(Box::new(e)))
    })();
    // On disk before it takes the name: a crash after the rename never leaves a torn figure.
    let result = result.and_then(|()| {
        std::fs::File::open(tmp)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(tmp, path))
            .map_err(|e| Fail::Write(Box::new(e)))
    });
    match result {
        Ok(()) => Ok(()),
        Err(fail) => {
            // The temporary file may or may not exist (drawing error, failed rename).
            let _ = std::fs::remove_file(tmp);
            let path = path.to_path_buf();
            Err(match fail {
                Fail::Draw(source) => PlotError::Draw { path, source },
                Fail::Write(source) => PlotError::Write { path, source },
            })
        }
    }
}

/// Internal failure, before the output path is attached.
enum Fail {
    Draw(Box<dyn StdError + Send + Sync>),
    Write(Box<dyn StdError + Send + Sync>),
}

/// A unique sibling of `path` ending in `.png` (the encoder picks the format by extension).
fn temp_path(path: &Path) -> Option<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name()?.to_string_lossy();
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp_name = format!(".{name}.{}-{n}.tmp.png", std::process::id());
    Some(path.with_file_name(tmp_name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::plot::tests::temp_dir;

    /// A file or symlink already at the temporary name is an error, never written through: the
    /// symlink's target keeps its bytes and the figure is not written.
    #[test]
    fn a_planted_temporary_file_is_not_followed() {
        let scratch = temp_dir("planted");
        let dir = scratch.path();
        let outside = dir.join("outside.txt");
        std::fs::write(&outside, "keep").unwrap();
        let tmp = dir.join(".fig.png.tmp.png");
        std::os::unix::fs::symlink(&outside, &tmp).unwrap();
        let path = dir.join("fig.png");
        let e = render_png_via(&path, &tmp, (10, 10), |root| {
            root.fill(&WHITE)?;
            Ok(())
        })
        .unwrap_err();
        assert!(matches!(e, PlotError::Write { .. }), "{e}");
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep");
        assert!(!path.exists());
    }
}
