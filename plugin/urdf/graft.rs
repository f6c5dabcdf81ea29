//! Grafting AeroTails onto any URDF: `aerotail graft ROBOT.urdf --link LINK --tails pitch|roll|both`.
//!
//! [`graft`] adds one or two tails to a link of a checked document and returns the new file's
//! text. The original text is kept as it was, byte for byte; the graft is new elements before
//! `</robot>` (and, if the file lacks it, the inducer namespace on `<robot>`), so every element
//! of the original is present and means the same.
//!
//! Each tail is, in its own frame (the joint frame):
//! - a `continuous` joint about the frame's `y` (`<axis xyz="0 1 0"/>`), its origin on the
//!   link at [`GraftSpec::mast_m`] along the link's `z` for the first tail and `mast_m` plus the
//!   clearance for the second, its rotation carrying `y` onto the tail's axis
//!   ([`GraftSpec::axes`], in the link's frame; the pitch tail's default is the link's `y`, the
//!   roll tail's its `x`);
//! - a rod of mass [`GraftSpec::tail_mass_kg`] and half length [`GraftSpec::half_length_m`] along
//!   the frame's `x`, about its middle on the axle (`I = m l²/3` across it, `m r²/2` about it,
//!   `r` the reference tail's radius); no `<collision>`, so it never touches the robot;
//! - one `<aerotail:inducer>` at each end, area [`GraftSpec::inducer_area_m2`] and the
//!   reference `C_D`, its normal along the end's travel for a positive spin (as the generator's
//!   tails).
//!
//! With two tails the second sits [`GraftSpec::clearance_m`] further along the link's `z` on a
//! massless mast (its joint origin), so that the two spinning rods never cross: `2 l + 1 cm` by
//! default, as the two-tail generator's.
//!
//! # Sizing from the robot (`--size auto`, [`size_auto`])
//!
//! The tail is sized to hold the robot still at a stated tilt `θ` with a motor of stated torque
//! `τ_max` and top speed `ω_max`. The robot stands on its root link's origin (the support: a
//! point foot, or a line of feet through it along the tail's axis). About it, gravity's moment
//! at tilt `θ` is `G sin θ` with `G = g Σ m h`, `h` each mass's height above the support in the
//! root's frame (the planar model's `G`; the tails' own rods included, on their axles).
//!
//! 1. Held still, the body is in equilibrium when the motor's reaction on it equals gravity's
//!    moment: `τ = G sin θ`. So the motor must give it: `τ_max ≥ G sin θ`, else no tail of any
//!    size holds the robot there (refused, naming `--max-torque`, with both numbers).
//! 2. A tail spinning steadily at `ω` turns all of the motor's torque into drag: `τ = K ω²`,
//!    with `K = 2 · ½ ρ C_D A l³ = ρ C_D A l³` (two lumped faces at lever `l`). The motor
//!    cannot spin it faster than `ω_max`, so the tail needs `K ≥ G sin θ / ω_max²`: the
//!    smallest that holds has `A = G sin θ / (ρ C_D l³ ω_max²)` and spins at `ω_max`.
//! 3. A face wider than its half of the rod (`√A > l`) is refused, naming `--half-length`: the
//!    robot needs a longer tail (`A` falls as `l⁻³`), or a faster motor (`ω_max⁻²`).
//!
//! This is the static rule; recovering from the tilt also needs the motor to spin the tail up
//! (`t_c = I_t / √(τ K)`), which the sweep and the design study measure.
//!
//! Names never clash with the file's: a tail is `aerotail_pitch` / `aerotail_roll` (link),
//! `…_joint`, `…_tip_pos`, `…_tip_neg`, with `_2`, `_3`, … appended until no link, joint or
//! inducer of the file has the name.

use std::collections::HashSet;
use std::fmt::Write as _;

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::document::UrdfDocument;
use super::error::UrdfError;
use super::generate::{num, pitch_tips, write_rod_link, write_tip_inducers, Rod};
use super::xml::INDUCER_NAMESPACE;
use crate::aero::Inducer;

/// Which tails to graft.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum GraftTails {
    /// One tail about the link's `y` (or the given axis).
    #[default]
    Pitch,
    /// One tail about the link's `x` (or the given axis).
    Roll,
    /// A pitch tail and a roll tail above it.
    Both,
}

impl GraftTails {
    /// The tails' names (`pitch`, `roll`) in order.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            GraftTails::Pitch => &["pitch"],
            GraftTails::Roll => &["roll"],
            GraftTails::Both => &["pitch", "roll"],
        }
    }
}

/// What to graft, where (SI units). `Default` is one pitch tail of the reference robot's size.
#[derive(Clone, Debug, PartialEq)]
pub struct GraftSpec {
    /// The link the tails turn on (`--link`).
    pub link: String,
    /// Which tails (`--tails`).
    pub tails: GraftTails,
    /// Each tail's axis in the link's frame, in the order of [`GraftTails::names`] (`--axis`);
    /// `None` for a tail: the pitch tail's `y`, the roll tail's `x`.
    pub axes: Vec<Option<[f64; 3]>>,
    /// Each rod's mass, kg (`--tail-mass`). Default the reference AeroTail's.
    pub tail_mass_kg: f64,
    /// Each rod's half length, m (`--half-length`). Default the reference tail's.
    pub half_length_m: f64,
    /// Each inducer's area, m² (`--inducer-area`). Default the paper's.
    pub inducer_area_m2: f64,
    /// The first tail's axle along the link's `z` from its origin, m (`--mast`). Default 0.
    pub mast_m: f64,
    /// The second tail's axle above the first, m. Default `None`: `2 l + 1 cm`.
    pub clearance_m: Option<f64>,
}

impl Default for GraftSpec {
    fn default() -> Self {
        Self {
            link: String::new(),
            tails: GraftTails::Pitch,
            axes: vec![],
            tail_mass_kg: crate::reference::AEROTAIL_MASS_KG,
            half_length_m: crate::reference::TAIL_HALF_LENGTH_M,
            inducer_area_m2: crate::reference::INDUCER.area_m2,
            mast_m: 0.0,
            clearance_m: None,
        }
    }
}

impl GraftSpec {
    /// The second tail's axle above the first, m.
    pub fn clearance(&self) -> f64 {
        self.clearance_m.unwrap_or(2.0 * self.half_length_m + 0.01)
    }

    /// Each inducer's face: the spec's area with the reference coefficients.
    pub fn inducer(&self) -> Inducer {
        Inducer {
            area_m2: self.inducer_area_m2,
            ..crate::reference::INDUCER
        }
    }

    /// Each rod's principal moments in its frame (along `x`, across it), kg·m².
    pub fn rod_moments_kg_m2(&self) -> [f64; 3] {
        let (axial, across) = self.rod().moments_kg_m2();
        [axial, across, across]
    }

    /// Each tail's rod: the reference tail's radius.
    fn rod(&self) -> Rod {
        Rod {
            mass_kg: self.tail_mass_kg,
            half_length_m: self.half_length_m,
            radius_m: crate::reference::TAIL_RADIUS_M,
            across_kg_m2: None,
        }
    }
}

/// `--size auto` (see the module docs): the tilt to hold, the motor's torque and top speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoSize {
    /// The tilt to hold, degrees from upright (`--tilt-deg`).
    pub tilt_deg: f64,
    /// The motor's largest torque, N·m (`--max-torque`).
    pub max_torque_nm: f64,
    /// The motor's top speed, rad/s (`--max-speed`).
    pub max_speed_rad_s: f64,
}

/// What [`size_auto`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sizing {
    /// `G = g Σ m h` about the support, N·m (tails included).
    pub gravity_coefficient_nm: f64,
    /// The torque that holds the tilt, `G sin θ`, N·m.
    pub holding_torque_nm: f64,
    /// Each inducer's area, m².
    pub inducer_area_m2: f64,
    /// The tail's drag coefficient `K = ρ C_D A l³`, N·m·s².
    pub k_nm_s2: f64,
}

/// `spec` with the inducer area that holds the robot at `auto`'s tilt (see the module docs),
/// and the numbers of the rule. Air at sea level, `g` = 9.81 m/s².
pub fn size_auto(
    doc: &UrdfDocument,
    spec: &GraftSpec,
    auto: AutoSize,
) -> Result<(GraftSpec, Sizing), UrdfError> {
    check(doc, spec)?;
    let flag = |flag, v: f64, ok: bool, what: &str| {
        if v.is_finite() && ok {
            Ok(())
        } else {
            Err(bad(doc, flag, format!("{v}: expected {what}")))
        }
    };
    flag(
        "--tilt-deg",
        auto.tilt_deg,
        auto.tilt_deg > 0.0 && auto.tilt_deg < 90.0,
        "a tilt between 0 and 90 degrees",
    )?;
    flag(
        "--max-torque",
        auto.max_torque_nm,
        auto.max_torque_nm > 0.0,
        "a finite torque > 0 N m",
    )?;
    flag(
        "--max-speed",
        auto.max_speed_rad_s,
        auto.max_speed_rad_s > 0.0,
        "a finite speed > 0 rad/s",
    )?;
    // G of the robot with its tails (their mass does not depend on the area).
    let grafted = graft(doc, spec)?.document;
    let tree = grafted.tree();
    let (mut mh, mut m) = (0.0, 0.0);
    for l in &grafted.links {
        if let Some(i) = &l.inertial {
            let c = tree.pose_in_root(&l.name) * rapier3d::glamx::DVec3::from(i.origin.xyz);
            mh += i.mass_kg * c.z;
            m += i.mass_kg;
        }
    }
    let g = super::loader::GRAVITY_M_S2 * mh;
    if !(g > 0.0 && m > 0.0) {
        return Err(bad(
            doc,
            "--size auto",
            format!(
                "the robot's centre of mass is at {:.4} m above its root's origin: expected the root to be the support, below the centre of mass",
                if m > 0.0 { mh / m } else { 0.0 }
            ),
        ));
    }
    let hold = g * auto.tilt_deg.to_radians().sin();
    if auto.max_torque_nm < hold {
        return Err(bad(
            doc,
            "--max-torque",
            format!(
                "{} N m cannot hold the robot at {}°: it needs G sin θ = {hold:.4} N m (G = {g:.4} N m)",
                auto.max_torque_nm, auto.tilt_deg
            ),
        ));
    }
    let air = crate::aero::Air::default();
    let (cd, l) = (spec.inducer().cd.front, spec.half_length_m);
    let area = hold / (air.density_kg_m3 * cd * l.powi(3) * auto.max_speed_rad_s.powi(2));
    if area.sqrt() > l {
        return Err(bad(
            doc,
            "--half-length",
            format!(
                "{l} m: holding {hold:.4} N m at {} rad/s needs faces of {area:.3e} m^2, wider ({:.3} m) than half the rod: expected a longer tail (the area falls as l^-3) or a faster motor",
                auto.max_speed_rad_s,
                area.sqrt()
            ),
        ));
    }
    let sized = GraftSpec {
        inducer_area_m2: area,
        ..spec.clone()
    };
    let k = 2.0 * sized.inducer().rotary_coefficient(l, cd, air);
    Ok((
        sized,
        Sizing {
            gravity_coefficient_nm: g,
            holding_torque_nm: hold,
            inducer_area_m2: area,
            k_nm_s2: k,
        },
    ))
}

/// What was grafted: for each tail, its link and joint names and its joint frame in the
/// link's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct GraftedTail {
    /// `pitch` or `roll`.
    pub role: &'static str,
    /// The tail's link.
    pub link: String,
    /// Its joint.
    pub joint: String,
    /// Its two inducers (positive, negative end).
    pub inducers: [String; 2],
    /// The joint origin in the parent link's frame, m.
    pub origin_m: [f64; 3],
    /// The tail's axis in the parent link's frame (unit).
    pub axis: [f64; 3],
}

/// A graft's output: the new file's text, its document and what it added.
#[derive(Clone, Debug, PartialEq)]
pub struct Graft {
    /// The new URDF.
    pub urdf: String,
    /// The new URDF read back (labelled as the original).
    pub document: UrdfDocument,
    /// The tails, in the order of [`GraftTails::names`].
    pub tails: Vec<GraftedTail>,
}

fn bad(doc: &UrdfDocument, flag: &'static str, message: String) -> UrdfError {
    UrdfError::Graft {
        file: doc.file.clone(),
        flag,
        message,
    }
}

/// The physical range of each size a graft takes, checked before anything is written: a rod
/// of 1 mg to 1 t ([`GraftSpec::tail_mass_kg`]), 5 mm to 10 m in half length (the rod is
/// `2 r` = 3 mm thick, and a rod shorter than about its radius has no rigid body's inertia:
/// `m l²/3` across must reach half of `m r²/2` along), faces of 1e-8 to 100 m², and a mast
/// within 10 m of the link's origin. Within them every number of the grafted file is finite in
/// single precision, as the loader requires.
pub const GRAFT_RANGES: [(&str, f64, f64, &str); 4] = [
    ("--tail-mass", 1e-6, 1e3, "kg"),
    ("--half-length", 5e-3, 10.0, "m"),
    ("--inducer-area", 1e-8, 100.0, "m^2"),
    ("--mast", -10.0, 10.0, "m"),
];

/// `value` of `flag` within its [`GRAFT_RANGES`] row.
fn in_range(doc: &UrdfDocument, flag: &'static str, value: f64) -> Result<(), UrdfError> {
    let Some(&(_, lo, hi, unit)) = GRAFT_RANGES.iter().find(|r| r.0 == flag) else {
        return Ok(());
    };
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(bad(
            doc,
            flag,
            format!(
                "{}: expected a finite {}, in [{}, {}] {unit} (a physical tail)",
                crate::files::short(value),
                if lo > 0.0 {
                    format!("value > 0 {unit}")
                } else {
                    format!("length in {unit}")
                },
                crate::files::short(lo),
                crate::files::short(hi)
            ),
        ))
    }
}

/// Checks the spec against the document; returns each tail's unit axis.
fn check(doc: &UrdfDocument, spec: &GraftSpec) -> Result<Vec<Vector3<f64>>, UrdfError> {
    if doc.link(&spec.link).is_none() {
        let mut names: Vec<&str> = doc.links.iter().map(|l| l.name.as_str()).collect();
        names.truncate(12);
        return Err(bad(
            doc,
            "--link",
            format!(
                "no link `{}` in the file (its links: {}{})",
                spec.link,
                names.join(", "),
                if doc.links.len() > 12 { ", …" } else { "" }
            ),
        ));
    }
    in_range(doc, "--tail-mass", spec.tail_mass_kg)?;
    in_range(doc, "--half-length", spec.half_length_m)?;
    in_range(doc, "--inducer-area", spec.inducer_area_m2)?;
    in_range(doc, "--mast", spec.mast_m)?;
    if spec.tails == GraftTails::Both {
        let c = spec.clearance();
        if !(c.is_finite() && c > 0.0 && c <= 100.0) {
            return Err(bad(
                doc,
                "--mast (clearance)",
                format!(
                    "{}: expected a clearance > 0 and at most 100 m",
                    crate::files::short(c)
                ),
            ));
        }
    }
    let names = spec.tails.names();
    if spec.axes.len() > names.len() {
        return Err(bad(
            doc,
            "--axis",
            format!(
                "{} axes for {} tail(s): expected one --axis X,Y,Z per tail, in the order {}",
                spec.axes.len(),
                names.len(),
                names.join(", ")
            ),
        ));
    }
    let mut axes = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let given = spec.axes.get(i).copied().flatten();
        let a = match given {
            Some(a) => Vector3::from(a),
            None if *name == "pitch" => Vector3::y(),
            None => Vector3::x(),
        };
        // Scaled by its largest component before it is normalised (as the loader reads an
        // `<axis>`), so `1e-300,0,0` is `x` and `1e300,1e300,0` the diagonal.
        let largest = a.amax();
        let a = if largest.is_finite() && largest > 0.0 {
            a / largest
        } else {
            a
        };
        let n = a.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(bad(
                doc,
                "--axis",
                format!(
                    "the {name} tail's axis {:?} has no direction: expected a finite X,Y,Z of nonzero length",
                    given.unwrap_or_default()
                ),
            ));
        }
        axes.push(a / n);
    }
    if axes.len() == 2 && axes[0].cross(&axes[1]).norm() < 1e-6 {
        return Err(bad(
            doc,
            "--axis",
            "the pitch and roll axes are parallel: expected two independent axes".into(),
        ));
    }
    Ok(axes)
}

/// A name like `base` that no link, joint or inducer of the file (or of the graft) has.
fn fresh(taken: &mut HashSet<String>, base: &str) -> String {
    let mut name = base.to_string();
    let mut k = 2;
    while taken.contains(&name) {
        name = format!("{base}_{k}");
        k += 1;
    }
    taken.insert(name.clone());
    name
}

/// The joint frame of a tail with axis `a` (unit, link frame): columns `x` (the rod), `y = a`,
/// `z = x × y`, with `x` the axis crossed with the link's `z` (or its `x`, for an axis along
/// `z`), so the default pitch tail's frame is the link's own.
fn tail_frame(a: Vector3<f64>) -> Rotation3<f64> {
    let helper = if a.cross(&Vector3::z()).norm() > 1e-6 {
        Vector3::z()
    } else {
        Vector3::x()
    };
    let x = a.cross(&helper).normalize();
    let z = x.cross(&a);
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, a, z]))
}

fn triple(v: [f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

/// Grafts the tails of `spec` onto `doc` (see the module docs); `doc` must be parsed from its
/// own text, which the output keeps.
pub fn graft(doc: &UrdfDocument, spec: &GraftSpec) -> Result<Graft, UrdfError> {
    let axes = check(doc, spec)?;
    let source = doc.source();
    let xml = roxmltree::Document::parse(source).map_err(|e| {
        bad(
            doc,
            "ROBOT.urdf",
            format!("the document's text no longer parses: {e}"),
        )
    })?;
    let root = xml.root_element();
    // The prefix the file binds to the inducer namespace, or a free one to declare.
    let (prefix, declare) = match root.lookup_prefix(INDUCER_NAMESPACE) {
        Some(p) if !p.is_empty() => (p.to_string(), false),
        _ => {
            let mut p = "aerotail".to_string();
            let mut k = 2;
            while root.lookup_namespace_uri(Some(&p)).is_some() {
                p = format!("aerotail{k}");
                k += 1;
            }
            (p, true)
        }
    };
    let mut taken: HashSet<String> = doc
        .links
        .iter()
        .map(|l| l.name.clone())
        .chain(doc.joints.iter().map(|j| j.name.clone()))
        .chain(doc.inducers.iter().map(|i| i.name.clone()))
        .collect();
    let mut added = String::new();
    let mut tails = Vec::new();
    for (i, (&role, axis)) in spec.tails.names().iter().zip(&axes).enumerate() {
        let link = fresh(&mut taken, &format!("aerotail_{role}"));
        let joint = fresh(&mut taken, &format!("aerotail_{role}_joint"));
        let inducers = [
            fresh(&mut taken, &format!("aerotail_{role}_tip_pos")),
            fresh(&mut taken, &format!("aerotail_{role}_tip_neg")),
        ];
        let height = spec.mast_m + if i == 1 { spec.clearance() } else { 0.0 };
        let origin = [0.0, 0.0, height];
        let frame = tail_frame(*axis);
        let (r, p, y) = frame.euler_angles();
        write_tail(
            &mut added,
            spec,
            &prefix,
            &spec.link,
            &link,
            &joint,
            &inducers,
            origin,
            [r, p, y],
        );
        tails.push(GraftedTail {
            role,
            link,
            joint,
            inducers,
            origin_m: origin,
            axis: [axis.x, axis.y, axis.z],
        });
    }
    let range = root.range();
    let close = source[..range.end].rfind("</").ok_or_else(|| {
        bad(
            doc,
            "ROBOT.urdf",
            "<robot/> has no closing tag to graft before: expected <robot>…</robot>".into(),
        )
    })?;
    let open_end = range.start + "<robot".len();
    let mut out = String::with_capacity(source.len() + added.len() + 64);
    out.push_str(&source[..open_end]);
    if declare {
        let _ = write!(out, r#" xmlns:{prefix}="{INDUCER_NAMESPACE}""#);
    }
    out.push_str(&source[open_end..close]);
    out.push_str("\n  <!-- AeroTails grafted by `aerotail graft` -->\n");
    out.push_str(&added);
    out.push_str(&source[close..]);
    // The graft must read back as a URDF with the new tails, and each tail must have a rigid
    // body's inertia, as the loader requires: else nothing is returned to be written. The
    // sizes are checked above, so this is the backstop; its message names the grafted text,
    // never a line of the user's file.
    let not_loadable = |e: UrdfError| {
        bad(
            doc,
            "--tail-mass, --half-length, --inducer-area, --mast",
            format!(
                "the grafted file would not load ({e}): expected sizes the loader takes \
                 (aerotail::urdf::graft::GRAFT_RANGES)"
            ),
        )
    };
    let label = format!("{} (grafted text)", doc.file);
    let mut document = UrdfDocument::parse(&out, &label).map_err(not_loadable)?;
    for t in &tails {
        if let Some(i) = document.link(&t.link).and_then(|l| l.inertial) {
            i.check_plausible(&label, &t.link).map_err(not_loadable)?;
        }
    }
    document.file = doc.file.clone();
    Ok(Graft {
        urdf: out,
        document,
        tails,
    })
}

/// One tail's joint, link and inducers: the generator's rod and tip inducers (without its
/// materials, which this file does not define).
#[allow(clippy::too_many_arguments)]
fn write_tail(
    w: &mut String,
    spec: &GraftSpec,
    prefix: &str,
    parent: &str,
    link: &str,
    joint: &str,
    inducers: &[String; 2],
    origin: [f64; 3],
    rpy: [f64; 3],
) {
    let _ = writeln!(
        w,
        r#"  <joint name="{joint}" type="continuous">
    <origin xyz="{xyz}" rpy="{rpy}"/>
    <parent link="{parent}"/>
    <child link="{link}"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>"#,
        xyz = triple(origin),
        rpy = triple(rpy),
    );
    write_rod_link(w, link, spec.rod(), true, "", None);
    let [pos, neg] = pitch_tips(spec.half_length_m);
    let tips = [
        (inducers[0].as_str(), pos.0, pos.1),
        (inducers[1].as_str(), neg.0, neg.1),
    ];
    write_tip_inducers(w, &spec.inducer(), prefix, None, tips);
    let _ = writeln!(w, "  </link>");
}

#[cfg(test)]
mod tests;
