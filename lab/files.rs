//! Output files (used by reports, sweeps and the URDF generator).
//!
//! Writing an output file so that a reader never sees half of it and a symlink at its path is
//! never followed: the bytes go to a new temporary file beside it (created exclusively, so an
//! existing file or symlink of that name is not reused), which is then renamed over the path.
//! A rename replaces a symlink itself, not what it points to. Errors name the operation and the
//! path.

use std::io::Write;
use std::path::Path;

fn named(op: &str, path: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{op} {}: {e}", path.display()))
}

/// The temporary file beside `path` that [`write_atomic`] and [`CsvFile`] write first.
fn temp_beside(path: &Path) -> std::path::PathBuf {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

/// Creates `tmp` exclusively: a file or symlink already there is an error, never followed.
fn create_new(tmp: &Path) -> std::io::Result<std::fs::File> {
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
        .map_err(|e| named("creating", tmp, e))
}

/// Writes `bytes` to `path` atomically (see the module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_beside(path);
    let result = (|| {
        let mut f = create_new(&tmp)?;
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

/// A CSV file written row by row, as [`CsvTable`] writes one (the same quoting and numbers),
/// streamed into its temporary file and renamed onto its path by [`CsvFile::finish`]: a
/// trajectory of 1e7 steps never sits in memory as text (it peaked at 3 GB). Dropped without
/// `finish` (an error part way), it leaves no file.
pub struct CsvFile {
    writer: Option<csv::Writer<std::io::BufWriter<std::fs::File>>>,
    fields: Option<usize>,
    tmp: std::path::PathBuf,
    path: std::path::PathBuf,
}

impl CsvFile {
    /// Starts `path` with this header row.
    pub fn create<S: AsRef<[u8]>>(
        path: &Path,
        header: impl IntoIterator<Item = S>,
    ) -> std::io::Result<Self> {
        let tmp = temp_beside(path);
        let file = create_new(&tmp)?;
        let writer = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(std::io::BufWriter::with_capacity(1 << 16, file));
        let mut out = Self {
            writer: Some(writer),
            fields: None,
            tmp,
            path: path.to_path_buf(),
        };
        out.push(header)?;
        Ok(out)
    }

    /// Appends a row; a row whose field count differs from the header's is refused.
    pub fn push<S: AsRef<[u8]>>(
        &mut self,
        row: impl IntoIterator<Item = S>,
    ) -> std::io::Result<()> {
        let row = fields(row, self.fields)?;
        self.fields = Some(row.len());
        let tmp = &self.tmp;
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| std::io::Error::other("CSV file already finished"))?;
        w.write_record(row).map_err(|e| match e.into_kind() {
            csv::ErrorKind::Io(e) => named("writing", tmp, e),
            other => std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("CSV row: {other:?}"),
            ),
        })
    }

    /// Flushes, syncs and renames the file onto its path.
    pub fn finish(mut self) -> std::io::Result<()> {
        let w = self
            .writer
            .take()
            .ok_or_else(|| std::io::Error::other("CSV file already finished"))?;
        let file = w
            .into_inner()
            .map_err(|e| named("writing", &self.tmp, std::io::Error::other(e.to_string())))?
            .into_inner()
            .map_err(|e| named("writing", &self.tmp, e.into_error()))?;
        file.sync_all()
            .map_err(|e| named("syncing", &self.tmp, e))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| named("renaming onto", &self.path, e))
    }
}

impl Drop for CsvFile {
    fn drop(&mut self) {
        // Unfinished (or its rename failed): the temporary file goes.
        if self.writer.take().is_some() || self.tmp.exists() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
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
/// let mut t = aerotail_lab::files::CsvTable::new(["tail", "energy_j"]);
/// t.push(["a, \"quoted\" name", &aerotail_lab::files::number(0.5)]).unwrap();
/// assert_eq!(t.into_bytes(), b"tail,energy_j\n\"a, \"\"quoted\"\" name\",0.5\n");
/// ```
pub struct CsvTable {
    writer: csv::Writer<Vec<u8>>,
    fields: usize,
}

/// A row's fields, refused before a byte is written when their count is not the header's (the
/// `csv` writer finds out only after writing the fields it was given).
fn fields<S: AsRef<[u8]>>(
    row: impl IntoIterator<Item = S>,
    expected: Option<usize>,
) -> std::io::Result<Vec<S>> {
    let row: Vec<S> = row.into_iter().collect();
    match expected {
        Some(n) if row.len() != n => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("CSV row of {} fields, the header has {n}", row.len()),
        )),
        _ => Ok(row),
    }
}

impl CsvTable {
    /// A table with this header row. Every row must have as many fields.
    pub fn new<S: AsRef<[u8]>>(header: impl IntoIterator<Item = S>) -> Self {
        let mut writer = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        // Writing into memory cannot fail; a header is a row like any other.
        let header: Vec<S> = header.into_iter().collect();
        let fields = header.len();
        let _ = writer.write_record(header);
        Self { writer, fields }
    }

    /// Appends a row. A row whose field count differs from the header's is refused
    /// (`InvalidInput`), never written ragged.
    pub fn push<S: AsRef<[u8]>>(
        &mut self,
        row: impl IntoIterator<Item = S>,
    ) -> std::io::Result<()> {
        let row = fields(row, Some(self.fields))?;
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

pub use aerotail::files::{read_bounded, read_text_bounded, short, MAX_URDF_BYTES};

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

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("aerotail-files-{name}-"))
            .tempdir()
            .unwrap()
    }

    /// A streamed CSV file holds the bytes the in-memory table would, appears only when
    /// finished, and leaves nothing when dropped part way; a file planted at its temporary
    /// name is an error, not followed.
    #[test]
    fn a_streamed_csv_is_the_table_and_appears_only_when_finished() {
        let scratch = dir("csv");
        let d = scratch.path();
        let path = d.join("t.csv");
        let rows = [["a, \"b\"", "0.5"], ["c", "1e-300"]];
        let mut table = CsvTable::new(["name", "x"]);
        let mut file = CsvFile::create(&path, ["name", "x"]).unwrap();
        for r in rows {
            table.push(r).unwrap();
            file.push(r).unwrap();
        }
        assert!(!path.exists());
        assert!(file.push(["ragged"]).is_err());
        file.finish().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), table.into_bytes());
        let unfinished = CsvFile::create(&d.join("u.csv"), ["x"]).unwrap();
        drop(unfinished);
        assert_eq!(
            std::fs::read_dir(d).unwrap().count(),
            1,
            "only t.csv is left"
        );
        std::fs::write(temp_beside(&d.join("p.csv")), "planted").unwrap();
        assert!(CsvFile::create(&d.join("p.csv"), ["x"]).is_err());
    }

    /// `create_dir` refuses a file where the directory should be.
    #[test]
    fn a_file_is_not_a_directory() {
        let scratch = dir("bounded");
        let d = scratch.path();
        let f = d.join("f");
        std::fs::write(&f, [0u8; 10]).unwrap();
        let e = create_dir(&f).unwrap_err().to_string();
        assert!(e.contains("is a file"), "{e}");
        create_dir(&d.join("a/b")).unwrap();
    }
}
