//! Output files (used by reports, sweeps and the URDF generator).
//!
//! Writing an output file so that a reader never sees half of it and a symlink at its path is
//! never followed: the bytes go to a new temporary file beside it ([`AtomicFile`]: a
//! `tempfile` of a random name, created exclusively), which is synced to disk and then renamed
//! over the path. A rename replaces a symlink itself, not what it points to; a write that fails
//! part way leaves the previous file as it was and removes its temporary file. Errors name the
//! operation and the path.
//!
//! CSV tables whose rows are structs are written by serde ([`CsvTable::of_rows`],
//! [`CsvFile::of_rows`]): the header is the row's field names, so a column cannot drift from
//! its value. Numbers in them are [`Num`] (the text of [`number`]), `None` an empty field.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

fn named(op: &str, path: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{op} {}: {e}", path.display()))
}

/// A file being written atomically (see the module docs): a new temporary file beside its
/// path, renamed onto it by [`AtomicFile::commit`]. Dropped without `commit` (an error part
/// way), the temporary file is removed and the path keeps what it held.
pub struct AtomicFile {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
}

impl AtomicFile {
    /// Starts writing `path`: a temporary file `.NAME.RANDOM.tmp` in its directory.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        Self::with_suffix(path, ".tmp")
    }

    /// [`AtomicFile::create`] with a temporary name ending in `suffix` (an encoder that picks
    /// its format by extension needs its own, `.tmp.png`).
    pub fn with_suffix(path: &Path, suffix: &str) -> std::io::Result<Self> {
        let name = path.file_name().ok_or_else(|| {
            named(
                "creating",
                path,
                std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "the path has no file name",
                ),
            )
        })?;
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let prefix = format!(".{}.", name.to_string_lossy());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(suffix);
        // Read and write for all, less the umask, as `File::create` makes it (not `tempfile`'s
        // private 0600): the output is a report for others to read.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        let tmp = builder
            .tempfile_in(dir)
            .map_err(|e| named("creating a temporary file beside", path, e))?;
        Ok(Self {
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// The temporary file's path (for a writer that opens the file by name).
    pub fn temp_path(&self) -> &Path {
        self.tmp.path()
    }

    /// Syncs the temporary file and renames it onto the path.
    pub fn commit(self) -> std::io::Result<()> {
        // On disk before it takes the name: a crash after the rename never leaves a torn file.
        self.tmp
            .as_file()
            .sync_all()
            .map_err(|e| named("syncing", self.tmp.path(), e))?;
        let path = self.path;
        // A failed rename hands the temporary file back; dropping it removes it.
        self.tmp
            .persist(&path)
            .map(drop)
            .map_err(|e| named("renaming onto", &path, e.error))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let tmp = &mut self.tmp;
        tmp.as_file_mut()
            .write(buf)
            .map_err(|e| named("writing", tmp.path(), e))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let tmp = &mut self.tmp;
        tmp.as_file_mut()
            .flush()
            .map_err(|e| named("writing", tmp.path(), e))
    }
}

/// Writes `bytes` to `path` atomically (see the module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// A number in a serde-written CSV row: the text of [`number`] (`5`, not the `5.0` of the
/// `csv` crate's own float formatting).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// An optional number in a serde-written CSV row: empty for `None`.
pub fn num(x: Option<f64>) -> Option<Num> {
    x.map(Num)
}

/// The CSV header of rows like `row` (a struct, or a tuple of structs): its field names.
pub fn header_of<R: Serialize>(row: &R) -> std::io::Result<Vec<String>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(row).map_err(csv_error)?;
    let bytes = w
        .into_inner()
        .map_err(|e| std::io::Error::other(e.to_string()))?;
    let header = csv::Reader::from_reader(bytes.as_slice())
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(String::from)
        .collect();
    Ok(header)
}

/// The CSV header of rows of type `R` (its field names, from `R::default()`).
pub fn header<R: Serialize + Default>() -> Vec<String> {
    // A struct of scalars always has a header; anything else is a bug of the row type.
    header_of(&R::default()).expect("a CSV row type is a struct (or a tuple of structs) of scalars")
}

/// A `csv` error as an I/O error: its own I/O error as it is, any other as `InvalidInput`.
fn csv_error(e: csv::Error) -> std::io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("CSV row: {other:?}"),
        ),
    }
}

/// The `csv` writer every table uses: `\n` line ends, and the header written as a record of
/// its own (never again by `serialize`).
fn csv_writer<W: Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .has_headers(false)
        .from_writer(w)
}

/// A CSV file written row by row, as [`CsvTable`] writes one (the same quoting and numbers),
/// streamed into an [`AtomicFile`] and renamed onto its path by [`CsvFile::finish`]: a
/// trajectory of 1e7 steps never sits in memory as text (it peaked at 3 GB). Dropped without
/// `finish` (an error part way), it leaves no file.
pub struct CsvFile {
    writer: csv::Writer<std::io::BufWriter<AtomicFile>>,
    fields: usize,
}

impl CsvFile {
    /// Starts `path` with this header row.
    pub fn create<S: AsRef<[u8]>>(
        path: &Path,
        header: impl IntoIterator<Item = S>,
    ) -> std::io::Result<Self> {
        let file = AtomicFile::create(path)?;
        let mut writer = csv_writer(std::io::BufWriter::with_capacity(1 << 16, file));
        let header: Vec<S> = header.into_iter().collect();
        let fields = header.len();
        writer.write_record(header).map_err(csv_error)?;
        Ok(Self { writer, fields })
    }

    /// Starts `path` for rows of type `R`, [`CsvFile::serialize`]d: the header is
    /// [`header::<R>()`](header).
    pub fn of_rows<R: Serialize + Default>(path: &Path) -> std::io::Result<Self> {
        Self::create(path, header::<R>())
    }

    /// Appends a row; a row whose field count differs from the header's is refused.
    pub fn push<S: AsRef<[u8]>>(
        &mut self,
        row: impl IntoIterator<Item = S>,
    ) -> std::io::Result<()> {
        let row = fields(row, self.fields)?;
        self.writer.write_record(row).map_err(csv_error)
    }

    /// Appends a row of the type the file was started for ([`CsvFile::of_rows`]).
    pub fn serialize<R: Serialize>(&mut self, row: &R) -> std::io::Result<()> {
        self.writer.serialize(row).map_err(csv_error)
    }

    /// Flushes, syncs and renames the file onto its path.
    pub fn finish(self) -> std::io::Result<()> {
        let file = self
            .writer
            .into_inner()
            .map_err(|e| e.into_error())?
            .into_inner()
            .map_err(|e| e.into_error())?;
        file.commit()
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
/// quote or a line break is quoted), then to its file with [`write_atomic`] ([`CsvFile`] streams
/// the same text into its file). Rows are a struct [`CsvTable::serialize`]d, the header its field
/// names ([`CsvTable::of_rows`]), or, for a table built column by column, fields under a header
/// given by hand ([`CsvTable::new`]). Numbers (in a struct, as [`Num`]) are written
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
    expected: usize,
) -> std::io::Result<Vec<S>> {
    let row: Vec<S> = row.into_iter().collect();
    if row.len() != expected {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("CSV row of {} fields, the header has {expected}", row.len()),
        ));
    }
    Ok(row)
}

impl CsvTable {
    /// A table with this header row. Every row must have as many fields.
    pub fn new<S: AsRef<[u8]>>(header: impl IntoIterator<Item = S>) -> Self {
        let mut writer = csv_writer(Vec::new());
        // Writing into memory cannot fail; a header is a row like any other.
        let header: Vec<S> = header.into_iter().collect();
        let fields = header.len();
        let _ = writer.write_record(header);
        Self { writer, fields }
    }

    /// A table of rows of type `R`, [`CsvTable::serialize`]d: the header is
    /// [`header::<R>()`](header).
    ///
    /// ```
    /// use aerotail_lab::files::{CsvTable, Num};
    /// #[derive(Default, serde::Serialize)]
    /// struct Row<'a> {
    ///     tail: &'a str,
    ///     energy_j: Num,
    ///     settle_s: Option<Num>,
    /// }
    /// let mut t = CsvTable::of_rows::<Row>();
    /// t.serialize(&Row { tail: "a", energy_j: Num(5.0), settle_s: None }).unwrap();
    /// assert_eq!(t.into_bytes(), b"tail,energy_j,settle_s\na,5,\n");
    /// ```
    pub fn of_rows<R: Serialize + Default>() -> Self {
        Self::new(header::<R>())
    }

    /// Appends a row. A row whose field count differs from the header's is refused
    /// (`InvalidInput`), never written ragged.
    pub fn push<S: AsRef<[u8]>>(
        &mut self,
        row: impl IntoIterator<Item = S>,
    ) -> std::io::Result<()> {
        let row = fields(row, self.fields)?;
        self.writer.write_record(row).map_err(csv_error)
    }

    /// Appends a row of the type the table was made for ([`CsvTable::of_rows`]).
    pub fn serialize<R: Serialize>(&mut self, row: &R) -> std::io::Result<()> {
        self.writer.serialize(row).map_err(csv_error)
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

/// The file in an output directory that records which command wrote it, and from which inputs
/// ([`claim_dir`]).
pub const OWNER_FILE: &str = ".aerotail-output.json";

/// The files of a directory that say how a run ended (balanced, feasible, the cases' outcomes):
/// removed when a command claims the directory, so that a run that then fails leaves none of an
/// earlier run's verdicts behind ([`claim_dir`]).
pub const VERDICT_FILES: [&str; 7] = [
    "summary.json",
    "report.md",
    "compare.json",
    "cases.json",
    "cases.csv",
    "scaling.json",
    "designs.csv",
];

/// What [`OWNER_FILE`] holds.
#[derive(Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
struct Owner {
    /// The command, as typed after `aerotail` (`balance`, `sweep`; the main job is `main job`).
    command: String,
    /// The command's inputs: its arguments but the output directory (and, for a sweep, its
    /// thread count), as the command line parsed them.
    inputs: String,
    /// Whether the command ran to its end (balanced or not); `false` while it runs, and after
    /// it failed or was killed.
    #[serde(default)]
    complete: bool,
}

/// Claims the output directory `dir` for `command` run from `inputs` (creating it): each
/// directory belongs to one command and one set of inputs. A directory that another command
/// wrote, or this command from other inputs, is refused, naming both; one written by the same
/// command from the same inputs is taken again (a sweep resumes there), and so is one whose
/// run by the same command did not complete (a mistyped flag does not lock the directory). A
/// directory without a record (empty, or written before records were kept) is taken. The record is written before
/// the command runs, and the [`VERDICT_FILES`] an earlier run left are removed, so a run that
/// fails part way leaves no `summary.json` or report claiming success.
pub fn claim_dir(dir: &Path, command: &str, inputs: &str) -> std::io::Result<()> {
    use std::io::{Error, ErrorKind};
    match std::fs::metadata(dir) {
        // Nothing there yet: nothing to refuse or clear, and nothing is created for an input
        // the command may still refuse (the record comes with its output, [`finish_dir`]).
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(()),
        Ok(m) if !m.is_dir() => {
            return Err(named(
                "creating",
                dir,
                Error::new(
                    ErrorKind::AlreadyExists,
                    "is a file: expected a directory (or a path that does not exist yet)",
                ),
            ))
        }
        _ => {}
    }
    let record = dir.join(OWNER_FILE);
    let now = Owner {
        command: command.to_owned(),
        inputs: inputs.to_owned(),
        complete: false,
    };
    match std::fs::symlink_metadata(&record) {
        Ok(m) if !m.file_type().is_file() => {
            return Err(Error::new(
                ErrorKind::InvalidData,
                format!(
                    "{}: {}, expected a regular file (the record of the command that wrote {})",
                    record.display(),
                    aerotail::files::special_kind(&m.file_type()).unwrap_or("a regular file"),
                    dir.display()
                ),
            ))
        }
        Ok(_) => {
            let text =
                read_text_bounded(&record, 1 << 20).map_err(|e| named("reading", &record, e))?;
            let then: Owner = serde_json::from_str(&text).map_err(|e| {
                Error::new(
                    ErrorKind::InvalidData,
                    format!(
                        "{}: {e}: expected the record of the command that wrote {} (remove the directory to reuse it)",
                        record.display(),
                        dir.display()
                    ),
                )
            })?;
            if then.command != now.command {
                return Err(Error::new(
                    ErrorKind::AlreadyExists,
                    format!(
                        "{} holds the output of `aerotail {}`: refusing to write `aerotail {}` there (another directory, or remove it first)",
                        dir.display(),
                        then.command,
                        now.command
                    ),
                ));
            }
            if then.inputs != now.inputs && then.complete {
                return Err(Error::new(
                    ErrorKind::AlreadyExists,
                    format!(
                        "{} holds the output of `aerotail {}` from other inputs ({}): refusing to mix two runs' files (another directory, or remove it first)",
                        dir.display(),
                        now.command,
                        inputs_difference(&then.inputs, &now.inputs)
                    ),
                ));
            }
        }
        Err(e) if e.kind() == ErrorKind::NotFound => {}
        Err(e) => return Err(named("reading", &record, e)),
    }
    // A verdict's path that holds something other than a file (a FIFO, a directory, a device)
    // is not an earlier run's output: refused, never removed.
    for name in VERDICT_FILES {
        let stale = dir.join(name);
        if let Ok(m) = std::fs::symlink_metadata(&stale) {
            let t = m.file_type();
            if !(t.is_file() || t.is_symlink()) {
                return Err(Error::new(
                    ErrorKind::InvalidData,
                    format!(
                        "{}: {}, expected a regular file (a command writes only regular files in its directory)",
                        stale.display(),
                        aerotail::files::special_kind(&t).unwrap_or("a regular file")
                    ),
                ));
            }
        }
    }
    let json = serde_json::to_string_pretty(&now).map_err(Error::other)? + "\n";
    write_atomic(&record, json.as_bytes())?;
    for name in VERDICT_FILES {
        let stale = dir.join(name);
        if std::fs::symlink_metadata(&stale).is_ok() {
            std::fs::remove_file(&stale).map_err(|e| named("removing the earlier", &stale, e))?;
        }
    }
    Ok(())
}

/// Records in `dir`, once the command that claimed it ([`claim_dir`]) has run, that it is
/// `command`'s output from `inputs`, and whether the command ran to its end (`complete`,
/// balanced or not: only then does the directory refuse the same command from other inputs).
/// A directory the command never made is left alone.
pub fn finish_dir(dir: &Path, command: &str, inputs: &str, complete: bool) -> std::io::Result<()> {
    if !dir.is_dir() {
        return Ok(());
    }
    let owner = Owner {
        command: command.to_owned(),
        inputs: inputs.to_owned(),
        complete,
    };
    let json = serde_json::to_string_pretty(&owner).map_err(std::io::Error::other)? + "\n";
    write_atomic(&dir.join(OWNER_FILE), json.as_bytes())
}

/// The parts of two `Debug` renderings of a command's arguments that differ: `then` → `now`,
/// at most three, each shortened.
fn inputs_difference(then: &str, now: &str) -> String {
    let parts = |s: &str| -> Vec<String> {
        s.split([',', '{', '}', '(', ')'])
            .map(|p| p.trim().to_owned())
            .filter(|p| !p.is_empty())
            .collect()
    };
    let (a, b) = (parts(then), parts(now));
    let cut = |s: &str| -> String {
        if s.chars().count() > 60 {
            s.chars().take(57).collect::<String>() + "..."
        } else {
            s.to_owned()
        }
    };
    let mut shown: Vec<String> = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| x != y)
        .take(3)
        .map(|(x, y)| format!("then `{}`, now `{}`", cut(x), cut(y)))
        .collect();
    if shown.is_empty() {
        shown.push(format!("then `{}`, now `{}`", cut(then), cut(now)));
    }
    shown.join("; ")
}

/// Where an output path named by a flag (`-o FILE`) sends its bytes ([`output_sink`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Sink {
    /// `-`: standard output.
    Stdout,
    /// A FIFO, a terminal or another device (also through a symlink, as `/dev/stdout` is):
    /// opened and written as a stream, never replaced.
    Stream(PathBuf),
    /// A regular file, a path that does not exist yet, or a symlink to either: written
    /// atomically (a symlink is replaced, never followed; the module docs).
    File(PathBuf),
}

/// Where `path`'s bytes go. A directory is an error naming the path.
pub fn output_sink(path: &Path) -> std::io::Result<Sink> {
    if path.as_os_str() == "-" {
        return Ok(Sink::Stdout);
    }
    let Ok(link) = std::fs::symlink_metadata(path) else {
        return Ok(Sink::File(path.to_path_buf()));
    };
    // What the path leads to: a symlink's target, if there is one.
    let target = if link.file_type().is_symlink() {
        std::fs::metadata(path).ok()
    } else {
        Some(link)
    };
    match target {
        Some(m) if m.is_dir() => Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            format!("{}: is a directory, expected a file", path.display()),
        )),
        Some(m) if !m.is_file() => Ok(Sink::Stream(path.to_path_buf())),
        _ => Ok(Sink::File(path.to_path_buf())),
    }
}

/// Writes `bytes` to the output path `path` as [`output_sink`] says: standard output (a
/// closed pipe ends it quietly), a stream (a device that cannot take the bytes, `/dev/full`,
/// is an error naming it), or atomically. Returns where they went.
pub fn write_output(path: &Path, bytes: &[u8]) -> std::io::Result<Sink> {
    let sink = output_sink(path)?;
    match &sink {
        Sink::Stdout => {
            let mut out = std::io::stdout().lock();
            match out.write_all(bytes).and_then(|()| out.flush()) {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                r => r.map_err(|e| named("writing", Path::new("standard output"), e))?,
            }
        }
        Sink::Stream(p) => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(p)
                .map_err(|e| named("opening", p, e))?;
            f.write_all(bytes)
                .and_then(|()| f.flush())
                .map_err(|e| named("writing", p, e))?;
        }
        Sink::File(p) => write_atomic(p, bytes)?,
    }
    Ok(sink)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("aerotail-files-{name}-"))
            .tempdir()
            .unwrap()
    }

    fn names(d: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[derive(Default, Serialize)]
    struct Row<'a> {
        name: &'a str,
        x: Num,
        y: Option<Num>,
    }

    /// A streamed CSV file holds the bytes the in-memory table would (by hand or by serde),
    /// appears only when finished, and leaves nothing when dropped part way.
    #[test]
    fn a_streamed_csv_is_the_table_and_appears_only_when_finished() {
        let scratch = dir("csv");
        let d = scratch.path();
        let path = d.join("t.csv");
        let rows = [["a, \"b\"", "0.5", ""], ["c", "1e-300", "5"]];
        let mut table = CsvTable::new(["name", "x", "y"]);
        let mut file = CsvFile::of_rows::<Row>(&path).unwrap();
        for r in rows {
            let x = Num(r[1].parse().unwrap());
            let y = r[2].parse().ok().map(Num);
            // The table gets each number as `number` writes it; the file, serde's `Num`.
            let y_text = y.map(|y| number(y.0)).unwrap_or_default();
            table.push([r[0], &number(x.0), &y_text]).unwrap();
            file.serialize(&Row { name: r[0], x, y }).unwrap();
        }
        assert!(!path.exists());
        assert!(file.push(["ragged"]).is_err());
        file.finish().unwrap();
        let bytes = table.into_bytes();
        assert_eq!(std::fs::read(&path).unwrap(), bytes);
        let text = String::from_utf8(bytes).unwrap();
        assert!(
            text.contains(",5\n") && text.contains(&number(1e-300)),
            "{text}"
        );
        let mut unfinished = CsvFile::create(&d.join("u.csv"), ["x"]).unwrap();
        unfinished.push(["1"]).unwrap();
        drop(unfinished);
        assert_eq!(names(d), ["t.csv"], "only t.csv is left");
    }

    /// A table of no rows still has its header, from the row type.
    #[test]
    fn a_table_of_no_rows_has_the_header() {
        assert_eq!(header::<Row>(), ["name", "x", "y"]);
        assert_eq!(header::<(Row, Row)>(), ["name", "x", "y", "name", "x", "y"]);
        assert_eq!(CsvTable::of_rows::<Row>().into_bytes(), b"name,x,y\n");
    }

    /// A symlink at the target path is replaced by the file; what it pointed to keeps its bytes.
    #[test]
    fn a_symlink_at_the_target_is_replaced_not_followed() {
        let scratch = dir("symlink");
        let d = scratch.path();
        let outside = d.join("outside.txt");
        std::fs::write(&outside, "keep").unwrap();
        let path = d.join("out.csv");
        std::os::unix::fs::symlink(&outside, &path).unwrap();
        write_atomic(&path, b"new").unwrap();
        assert!(!std::fs::symlink_metadata(&path).unwrap().is_symlink());
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep");
        assert_eq!(names(d), ["out.csv", "outside.txt"]);
    }

    /// A write that fails part way (here the rename: a directory is at the path; and a file
    /// dropped before it is committed) leaves the previous content and no temporary file; a
    /// committed one replaces it whole.
    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let scratch = dir("failed");
        let d = scratch.path();
        let path = d.join("t.txt");
        std::fs::write(&path, "old").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"half").unwrap();
        assert!(f.temp_path().starts_with(d));
        drop(f);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(names(d), ["t.txt"]);

        let busy = d.join("busy");
        std::fs::create_dir(&busy).unwrap();
        std::fs::write(busy.join("inside"), "x").unwrap();
        let e = write_atomic(&busy, b"new").unwrap_err().to_string();
        assert!(e.starts_with("renaming onto ") && e.contains("busy"), "{e}");
        assert_eq!(names(d), ["busy", "t.txt"]);

        let missing = d.join("no/such/dir.txt");
        let e = write_atomic(&missing, b"new").unwrap_err().to_string();
        assert!(
            e.starts_with("creating a temporary file beside ") && e.contains("dir.txt"),
            "{e}"
        );

        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(names(d), ["busy", "t.txt"]);
    }

    /// The file gets the permissions `File::create` would give it, not a private temporary's.
    #[test]
    fn a_written_file_is_readable_by_others_as_the_umask_allows() {
        use std::os::unix::fs::PermissionsExt;
        let scratch = dir("mode");
        let path = scratch.path().join("m.txt");
        write_atomic(&path, b"x").unwrap();
        let plain = scratch.path().join("plain.txt");
        std::fs::write(&plain, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&path), mode(&plain));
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

    /// A directory is claimed by one command from one set of inputs: another command is
    /// refused, and so are other inputs once the first run completed (not before: a failed
    /// run does not lock it); the verdicts an earlier run left are removed, and a verdict's
    /// path that is a FIFO or a directory is refused, never removed.
    #[test]
    fn a_directory_is_claimed_by_one_command_from_one_set_of_inputs() {
        let d = dir("claim");
        let out = d.path().join("out");
        claim_dir(&out, "balance", "tilt 10").unwrap();
        assert!(!out.exists(), "nothing is made before the command makes it");
        std::fs::create_dir(&out).unwrap();
        finish_dir(&out, "balance", "tilt 10", false).unwrap();
        std::fs::write(out.join("summary.json"), "{\"balanced\": true}").unwrap();
        // Not complete: the same command from other inputs takes it, and its verdict goes.
        claim_dir(&out, "balance", "tilt 5").unwrap();
        assert!(!out.join("summary.json").exists());
        finish_dir(&out, "balance", "tilt 5", true).unwrap();
        let e = claim_dir(&out, "balance", "tilt 10")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("from other inputs") && e.contains("`tilt 5`"),
            "{e}"
        );
        let e = claim_dir(&out, "sweep", "tilt 5").unwrap_err().to_string();
        assert!(
            e.contains("`aerotail balance`") && e.contains("`aerotail sweep`"),
            "{e}"
        );
        claim_dir(&out, "balance", "tilt 5").unwrap();
        std::fs::create_dir(out.join("report.md")).unwrap();
        let e = claim_dir(&out, "balance", "tilt 5")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("report.md: a directory, expected a regular file"),
            "{e}"
        );
        assert!(out.join("report.md").is_dir());
    }
}
