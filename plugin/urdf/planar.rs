//! The planar model's parameters derived from a URDF, so one file drives both engines.
//!
//! The URDF must have the monopod's structure: the root link's frame is the foot (the pitch
//! pivot, axis `y`); exactly one moving joint, a hinge about `±y` whose axle sits on the root's
//! `z` axis at height `2 l1`; the links on the root side form the rigid *body group*, the links
//! beyond the hinge the *tail group*. All sums are in f64 from the parsed inertials, upright.
//!
//! | planar parameter | from the URDF | unit |
//! | --- | --- | --- |
//! | `l1` | half the height of the tail axle above the foot | m |
//! | `m1`, `m3` | the uniform leg + point body with the body group's mass `M` and first moment `S` about the foot: `m3 = S/l1 − M`, `m1 = 2M − S/l1` | kg |
//! | body pitch moment | the body group's pitch inertia about the foot minus `(4/3) m1 l1² + 4 m3 l1²` (0 within a relative 1e-9; negative is an error) | kg·m² |
//! | `m2` | the tail group's mass (its centre of mass must be on the axle) | kg |
//! | `l2` | `√(3 It / m2)`, with `It` the tail group's pitch inertia about the axle (so `m2 l2²/3 = It` exactly) | m |
//! | drag | each tail inducer: lever = its distance from the axle; its normal must be tangential (`cd_front` applies if it points along `+y × r`) | N·m·s² |
//!
//! Inducers on the body group are refused: the planar model has no drag on the body.

use std::collections::HashSet;

use nalgebra::{Matrix3, Point3, Vector3};

use super::document::UrdfDocument;
use super::error::UrdfError;
use super::joints::{vector, JointDesc, JointKind};
use super::loader::{LoadedRobot, GRAVITY_M_S2};
use super::tree::KinematicTree;
use crate::aero::{Air, RotaryDrag, TipInducer};
use crate::planar::{EquationSet, GearedRotor, RobotParams, TailKind, TailParams};

/// Relative tolerance of the structural checks (the generated files are exact to ~1e-16).
const TOL: f64 = 1e-9;

/// The planar model of a URDF, with the sums it was derived from (all in f64, upright pose,
/// root-link frame).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarFromUrdf {
    /// The planar parameters (corrected equations, `g = 9.81`).
    pub params: RobotParams,
    /// Name of the tail hinge.
    pub tail_joint: String,
    /// Mass of every link, kg.
    pub total_mass_kg: f64,
    /// Centre of mass of the whole robot in the root frame, m.
    pub com_m: [f64; 3],
    /// The tail group's pitch inertia about its axle, kg·m².
    pub tail_inertia_about_axle_kg_m2: f64,
    /// The body group's (everything but the tail) pitch inertia about the foot, kg·m².
    pub body_group_inertia_about_foot_kg_m2: f64,
}

struct Mass {
    m: f64,
    c: Vector3<f64>,
    /// Inertia about the centre of mass, root frame.
    i: Matrix3<f64>,
}

fn not_planar(doc: &UrdfDocument, message: String) -> UrdfError {
    UrdfError::NotPlanar {
        file: doc.file.clone(),
        message,
    }
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= TOL * scale.abs().max(f64::MIN_POSITIVE)
}

/// Derives the planar model of a checked URDF (see the module docs for what it must look like).
pub fn planar_from_urdf(doc: &UrdfDocument, air: Air) -> Result<PlanarFromUrdf, UrdfError> {
    let tail = tail_hinge(doc)?;
    // One tree, computed once: linear in the links.
    let tree = doc.tree();
    let axle = tail_axle(doc, &tree, tail)?;
    let height = axle.z;
    let l1 = 0.5 * height;

    // Which links are beyond the tail hinge?
    let beyond = tree.subtree(tail.child.as_str());
    let (body, tail_masses) = link_masses(doc, &tree, &beyond);
    let (m_body, s_body) = sum(&body);
    let (m_tail, s_tail) = sum(&tail_masses);
    check_tail_on_axle(doc, m_tail, s_tail, axle, height)?;
    let (m1, m3) = leg_and_point_body(doc, m_body, s_body, l1, height)?;
    let j_body = pitch(&body, Vector3::zeros());
    let body_pitch = body_own_pitch(doc, j_body, m1, m3, l1)?;
    let it = tail_inertia_about_axle(doc, &tail_masses, axle)?;

    let tips = tail_tips(doc, &tree, &beyond, axle)?;
    let drag = RotaryDrag::from_inducers(&tips, air);
    let params = RobotParams {
        leg_mass_kg: m1,
        leg_half_length_m: l1,
        body_mass_kg: m3,
        body_pitch_inertia_kg_m2: body_pitch,
        gravity_m_s2: GRAVITY_M_S2,
        tail: TailParams {
            kind: if tips.is_empty() {
                TailKind::Rw
            } else {
                TailKind::MassDrag
            },
            mass_kg: m_tail,
            half_length_m: (3.0 * it / m_tail).sqrt(),
            rotor_mass_kg: 0.0,
            rotor_inertia_kg_m2: 0.0,
            drag,
            geared_rotor: GearedRotor::NONE,
        },
        equations: EquationSet::Corrected,
    };
    params.validate().map_err(|source| UrdfError::Planar {
        file: doc.file.clone(),
        source,
    })?;
    let total = m_body + m_tail;
    let com = (s_body + s_tail) / total;
    Ok(PlanarFromUrdf {
        params,
        tail_joint: tail.name.clone(),
        total_mass_kg: total,
        com_m: [com.x, com.y, com.z],
        tail_inertia_about_axle_kg_m2: it,
        body_group_inertia_about_foot_kg_m2: j_body,
    })
}

/// The one moving joint, a hinge: the tail's.
fn tail_hinge(doc: &UrdfDocument) -> Result<&JointDesc, UrdfError> {
    let moving: Vec<_> = doc
        .joints
        .iter()
        .filter(|j| j.kind != JointKind::Fixed)
        .collect();
    match moving.as_slice() {
        [j] if j.kind.is_hinge() => Ok(*j),
        [j] => Err(not_planar(
            doc,
            format!("the tail joint `{}` must be revolute or continuous", j.name),
        )),
        _ => Err(not_planar(
            doc,
            format!(
                "{} moving joints: the planar model has exactly one (the tail hinge)",
                moving.len()
            ),
        )),
    }
}

/// The tail axle in the root frame: about `±y`, above the foot on the `z` axis.
fn tail_axle(
    doc: &UrdfDocument,
    tree: &KinematicTree<'_>,
    tail: &JointDesc,
) -> Result<Vector3<f64>, UrdfError> {
    let joint_frame = tree.isometry_in_root(&tail.parent) * tail.origin.isometry();
    let axis = joint_frame.rotation * vector(tail.axis);
    if (axis.y.abs() - 1.0).abs() > TOL {
        return Err(not_planar(
            doc,
            format!("the tail axis {axis:?} (root frame) is not ±y"),
        ));
    }
    let axle = joint_frame.translation.vector;
    let height = axle.z;
    if height <= 0.0 || !close(axle.x, 0.0, height) {
        return Err(not_planar(
            doc,
            format!("the tail axle at {axle:?} is not above the foot on the z axis"),
        ));
    }
    Ok(axle)
}

/// Every link's mass in the root frame, upright: the body group's, and the tail group's (the
/// links in `beyond`).
fn link_masses(
    doc: &UrdfDocument,
    tree: &KinematicTree<'_>,
    beyond: &HashSet<&str>,
) -> (Vec<Mass>, Vec<Mass>) {
    let mut body = vec![];
    let mut tail_masses = vec![];
    for l in &doc.links {
        let Some(inertial) = l.inertial else { continue };
        let pose = tree.isometry_in_root(&l.name);
        let r = pose.rotation.to_rotation_matrix();
        let mass = Mass {
            m: inertial.mass_kg,
            c: (pose * Point3::from(vector(inertial.origin.xyz))).coords,
            i: r.matrix() * inertial.inertia_link_frame_na() * r.matrix().transpose(),
        };
        if beyond.contains(l.name.as_str()) {
            tail_masses.push(mass);
        } else {
            body.push(mass);
        }
    }
    (body, tail_masses)
}

/// Pitch inertia about an axis along y through `p`.
fn pitch(ms: &[Mass], p: Vector3<f64>) -> f64 {
    ms.iter()
        .map(|q| q.i[(1, 1)] + q.m * ((q.c.x - p.x).powi(2) + (q.c.z - p.z).powi(2)))
        .sum()
}

/// The masses' total and first moment.
fn sum(ms: &[Mass]) -> (f64, Vector3<f64>) {
    let m: f64 = ms.iter().map(|q| q.m).sum();
    let s: Vector3<f64> = ms.iter().map(|q| q.c * q.m).sum();
    (m, s)
}

/// The tail group (mass `m_tail`, first moment `s_tail`) has mass, centred on its axle.
fn check_tail_on_axle(
    doc: &UrdfDocument,
    m_tail: f64,
    s_tail: Vector3<f64>,
    axle: Vector3<f64>,
    height: f64,
) -> Result<(), UrdfError> {
    if m_tail <= 0.0 {
        return Err(not_planar(doc, "the tail has no mass".into()));
    }
    let c_tail = s_tail / m_tail;
    if !close(c_tail.x, axle.x, height) || !close(c_tail.z, axle.z, height) {
        return Err(not_planar(
            doc,
            format!("the tail's centre of mass {c_tail:?} is not on its axle {axle:?}"),
        ));
    }
    Ok(())
}

/// `(m1, m3)`: the uniform leg and the point body with the body group's mass `m_body` and first
/// moment `s_body` about the foot.
fn leg_and_point_body(
    doc: &UrdfDocument,
    m_body: f64,
    s_body: Vector3<f64>,
    l1: f64,
    height: f64,
) -> Result<(f64, f64), UrdfError> {
    if !close(s_body.x, 0.0, s_body.z) {
        return Err(not_planar(
            doc,
            "the body's centre of mass is not above the foot when upright".into(),
        ));
    }
    let m3 = s_body.z / l1 - m_body;
    let m1 = 2.0 * m_body - s_body.z / l1;
    let (m1, m3) = (clamp_tiny(m1, m_body), clamp_tiny(m3, m_body));
    if m1 < 0.0 || m3 < 0.0 {
        return Err(not_planar(
            doc,
            format!("the body group (mass {m_body} kg, centre of mass at z = {} m) is not a uniform leg of length {height} m plus a point mass at its top", s_body.z / m_body),
        ));
    }
    Ok((m1, m3))
}

/// The body's own pitch moment: what the body group (`j_body` about the foot) has beyond a
/// uniform leg and a point body (0 within the tolerance).
fn body_own_pitch(
    doc: &UrdfDocument,
    j_body: f64,
    m1: f64,
    m3: f64,
    l1: f64,
) -> Result<f64, UrdfError> {
    let j_model = 4.0 / 3.0 * m1 * l1 * l1 + 4.0 * m3 * l1 * l1;
    // What the body group has beyond a uniform leg and a point body is the body's own moment.
    let body_pitch = j_body - j_model;
    if body_pitch < 0.0 && !close(j_body, j_model, j_model) {
        return Err(not_planar(
            doc,
            format!("the body group's pitch inertia about the foot is {j_body} kg m^2, less than the {j_model} of a uniform leg plus point body with its mass and centre of mass"),
        ));
    }
    Ok(if close(j_body, j_model, j_model) {
        0.0
    } else {
        body_pitch
    })
}

/// `It`: the tail group's pitch inertia about its axle, which must be positive.
fn tail_inertia_about_axle(
    doc: &UrdfDocument,
    tail_masses: &[Mass],
    axle: Vector3<f64>,
) -> Result<f64, UrdfError> {
    let it = pitch(tail_masses, axle);
    if it.is_nan() || it <= 0.0 {
        return Err(not_planar(
            doc,
            format!(
                "the tail has no inertia about its axle (It = {it} kg m^2): give the tail's \
                 <inertial> a moment about the hinge axis, or spread its mass along the rod"
            ),
        ));
    }
    Ok(it)
}

/// Each inducer as a tip of the tail (its lever from the axle and the side it faces); every
/// inducer must be on a link in `beyond`, its normal tangential and its span radial.
fn tail_tips(
    doc: &UrdfDocument,
    tree: &KinematicTree<'_>,
    beyond: &HashSet<&str>,
    axle: Vector3<f64>,
) -> Result<Vec<TipInducer>, UrdfError> {
    let mut tips = vec![];
    for d in &doc.inducers {
        if !beyond.contains(d.link.as_str()) {
            return Err(not_planar(doc, format!("inducer `{}` is on link `{}`, not on the tail: the planar model has no drag on the body", d.name, d.link)));
        }
        let frame = tree.isometry_in_root(&d.link) * d.origin.isometry();
        let r = frame.translation.vector - axle;
        let r = Vector3::new(r.x, 0.0, r.z);
        let lever = r.norm();
        let normal = frame.rotation * Vector3::z();
        let travel = Vector3::y().cross(&r) / lever.max(f64::MIN_POSITIVE);
        let cos = normal.dot(&travel);
        if lever <= 0.0 || (cos.abs() - 1.0).abs() > 1e-6 {
            return Err(not_planar(doc, format!("inducer `{}`: its normal must be tangential to the tail's rotation (|cos| = {:.6})", d.name, cos.abs())));
        }
        if d.inducer.span_m.is_some() {
            let span_dir = frame.rotation * Vector3::x();
            if (span_dir.dot(&r).abs() / lever - 1.0).abs() > 1e-6 {
                return Err(not_planar(
                    doc,
                    format!("inducer `{}`: its span (local x) must be radial", d.name),
                ));
            }
        }
        tips.push(TipInducer::facing(d.inducer, lever, cos));
    }
    Ok(tips)
}

/// Rounding can leave `-1e-19` where the URDF means 0.
fn clamp_tiny(x: f64, scale: f64) -> f64 {
    if x < 0.0 && x > -TOL * scale {
        0.0
    } else {
        x
    }
}

impl LoadedRobot {
    /// The planar model of the loaded URDF (see [`planar_from_urdf`]).
    pub fn planar(&self, air: Air) -> Result<PlanarFromUrdf, UrdfError> {
        planar_from_urdf(&self.document, air)
    }
}
