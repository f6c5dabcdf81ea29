//! Reading input files with a bound on their size, and numbers written for messages.
//!
//! One rule for every file the project reads (a URDF, a scene, a mesh): it must be a regular
//! file (a symlink to one is fine). A FIFO, a socket, a device or a directory is refused at
//! once with what it is ([`check_regular`]): opening a FIFO with no writer blocks for ever,
//! and a device such as `/dev/zero` never ends.

use std::path::Path;

/// The largest URDF read, bytes (64 MiB; the largest of 20+ real robots' files is under 1 MiB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// What a file that is not a regular file is (`"a FIFO"`, `"a directory"`, `"a symbolic
/// link"` for a type read without following links, ...); `None` for a regular file. The one
/// wording for every message about a file the project reads or writes.
pub fn special_kind(t: &std::fs::FileType) -> Option<&'static str> {
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a directory");
    }
    if t.is_symlink() {
        return Some("a symbolic link");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_fifo() {
            return Some("a FIFO");
        }
        if t.is_socket() {
            return Some("a socket");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
    }
    Some("not a regular file")
}

/// Checks that `path` is a regular file (or a symlink to one) before it is opened: a FIFO,
/// socket, device or directory is an [`std::io::ErrorKind::InvalidInput`] error saying what it
/// is (`is a FIFO, not a regular file`), without opening it (a FIFO with no writer would
/// block). A path that does not exist is the usual `NotFound`.
pub fn check_regular(path: &Path) -> std::io::Result<()> {
    let meta = std::fs::metadata(path)?;
    match special_kind(&meta.file_type()) {
        None => Ok(()),
        Some(what) => Err(not_regular(what)),
    }
}

/// The error of [`check_regular`] for a path that is `what`.
fn not_regular(what: &str) -> std::io::Error {
    let text = if what.starts_with("not ") {
        what.to_string()
    } else {
        format!("is {what}, not a regular file")
    };
    std::io::Error::new(std::io::ErrorKind::InvalidInput, text)
}

/// Opens a regular file for reading ([`check_regular`] first, and again on the opened file,
/// in case the path changed in between).
pub fn open_regular(path: &Path) -> std::io::Result<std::fs::File> {
    check_regular(path)?;
    let file = std::fs::File::open(path)?;
    if let Some(what) = special_kind(&file.metadata()?.file_type()) {
        return Err(not_regular(what));
    }
    Ok(file)
}

/// Reads a whole regular file of at most `limit` bytes: a larger one is an error saying so,
/// read no further than `limit + 1` bytes; a FIFO, device or directory is refused before it is
/// opened ([`check_regular`]).
pub fn read_bounded(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    open_regular(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {limit} bytes (the most this file may have)"),
        ));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_text_bounded(path: &Path, limit: u64) -> std::io::Result<String> {
    String::from_utf8(read_bounded(path, limit)?)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()))
}

/// A number for a message: the shortest text that reads back to the same `f64`, in scientific
/// form outside `[1e-4, 1e15)` (`1e-300`, not three hundred zeros).
pub fn short(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// A size for a message: `1.23 GB`, `456 MB`, `789 kB` (powers of 1000).
pub fn human_bytes(b: u64) -> String {
    let b = b as f64;
    match b {
        _ if b >= 1e9 => format!("{:.2} GB", b / 1e9),
        _ if b >= 1e6 => format!("{:.0} MB", b / 1e6),
        _ => format!("{:.0} kB", b / 1e3),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `read_bounded` refuses a file over its limit after reading one byte past it.
    #[test]
    fn reads_are_bounded() {
        let scratch = tempfile::tempdir().unwrap();
        let f = scratch.path().join("f");
        std::fs::write(&f, [0u8; 10]).unwrap();
        assert_eq!(read_bounded(&f, 10).unwrap().len(), 10);
        let e = read_bounded(&f, 9).unwrap_err().to_string();
        assert!(e.contains("larger than 9 bytes"), "{e}");
    }
}
