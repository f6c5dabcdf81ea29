//! The `[grid]` sweep: a cartesian product over any scene keys that hold numbers.

use super::check::Checker;
use super::{parse, read_text, Scene, SceneError, SweepParameter};
use aerotail::planar::TailKind;
use std::path::{Path, PathBuf};

/// One point of a scene's `[grid]`: the values set there and the scene with them.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPoint {
    /// `(dotted key, value)`, in the grid's key order.
    pub values: Vec<(String, f64)>,
    /// The scene with those values written in, or why it is not a valid scene.
    pub scene: Result<Scene, String>,
}

/// The most grid points a scene may have.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The most parts a `[grid]` key may have (`tails.NAME.key` has three).
pub const MAX_GRID_KEY_PARTS: usize = 8;

/// Reads a scene file and expands its `[grid]` (one point without a grid). The base file must be
/// valid; a grid point whose values make it invalid carries its error (a sweep records it and
/// goes on).
pub fn load_grid(path: &Path) -> Result<Vec<GridPoint>, SceneError> {
    let text = read_text(path)?;
    parse_grid(path, &text)
}

/// [`load_grid`] on text; `file` names it in errors and anchors relative paths.
pub fn parse_grid(file: &Path, text: &str) -> Result<Vec<GridPoint>, SceneError> {
    let grid = Grid::parse(file, text)?;
    Ok((0..grid.len()).map(|p| grid.point(p)).collect())
}

/// A scene's `[grid]`, checked but not expanded: its points are made one at a time, from their
/// number ([`Grid::point`]), so a sweep holds the points it runs, not the grid.
#[derive(Clone, Debug)]
pub struct Grid {
    file: PathBuf,
    /// The scene without a grid (its one point), or the grid's keys and the table they are
    /// written into.
    form: GridForm,
    points: usize,
}

#[derive(Clone, Debug)]
enum GridForm {
    Single(Box<Scene>),
    Product {
        table: toml::Table,
        keys: Vec<(String, Vec<f64>)>,
    },
}

impl Grid {
    /// Parses a scene and checks its `[grid]` (its keys, its values, its size) without making
    /// a point; `file` names it in errors and anchors relative paths.
    pub fn parse(file: &Path, text: &str) -> Result<Self, SceneError> {
        let base = parse(file, text)?;
        let Some(grid) = base.content.grid.clone() else {
            return Ok(Self {
                file: file.to_path_buf(),
                form: GridForm::Single(Box::new(base)),
                points: 1,
            });
        };
        let c = Checker { file };
        let mut points = 1usize;
        for (key, values) in &grid {
            check_key(&c, &base, key, values)?;
            points = points.saturating_mul(values.len());
        }
        if points > MAX_GRID_POINTS {
            return Err(c.invalid("grid", points, &format!("at most {MAX_GRID_POINTS} points")));
        }
        let table = base_table(file, text)?;
        for (key, values) in &grid {
            check_names_a_number(&c, file, &table, key, values[0])?;
        }
        Ok(Self {
            file: file.to_path_buf(),
            form: GridForm::Product {
                table,
                keys: grid.into_iter().collect(),
            },
            points,
        })
    }

    /// How many points the grid has (1 without a `[grid]`).
    pub fn len(&self) -> usize {
        self.points
    }

    /// Whether the grid has no point (never: a grid key has at least one value).
    pub fn is_empty(&self) -> bool {
        self.points == 0
    }

    /// Point `p` (`p < len()`): its values, the first key slowest, written into the scene's
    /// table, and the scene they make (or why it is not one).
    pub fn point(&self, p: usize) -> GridPoint {
        match &self.form {
            GridForm::Single(scene) => GridPoint {
                values: vec![],
                scene: Ok((**scene).clone()),
            },
            GridForm::Product { table, keys } => {
                let values = point_values(keys, p);
                let mut t = table.clone();
                let scene = values
                    .iter()
                    .try_for_each(|(key, v)| set_dotted(&mut t, key, *v))
                    .and_then(|()| {
                        let text = toml::to_string(&t).map_err(|e| e.to_string())?;
                        parse(&self.file, &text).map_err(|e| e.to_string())
                    });
                GridPoint { values, scene }
            }
        }
    }
}

/// A grid key and its values: at least one value, all finite; a dotted key path of the
/// scene, not of the grid, of at most [`MAX_GRID_KEY_PARTS`] parts, that the sweep does not
/// set.
fn check_key(c: &Checker, base: &Scene, key: &str, values: &[f64]) -> Result<(), SceneError> {
    let at = format!("grid.\"{key}\"");
    if values.is_empty() {
        return Err(c.invalid(&at, "[]", "at least one value"));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(c.invalid(&at, v, "finite values"));
    }
    if key.split('.').any(str::is_empty) || key == "grid" || key.starts_with("grid.") {
        return Err(c.invalid(
            &at,
            key,
            "a dotted key path of the scene (`run.correction_deg`)",
        ));
    }
    if key.split('.').count() > MAX_GRID_KEY_PARTS {
        return Err(c.invalid(
            &at,
            format!("{} parts", key.split('.').count()),
            &format!("a dotted key path of at most {MAX_GRID_KEY_PARTS} parts"),
        ));
    }
    check_not_swept(c, base, &at, key)
}

/// A grid key (`at` in errors) that the `[sweep]` does not set in every case: its
/// parameter's key, or, for `rw_mass_pct`, an rw tail's mass (a grid there would be
/// overridden).
fn check_not_swept(c: &Checker, base: &Scene, at: &str, key: &str) -> Result<(), SceneError> {
    let swept = base.content.sweep.as_ref().map(|w| w.parameter);
    if let Some(p) = swept.filter(|p| p.overrides_key() == Some(key)) {
        return Err(c.invalid(
            at,
            key,
            &format!(
                "a key the [sweep] does not set (`sweep.parameter = \"{}\"` sets it in every case)",
                p.name()
            ),
        ));
    }
    if swept != Some(SweepParameter::RwMassPct) {
        return Ok(());
    }
    let parts: Vec<&str> = key.split('.').collect();
    if let ["tails", tail, "mass_kg" | "mass_ratio_to_body"] = parts.as_slice() {
        if base
            .content
            .tails
            .get(*tail)
            .is_some_and(|t| t.kind == TailKind::Rw)
        {
            return Err(c.invalid(
                at,
                key,
                "a key the [sweep] does not set (`sweep.parameter = \"rw_mass_pct\"` \
                 sets every rw tail's mass in every case)",
            ));
        }
    }
    Ok(())
}

/// The scene's TOML table without its `[grid]`: the table each grid point writes its values
/// into.
fn base_table(file: &Path, text: &str) -> Result<toml::Table, SceneError> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| SceneError::Parse {
            file: file.to_path_buf(),
            key: "(top level)".into(),
            line: 1,
            column: 1,
            message: e.message().to_string(),
        })?;
    table.remove("grid");
    Ok(table)
}

/// Each key must name a number of the scene: set alone to its first value, it may make the
/// scene invalid (a value out of range is a case's error), but not name a key the scene does
/// not have, or a table.
fn check_names_a_number(
    c: &Checker,
    file: &Path,
    table: &toml::Table,
    key: &str,
    first: f64,
) -> Result<(), SceneError> {
    let mut t = table.clone();
    let named = set_dotted(&mut t, key, first).and_then(|()| {
        let text = toml::to_string(&t).map_err(|e| e.to_string())?;
        match parse(file, &text) {
            Err(e) => {
                let m = e.to_string();
                let not_a_key = ["unknown field", "invalid type", "is not a table"];
                if not_a_key.iter().any(|p| m.contains(p)) {
                    Err(m)
                } else {
                    Ok(())
                }
            }
            Ok(_) => Ok(()),
        }
    });
    named.map_err(|m| {
        c.invalid(
            &format!("grid.\"{key}\""),
            key,
            &format!("a key of the scene that holds a number ({m})"),
        )
    })
}

/// The values of grid point `p`: its index in mixed radix over the keys' value counts, the
/// first key slowest.
fn point_values(keys: &[(String, Vec<f64>)], p: usize) -> Vec<(String, f64)> {
    let mut rest = p;
    let mut values = vec![(String::new(), 0.0); keys.len()];
    for (k, (key, vals)) in keys.iter().enumerate().rev() {
        values[k] = (key.clone(), vals[rest % vals.len()]);
        rest /= vals.len();
    }
    values
}

/// Sets `key` (dotted) to `value` in a TOML table, creating tables on the way. An integer key
/// (`tails.t.inducer_count`) gets an integer when the value is whole.
pub(super) fn set_dotted(table: &mut toml::Table, key: &str, value: f64) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| format!("grid key `{key}`: `{p}` is not a table"))?;
    }
    let last = parts[parts.len() - 1].to_string();
    let v = match t.get(&last) {
        Some(toml::Value::Integer(_)) if value.fract() == 0.0 && value.abs() < 9e15 => {
            toml::Value::Integer(value as i64)
        }
        _ if last.ends_with("_count") || last == "solver_iterations" => {
            if value.fract() != 0.0 || value < 0.0 || value > u32::MAX as f64 {
                return Err(format!(
                    "grid key `{key}` = {value}: expected a whole number"
                ));
            }
            toml::Value::Integer(value as i64)
        }
        _ => toml::Value::Float(value),
    };
    t.insert(last, v);
    Ok(())
}
