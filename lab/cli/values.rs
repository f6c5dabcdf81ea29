//! The command line's own enums of the lab's choices, with clap's possible values and their
//! help: clap stays in this layer, and each maps onto the experiment's type ([`Engines`],
//! [`ParamSet`]), which knows nothing of clap. Their names on the command line are the
//! experiments' names in files (`planar`, `as-printed`, ...).

use clap::ValueEnum;

use crate::experiments::sweep::Engines;
use crate::scene::ParamSet;

/// `--engine`: which engines a sweep (or `aerotail run`) runs ([`Engines`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EnginesArg {
    /// The planar model only.
    Planar,
    /// rapier only (cases without a 3D robot are errors).
    Rapier,
    /// Both, and their differences (cases without a 3D robot run planar only).
    Both,
}

impl From<EnginesArg> for Engines {
    fn from(e: EnginesArg) -> Self {
        match e {
            EnginesArg::Planar => Engines::Planar,
            EnginesArg::Rapier => Engines::Rapier,
            EnginesArg::Both => Engines::Both,
        }
    }
}

/// `--set`: a parameter set ([`ParamSet`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ParamSetArg {
    /// Corrected equations, `l1` = 4.06 cm, `Kp` = 16.34 1/s², `Kd` = 3.99 1/s (default).
    Reference,
    /// The paper's printed eqs. (5), (7), (10), `l1` = 5.52 cm, `Kp` = 9.44 1/s², `Kd` = 2.98 1/s.
    AsPrinted,
}

impl From<ParamSetArg> for ParamSet {
    fn from(s: ParamSetArg) -> Self {
        match s {
            ParamSetArg::Reference => ParamSet::Reference,
            ParamSetArg::AsPrinted => ParamSet::AsPrinted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each choice's name on the command line is its experiment type's name in files (the
    /// serde names of the sweep's manifest and the parameter set's `name`).
    #[test]
    fn command_line_names_are_the_file_names() {
        for e in EnginesArg::value_variants() {
            let name = e.to_possible_value().unwrap().get_name().to_string();
            let file = serde_json::to_value(Engines::from(*e)).unwrap();
            assert_eq!(file, name.as_str(), "{e:?}");
        }
        for s in ParamSetArg::value_variants() {
            let name = s.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(ParamSet::from(*s).name(), name, "{s:?}");
            let file = serde_json::to_value(ParamSet::from(*s)).unwrap();
            assert_eq!(file, name.as_str(), "{s:?}");
        }
        assert_eq!(EnginesArg::value_variants().len(), 3);
        assert_eq!(ParamSetArg::value_variants().len(), ParamSet::ALL.len());
    }
}
