//! Output files (used by reports, sweeps and the URDF generator). Writing an output file so that a reader never sees half of it and a symlink at its path is
//! never followed: the bytes go to a new temporary file beside it (created exclusively, so an
//! existing file or symlink of that name is not reused), which is then renamed over the path.
//! A rename replaces a symlink itself, not what it points to. Errors name the operation and the
//! path.

use std::io::Write;
use std::path::Path;

fn named(op: &str, path: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{op} {}: {e}", path.display()))
}

/// Writes `bytes` to `path` atomically (see the module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| named("creating", &tmp, e))?;
        f.write_all(bytes).map_err(|e| named("writing", &tmp, e))?;
        f.flush().map_err(|e| named("writing", &tmp, e))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(|e| named("renaming onto", path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
