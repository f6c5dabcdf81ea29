//! `aerotail urdf`: the command-line options of the generator, and its entry point.

use std::path::PathBuf;

use aerotail::reference as r;
use aerotail::urdf::{MonopodSpec, MonopodTail, UrdfError};
use clap::builder::{PossibleValuesParser, TypedValueParser};

/// `--tail-kind`: the generator's tail names, with clap's list of possible values.
fn tail_kind() -> impl TypedValueParser<Value = MonopodTail> {
    PossibleValuesParser::new([MonopodTail::Rw.name(), MonopodTail::Aerotail.name()]).map(|s| {
        if s == MonopodTail::Rw.name() {
            MonopodTail::Rw
        } else {
            MonopodTail::Aerotail
        }
    })
}

/// Options of `aerotail urdf` (flatten into the binary's subcommand). Defaults: the reference robot.
#[derive(Clone, Debug, PartialEq, clap::Args)]
// `--tail-mass -0.01` is a (refused) value, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct UrdfArgs {
    /// Tail: `rw` (reaction wheel rod) or `aerotail` (light rod with two drag inducers).
    #[arg(long, value_parser = tail_kind(), default_value = "rw")]
    pub tail_kind: MonopodTail,
    /// Tail rod mass m2, kg [default: 0.010 for rw, 0.001 for aerotail].
    #[arg(long, allow_hyphen_values = true)]
    pub tail_mass: Option<f64>,
    /// The tail's moment about its axle, kg m^2, when it is not the rod's m2 l2^2/3 (a designed
    /// tail's plates and motor rotor; at least the rod's) [default: the rod's].
    #[arg(long, allow_hyphen_values = true)]
    pub tail_inertia: Option<f64>,
    /// Body mass m3, kg.
    #[arg(long, allow_hyphen_values = true, default_value_t = r::BODY_MASS_KG)]
    pub body_mass: f64,
    /// Body radius, m: a solid sphere (2/5 m3 r^2 about every axis); 0 is the paper's point mass.
    #[arg(long, allow_hyphen_values = true, default_value_t = r::BODY_RADIUS_M)]
    pub body_radius: f64,
    /// Leg length 2 l1 (foot to body), m.
    #[arg(long, allow_hyphen_values = true, default_value_t = r::LEG_LENGTH_M)]
    pub leg_length: f64,
    /// Leg mass m1, kg (the paper's leg is massless; see urdf/README.md).
    #[arg(long, allow_hyphen_values = true, default_value_t = r::LEG_MASS_KG)]
    pub leg_mass: f64,
    /// Tail half length l2 (axle to tip), m.
    #[arg(long, allow_hyphen_values = true, default_value_t = r::TAIL_HALF_LENGTH_M)]
    pub tail_half_length: f64,
    /// Area of each of the two inducers, m^2 (aerotail only) [default: 5e-4].
    #[arg(long, allow_hyphen_values = true)]
    pub inducer_area: Option<f64>,
    /// Drag coefficient with the face's +z side leading (tail turning about +y; aerotail only)
    /// [default: 2].
    #[arg(long, allow_hyphen_values = true)]
    pub cd_front: Option<f64>,
    /// Drag coefficient with the -z side leading (aerotail only) [default: 2].
    #[arg(long, allow_hyphen_values = true)]
    pub cd_back: Option<f64>,
    /// Inducer span along the tail for strip integration, m (aerotail only) [default: lumped
    /// at the tip].
    #[arg(long, allow_hyphen_values = true)]
    pub inducer_span: Option<f64>,
    /// Gauss-Legendre strips when a span is given (1..=8) [default: 4].
    #[arg(long)]
    pub inducer_span_samples: Option<usize>,
    /// Tails: 1 (pitch, knife-edge foot) or 2 (pitch about y and roll about x, spherical foot).
    #[arg(long, default_value_t = 1)]
    pub tails: usize,
    /// Foot radius, m: the knife edge's (1 tail) or the ball's (2 tails).
    #[arg(long, allow_hyphen_values = true, default_value_t = r::FOOT_RADIUS_M)]
    pub foot_radius: f64,
    /// Two tails: the roll tail's axle above the body, m [default: 2 l2 + 1 cm].
    #[arg(long, allow_hyphen_values = true)]
    pub roll_tail_height: Option<f64>,
    /// Write the URDF to this file instead of standard output.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

impl Default for UrdfArgs {
    fn default() -> Self {
        let s = MonopodSpec::reference(MonopodTail::Rw);
        Self {
            tail_kind: s.tail,
            tail_mass: s.tail_mass_kg,
            tail_inertia: s.tail_inertia_kg_m2,
            body_mass: s.body_mass_kg,
            body_radius: s.body_radius_m,
            leg_length: s.leg_length_m,
            leg_mass: s.leg_mass_kg,
            tail_half_length: s.tail_half_length_m,
            inducer_area: None,
            cd_front: None,
            cd_back: None,
            inducer_span: s.inducer_span_m,
            inducer_span_samples: None,
            tails: s.tails,
            foot_radius: s.foot_radius_m,
            roll_tail_height: s.roll_tail_height_m,
            output: None,
        }
    }
}

impl UrdfArgs {
    /// The generator parameters these options describe (foot width and rod radii at defaults).
    pub fn spec(&self) -> MonopodSpec {
        let d = MonopodSpec::reference(self.tail_kind);
        MonopodSpec {
            tail: self.tail_kind,
            tail_mass_kg: self.tail_mass,
            tail_inertia_kg_m2: self.tail_inertia,
            body_mass_kg: self.body_mass,
            body_radius_m: self.body_radius,
            leg_length_m: self.leg_length,
            leg_mass_kg: self.leg_mass,
            tail_half_length_m: self.tail_half_length,
            inducer_area_m2: self.inducer_area.unwrap_or(d.inducer_area_m2),
            cd_front: self.cd_front.unwrap_or(d.cd_front),
            cd_back: self.cd_back.unwrap_or(d.cd_back),
            inducer_span_m: self.inducer_span,
            inducer_span_samples: self.inducer_span_samples.unwrap_or(d.inducer_span_samples),
            tails: self.tails,
            foot_radius_m: self.foot_radius,
            roll_tail_height_m: self.roll_tail_height,
            ..d
        }
    }

    /// Refuses a flag that this variant does not use, naming it: inducer flags on a reaction
    /// wheel, strips without a span, a roll tail's height with one tail. A flag is never
    /// silently ignored.
    pub fn check_flags(&self) -> Result<(), UrdfError> {
        let unused = |option: &'static str, value: f64, expected: &'static str| {
            Err(UrdfError::Option {
                option,
                value,
                expected,
            })
        };
        if self.tail_kind == MonopodTail::Rw {
            let no_inducers = "no inducer flag with --tail-kind rw (a reaction wheel has no \
                               inducers: use --tail-kind aerotail)";
            let given = [
                ("--inducer-area", self.inducer_area),
                ("--cd-front", self.cd_front),
                ("--cd-back", self.cd_back),
                ("--inducer-span", self.inducer_span),
                (
                    "--inducer-span-samples",
                    self.inducer_span_samples.map(|n| n as f64),
                ),
            ];
            if let Some((option, Some(v))) = given.into_iter().find(|(_, v)| v.is_some()) {
                return unused(option, v, no_inducers);
            }
        }
        if let (Some(n), None) = (self.inducer_span_samples, self.inducer_span) {
            return unused(
                "--inducer-span-samples",
                n as f64,
                "no strips without --inducer-span (the inducers are lumped at the tips)",
            );
        }
        if let (Some(h), 1) = (self.roll_tail_height, self.tails) {
            return unused(
                "--roll-tail-height",
                h,
                "no roll tail height with --tails 1 (there is no roll tail: use --tails 2)",
            );
        }
        Ok(())
    }
}

/// Runs `aerotail urdf`: generates the variant, writes it to `--output` if given, and returns
/// the URDF text (the binary prints it when there is no `--output`).
pub fn run(args: &UrdfArgs) -> Result<String, UrdfError> {
    args.check_flags()?;
    let text = args.spec().to_urdf_string()?;
    if let Some(path) = &args.output {
        crate::files::write_output(path, text.as_bytes()).map_err(|source| UrdfError::Io {
            path: path.display().to_string(),
            operation: "write",
            source,
        })?;
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerotail::urdf::{load_file, LoadOptions};

    fn reference_xml(tail: MonopodTail) -> String {
        MonopodSpec::reference(tail).to_urdf_string().unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn cli_run_writes_the_variant() {
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path().to_path_buf();
        let out = dir.join("v.urdf");
        let args = UrdfArgs {
            tail_kind: MonopodTail::Aerotail,
            tail_mass: Some(0.002),
            inducer_area: Some(6e-4),
            output: Some(out.clone()),
            ..Default::default()
        };
        let text = run(&args).unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
        let p = load_file(&out, &LoadOptions::default())
            .unwrap()
            .planar(Default::default())
            .unwrap();
        assert!(rel(p.params.tail.mass_kg, 0.002) < 1e-12);
        assert_eq!(UrdfArgs::default().spec(), MonopodSpec::default());
        let bad = UrdfArgs {
            body_mass: -1.0,
            ..Default::default()
        };
        assert!(run(&bad).unwrap_err().to_string().contains("--body-mass"));
        // A flag the variant does not use is refused, naming it (it was silently ignored).
        for (bad, flag) in [
            (
                UrdfArgs {
                    inducer_area: Some(1e-3),
                    ..Default::default()
                },
                "--inducer-area",
            ),
            (
                UrdfArgs {
                    tail_kind: MonopodTail::Aerotail,
                    inducer_span_samples: Some(6),
                    ..Default::default()
                },
                "--inducer-span-samples",
            ),
            (
                UrdfArgs {
                    roll_tail_height: Some(0.2),
                    ..Default::default()
                },
                "--roll-tail-height",
            ),
        ] {
            let e = run(&bad).unwrap_err().to_string();
            assert!(e.contains(flag) && e.contains("expected no"), "{e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn urdf_args_parse_as_a_clap_subcommand_with_the_reference_defaults() {
        use clap::Parser;
        #[derive(Parser)]
        struct Cli {
            #[command(subcommand)]
            cmd: Cmd,
        }
        #[derive(clap::Subcommand)]
        enum Cmd {
            Urdf(UrdfArgs),
        }
        let Cmd::Urdf(a) = Cli::parse_from(["aerotail", "urdf"]).cmd;
        assert_eq!(a, UrdfArgs::default());
        assert_eq!(run(&a).unwrap(), reference_xml(MonopodTail::Rw));
        let Cmd::Urdf(a) = Cli::parse_from([
            "aerotail",
            "urdf",
            "--tail-kind",
            "aerotail",
            "--tail-mass",
            "0.002",
            "--inducer-span",
            "0.01",
            "--cd-back",
            "1.2",
            "-o",
            "v.urdf",
        ])
        .cmd;
        assert_eq!(a.tail_kind, MonopodTail::Aerotail);
        assert_eq!(a.spec().tail_mass(), 0.002);
        assert_eq!(a.spec().inducer_span_m, Some(0.01));
        assert_eq!(a.spec().cd_back, 1.2);
        assert_eq!(a.output.as_deref(), Some(std::path::Path::new("v.urdf")));
        assert!(Cli::try_parse_from(["aerotail", "urdf", "--tail-kind", "wing"]).is_err());
    }
}
