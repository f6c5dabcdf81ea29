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
        // On disk before it takes the name: a crash after the rename never leaves a torn file.
        f.sync_all().map_err(|e| named("syncing", &tmp, e))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(|e| named("renaming onto", path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `name` with every character outside `[A-Za-z0-9]` and `keep` replaced by `_`: a file name
/// part that no shell, OS or path separator can misread.
pub fn file_safe(name: &str, keep: &[char]) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || keep.contains(&c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A CSV table written through the `csv` crate (RFC 4180 quoting: a field holding a comma, a
/// quote or a line break is quoted), then to its file with [`write_atomic`]. Every table the
/// crate writes (trajectories, sweeps, the paper's tests) goes through it. Numbers are written
/// with Rust's shortest round-trip formatting ([`number`]), `None` as an empty field.
///
/// ```
/// let mut t = aerotail::files::CsvTable::new(["tail", "energy_j"]);
/// t.push(["a, \"quoted\" name", &aerotail::files::number(0.5)]).unwrap();
/// assert_eq!(t.into_bytes(), b"tail,energy_j\n\"a, \"\"quoted\"\" name\",0.5\n");
/// ```
pub struct CsvTable {
    writer: csv::Writer<Vec<u8>>,
}

impl CsvTable {
    /// A table with this header row. Every row must have as many fields.
    pub fn new<S: AsRef<[u8]>>(header: impl IntoIterator<Item = S>) -> Self {
        let mut writer = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        // Writing into memory cannot fail; a header is a row like any other.
        let _ = writer.write_record(header);
        Self { writer }
    }

    /// Appends a row. A row whose field count differs from the header's is refused
    /// (`InvalidInput`), never written ragged.
    pub fn push<S: AsRef<[u8]>>(
        &mut self,
        row: impl IntoIterator<Item = S>,
    ) -> std::io::Result<()> {
        self.writer
            .write_record(row)
            .map_err(|e| match e.into_kind() {
                csv::ErrorKind::Io(e) => e,
                other => std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("CSV row: {other:?}"),
                ),
            })
    }

    /// The table's bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        // The inner writer is a Vec: flushing into it cannot fail.
        self.writer
            .into_inner()
            .unwrap_or_else(|e| e.into_inner().get_ref().clone())
    }

    /// Writes the table to `path` atomically.
    pub fn write(self, path: &Path) -> std::io::Result<()> {
        write_atomic(path, &self.into_bytes())
    }
}

/// A number as a CSV field: the shortest text that reads back to the same `f64`.
pub fn number(x: f64) -> String {
    x.to_string()
}

/// The largest scene file read, bytes (16 MiB).
pub const MAX_SCENE_BYTES: u64 = 16 << 20;
/// The largest URDF read, bytes (64 MiB; the largest of 20+ real robots' files is under 1 MiB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;
/// The largest sweep manifest (`sweep.json`) read, bytes (1 GiB: a million cases' keys).
pub const MAX_MANIFEST_BYTES: u64 = 1 << 30;

/// Creates the output directory `dir` (and its parents). A file already at that path is an
/// error saying so (it was `File exists (os error 17)`), never replaced.
pub fn create_dir(dir: &Path) -> std::io::Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "is a file: expected a directory (or a path that does not exist yet)",
        )),
        _ => std::fs::create_dir_all(dir),
    }
}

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

/// A value for a message: numbers as [`short`], any other text as it is.
pub fn shown(value: String) -> String {
    match value.parse::<f64>().map(short) {
        Ok(s) if s.len() < value.len() => s,
        _ => value,
    }
}

/// An optional number as a CSV field: empty for `None`.
pub fn optional(x: Option<f64>) -> String {
    x.map(number).unwrap_or_default()
}
