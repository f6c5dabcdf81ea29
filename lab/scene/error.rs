//! The scene's error, and how a loader's error lands on the key it came from.

use super::Scene;
use std::path::PathBuf;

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

impl Scene {
    /// A loader's or generator's error about the robot `key` names or builds: its own message,
    /// not wrapped in "expected".
    pub(super) fn robot_error(&self, key: &str, e: impl ToString) -> SceneError {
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
    pub(super) fn model_error(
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
}
