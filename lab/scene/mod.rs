//! Scene files (TOML): one experiment, or a sweep of it, on named tails.
//!
//! The schema is documented in `scenes/README.md`; [`SceneFile`] is its exact form. Parsing names
//! the file, the key path and what was expected in a one-line error; values are then checked
//! (finite, in range) with the key they came from. A scene resolves into [`Case`]s, one per
//! (sweep value, tail), each a ready-to-run planar model with its drive.

mod schema;
mod sets;

pub use schema::*;
pub use sets::ParamSet;

use aerotail::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use aerotail::control::{BalanceController, BodyReading, ControlModel, MotorLimits, PdGains};
use aerotail::planar::{Integrator, PlanarModel, PlanarState, RobotParams, TailKind, TailParams};
use aerotail::robots::monopod::{MonopodOptions, Push};
use aerotail::robots::standalone::{self as standalone3d, StandaloneScene};
use aerotail::robots::two_axis::{Gust, Push3, TwoAxisOptions, TwoAxisRun, TwoAxisSim};
use aerotail::urdf::{self, BaseMode, MonopodSpec, MonopodTail, UrdfDocument};
use std::path::{Path, PathBuf};

/// Error in a scene file: always names the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML is malformed, has an unknown or missing key, or a value of the wrong type.
    #[error("{file}:{line}:{column}: key `{key}`: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// The key path (`run.duration_s`), or `(top level)`.
        key: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What went wrong and what was expected.
        message: String,
    },
    /// The robot a key names or builds cannot be loaded: the cause, as its loader says it.
    #[error("{file}: key `{key}`: {message}")]
    Robot {
        /// The file.
        file: PathBuf,
        /// The key path.
        key: String,
        /// What the loader said.
        message: String,
    },
    /// A value is out of range or a combination is inconsistent.
    #[error("{file}: key `{key}` = {value}: expected {expected}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The key path.
        key: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
}

/// A parsed scene and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file (or a label for built-in scenes).
    pub file: PathBuf,
    /// Its content.
    pub content: SceneFile,
}

/// How the motor is driven in a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// The computed-torque balance law.
    Balance(BalanceController),
    /// A constant torque, N·m.
    Constant(f64),
}

impl Drive {
    /// The motor torque in planar state `s` (with `sin θ1`), N·m.
    #[inline]
    pub fn torque(&self, s: &PlanarState, sin_theta1: f64) -> f64 {
        match self {
            Drive::Balance(c) => c.motor_torque_with_sin(
                &BodyReading {
                    theta1: s.theta1,
                    omega1: s.omega1,
                    motor_speed: s.motor_speed(),
                },
                sin_theta1,
            ),
            Drive::Constant(t) => *t,
        }
    }
}

/// One run of a scene: a tail, at one sweep value.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The tail's name in the scene.
    pub tail_name: String,
    /// The tail's kind.
    pub tail_kind: TailKind,
    /// The sweep value of this case, in the sweep parameter's unit.
    pub sweep_value: Option<f64>,
    /// The planar model.
    pub model: PlanarModel,
    /// The motor drive.
    pub drive: Drive,
    /// Initial state.
    pub initial: PlanarState,
    /// Duration, s.
    pub duration_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Scheme.
    pub integrator: Integrator,
    /// The 3D robot and the rapier settings, when the scene has a `[rapier]` section or a URDF.
    pub rapier: Option<RapierSetup>,
}

/// What the 3D engine runs for a case.
#[derive(Clone, Debug, PartialEq)]
pub enum RapierSetup {
    /// The monopod robot from a URDF.
    Monopod(RapierCase),
    /// A tail alone on an axle fixed to the world (the stand-alone tests).
    Standalone(StandaloneScene),
    /// The two-tail robot on its ball foot (`[two_axis]`).
    TwoAxis(TwoAxisCase),
}

impl RapierSetup {
    /// The monopod's options, for a monopod case.
    pub fn monopod(&self) -> Option<&RapierCase> {
        match self {
            RapierSetup::Monopod(m) => Some(m),
            _ => None,
        }
    }

    /// The URDF text the case loads, if it loads one.
    pub fn urdf_xml(&self) -> Option<&str> {
        self.urdf().map(|(xml, _)| xml)
    }

    /// The URDF text the case loads and where it came from (a path, or a label for a
    /// generated robot), if it loads one.
    pub fn urdf(&self) -> Option<(&str, &str)> {
        match self {
            RapierSetup::Monopod(m) => Some((&m.urdf_xml, &m.urdf_file)),
            RapierSetup::TwoAxis(t) => Some((&t.urdf_xml, &t.urdf_file)),
            RapierSetup::Standalone(_) => None,
        }
    }
}

/// The 3D side of a two-axis case: the two-tail robot's URDF and the run's options. The case's
/// planar model is the twin of the axis the start tilts most about
/// ([`TwoAxisRun::twin_axis`](aerotail::robots::two_axis::TwoAxisRun::twin_axis)).
#[derive(Clone, Debug, PartialEq)]
pub struct TwoAxisCase {
    /// URDF text.
    pub urdf_xml: String,
    /// Where it came from (a path, or `generated from SCENE`), for errors.
    pub urdf_file: String,
    /// The run's options.
    pub options: TwoAxisOptions,
    /// The axis of the planar twin (0 pitch, 1 roll).
    pub twin_axis: usize,
}

/// The 3D side of a case: the URDF (read or generated) and the monopod options.
#[derive(Clone, Debug, PartialEq)]
pub struct RapierCase {
    /// URDF text.
    pub urdf_xml: String,
    /// Where it came from (a path, or `generated from SCENE`), for errors.
    pub urdf_file: String,
    /// Monopod options (base, step, solver, friction, gains, limits, pushes...).
    pub options: MonopodOptions,
}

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

/// A scene file's text, read no further than [`crate::files::MAX_SCENE_BYTES`].
pub fn read_text(path: &Path) -> Result<String, SceneError> {
    aerotail::files::read_text_bounded(path, crate::files::MAX_SCENE_BYTES).map_err(|source| {
        SceneError::Io {
            file: path.to_path_buf(),
            source,
        }
    })
}

/// Reads a scene file and expands its `[grid]` (one point without a grid). The base file must be
/// valid; a grid point whose values make it invalid carries its error (a sweep records it and
/// goes on).
pub fn load_grid(path: &Path) -> Result<Vec<GridPoint>, SceneError> {
    let text = read_text(path)?;
    parse_grid(path, &text)
}

/// [`load_grid`] on text; `file` names it in errors and anchors relative paths.
pub fn parse_grid(file: &Path, text: &str) -> Result<Vec<GridPoint>, SceneError> {
    let base = parse(file, text)?;
    let Some(grid) = base.content.grid.clone() else {
        return Ok(vec![GridPoint {
            values: vec![],
            scene: Ok(base),
        }]);
    };
    let c = Checker { file };
    let mut points = 1usize;
    for (key, values) in &grid {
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
        let swept = base.content.sweep.as_ref().map(|w| w.parameter);
        if let Some(p) = swept.filter(|p| p.overrides_key() == Some(key.as_str())) {
            return Err(c.invalid(
                &at,
                key,
                &format!(
                    "a key the [sweep] does not set (`sweep.parameter = \"{}\"` sets it in every case)",
                    p.name()
                ),
            ));
        }
        // `rw_mass_pct` sets every rw tail's mass: a grid on that mass would be overridden.
        if swept == Some(SweepParameter::RwMassPct) {
            let parts: Vec<&str> = key.split('.').collect();
            if let ["tails", tail, "mass_kg" | "mass_ratio_to_body"] = parts.as_slice() {
                if base
                    .content
                    .tails
                    .get(*tail)
                    .is_some_and(|t| t.kind == TailKind::Rw)
                {
                    return Err(c.invalid(
                        &at,
                        key,
                        "a key the [sweep] does not set (`sweep.parameter = \"rw_mass_pct\"` \
                         sets every rw tail's mass in every case)",
                    ));
                }
            }
        }
        points = points.saturating_mul(values.len());
    }
    if points > MAX_GRID_POINTS {
        return Err(c.invalid("grid", points, &format!("at most {MAX_GRID_POINTS} points")));
    }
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
    // Each key must name a number of the scene: set alone to its first value, it may make the
    // scene invalid (a value out of range is a case's error), but not name a key the scene
    // does not have, or a table.
    for (key, values) in &grid {
        let mut t = table.clone();
        let named = set_dotted(&mut t, key, values[0]).and_then(|()| {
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
        if let Err(m) = named {
            return Err(c.invalid(
                &format!("grid.\"{key}\""),
                key,
                &format!("a key of the scene that holds a number ({m})"),
            ));
        }
    }
    let keys: Vec<(&String, &Vec<f64>)> = grid.iter().collect();
    let mut out = Vec::with_capacity(points);
    for p in 0..points {
        // Mixed radix, the first key slowest.
        let mut rest = p;
        let mut values = vec![(String::new(), 0.0); keys.len()];
        for (k, (key, vals)) in keys.iter().enumerate().rev() {
            values[k] = ((*key).clone(), vals[rest % vals.len()]);
            rest /= vals.len();
        }
        let mut t = table.clone();
        let scene = values
            .iter()
            .try_for_each(|(key, v)| set_dotted(&mut t, key, *v))
            .and_then(|()| {
                let text = toml::to_string(&t).map_err(|e| e.to_string())?;
                parse(file, &text).map_err(|e| e.to_string())
            });
        out.push(GridPoint { values, scene });
    }
    Ok(out)
}

/// Sets `key` (dotted) to `value` in a TOML table, creating tables on the way. An integer key
/// (`tails.t.inducer_count`) gets an integer when the value is whole.
fn set_dotted(table: &mut toml::Table, key: &str, value: f64) -> Result<(), String> {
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

/// Reads and parses a scene file.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = read_text(path)?;
    parse(path, &text)
}

/// Parses scene text; `file` names it in errors.
pub fn parse(file: &Path, text: &str) -> Result<Scene, SceneError> {
    let parse_err = |key: String, span: Option<std::ops::Range<usize>>, message: &str| {
        let offset = span.map(|s| s.start).unwrap_or(0).min(text.len());
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before
            .rsplit('\n')
            .next()
            .map(|l| l.chars().count())
            .unwrap_or(0)
            + 1;
        SceneError::Parse {
            file: file.to_path_buf(),
            key,
            line,
            column,
            message: message.replace('\n', " ").trim().to_string(),
        }
    };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let key = e
            .span()
            .and_then(|span| key_at(text, span.start))
            .unwrap_or_else(|| "(top level)".into());
        parse_err(key, e.span(), e.message())
    })?;
    let content: SceneFile = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." {
            "(top level)".to_string()
        } else {
            key
        };
        let inner = e.into_inner();
        parse_err(key, inner.span(), inner.message())
    })?;
    Ok(Scene {
        file: file.to_path_buf(),
        content,
    })
}

/// The dotted key whose line starts at `offset` (`run.dt_s` for `dt_s = …` under `[run]`), for
/// a syntax error there (a duplicate key); `None` when the line is not a `key = value`.
fn key_at(text: &str, offset: usize) -> Option<String> {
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

/// Value checks that name the scene key.
struct Checker<'a> {
    file: &'a Path,
}

impl Checker<'_> {
    /// A step `dt` (key `key`) that records at most [`aerotail::blowup::MAX_RECORDED_STEPS`]
    /// samples over `duration_s`: refused here, before a run allocates anything.
    fn recorded_steps(&self, key: &str, dt: f64, duration_s: f64) -> Result<f64, SceneError> {
        let max = aerotail::blowup::MAX_RECORDED_STEPS as f64;
        if duration_s / dt > max {
            let expected = format!(
                "at most {max:.0e} recorded steps: run.duration_s / {key} = {:.3e} (each step \
                 is 80 bytes in memory and about 220 bytes of planar.csv, 360 of rapier.csv)",
                duration_s / dt
            );
            return Err(self.invalid(key, dt, &expected));
        }
        if duration_s / dt < 0.5 {
            let expected = format!(
                "at least one step: a duration at least half {key} = {} s",
                aerotail::files::short(dt)
            );
            return Err(self.invalid("run.duration_s", duration_s, &expected));
        }
        Ok(dt)
    }

    /// A planar step `dt` (key `key`) that the integrator resolves: the balance problem's
    /// fastest rate is the pendulum's `√(G/Jb)` or the closed loop's (`s² + Kd s + Kp`: at most
    /// `√Kp` or `Kd`), and `dt` times it must stay within 1 (RK4 is stable to about 2.8; a
    /// larger step gives a trajectory that is not the model's, with no blow-up to see).
    fn resolvable_step(
        &self,
        key: &str,
        dt: f64,
        model: &PlanarModel,
        gains: Option<PdGains>,
    ) -> Result<(), SceneError> {
        let m = ControlModel::of(model.params());
        let pendulum = (m.gravity_coefficient_nm / m.body_inertia_kg_m2)
            .abs()
            .sqrt();
        let (kp, kd) = gains.map_or((0.0, 0.0), |g| (g.kp.sqrt(), g.kd));
        let rate = pendulum.max(kp).max(kd);
        if rate.is_finite() && dt * rate > 1.0 {
            let expected = format!(
                "a step the integrator resolves: {key} × max(√(G/Jb), √kp, kd) ≤ 1, here \
                 at most {} s (√(G/Jb) = {}/s, √kp = {}/s, kd = {}/s)",
                aerotail::files::short(1.0 / rate),
                aerotail::files::short(pendulum),
                aerotail::files::short(kp),
                aerotail::files::short(kd)
            );
            return Err(self.invalid(key, dt, &expected));
        }
        Ok(())
    }

    fn invalid(&self, key: &str, value: impl ToString, expected: &str) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            value: crate::files::shown(value.to_string()),
            expected: expected.to_string(),
        }
    }

    fn num(
        &self,
        key: &str,
        v: Option<f64>,
        default: f64,
        min: f64,
        strict: bool,
    ) -> Result<f64, SceneError> {
        let x = v.unwrap_or(default);
        let ok = x.is_finite() && if strict { x > min } else { x >= min };
        if ok {
            Ok(x)
        } else {
            let expected = format!("a finite number {} {min}", if strict { ">" } else { ">=" });
            Err(self.invalid(key, x, &expected))
        }
    }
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

    /// Resolves the scene into cases: for each sweep value (or once), each tail in name order.
    pub fn cases(&self, set_override: Option<ParamSet>) -> Result<Vec<Case>, SceneError> {
        let c = Checker { file: &self.file };
        let s = &self.content;
        let set = self.param_set(set_override);
        if s.tails.is_empty() {
            return Err(c.invalid("tails", "{}", "at least one [tails.NAME] table"));
        }
        let values: Vec<Option<f64>> = match &s.sweep {
            Some(sw) if sw.values.is_empty() => {
                return Err(c.invalid("sweep.values", "[]", "at least one value"))
            }
            Some(sw) => {
                for (i, v) in sw.values.iter().enumerate() {
                    if !v.is_finite() || *v < 0.0 {
                        return Err(c.invalid(
                            &format!("sweep.values[{i}]"),
                            v,
                            "a finite number >= 0",
                        ));
                    }
                }
                sw.values.iter().map(|&v| Some(v)).collect()
            }
            None => vec![None],
        };
        let mut out = Vec::new();
        for value in values {
            for (name, tail) in &s.tails {
                out.push(self.case(&c, set, name, tail, value)?);
            }
        }
        Ok(out)
    }

    /// A loader's or generator's error about the robot `key` names or builds: its own message,
    /// not wrapped in "expected".
    fn robot_error(&self, key: &str, e: impl ToString) -> SceneError {
        SceneError::Robot {
            file: self.file.clone(),
            key: key.to_string(),
            message: e.to_string(),
        }
    }

    /// The planar model's refusal of a case's parameters, on the scene key they came from: a
    /// tail's parameter on `tails.NAME.…`, a robot's on `robot.…` (on `tails.NAME.urdf` when
    /// the robot comes from a file); the body inertia (all masses zero) on
    /// `robot.body_mass_kg`.
    fn model_error(
        &self,
        name: &str,
        from_urdf: bool,
        e: aerotail::planar::PlanarError,
    ) -> SceneError {
        use aerotail::planar::PlanarError;
        let key = match &e {
            _ if from_urdf => format!("tails.{name}.urdf"),
            PlanarError::Invalid { field, .. } => match field.split_once('.') {
                Some(("tail", k)) => format!("tails.{name}.{k}"),
                Some(("robot", k)) => format!("robot.{k}"),
                _ if field.starts_with("body inertia") => "robot.body_mass_kg".into(),
                _ => format!("tails.{name}"),
            },
            PlanarError::Inconsistent(_) => format!("tails.{name}"),
        };
        self.robot_error(&key, e)
    }

    /// The scene's air.
    fn air(&self, c: &Checker) -> Result<Air, SceneError> {
        Ok(Air {
            density_kg_m3: c.num(
                "air.density_kg_m3",
                self.content.air.density_kg_m3,
                aerotail::aero::AIR_DENSITY_SEA_LEVEL,
                0.0,
                false,
            )?,
        })
    }

    /// The URDF file of a tail with a `urdf` key (`path`): its text and resolved path. The
    /// tail's geometry keys and `[robot]` must not be given (the file has them).
    fn urdf_file(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        path: &str,
    ) -> Result<(String, String), SceneError> {
        let s = &self.content;
        let key = |k: &str| format!("tails.{name}.{k}");
        let given = [
            ("mass_kg", t.mass_kg.is_some()),
            ("mass_ratio_to_body", t.mass_ratio_to_body.is_some()),
            ("half_length_m", t.half_length_m.is_some()),
            ("rotor_mass_kg", t.rotor_mass_kg.is_some()),
            ("rotor_inertia_kg_m2", t.rotor_inertia_kg_m2.is_some()),
            ("inducer_area_m2", t.inducer_area_m2.is_some()),
            ("inducer_count", t.inducer_count.is_some()),
            ("cd_front", t.cd_front.is_some()),
            ("cd_back", t.cd_back.is_some()),
            ("inducer_span_m", t.inducer_span_m.is_some()),
        ];
        if let Some((k, _)) = given.iter().find(|(_, g)| *g) {
            return Err(c.invalid(&key(k), "set", "nothing: the tail comes from the URDF file"));
        }
        let r = &s.robot;
        if r.leg_mass_kg.is_some() || r.leg_half_length_m.is_some() || r.body_mass_kg.is_some() {
            return Err(c.invalid(
                "robot",
                "set",
                "no [robot] keys: the robot comes from the URDF file",
            ));
        }
        if matches!(
            s.sweep.as_ref().map(|w| w.parameter),
            Some(SweepParameter::BodyMassKg | SweepParameter::RwMassPct)
        ) {
            return Err(c.invalid(
                "sweep.parameter",
                "a mass",
                "correction_deg with a URDF file (generate the robot to sweep masses)",
            ));
        }
        let base = self.file.parent().unwrap_or(Path::new("."));
        let resolved = [base.join(path), PathBuf::from(path)]
            .into_iter()
            .find(|p| p.exists());
        let Some(resolved) = resolved else {
            return Err(c.invalid(
                &key("urdf"),
                path,
                "an existing URDF file (relative to the scene or the working directory)",
            ));
        };
        let xml = aerotail::files::read_text_bounded(&resolved, aerotail::files::MAX_URDF_BYTES)
            .map_err(|e| c.invalid(&key("urdf"), resolved.display(), &e.to_string()))?;
        Ok((xml, resolved.display().to_string()))
    }

    /// `[controller]`'s PD gains, the set's where not given.
    fn gains(&self, c: &Checker, set: ParamSet) -> Result<PdGains, SceneError> {
        let (ctl, g) = (&self.content.controller, set.gains());
        Ok(PdGains {
            kp: c.num("controller.kp", ctl.kp, g.kp, 0.0, false)?,
            kd: c.num("controller.kd", ctl.kd, g.kd, 0.0, false)?,
        })
    }

    /// `[controller]`'s motor limits (none where not given).
    fn motor_limits(&self, c: &Checker) -> Result<MotorLimits, SceneError> {
        let ctl = &self.content.controller;
        let limit = |key: &str, v: Option<f64>| v.map(|v| c.num(key, Some(v), 0.0, 0.0, true));
        Ok(MotorLimits {
            max_torque_nm: limit("controller.max_torque_nm", ctl.max_torque_nm).transpose()?,
            max_speed_rad_s: limit("controller.max_speed_rad_s", ctl.max_speed_rad_s)
                .transpose()?,
        })
    }

    /// The generator's robot (`aerotail urdf`) for a tail given by its keys: the one-tail
    /// monopod (`tails` 1) or the two-tail robot (2, its roll tail `roll_tail_height_m` up),
    /// its URDF text and a label. A rotor, other than two inducers and a gravity other than
    /// rapier's are refused; a massless leg gets the generator's 1 g (urdf/README.md: a
    /// massless leg is not simulable in 3D).
    #[allow(clippy::too_many_arguments)]
    fn generated_urdf(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        tails: usize,
        roll_tail_height_m: Option<f64>,
    ) -> Result<(String, String), SceneError> {
        let key = |k: &str| format!("tails.{name}.{k}");
        let mut p = self.scene_params(c, set, name, t, value)?;
        if p.tail.rotor_mass_kg != 0.0 || p.tail.rotor_inertia_kg_m2 != 0.0 {
            return Err(c.invalid(
                &key("rotor_mass_kg"),
                "set",
                "no rotor in a generated 3D robot (not in the URDF generator)",
            ));
        }
        if t.inducer_count.is_some_and(|n| n != 2) {
            return Err(c.invalid(
                &key("inducer_count"),
                t.inducer_count.unwrap_or(2),
                "2 inducers in a generated 3D robot",
            ));
        }
        if p.gravity_m_s2 != urdf::GRAVITY_M_S2 {
            return Err(c.invalid(
                "robot.gravity_m_s2",
                p.gravity_m_s2,
                "9.81 with a 3D robot (rapier's gravity)",
            ));
        }
        if p.leg_mass_kg == 0.0 {
            p.leg_mass_kg = aerotail::reference::LEG_MASS_KG;
        }
        let spec = MonopodSpec {
            tail: if t.kind == TailKind::Rw {
                MonopodTail::Rw
            } else {
                MonopodTail::Aerotail
            },
            tail_mass_kg: (t.kind != TailKind::Aerotail).then_some(p.tail.mass_kg),
            body_mass_kg: p.body_mass_kg,
            leg_length_m: 2.0 * p.leg_half_length_m,
            leg_mass_kg: p.leg_mass_kg,
            tail_half_length_m: p.tail.half_length_m,
            inducer_area_m2: t
                .inducer_area_m2
                .unwrap_or(aerotail::reference::INDUCER.area_m2),
            cd_front: t.cd_front.unwrap_or(2.0),
            cd_back: t.cd_back.unwrap_or(2.0),
            inducer_span_m: t.inducer_span_m,
            tails,
            roll_tail_height_m,
            ..MonopodSpec::default()
        };
        let xml = spec
            .to_urdf_string()
            .map_err(|e| self.robot_error(&format!("tails.{name}"), e))?;
        Ok((
            xml,
            format!("{} (tail `{name}`, generated)", self.file.display()),
        ))
    }

    /// The planar twin of a 3D robot, and the robot: from the tail's `urdf` file, or generated
    /// by the monopod generator from the scene's keys.
    fn urdf_params(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<(RobotParams, (String, String)), SceneError> {
        let s = &self.content;
        let key = |k: &str| format!("tails.{name}.{k}");
        let air = self.air(c)?;
        let (xml, file) = match &t.urdf {
            Some(path) => self.urdf_file(c, name, t, path)?,
            None => self.generated_urdf(c, set, name, t, value, 1, None)?,
        };
        let doc =
            UrdfDocument::parse(&xml, &file).map_err(|e| self.robot_error(&key("urdf"), e))?;
        let derived =
            urdf::planar_from_urdf(&doc, air).map_err(|e| self.robot_error(&key("urdf"), e))?;
        let mut params = derived.params;
        if let Some(g) = s.robot.gravity_m_s2 {
            if g != params.gravity_m_s2 {
                return Err(c.invalid(
                    "robot.gravity_m_s2",
                    g,
                    "9.81 with a 3D robot (rapier's gravity)",
                ));
            }
        }
        match (t.kind, params.tail.drag.is_zero()) {
            (TailKind::Rw, false) => {
                return Err(c.invalid(
                    &key("kind"),
                    "rw",
                    "mass-drag or aerotail: the URDF's tail has inducers",
                ))
            }
            (TailKind::MassDrag | TailKind::Aerotail, true) => {
                return Err(c.invalid(
                    &key("kind"),
                    t.kind.name(),
                    "rw: the URDF's tail has no inducers",
                ))
            }
            _ => {}
        }
        params.tail.kind = t.kind;
        if t.kind == TailKind::Aerotail {
            // The planar twin is the massless ideal of the same geometry.
            params.tail.mass_kg = 0.0;
            params.tail.rotor_inertia_kg_m2 = 0.0;
        }
        Ok((params, (xml, file)))
    }

    /// The stand-alone tail in 3D: the case's tail on an axle fixed to the world.
    fn standalone_3d(
        &self,
        c: &Checker,
        name: &str,
        t: &TailSection,
        tail: &TailParams,
        drive: &Drive,
        duration_s: f64,
    ) -> Result<StandaloneScene, SceneError> {
        let Drive::Constant(torque_nm) = *drive else {
            return Err(c.invalid(
                "controller.kind",
                "computed-torque",
                "constant-torque for a stand-alone tail",
            ));
        };
        let key = |k: &str| format!("tails.{name}.{k}");
        if t.kind == TailKind::Aerotail {
            return Err(c.invalid(
                &key("kind"),
                "aerotail",
                "rw or mass-drag: a 3D tail needs mass",
            ));
        }
        if t.inducer_span_m.is_some() || t.inducer_count.is_some_and(|n| n != 2) {
            return Err(c.invalid(
                &key("inducer_count"),
                "set",
                "two lumped inducers for the 3D stand-alone tail",
            ));
        }
        let r = self.content.rapier.as_ref().cloned().unwrap_or_default();
        let inducers = (t.kind == TailKind::MassDrag).then(|| standalone3d::InducersSection {
            area_m2: t
                .inducer_area_m2
                .unwrap_or(aerotail::reference::INDUCER.area_m2),
            cd_front: t.cd_front.unwrap_or(2.0),
            cd_back: t.cd_back.unwrap_or(2.0),
        });
        let scene = StandaloneScene {
            tail: standalone3d::TailSection {
                mass_kg: tail.mass_kg,
                half_length_m: tail.half_length_m,
                rotor_inertia_kg_m2: tail.rotor_inertia_kg_m2,
            },
            motor: standalone3d::MotorSection { torque_nm },
            inducers,
            run: standalone3d::RunSection {
                dt_s: c.recorded_steps(
                    "rapier.dt_s",
                    c.num("rapier.dt_s", r.dt_s, 1e-3, 0.0, true)?,
                    duration_s,
                )?,
                duration_s,
                density_kg_m3: self.air(c)?.density_kg_m3,
            },
        };
        scene
            .validate(&self.file.display().to_string())
            .map_err(|e| self.robot_error(&format!("tails.{name}"), e))?;
        Ok(scene)
    }

    /// A case of a `[two_axis]` scene: the two-tail robot (the tail's `urdf`, or generated from
    /// the tail's and `[robot]`'s keys), its options, and the planar twin of the axis the start
    /// tilts most about as the case's planar model.
    fn two_axis_case(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
        two: &TwoAxisSection,
    ) -> Result<Case, SceneError> {
        let s = &self.content;
        let run = &s.run;
        let key = |k: &str| format!("tails.{name}.{k}");
        if s.rapier.is_some() {
            return Err(c.invalid(
                "rapier",
                "set",
                "either [rapier] (the one-tail monopod) or [two_axis] (the two-tail robot), not both",
            ));
        }
        if run.mode == Some(RunMode::Standalone) {
            return Err(c.invalid("run.mode", "standalone", "balance with [two_axis]"));
        }
        if let Some(v) = run.correction_deg {
            return Err(c.invalid(
                "run.correction_deg",
                v,
                "nothing with [two_axis]: two_axis.tilt_deg is the starting tilt",
            ));
        }
        match (s.sweep.as_ref().map(|w| w.parameter), &t.urdf) {
            (None, _) | (Some(SweepParameter::BodyMassKg), None) => {}
            (Some(p), _) => {
                return Err(c.invalid(
                    "sweep.parameter",
                    p.name(),
                    "body_mass_kg (of a generated robot) with [two_axis]; sweep the tilt and \
                     azimuth with a [grid] on two_axis.tilt_deg and two_axis.azimuth_deg",
                ))
            }
        }
        if t.kind == TailKind::Rw {
            return Err(c.invalid(
                &key("kind"),
                "rw",
                "mass-drag or aerotail: the two-tail robot's tails have inducers",
            ));
        }
        if s.controller.kind == Some(ControllerKind::ConstantTorque) {
            return Err(c.invalid(
                "controller.kind",
                "constant-torque",
                "computed-torque for the two-axis robot",
            ));
        }
        let (xml, file) = match &t.urdf {
            Some(path) => {
                if let Some(h) = two.roll_tail_height_m {
                    return Err(c.invalid(
                        "two_axis.roll_tail_height_m",
                        h,
                        "nothing: the tail comes from the URDF file",
                    ));
                }
                self.urdf_file(c, name, t, path)?
            }
            None => {
                let height = two
                    .roll_tail_height_m
                    .map(|h| c.num("two_axis.roll_tail_height_m", Some(h), 0.0, 0.0, true))
                    .transpose()?;
                self.generated_urdf(c, set, name, t, value, 2, height)?
            }
        };
        let gains = self.gains(c, set)?;
        let limits = self.motor_limits(c)?;
        let duration_s = c.num("run.duration_s", Some(run.duration_s), 0.0, 0.0, true)?;
        let dt_s = c.num("run.dt_s", Some(run.dt_s), 0.0, 0.0, true)?;
        c.recorded_steps("run.dt_s", dt_s, duration_s)?;
        let tilt_deg = c.num("two_axis.tilt_deg", two.tilt_deg, 30.0, 0.0, false)?;
        if tilt_deg >= 90.0 {
            return Err(c.invalid("two_axis.tilt_deg", tilt_deg, "a tilt in [0, 90) degrees"));
        }
        let azimuth_deg = two.azimuth_deg.unwrap_or(0.0);
        if !azimuth_deg.is_finite() {
            return Err(c.invalid(
                "two_axis.azimuth_deg",
                azimuth_deg,
                "a finite angle, degrees",
            ));
        }
        let defaults = TwoAxisOptions::default();
        let three_d_dt = c.num("two_axis.dt_s", two.dt_s, defaults.dt_s, 0.0, true)?;
        if three_d_dt > 0.1 {
            return Err(c.invalid("two_axis.dt_s", three_d_dt, "a time step in (0, 0.1] s"));
        }
        let solver_iterations = two.solver_iterations.unwrap_or(defaults.solver_iterations);
        if !(1..=aerotail::robots::monopod::MAX_SOLVER_ITERATIONS).contains(&solver_iterations) {
            return Err(c.invalid(
                "two_axis.solver_iterations",
                solver_iterations,
                &format!(
                    "1 to {} sub-steps",
                    aerotail::robots::monopod::MAX_SOLVER_ITERATIONS
                ),
            ));
        }
        let mut pushes = Vec::with_capacity(two.pushes.len());
        for (k, p) in two.pushes.iter().enumerate() {
            let at = format!("two_axis.pushes[{k}]");
            let time_s = c.num(&format!("{at}.time_s"), Some(p.time_s), 0.0, 0.0, false)?;
            if let Some(x) = p.impulse_n_s.iter().find(|x| !x.is_finite()) {
                return Err(c.invalid(&format!("{at}.impulse_n_s"), x, "a finite impulse, N s"));
            }
            pushes.push(Push3 {
                time_s,
                impulse_n_s: p.impulse_n_s,
            });
        }
        pushes.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let gust = match two.gust {
            None => None,
            Some(g) => {
                if !g.start_s.is_finite() {
                    return Err(c.invalid("two_axis.gust.start_s", g.start_s, "a finite time, s"));
                }
                let duration_s = c.num(
                    "two_axis.gust.duration_s",
                    Some(g.duration_s),
                    0.0,
                    0.0,
                    true,
                )?;
                if let Some(x) = g.peak_m_s.iter().find(|x| !x.is_finite()) {
                    return Err(c.invalid("two_axis.gust.peak_m_s", x, "a finite wind, m/s"));
                }
                Some(Gust {
                    start_s: g.start_s,
                    duration_s,
                    peak_m_s: g.peak_m_s,
                })
            }
        };
        let options = TwoAxisOptions {
            tilt_deg,
            azimuth_deg,
            dt_s: c.recorded_steps("two_axis.dt_s", three_d_dt, duration_s)?,
            solver_iterations,
            friction: c.num(
                "two_axis.friction",
                two.friction,
                defaults.friction,
                0.0,
                false,
            )?,
            gains,
            limits,
            compensation: two.compensation.unwrap_or_default().compensation(),
            air: self.air(c)?,
            gust,
            pushes,
            fall_tilt_deg: two
                .fall_tilt_deg
                .map(|v| c.num("two_axis.fall_tilt_deg", Some(v), 0.0, 0.0, true))
                .transpose()?,
            ..defaults
        };
        let robot_key = if t.urdf.is_some() {
            key("urdf")
        } else {
            format!("tails.{name}")
        };
        let robot_error = |e: aerotail::robots::monopod::MonopodError| SceneError::Robot {
            file: self.file.clone(),
            key: robot_key.clone(),
            message: e.to_string(),
        };
        // The robot is loaded once here: its loader's errors are the scene's, before a run,
        // and the planar twin needs its true J, G, It and drag.
        let sim = TwoAxisSim::from_urdf_str(&xml, &file, options.clone()).map_err(robot_error)?;
        let twin_axis = TwoAxisRun::twin_axis(azimuth_deg);
        let params = sim.planar_twin(twin_axis, t.kind).map_err(robot_error)?;
        let model = PlanarModel::new(params).map_err(|e| self.model_error(name, true, e))?;
        c.resolvable_step("run.dt_s", dt_s, &model, Some(gains))?;
        let mut b = BalanceController::new(gains, ControlModel::of(model.params()));
        b.limits = limits;
        Ok(Case {
            tail_name: name.to_string(),
            tail_kind: t.kind,
            sweep_value: value,
            model,
            drive: Drive::Balance(b),
            initial: PlanarState::at_rest(
                std::f64::consts::PI + TwoAxisRun::twin_sign(azimuth_deg) * tilt_deg.to_radians(),
            ),
            duration_s,
            dt_s,
            integrator: run.integrator.unwrap_or_default(),
            rapier: Some(RapierSetup::TwoAxis(TwoAxisCase {
                urdf_xml: xml,
                urdf_file: file,
                options,
                twin_axis,
            })),
        })
    }

    /// The monopod options of the `[rapier]` section.
    fn rapier_options(
        &self,
        c: &Checker,
        urdf: (String, String),
        drive: &Drive,
        correction_deg: f64,
        duration_s: f64,
    ) -> Result<RapierCase, SceneError> {
        let d = RapierSection::default();
        let r = self.content.rapier.as_ref().unwrap_or(&d);
        let Drive::Balance(ctl) = drive else {
            return Err(c.invalid(
                "controller.kind",
                "constant-torque",
                "computed-torque for a 3D monopod",
            ));
        };
        let defaults = MonopodOptions::default();
        let mut pushes: Vec<Push> = r
            .pushes
            .iter()
            .map(|p| Push {
                time_s: p.time_s,
                impulse_n_s: p.impulse_n_s,
            })
            .collect();
        if let Some(every) = r.push_every_s {
            let every = c.num("rapier.push_every_s", Some(every), 0.0, 0.0, true)?;
            let impulse = r.push_impulse_n_s.ok_or_else(|| {
                c.invalid(
                    "rapier.push_impulse_n_s",
                    "missing",
                    "an impulse in N s with push_every_s",
                )
            })?;
            let n = (self.content.run.duration_s / every).floor() as usize;
            if n > 100_000 {
                return Err(c.invalid(
                    "rapier.push_every_s",
                    every,
                    "at most 100000 pushes in the run",
                ));
            }
            for i in 1..=n {
                let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
                pushes.push(Push {
                    time_s: i as f64 * every,
                    impulse_n_s: sign * impulse,
                });
            }
            pushes.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        }
        Ok(RapierCase {
            urdf_xml: urdf.0,
            urdf_file: urdf.1,
            options: MonopodOptions {
                base: match r.base.unwrap_or_default() {
                    BaseSection::Pinned => BaseMode::Pinned,
                    BaseSection::Contact => BaseMode::Contact,
                },
                correction_deg,
                dt_s: c.recorded_steps(
                    "rapier.dt_s",
                    c.num("rapier.dt_s", r.dt_s, defaults.dt_s, 0.0, true)?,
                    duration_s,
                )?,
                solver_iterations: r.solver_iterations.unwrap_or(defaults.solver_iterations),
                friction: c.num("rapier.friction", r.friction, defaults.friction, 0.0, false)?,
                pillar_half_width_m: c.num(
                    "rapier.pillar_half_width_m",
                    r.pillar_half_width_m,
                    defaults.pillar_half_width_m,
                    0.0,
                    true,
                )?,
                gains: ctl.gains,
                limits: ctl.limits,
                air: defaults.air,
                pushes,
                fall_tilt_deg: match r.fall_tilt_deg {
                    None => None,
                    Some(v) => Some(c.num("rapier.fall_tilt_deg", Some(v), v, 0.0, true)?),
                },
                spin_only_airspeed: r.airspeed == Some(AirspeedSection::SpinOnly),
                ..defaults
            },
        })
    }

    /// `value` if the scene sweeps `parameter`, else `None`.
    fn swept(&self, parameter: SweepParameter, value: Option<f64>) -> Option<f64> {
        let swept = self.content.sweep.as_ref().map(|sw| sw.parameter);
        (swept == Some(parameter)).then_some(value).flatten()
    }

    /// The planar robot of a scene tail given by its keys (no URDF).
    fn scene_params(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<RobotParams, SceneError> {
        let s = &self.content;
        let sweep = |p: SweepParameter| self.swept(p, value);
        let r = &s.robot;
        let body_mass = match sweep(SweepParameter::BodyMassKg) {
            Some(v) => v,
            None => c.num("robot.body_mass_kg", r.body_mass_kg, 0.020, 0.0, false)?,
        };
        let key = |k: &str| format!("tails.{name}.{k}");
        let air = self.air(c)?;
        let half_length = c.num(&key("half_length_m"), t.half_length_m, 0.05, 0.0, true)?;
        let mass = match (t.kind, t.mass_kg, t.mass_ratio_to_body) {
            (TailKind::Aerotail, Some(m), _) if m != 0.0 => {
                return Err(c.invalid(
                    &key("mass_kg"),
                    m,
                    "no mass: the aerotail is the massless limit (use kind = \"mass-drag\")",
                ))
            }
            (_, Some(_), Some(_)) => {
                return Err(c.invalid(
                    &key("mass_ratio_to_body"),
                    "set",
                    "only one of mass_kg and mass_ratio_to_body",
                ))
            }
            (TailKind::Rw, _, _) if sweep(SweepParameter::RwMassPct).is_some() => {
                sweep(SweepParameter::RwMassPct).unwrap_or(0.0) / 100.0 * body_mass
            }
            (_, Some(m), None) => c.num(&key("mass_kg"), Some(m), 0.0, 0.0, false)?,
            (_, None, Some(ratio)) => {
                c.num(&key("mass_ratio_to_body"), Some(ratio), 0.0, 0.0, false)? * body_mass
            }
            (TailKind::Aerotail, None, None) => 0.0,
            (_, None, None) => {
                return Err(c.invalid(
                    &key("mass_kg"),
                    "missing",
                    "a tail mass (mass_kg or mass_ratio_to_body)",
                ))
            }
        };
        let drag = if t.kind == TailKind::Rw {
            if let Some(a) = t.inducer_area_m2 {
                return Err(c.invalid(
                    &key("inducer_area_m2"),
                    a,
                    "no inducers on an rw tail (use kind = \"mass-drag\")",
                ));
            }
            RotaryDrag::default()
        } else {
            let area = c.num(
                &key("inducer_area_m2"),
                t.inducer_area_m2,
                aerotail::reference::INDUCER.area_m2,
                0.0,
                true,
            )?;
            let cd = DragCoefficients {
                front: c.num(&key("cd_front"), t.cd_front, 2.0, 0.0, true)?,
                back: c.num(&key("cd_back"), t.cd_back, 2.0, 0.0, true)?,
            };
            let count = t.inducer_count.unwrap_or(2);
            if count == 0 {
                return Err(c.invalid(&key("inducer_count"), count, "at least 1 inducer"));
            }
            let (span_m, lever_m) = match t.inducer_span_m {
                None => (None, half_length),
                Some(span) => {
                    let span = c.num(&key("inducer_span_m"), Some(span), 0.0, 0.0, true)?;
                    if span > half_length {
                        return Err(c.invalid(
                            &key("inducer_span_m"),
                            span,
                            "a span no longer than half_length_m",
                        ));
                    }
                    (Some(span), half_length - 0.5 * span)
                }
            };
            let tip = TipInducer {
                inducer: Inducer {
                    area_m2: area,
                    cd,
                    span_m,
                    span_samples: 4,
                },
                lever_m,
            };
            // `count` identical faces: the coefficient of one, times the count (no list of
            // `count` copies: a count of 4e9 allocated 4e9 records and aborted).
            let one = RotaryDrag::from_inducers(&[tip], air);
            RotaryDrag {
                k_positive: one.k_positive * f64::from(count),
                k_negative: one.k_negative * f64::from(count),
            }
        };
        let tail = TailParams {
            kind: t.kind,
            mass_kg: mass,
            half_length_m: half_length,
            rotor_mass_kg: c.num(&key("rotor_mass_kg"), t.rotor_mass_kg, 0.0, 0.0, false)?,
            rotor_inertia_kg_m2: c.num(
                &key("rotor_inertia_kg_m2"),
                t.rotor_inertia_kg_m2,
                0.0,
                0.0,
                false,
            )?,
            drag,
        };
        Ok(RobotParams {
            leg_mass_kg: c.num(
                "robot.leg_mass_kg",
                r.leg_mass_kg,
                set.leg_mass_kg(),
                0.0,
                false,
            )?,
            leg_half_length_m: c.num(
                "robot.leg_half_length_m",
                r.leg_half_length_m,
                set.leg_half_length_m(),
                0.0,
                true,
            )?,
            body_mass_kg: body_mass,
            gravity_m_s2: c.num("robot.gravity_m_s2", r.gravity_m_s2, 9.81, 0.0, false)?,
            // The paper's body is a point mass.
            body_pitch_inertia_kg_m2: 0.0,
            tail,
            equations: r.equations.unwrap_or(set.equations()),
        })
    }

    fn case(
        &self,
        c: &Checker,
        set: ParamSet,
        name: &str,
        t: &TailSection,
        value: Option<f64>,
    ) -> Result<Case, SceneError> {
        let s = &self.content;
        if let Some(two) = &s.two_axis {
            return self.two_axis_case(c, set, name, t, value, two);
        }
        let run = &s.run;
        let mode = run.mode.unwrap_or_default();
        let standalone_3d = mode == RunMode::Standalone && s.rapier.is_some();
        let (params, robot3d) = if (t.urdf.is_some() || s.rapier.is_some()) && !standalone_3d {
            if mode == RunMode::Standalone {
                return Err(c.invalid(
                    &format!("tails.{name}.urdf"),
                    "set",
                    "no urdf in standalone mode (the tail alone is built from its keys)",
                ));
            }
            let (params, urdf) = self.urdf_params(c, set, name, t, value)?;
            (params, Some(urdf))
        } else {
            (self.scene_params(c, set, name, t, value)?, None)
        };
        let tail = params.tail;
        let sweep = |p: SweepParameter| self.swept(p, value);
        let model = match mode {
            RunMode::Balance => PlanarModel::new(params),
            RunMode::Standalone => PlanarModel::standalone(tail),
        }
        .map_err(|e| self.model_error(name, robot3d.is_some() && t.urdf.is_some(), e))?;
        let ctl = &s.controller;
        let limits = self.motor_limits(c)?;
        let drive = match ctl.kind.unwrap_or_default() {
            ControllerKind::ComputedTorque => {
                if mode == RunMode::Standalone {
                    return Err(c.invalid(
                        "controller.kind",
                        "computed-torque",
                        "constant-torque in standalone mode (there is no body to balance)",
                    ));
                }
                let gains = self.gains(c, set)?;
                let mut b = BalanceController::new(gains, ControlModel::of(model.params()));
                b.limits = limits;
                Drive::Balance(b)
            }
            ControllerKind::ConstantTorque => {
                let torque = ctl.torque_nm.ok_or_else(|| {
                    c.invalid(
                        "controller.torque_nm",
                        "missing",
                        "a torque in N m for constant-torque",
                    )
                })?;
                if !torque.is_finite() {
                    return Err(c.invalid(
                        "controller.torque_nm",
                        torque,
                        "a finite torque in N m",
                    ));
                }
                Drive::Constant(torque)
            }
        };
        let correction = match sweep(SweepParameter::CorrectionDeg) {
            Some(v) => v,
            None => c.num("run.correction_deg", run.correction_deg, 90.0, 0.0, false)?,
        };
        if correction > 360.0 {
            return Err(c.invalid(
                "run.correction_deg",
                correction,
                "a correction angle between 0 and 360 degrees",
            ));
        }
        let duration_s = c.num("run.duration_s", Some(run.duration_s), 0.0, 0.0, true)?;
        let dt_s = c.num("run.dt_s", Some(run.dt_s), 0.0, 0.0, true)?;
        c.recorded_steps("run.dt_s", dt_s, duration_s)?;
        if mode == RunMode::Balance {
            let gains = match drive {
                Drive::Balance(b) => Some(b.gains),
                Drive::Constant(_) => None,
            };
            c.resolvable_step("run.dt_s", dt_s, &model, gains)?;
        }
        let initial = match mode {
            RunMode::Balance => {
                PlanarState::at_rest(std::f64::consts::PI - correction.to_radians())
            }
            RunMode::Standalone => PlanarState::default(),
        };
        let rapier = match robot3d {
            Some(urdf) => Some(RapierSetup::Monopod(
                self.rapier_options(c, urdf, &drive, correction, duration_s)?,
            )),
            None if standalone_3d => Some(RapierSetup::Standalone(
                self.standalone_3d(c, name, t, &tail, &drive, duration_s)?,
            )),
            None => None,
        };
        Ok(Case {
            tail_name: name.to_string(),
            tail_kind: t.kind,
            sweep_value: value,
            model,
            drive,
            initial,
            duration_s,
            dt_s,
            integrator: run.integrator.unwrap_or_default(),
            rapier,
        })
    }
}

#[cfg(test)]
mod tests;
