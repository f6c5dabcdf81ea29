//! A URDF `<joint>`: type, links, axis, `<dynamics>` and `<limit>`, read and checked.

use nalgebra::Vector3;
use roxmltree::Node;

use super::error::{Location, UrdfError};
use super::xml::{urdf_children, Ctx, Origin};

/// A URDF joint type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// `fixed`: no degree of freedom.
    Fixed,
    /// `revolute`: a hinge with limits.
    Revolute,
    /// `continuous`: a hinge without limits.
    Continuous,
    /// `prismatic`: a slider.
    Prismatic,
    /// `floating`: six degrees of freedom.
    Floating,
    /// `planar`: motion in a plane.
    Planar,
    /// `spherical` (urdf-rs extension): a ball joint.
    Spherical,
}

impl JointKind {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "fixed" => Self::Fixed,
            "revolute" => Self::Revolute,
            "continuous" => Self::Continuous,
            "prismatic" => Self::Prismatic,
            "floating" => Self::Floating,
            "planar" => Self::Planar,
            "spherical" => Self::Spherical,
            _ => return None,
        })
    }

    /// `true` for a hinge (`revolute` or `continuous`).
    pub fn is_hinge(self) -> bool {
        matches!(self, Self::Revolute | Self::Continuous)
    }
}

/// A `<joint>`, with the parts rapier3d-urdf drops (`<dynamics>`, effort and velocity limits).
#[derive(Clone, Debug, PartialEq)]
pub struct JointDesc {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Joint frame in the parent link frame (the child link frame at zero displacement).
    pub origin: Origin,
    /// Axis in the joint frame (unit length after loading; default `1 0 0`).
    pub axis: [f64; 3],
    /// `<dynamics damping>`: viscous damping, N·m·s/rad (hinge) or N·s/m (slider). Default 0.
    pub damping: f64,
    /// `<dynamics friction>`: dry friction, N·m or N. Default 0.
    pub friction: f64,
    /// `<limit effort>`, N·m or N, if given.
    pub effort_limit: Option<f64>,
    /// `<limit velocity>`, rad/s or m/s, if given.
    pub velocity_limit: Option<f64>,
    /// `<limit lower upper>` of a `revolute` or `prismatic` joint, rad or m (enforced by rapier).
    pub position_limits: Option<[f64; 2]>,
    /// Where it is declared.
    pub at: Location,
}

/// `<limit>` read: effort, velocity, and the position limits the joint enforces.
type Limits = (Option<f64>, Option<f64>, Option<[f64; 2]>);

/// The `<joint>` `j`; a `<limit>` read other than as written adds to `warnings`.
pub(super) fn read_joint(
    cx: &Ctx,
    j: Node,
    warnings: &mut Vec<String>,
) -> Result<JointDesc, UrdfError> {
    let name = cx.required(j, "name")?.to_string();
    let ty = cx.required(j, "type")?;
    let kind = JointKind::parse(ty).ok_or_else(|| {
        cx.attr_err(
            j,
            "type",
            ty,
            "fixed, revolute, continuous, prismatic, floating, planar or spherical",
        )
    })?;
    let link_of = |role: &'static str| -> Result<String, UrdfError> {
        let e = urdf_children(j, role)
            .next()
            .ok_or_else(|| UrdfError::Element {
                at: cx.at_node(j),
                element: "joint".into(),
                message: format!("joint `{name}` has no <{role}>"),
            })?;
        Ok(cx.required(e, "link")?.to_string())
    };
    let (parent, child) = (link_of("parent")?, link_of("child")?);
    let axis = read_axis(cx, j, kind)?;
    let (damping, friction) = read_dynamics(cx, j)?;
    let (effort_limit, velocity_limit, position_limits) = match urdf_children(j, "limit").next() {
        Some(l) => read_limit(cx, l, kind, &name, warnings)?,
        None if kind == JointKind::Revolute || kind == JointKind::Prismatic => {
            return Err(UrdfError::Element {
                at: cx.at_node(j),
                element: "joint".into(),
                message: format!("{ty} joint `{name}` needs a <limit> (URDF requires it)"),
            });
        }
        None => (None, None, None),
    };
    Ok(JointDesc {
        name,
        kind,
        parent,
        child,
        origin: cx.origin(j)?,
        axis,
        damping,
        friction,
        effort_limit,
        velocity_limit,
        position_limits,
        at: cx.at_node(j),
    })
}

/// The unit `<axis xyz>` of joint `j` (default `1 0 0`; zero only for a fixed joint).
fn read_axis(cx: &Ctx, j: Node, kind: JointKind) -> Result<[f64; 3], UrdfError> {
    let mut axis = [1.0, 0.0, 0.0];
    if let Some(a) = urdf_children(j, "axis").next() {
        axis = cx.vec3_f64(a, "xyz", axis)?;
        // Scaled by its largest component first: `1e200 0 0` would overflow the norm to
        // infinity and normalise to zero.
        let big = axis.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if big > 0.0 {
            axis = axis.map(|x| x / big);
        }
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if n == 0.0 && kind != JointKind::Fixed {
            return Err(cx.attr_err(
                a,
                "xyz",
                a.attribute("xyz").unwrap_or(""),
                "a non-zero axis",
            ));
        }
        if n > 0.0 {
            axis = axis.map(|x| x / n);
        }
    }
    Ok(axis)
}

/// `<dynamics damping friction>` of joint `j` (0 and 0 without one).
fn read_dynamics(cx: &Ctx, j: Node) -> Result<(f64, f64), UrdfError> {
    let Some(d) = urdf_children(j, "dynamics").next() else {
        return Ok((0.0, 0.0));
    };
    let damping = cx.number(
        d,
        "damping",
        Some(0.0),
        |x| x >= 0.0,
        "a finite damping >= 0",
    )?;
    let friction = cx.number(
        d,
        "friction",
        Some(0.0),
        |x| x >= 0.0,
        "a finite friction >= 0",
    )?;
    Ok((damping, friction))
}

/// The `<limit>` `l` of the `kind` joint `name`.
fn read_limit(
    cx: &Ctx,
    l: Node,
    kind: JointKind,
    name: &str,
    warnings: &mut Vec<String>,
) -> Result<Limits, UrdfError> {
    // One rule for both: URDF (and urdfdom, which pinocchio and ROS use) requires effort
    // and velocity in every <limit>.
    let effort = cx.number(
        l,
        "effort",
        None,
        |x| x >= 0.0,
        "a finite effort >= 0 (required by URDF)",
    )?;
    let velocity = cx.number(
        l,
        "velocity",
        None,
        |x| x >= 0.0,
        "a finite velocity >= 0 (required by URDF)",
    )?;
    let lower = cx.number(l, "lower", Some(0.0), |_| true, "a finite limit")?;
    let upper = cx.number(l, "upper", Some(0.0), |_| true, "a finite limit")?;
    let mut position = None;
    if matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
        if upper < lower {
            // Bullet's (and pybullet_data's) spelling of "no limit": read it as unlimited,
            // and say so.
            warnings.push(format!(
                "{}: joint `{name}`: <limit lower=\"{lower}\" upper=\"{upper}\"> has upper < lower, \
                 which Bullet reads as no limit; loaded without position limits",
                cx.at_node(l)
            ));
        } else {
            position = Some([lower, upper]);
        }
    }
    Ok((Some(effort), Some(velocity), position))
}

/// A unit 3-vector from an array (the axis of a checked joint is already unit).
pub(super) fn vector(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}
