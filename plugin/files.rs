//! Reading input files with a bound on their size, and numbers written for messages.

use std::path::Path;

/// The largest URDF read, bytes (64 MiB; the largest of 20+ real robots' files is under 1 MiB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Reads a whole file of at most `limit` bytes: a larger one (or an endless one, `/dev/zero`)
/// is an error saying so, read no further than `limit + 1` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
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
