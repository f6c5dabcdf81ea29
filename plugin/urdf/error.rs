//! The loader's error type: every variant names the file and, where it has one, the place in it.

use std::fmt;

use crate::aero::InducerError;
use crate::planar::PlanarError;

/// A place in a URDF source: file (or a label such as `<string>`), line and column (1-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file name, or the label given for an in-memory string.
    pub file: String,
    /// Line, 1-based.
    pub line: u32,
    /// Column, 1-based.
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// Error loading, checking or generating a URDF.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The text is not well-formed XML.
    #[error("{at}: malformed XML: {message}")]
    Xml {
        /// Where the parser stopped.
        at: Location,
        /// The XML parser's message.
        message: String,
    },
    /// An attribute is missing or its value cannot be used.
    #[error("{at}: <{element}> attribute `{attribute}` = {value:?}: expected {expected}")]
    Attribute {
        /// Where the attribute (or, if missing, its element) is.
        at: Location,
        /// The element's name.
        element: String,
        /// The attribute's name.
        attribute: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A required attribute is not there.
    #[error("{at}: <{element}> attribute `{attribute}` is missing: expected {expected}")]
    MissingAttribute {
        /// Where its element is.
        at: Location,
        /// The element's name.
        element: String,
        /// The attribute's name.
        attribute: String,
        /// What was expected.
        expected: String,
    },
    /// An element is missing, misplaced or unknown.
    #[error("{at}: <{element}>: {message}")]
    Element {
        /// Where the element is (or, for a missing child, its parent).
        at: Location,
        /// The element's name.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// Two links, two joints or two inducers share a name.
    #[error("{at}: duplicate {kind} name `{name}` (first declared at line {first_line})")]
    DuplicateName {
        /// Where the second declaration is.
        at: Location,
        /// `link`, `joint` or `inducer`.
        kind: &'static str,
        /// The repeated name.
        name: String,
        /// Line of the first declaration.
        first_line: u32,
    },
    /// A joint names a link that does not exist.
    #[error("{at}: joint `{joint}` names {role} link `{link}`, which is not declared")]
    MissingLink {
        /// Where the joint's `<parent>`/`<child>` element is.
        at: Location,
        /// The joint's name.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A link that moves has no mass.
    #[error("{at}: link `{link}` moves ({why}) but has no <inertial> with a mass > 0 kg")]
    MissingInertial {
        /// Where the link is.
        at: Location,
        /// The link's name.
        link: String,
        /// Why it moves (root of the robot, or child of which joint).
        why: String,
    },
    /// An `<inertial>` no rigid body can have (not positive semi-definite, triangle inequality
    /// broken, not symmetric); [`crate::urdf::InertiaCheck::Warn`] loads it with a warning instead.
    #[error("{at}: link `{link}`: <inertial>: {reason}; expected a physically possible mass distribution (or load with InertiaCheck::Warn, `--lenient-inertia`)")]
    ImplausibleInertia {
        /// Where the `<inertial>` element is.
        at: Location,
        /// The link's name.
        link: String,
        /// What is impossible about it.
        #[source]
        reason: crate::rapier::inertia::InertiaError,
    },
    /// An inducer's parameters are out of range (for example a negative area).
    #[error("{at}: inducer `{name}` on link `{link}`: {reason}")]
    Inducer {
        /// Where the inducer element is.
        at: Location,
        /// The inducer's name.
        name: String,
        /// The link it belongs to.
        link: String,
        /// What the drag law rejected.
        #[source]
        reason: InducerError,
    },
    /// A graft the file cannot take (`aerotail graft`): the flag and what is wrong.
    #[error("{file}: {flag}: {message}")]
    Graft {
        /// The file.
        file: String,
        /// The command-line flag (or field) at fault.
        flag: &'static str,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A tail refit the document cannot take ([`crate::urdf::refit_tail`]): the tail joint and
    /// what is wrong.
    #[error("{file}: refit of tail joint `{joint}`: {message}")]
    Refit {
        /// The file.
        file: String,
        /// The tail joint named by the refit.
        joint: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// The links and joints do not form one tree (two parents, a cycle, several roots).
    #[error("{file}: kinematic tree: {message}")]
    Tree {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The links and joints do not form one tree, at the element concerned: the second joint
    /// of a link with two parents, a joint joining a link to itself, the second root link, a
    /// link on a cycle, the `<robot>` of a robot with no links.
    #[error("{at}: kinematic tree: {message}")]
    TreeAt {
        /// Where the element concerned is.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// A multibody larger than the loader builds ([`crate::urdf::MAX_MULTIBODY_DOFS`]): rapier
    /// holds a multibody in dense matrices that grow as its degrees of freedom squared (and as
    /// its links times its degrees of freedom).
    #[error(
        "{file}: the robot's multibody would have {dofs} degrees of freedom in {links} links: \
         rapier's dense matrices for it would take about {} ({} single-precision numbers: \
         12 x links x dofs + 4 x dofs^2); at most {} degrees of freedom and {} are loaded \
         (aerotail::urdf::MAX_MULTIBODY_DOFS, MAX_MULTIBODY_BYTES): split the robot or fix joints",
        crate::files::human_bytes(*bytes),
        format!("{:.2e}", (*bytes / 4) as f64),
        crate::urdf::MAX_MULTIBODY_DOFS,
        crate::files::human_bytes(crate::urdf::MAX_MULTIBODY_BYTES)
    )]
    MultibodyTooLarge {
        /// The file.
        file: String,
        /// Degrees of freedom of the multibody (joints and base).
        dofs: usize,
        /// Links (rigid bodies) of the multibody.
        links: usize,
        /// The estimated size of its dense matrices, bytes.
        bytes: u64,
    },
    /// urdf-rs rejected a file that passed this loader's own checks.
    #[error("{file}: urdf-rs: {message}")]
    UrdfRs {
        /// The file.
        file: String,
        /// urdf-rs's message.
        message: String,
    },
    /// The file cannot be read or written.
    #[error("{path}: cannot {operation}: {source}")]
    Io {
        /// The path.
        path: String,
        /// What was being done: `read`, `write`.
        operation: &'static str,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The robot does not have the planar model's structure (foot pin, rigid body, one pitch tail joint).
    #[error("{file}: not the planar monopod: {message}")]
    NotPlanar {
        /// The file.
        file: String,
        /// What does not fit.
        message: String,
    },
    /// A `<mesh>` file that cannot be found or read.
    #[error("{at}: link `{link}`: mesh `{filename}`: {message}")]
    Mesh {
        /// Where the `<collision>` is declared.
        at: Location,
        /// The link.
        link: String,
        /// The filename as written in the URDF.
        filename: String,
        /// What went wrong (the paths tried, or the reader's error).
        message: String,
    },
    /// A link's mass properties that rapier cannot take (e.g. non-finite after composition).
    #[error("{file}: link group `{group}`: {source}")]
    Inertia {
        /// The file.
        file: String,
        /// The rigid body's group (its root link).
        group: String,
        /// Why.
        source: crate::rapier::InertiaError,
    },
    /// The base (pin or ground) cannot be built for this robot.
    #[error("{file}: base: {message}")]
    Base {
        /// The file.
        file: String,
        /// What is missing.
        message: String,
    },
    /// A generator or loader option is out of range.
    #[error("invalid {option} = {}: expected {expected}", crate::files::short(*value))]
    Option {
        /// The option's name (as on the command line).
        option: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// Valid parameters whose generated robot is not: a derived mass, inertia or length
    /// overflows f64 (`--leg-length 1e300` squares to infinity), or the tensor is impossible.
    #[error("the parameters give a robot that cannot be simulated ({inner}): expected lengths and masses whose products stay finite")]
    Generated {
        /// What the generated file's own check found.
        inner: Box<UrdfError>,
    },
    /// The derived planar parameters are invalid.
    #[error("{file}: derived planar parameters: {source}")]
    Planar {
        /// The file.
        file: String,
        /// The planar model's complaint.
        #[source]
        source: PlanarError,
    },
}

impl From<crate::check::Invalid> for UrdfError {
    /// A loader option or generator parameter out of its range.
    fn from(e: crate::check::Invalid) -> Self {
        UrdfError::Option {
            option: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}
