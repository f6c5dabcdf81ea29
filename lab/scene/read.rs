//! Reading a scene: the bounded read, TOML parsing with the key path and position of an
//! error, and the scene's name and parameter set.

use super::{ParamSet, SceneError, SceneFile};
use std::path::{Path, PathBuf};

/// A parsed scene and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file (or a label for built-in scenes).
    pub file: PathBuf,
    /// Its content.
    pub content: SceneFile,
}

impl Scene {
    /// The scene's name: its `name` key, else the file stem.
    pub fn name(&self) -> String {
        self.content.name.clone().unwrap_or_else(|| {
            self.file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into())
        })
    }

    /// The parameter set: `set_override` if given, else the scene's, else `reference`.
    pub fn param_set(&self, set_override: Option<ParamSet>) -> ParamSet {
        set_override.or(self.content.set).unwrap_or_default()
    }
}

/// A scene file's text, read no further than [`crate::files::MAX_SCENE_BYTES`].
pub fn read_text(path: &Path) -> Result<String, SceneError> {
    aerotail::files::read_text_bounded(path, crate::files::MAX_SCENE_BYTES).map_err(|source| {
        SceneError::Io {
            file: path.to_path_buf(),
            source,
        }
    })
}

/// Reads and parses a scene file.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = read_text(path)?;
    parse(path, &text)
}

/// Parses scene text; `file` names it in errors.
pub fn parse(file: &Path, text: &str) -> Result<Scene, SceneError> {
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let key = e
            .span()
            .and_then(|span| key_at(text, span.start))
            .unwrap_or_else(|| "(top level)".into());
        parse_error(file, text, key, e.span(), e.message())
    })?;
    let content: SceneFile = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." {
            "(top level)".to_string()
        } else {
            key
        };
        let inner = e.into_inner();
        parse_error(file, text, key, inner.span(), inner.message())
    })?;
    Ok(Scene {
        file: file.to_path_buf(),
        content,
    })
}

/// A parse error at `span` of `text` (its start; the file's start without one), on `key`, in
/// one line.
fn parse_error(
    file: &Path,
    text: &str,
    key: String,
    span: Option<std::ops::Range<usize>>,
    message: &str,
) -> SceneError {
    let (line, column) = line_column(text, span.map(|s| s.start).unwrap_or(0));
    SceneError::Parse {
        file: file.to_path_buf(),
        key,
        line,
        column,
        message: message.replace('\n', " ").trim().to_string(),
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text` (its end, past it).
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit('\n')
        .next()
        .map(|l| l.chars().count())
        .unwrap_or(0)
        + 1;
    (line, column)
}

/// The dotted key whose line starts at `offset` (`run.dt_s` for `dt_s = …` under `[run]`), for
/// a syntax error there (a duplicate key); `None` when the line is not a `key = value`.
pub(super) fn key_at(text: &str, offset: usize) -> Option<String> {
    let before = text.get(..offset)?;
    let line = text.get(offset..)?.lines().next()?;
    let (name, _) = line.split_once('=')?;
    let name = name.trim().trim_matches('"');
    if name.is_empty() || name.starts_with('[') {
        return None;
    }
    let table = before
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{name}"),
        _ => name.to_string(),
    })
}
