//! `aerotail graft`: one or two AeroTails on a link of any URDF (`aerotail::urdf::graft`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};

use aerotail::urdf::{graft, size_auto, AutoSize, GraftSpec, GraftTails, UrdfDocument};

/// Which tails, on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TailsArg {
    /// One tail about the link's `y` (or `--axis`).
    Pitch,
    /// One tail about the link's `x` (or `--axis`).
    Roll,
    /// A pitch tail and a roll tail above it.
    Both,
}

impl From<TailsArg> for GraftTails {
    fn from(t: TailsArg) -> Self {
        match t {
            TailsArg::Pitch => GraftTails::Pitch,
            TailsArg::Roll => GraftTails::Roll,
            TailsArg::Both => GraftTails::Both,
        }
    }
}

/// How the tail is sized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SizeArg {
    /// The inducer area that holds `--tilt-deg` with `--max-torque` at `--max-speed`
    /// (urdf/README.md has the rule).
    Auto,
}

/// The arguments of `aerotail graft` (defaults: the reference robot's tail).
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct GraftArgs {
    /// The robot's URDF.
    pub robot: PathBuf,
    /// The link the tails turn on.
    #[arg(long)]
    pub link: String,
    /// Which tails: pitch, roll or both.
    #[arg(long, value_enum, default_value = "pitch")]
    pub tails: TailsArg,
    /// A tail's axis in the link's frame, X,Y,Z (once per tail, pitch first; default the
    /// link's y for pitch, x for roll).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_axis)]
    pub axis: Vec<[f64; 3]>,
    /// Each rod's mass, kg.
    #[arg(long, allow_hyphen_values = true, default_value_t = aerotail::reference::AEROTAIL_MASS_KG)]
    pub tail_mass: f64,
    /// Each rod's half length, m.
    #[arg(long, allow_hyphen_values = true, default_value_t = aerotail::reference::TAIL_HALF_LENGTH_M)]
    pub half_length: f64,
    /// Each inducer's area, m^2.
    #[arg(long, allow_hyphen_values = true, default_value_t = aerotail::reference::INDUCER.area_m2)]
    pub inducer_area: f64,
    /// The first tail's axle along the link's z from its origin, m (the second's is 2 l + 1 cm
    /// above it).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub mast: f64,
    /// Size the inducers from the robot: `auto` (needs --tilt-deg, --max-torque, --max-speed).
    #[arg(long, value_enum)]
    pub size: Option<SizeArg>,
    /// `--size auto`: the tilt to hold, degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub tilt_deg: Option<f64>,
    /// `--size auto`: the motor's largest torque, N m.
    #[arg(long, allow_hyphen_values = true)]
    pub max_torque: Option<f64>,
    /// `--size auto`: the motor's top speed, rad/s.
    #[arg(long, allow_hyphen_values = true)]
    pub max_speed: Option<f64>,
    /// Where to write the grafted URDF (default: standard output).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// `X,Y,Z` as three finite numbers.
fn parse_axis(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("`{s}`: expected X,Y,Z (three numbers, e.g. 0,1,0)");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (x, p) in v.iter_mut().zip(parts) {
        *x = p.parse::<f64>().map_err(|_| bad())?;
        if !x.is_finite() {
            return Err(bad());
        }
    }
    Ok(v)
}

impl GraftArgs {
    /// The graft these arguments ask for.
    /// `--size auto`'s numbers, or `None` without it; a flag missing or given without it is
    /// an error naming it.
    pub fn auto_size(&self) -> Result<Option<AutoSize>> {
        let given = [
            ("--tilt-deg", self.tilt_deg),
            ("--max-torque", self.max_torque),
            ("--max-speed", self.max_speed),
        ];
        match self.size {
            None => {
                if let Some((flag, _)) = given.iter().find(|(_, v)| v.is_some()) {
                    anyhow::bail!("{flag} applies only with --size auto");
                }
                Ok(None)
            }
            Some(SizeArg::Auto) => {
                if let Some((flag, _)) = given.iter().find(|(_, v)| v.is_none()) {
                    anyhow::bail!("--size auto needs {flag}");
                }
                Ok(Some(AutoSize {
                    tilt_deg: self.tilt_deg.unwrap_or_default(),
                    max_torque_nm: self.max_torque.unwrap_or_default(),
                    max_speed_rad_s: self.max_speed.unwrap_or_default(),
                }))
            }
        }
    }

    /// The graft these arguments ask for (before `--size auto`).
    pub fn spec(&self) -> GraftSpec {
        GraftSpec {
            link: self.link.clone(),
            tails: self.tails.into(),
            axes: self.axis.iter().map(|&a| Some(a)).collect(),
            tail_mass_kg: self.tail_mass,
            half_length_m: self.half_length,
            inducer_area_m2: self.inducer_area,
            mast_m: self.mast,
            clearance_m: None,
        }
    }
}

/// Reads the robot, grafts, and writes the result to `--output` (atomically) or returns it.
/// `say` gets one line per tail added.
pub fn run(args: &GraftArgs, say: &mut dyn FnMut(&str)) -> Result<String> {
    let path: &Path = &args.robot;
    let text = crate::files::read_text_bounded(path, crate::files::MAX_URDF_BYTES)
        .with_context(|| format!("reading {}", path.display()))?;
    let doc = UrdfDocument::parse(&text, &path.display().to_string())?;
    let mut spec = args.spec();
    if let Some(auto) = args.auto_size()? {
        let (sized, n) = size_auto(&doc, &spec, auto)?;
        say(&format!(
            "sized: G = {:.5} N m, holding {:.5} N m at {}° needs K = {:.4e} N m s^2 at {} rad/s: inducers of {:.4e} m^2",
            n.gravity_coefficient_nm,
            n.holding_torque_nm,
            auto.tilt_deg,
            n.k_nm_s2,
            auto.max_speed_rad_s,
            n.inducer_area_m2
        ));
        spec = sized;
    }
    let g = graft(&doc, &spec)?;
    check_loads(&doc, path, &g.document)?;
    for t in &g.tails {
        say(&format!(
            "{} tail `{}` on `{}` (joint `{}`), axis {:?}, axle at {:?} m",
            t.role, t.link, args.link, t.joint, t.axis, t.origin_m
        ));
    }
    if let Some(out) = &args.output {
        use crate::files::Sink;
        // Mesh paths resolve from a file's folder; a stream (`-`, a FIFO, `/dev/stdout`) is
        // read as standard output is, from wherever its reader stands.
        if let Sink::File(_) = crate::files::output_sink(out).context("-o")? {
            check_meshes_resolve(&doc, path, &g.document, out)?;
        }
        crate::files::write_output(out, g.urdf.as_bytes()).context("-o")?;
        say(&format!("wrote {}", out.display()));
    }
    Ok(g.urdf)
}

/// The project's loader takes the grafted file wherever it takes the robot's (as `balance`
/// loads it: inertias as given, rapier's floor on thin links): else nothing is written, and the
/// error names the graft's flags, not a line of text the user did not write. A robot the
/// loader refuses already is grafted as before (its file, its refusal).
fn check_loads(doc: &UrdfDocument, robot: &Path, grafted: &UrdfDocument) -> Result<()> {
    use aerotail::urdf::{load_document_in, mesh_dir, InertiaCheck, LoadOptions};
    let options = LoadOptions {
        inertia_check: InertiaCheck::Warn,
        inertia_floor: Some(aerotail::rapier::multibody_rod::DEFAULT_MIN_INERTIA_RATIO),
        ..LoadOptions::default()
    };
    let dir = mesh_dir(&robot.display().to_string());
    // One load when the graft loads; the robot's own only to tell whose refusal it is.
    if let Err(e) = load_document_in(grafted.clone(), &dir, &options) {
        if load_document_in(doc.clone(), &dir, &options).is_err() {
            return Ok(());
        }
        anyhow::bail!(
            "{}: --tail-mass, --half-length, --inducer-area, --mast: the robot loads, and with \
             these tails the loader refuses it ({e}): nothing written",
            robot.display()
        );
    }
    Ok(())
}

/// The graft keeps the robot's text, so its relative and `package://` mesh paths resolve from
/// the output's folder: refused, naming `-o`, when they would not find the same files as from
/// the robot's own folder.
fn check_meshes_resolve(
    doc: &UrdfDocument,
    robot: &Path,
    grafted: &UrdfDocument,
    out: &Path,
) -> Result<()> {
    use aerotail::urdf::{mesh_dir, mesh_files};
    let canonical = |v: Vec<PathBuf>| -> Vec<PathBuf> {
        v.into_iter()
            .map(|p| std::fs::canonicalize(&p).unwrap_or(p))
            .collect()
    };
    let here = canonical(mesh_files(doc, &mesh_dir(&robot.display().to_string())));
    if here.is_empty() {
        return Ok(());
    }
    let out_dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let there = canonical(mesh_files(grafted, &out_dir));
    if here != there {
        anyhow::bail!(
            "-o {}: the robot's {} mesh file(s) (e.g. {}) are found from its own folder, and from {} {}: expected the graft written beside the robot",
            out.display(),
            here.len(),
            here[0].display(),
            out_dir.display(),
            if there.is_empty() {
                "none would be".to_string()
            } else {
                format!("{} others would be", there.len())
            }
        );
    }
    Ok(())
}
