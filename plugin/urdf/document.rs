//! The URDF read with roxmltree, checked before any other tool sees it.
//!
//! urdf-rs and rapier3d-urdf assume a well-formed tree (rapier3d-urdf indexes links by the
//! names joints give, and panics on a missing one), and their errors carry no position. This
//! pass reads the parts the loader and the planar derivation need, in f64, and reports every
//! problem with file, line and column.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use roxmltree::Node;

use super::error::{Location, UrdfError};
use super::extension::{parse_inducer, InducerDesc, INDUCER_NAMESPACE};

/// A URDF `<origin>`: translation (m) and fixed-axis roll, pitch, yaw (rad), `R = Rz(y) Ry(p) Rx(r)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Origin {
    /// Translation, m.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw about the fixed x, y, z axes, rad.
    pub rpy: [f64; 3],
}

impl Origin {
    /// The pose as an f64 isometry (child frame in parent frame).
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.xyz;
        let [r, p, w] = self.rpy;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        )
    }
}

/// A link's `<inertial>`: mass (kg), centre of mass frame, inertia about it (kg·m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Frame of the centre of mass and inertia axes, in the link frame.
    pub origin: Origin,
    /// Mass, kg.
    pub mass_kg: f64,
    /// `ixx, ixy, ixz, iyy, iyz, izz` about the centre of mass, in `origin`'s axes, kg·m².
    pub inertia_kg_m2: [f64; 6],
    /// Line and column (1-based) of the `<inertia>` element, for errors.
    pub line_column: (u32, u32),
}

impl Inertial {
    /// [`UrdfError::ImplausibleInertia`] if no rigid body can have this mass distribution (not
    /// positive semi-definite, triangle inequality broken), naming the `<inertia>` element of
    /// link `link` in `file`.
    pub fn check_plausible(&self, file: &str, link: &str) -> Result<(), UrdfError> {
        self.mass_properties()
            .validate()
            .map_err(|reason| UrdfError::ImplausibleInertia {
                at: Location {
                    file: file.to_string(),
                    line: self.line_column.0,
                    column: self.line_column.1,
                },
                link: link.to_string(),
                reason,
            })
    }

    /// The link's mass distribution in its own frame, f64 (no plausibility check).
    pub fn mass_properties(&self) -> crate::rapier::BodyMassProperties {
        crate::rapier::BodyMassProperties {
            mass_kg: self.mass_kg,
            com_local_m: self.origin.isometry().translation.vector,
            inertia_com_local_kg_m2: self.inertia_link_frame(),
        }
    }

    /// The inertia tensor about the centre of mass, in the link frame, kg·m².
    pub fn inertia_link_frame(&self) -> Matrix3<f64> {
        let [xx, xy, xz, yy, yz, zz] = self.inertia_kg_m2;
        let i = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let r = self.origin.isometry().rotation.to_rotation_matrix();
        r.matrix() * i * r.matrix().transpose()
    }
}

/// A `<link>`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkDesc {
    /// Its name.
    pub name: String,
    /// Its inertial, if it has one.
    pub inertial: Option<Inertial>,
    /// Number of `<visual>` elements.
    pub visuals: usize,
    /// Its `<collision>` elements, in file order (any order among the link's other elements).
    pub collisions: Vec<CollisionDesc>,
    /// Where it is declared.
    pub at: Location,
}

/// A `<geometry>`: a primitive (m) or a mesh file.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// `<box size>`: full edge lengths along x, y, z.
    Box {
        /// Edge lengths, m.
        size: [f64; 3],
    },
    /// `<cylinder radius length>`, its axis along z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
    /// `<sphere radius>`.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// `<capsule radius length>` (ROS 2 URDF), its axis along z; `length` between the caps' centres.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylindrical part, m.
        length: f64,
    },
    /// `<mesh filename scale>`: a path (`package://PKG/...`, `file://...`, or relative to the
    /// URDF's folder) and a scale per axis.
    Mesh {
        /// The filename as written.
        filename: String,
        /// Scale along x, y, z. Default `1 1 1`.
        scale: [f64; 3],
    },
}

/// A link's `<collision>`.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionDesc {
    /// Its `name` attribute, if any.
    pub name: Option<String>,
    /// The shape's frame in the link frame.
    pub origin: Origin,
    /// The shape; `None` for an empty `<geometry/>` (which the loader skips with a warning).
    pub geometry: Option<Geometry>,
    /// Where it is declared.
    pub at: Location,
}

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

/// A URDF read and checked: one tree of links and joints, and the drag inducers.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfDocument {
    /// The file name or label used in errors.
    pub file: String,
    /// `<robot name>`.
    pub robot_name: String,
    /// Links, in file order.
    pub links: Vec<LinkDesc>,
    /// Joints, in file order.
    pub joints: Vec<JointDesc>,
    /// Drag inducers, in file order.
    pub inducers: Vec<InducerDesc>,
    /// What was read other than as written, with file and line (e.g. Bullet's `upper < lower`
    /// for "no limit").
    pub warnings: Vec<String>,
}

/// Reading context: the document and the file label for locations.
pub(super) struct Ctx<'a, 'i> {
    pub doc: &'a roxmltree::Document<'i>,
    pub file: &'a str,
    /// Byte offsets where lines start (0 first).
    pub line_starts: Vec<usize>,
    /// `(byte offset, its column)` about every [`COLUMN_CHECKPOINT_BYTES`]: a column is counted
    /// from the nearest one before it on its line, not from the line's start (a URDF on one
    /// line of 6 MB took 7.6 s to locate its 20,000 links).
    pub checkpoints: Vec<(usize, usize)>,
}

/// Bytes between two column checkpoints.
const COLUMN_CHECKPOINT_BYTES: usize = 1024;

/// The column checkpoints of `text` (see [`Ctx::checkpoints`]), in one pass.
fn column_checkpoints(text: &str) -> Vec<(usize, usize)> {
    let mut out = vec![(0, 1)];
    let mut next = COLUMN_CHECKPOINT_BYTES;
    let mut column = 1;
    for (i, c) in text.char_indices() {
        if i >= next {
            out.push((i, column));
            next = i + COLUMN_CHECKPOINT_BYTES;
        }
        column = if c == '\n' { 1 } else { column + 1 };
    }
    out
}

impl Ctx<'_, '_> {
    /// Line and column (1-based, in characters) of a byte offset: a binary search in the line
    /// starts and the column checkpoints, so that locating every element of a large file stays
    /// O(n log n), even on one line (roxmltree's own `text_pos_at` scans from the start of the
    /// file each time).
    pub fn at(&self, pos: usize) -> Location {
        let text = self.doc.input_text();
        let line = self.line_starts.partition_point(|&s| s <= pos).max(1);
        let start = self.line_starts[line - 1];
        let pos = pos.min(text.len());
        let k = self.checkpoints.partition_point(|&(o, _)| o <= pos).max(1);
        let (from, base) = match self.checkpoints[k - 1] {
            (o, c) if o >= start => (o, c),
            _ => (start, 1),
        };
        let column = text
            .get(from..pos)
            .map_or(base, |t| base + t.chars().count());
        Location {
            file: self.file.to_string(),
            line: line as u32,
            column: column as u32,
        }
    }

    pub fn at_node(&self, n: Node) -> Location {
        self.at(n.range().start)
    }

    fn attr_err(&self, n: Node, attribute: &str, value: &str, expected: &str) -> UrdfError {
        let pos = n
            .attributes()
            .find(|a| a.name() == attribute && a.namespace().is_none())
            .map(|a| a.range().start)
            .unwrap_or(n.range().start);
        UrdfError::Attribute {
            at: self.at(pos),
            element: qualified(n),
            attribute: attribute.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    fn missing(&self, n: Node, attribute: &str, expected: &str) -> UrdfError {
        UrdfError::MissingAttribute {
            at: self.at_node(n),
            element: qualified(n),
            attribute: attribute.to_string(),
            expected: expected.to_string(),
        }
    }

    pub fn required<'n>(&self, n: Node<'n, '_>, attr: &str) -> Result<&'n str, UrdfError> {
        n.attribute(attr)
            .ok_or_else(|| self.missing(n, attr, "the attribute to be present"))
    }

    /// A finite number, checked by `ok`, described by `expected`.
    pub fn number(
        &self,
        n: Node,
        attr: &str,
        default: Option<f64>,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, UrdfError> {
        let Some(s) = n.attribute(attr) else {
            return default.ok_or_else(|| self.missing(n, attr, expected));
        };
        match s.trim().parse::<f64>() {
            Ok(v) if single(v) && ok(v) => Ok(v),
            Ok(v) if v.is_finite() && ok(v) => Err(self.attr_err(n, attr, s, SINGLE)),
            _ => Err(self.attr_err(n, attr, s, expected)),
        }
    }

    /// Three numbers (an origin, a size, a scale): finite in single precision, as rapier
    /// holds them (an origin of 1e39 is finite here and infinite there).
    pub fn vec3(&self, n: Node, attr: &str, default: [f64; 3]) -> Result<[f64; 3], UrdfError> {
        let v = self.vec3_f64(n, attr, default)?;
        if v.iter().all(|&x| single(x)) {
            Ok(v)
        } else {
            let s = n.attribute(attr).unwrap_or_default();
            Err(self.attr_err(n, attr, s, SINGLE))
        }
    }

    /// Three finite numbers (a direction, normalised after: `1e200 0 0` is the x axis).
    pub fn vec3_f64(&self, n: Node, attr: &str, default: [f64; 3]) -> Result<[f64; 3], UrdfError> {
        let Some(s) = n.attribute(attr) else {
            return Ok(default);
        };
        let v: Vec<f64> = s
            .split_whitespace()
            .map(str::parse::<f64>)
            .collect::<Result<_, _>>()
            .map_err(|_| self.attr_err(n, attr, s, "three finite numbers"))?;
        match v.as_slice() {
            &[a, b, c] if v.iter().all(|x| x.is_finite()) => Ok([a, b, c]),
            _ => Err(self.attr_err(n, attr, s, "three finite numbers")),
        }
    }

    pub fn origin(&self, parent: Node) -> Result<Origin, UrdfError> {
        match urdf_children(parent, "origin").next() {
            None => Ok(Origin::default()),
            Some(o) => Ok(Origin {
                xyz: self.vec3(o, "xyz", [0.0; 3])?,
                rpy: self.vec3(o, "rpy", [0.0; 3])?,
            }),
        }
    }
}

/// An element's name as written (`prefix:name` for the extension).
pub(super) fn qualified(n: Node) -> String {
    match n.tag_name().namespace() {
        Some(INDUCER_NAMESPACE) => format!("aerotail:{}", n.tag_name().name()),
        Some(ns) => format!("{{{ns}}}{}", n.tag_name().name()),
        None => n.tag_name().name().to_string(),
    }
}

/// Child elements of `n` named `name` in no namespace (plain URDF).
pub(super) fn urdf_children<'a, 'i>(
    n: Node<'a, 'i>,
    name: &'static str,
) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(move |c| {
        c.is_element() && c.tag_name().namespace().is_none() && c.tag_name().name() == name
    })
}

fn read_inertial(cx: &Ctx, link: Node) -> Result<Option<Inertial>, UrdfError> {
    let Some(i) = urdf_children(link, "inertial").next() else {
        return Ok(None);
    };
    let missing = |what: &str| UrdfError::Element {
        at: cx.at_node(i),
        element: "inertial".into(),
        message: format!("missing <{what}>"),
    };
    let mass = urdf_children(i, "mass")
        .next()
        .ok_or_else(|| missing("mass"))?;
    let mass_kg = cx.number(mass, "value", None, |m| m >= 0.0, "a finite mass >= 0 kg")?;
    let inertia = urdf_children(i, "inertia")
        .next()
        .ok_or_else(|| missing("inertia"))?;
    let mut v = [0.0; 6];
    for (k, name) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
        .iter()
        .enumerate()
    {
        let diagonal = k == 0 || k == 3 || k == 5;
        v[k] = if diagonal {
            cx.number(
                inertia,
                name,
                None,
                // Exported files carry rounding-size negatives (icub: -5.4e-20).
                |x| x >= -1e-12,
                "a finite moment >= 0 kg m^2",
            )?
        } else {
            cx.number(
                inertia,
                name,
                None,
                |_| true,
                "a finite product of inertia, kg m^2",
            )?
        };
    }
    let at = cx.at_node(inertia);
    Ok(Some(Inertial {
        origin: cx.origin(i)?,
        mass_kg,
        inertia_kg_m2: v,
        line_column: (at.line, at.column),
    }))
}

fn read_collision(cx: &Ctx, c: Node) -> Result<CollisionDesc, UrdfError> {
    let positive = |n: Node, a: &str| cx.number(n, a, None, |x| x > 0.0, "a finite size > 0 m");
    // A cylinder's or capsule's radius (> 0) and length (>= 0), m.
    let round = |n: Node| -> Result<(f64, f64), UrdfError> {
        let length = cx.number(n, "length", None, |x| x >= 0.0, "a finite length >= 0 m")?;
        Ok((positive(n, "radius")?, length))
    };
    let geometry = match urdf_children(c, "geometry").next() {
        None => None,
        Some(g) => {
            let shape = g
                .children()
                .find(|n| n.is_element() && n.tag_name().namespace().is_none());
            match shape {
                None => None,
                Some(s) => Some(match s.tag_name().name() {
                    "box" => {
                        let size = cx.vec3(s, "size", [f64::NAN; 3])?;
                        if !size.iter().all(|&x| x >= 0.0) {
                            return Err(cx.attr_err(
                                s,
                                "size",
                                s.attribute("size").unwrap_or(""),
                                "three finite sizes >= 0 m",
                            ));
                        }
                        Geometry::Box { size }
                    }
                    "cylinder" => {
                        let (radius, length) = round(s)?;
                        Geometry::Cylinder { radius, length }
                    }
                    "capsule" => {
                        let (radius, length) = round(s)?;
                        Geometry::Capsule { radius, length }
                    }
                    "sphere" => Geometry::Sphere {
                        radius: positive(s, "radius")?,
                    },
                    "mesh" => {
                        let scale = cx.vec3(s, "scale", [1.0; 3])?;
                        Geometry::Mesh {
                            filename: cx.required(s, "filename")?.to_string(),
                            scale,
                        }
                    }
                    other => {
                        return Err(UrdfError::Element {
                            at: cx.at_node(s),
                            element: other.to_string(),
                            message:
                                "unknown geometry (known: box, cylinder, sphere, capsule, mesh)"
                                    .into(),
                        })
                    }
                }),
            }
        }
    };
    Ok(CollisionDesc {
        name: c.attribute("name").map(str::to_string),
        origin: cx.origin(c)?,
        geometry,
        at: cx.at_node(c),
    })
}

fn read_joint(cx: &Ctx, j: Node, warnings: &mut Vec<String>) -> Result<JointDesc, UrdfError> {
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
    let (mut damping, mut friction) = (0.0, 0.0);
    if let Some(d) = urdf_children(j, "dynamics").next() {
        damping = cx.number(
            d,
            "damping",
            Some(0.0),
            |x| x >= 0.0,
            "a finite damping >= 0",
        )?;
        friction = cx.number(
            d,
            "friction",
            Some(0.0),
            |x| x >= 0.0,
            "a finite friction >= 0",
        )?;
    }
    let (mut effort_limit, mut velocity_limit, mut position_limits) = (None, None, None);
    if let Some(l) = urdf_children(j, "limit").next() {
        // One rule for both: URDF (and urdfdom, which pinocchio and ROS use) requires effort
        // and velocity in every <limit>.
        effort_limit = Some(cx.number(
            l,
            "effort",
            None,
            |x| x >= 0.0,
            "a finite effort >= 0 (required by URDF)",
        )?);
        velocity_limit = Some(cx.number(
            l,
            "velocity",
            None,
            |x| x >= 0.0,
            "a finite velocity >= 0 (required by URDF)",
        )?);
        let lower = cx.number(l, "lower", Some(0.0), |_| true, "a finite limit")?;
        let upper = cx.number(l, "upper", Some(0.0), |_| true, "a finite limit")?;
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
                position_limits = Some([lower, upper]);
            }
        }
    } else if kind == JointKind::Revolute || kind == JointKind::Prismatic {
        return Err(UrdfError::Element {
            at: cx.at_node(j),
            element: "joint".into(),
            message: format!("{ty} joint `{name}` needs a <limit> (URDF requires it)"),
        });
    }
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

fn check_unique<'a>(
    items: impl Iterator<Item = (&'a str, &'a Location)>,
    kind: &'static str,
) -> Result<(), UrdfError> {
    let mut seen: HashMap<&str, u32> = HashMap::new();
    for (name, at) in items {
        if let Some(&first_line) = seen.get(name) {
            return Err(UrdfError::DuplicateName {
                at: at.clone(),
                kind,
                name: name.to_string(),
                first_line,
            });
        }
        seen.insert(name, at.line);
    }
    Ok(())
}

impl UrdfDocument {
    /// Reads and checks a URDF. `file` labels errors (a path, or e.g. `<string>`).
    pub fn parse(xml: &str, file: &str) -> Result<Self, UrdfError> {
        // Whitespace before the XML declaration (pybullet_data's `diff_ring.urdf` has a blank
        // line there) is refused by XML, accepted by urdfdom, PyBullet and MuJoCo: blank the
        // declaration out (same length, so every line and column stays where it was).
        let blanked;
        let xml = match xml.trim_start().strip_prefix("<?xml") {
            Some(rest) if xml.len() != xml.trim_start().len() => match rest.find("?>") {
                Some(end) => {
                    let start = xml.len() - xml.trim_start().len();
                    let stop = start + "<?xml".len() + end + 2;
                    let blank: String = xml[start..stop]
                        .chars()
                        .map(|c| if c == '\n' { '\n' } else { ' ' })
                        .collect();
                    blanked = format!("{}{blank}{}", &xml[..start], &xml[stop..]);
                    blanked.as_str()
                }
                None => xml,
            },
            _ => xml,
        };
        let doc = roxmltree::Document::parse(xml).map_err(|e| {
            let p = e.pos();
            UrdfError::Xml {
                at: Location {
                    file: file.to_string(),
                    line: p.row,
                    column: p.col,
                },
                message: e.to_string(),
            }
        })?;
        let line_starts = std::iter::once(0)
            .chain(xml.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        let cx = Ctx {
            doc: &doc,
            file,
            line_starts,
            checkpoints: column_checkpoints(doc.input_text()),
        };
        let root = doc.root_element();
        if root.tag_name().name() != "robot" || root.tag_name().namespace().is_some() {
            return Err(UrdfError::Element {
                at: cx.at_node(root),
                element: qualified(root),
                message: "the root element must be <robot>".into(),
            });
        }
        let robot_name = cx.required(root, "name")?.to_string();
        let mut out = Self {
            file: file.to_string(),
            robot_name,
            links: vec![],
            joints: vec![],
            inducers: vec![],
            warnings: vec![],
        };
        for n in doc.descendants().filter(|n| n.is_element()) {
            if n.tag_name().namespace() != Some(INDUCER_NAMESPACE) {
                continue;
            }
            let parent = n.parent_element();
            let in_link = parent.is_some_and(|p| {
                p.tag_name().namespace().is_none()
                    && p.tag_name().name() == "link"
                    && p.parent_element() == Some(root)
            });
            if n.tag_name().name() != "inducer" {
                // Children of an inducer are checked by the inducer parser.
                if parent.is_some_and(|p| p.tag_name().namespace() == Some(INDUCER_NAMESPACE)) {
                    continue;
                }
                return Err(UrdfError::Element {
                    at: cx.at_node(n),
                    element: qualified(n),
                    message: "unknown element of the aerotail namespace (known: aerotail:inducer)"
                        .into(),
                });
            }
            if !in_link {
                return Err(UrdfError::Element {
                    at: cx.at_node(n),
                    element: qualified(n),
                    message: "an inducer must be a direct child of a <link> of the <robot>".into(),
                });
            }
        }
        for link in urdf_children(root, "link") {
            let name = cx.required(link, "name")?.to_string();
            for ind in link
                .children()
                .filter(|c| c.is_element() && c.tag_name().namespace() == Some(INDUCER_NAMESPACE))
            {
                out.inducers.push(parse_inducer(&cx, ind, &name)?);
            }
            out.links.push(LinkDesc {
                inertial: read_inertial(&cx, link)?,
                visuals: urdf_children(link, "visual").count(),
                collisions: urdf_children(link, "collision")
                    .map(|c| read_collision(&cx, c))
                    .collect::<Result<_, _>>()?,
                at: cx.at_node(link),
                name,
            });
        }
        for j in urdf_children(root, "joint") {
            out.joints.push(read_joint(&cx, j, &mut out.warnings)?);
        }
        check_unique(out.links.iter().map(|l| (l.name.as_str(), &l.at)), "link")?;
        check_unique(out.joints.iter().map(|j| (j.name.as_str(), &j.at)), "joint")?;
        check_unique(
            out.inducers.iter().map(|i| (i.name.as_str(), &i.at)),
            "inducer",
        )?;
        out.check_tree(&cx, root)?;
        Ok(out)
    }

    fn check_tree(&self, cx: &Ctx, root: Node) -> Result<(), UrdfError> {
        let tree = |message: String| UrdfError::Tree {
            file: self.file.clone(),
            message,
        };
        let joint_nodes: Vec<Node> = urdf_children(root, "joint").collect();
        let link_of: HashMap<&str, &LinkDesc> =
            self.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut parent_of: HashMap<&str, &JointDesc> = HashMap::new();
        let mut children_of: HashMap<&str, Vec<&str>> = HashMap::new();
        for (j, node) in self.joints.iter().zip(&joint_nodes) {
            for (role, link) in [("parent", &j.parent), ("child", &j.child)] {
                if !link_of.contains_key(link.as_str()) {
                    let e = urdf_children(*node, role).next().unwrap_or(*node);
                    return Err(UrdfError::MissingLink {
                        at: cx.at_node(e),
                        joint: j.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
            if j.parent == j.child {
                return Err(tree(format!(
                    "joint `{}` joins link `{}` to itself",
                    j.name, j.child
                )));
            }
            if let Some(first) = parent_of.insert(&j.child, j) {
                return Err(tree(format!(
                    "link `{}` is the child of two joints, `{}` and `{}`",
                    j.child, first.name, j.name
                )));
            }
            children_of.entry(&j.parent).or_default().push(&j.child);
        }
        let roots: Vec<&LinkDesc> = self
            .links
            .iter()
            .filter(|l| !parent_of.contains_key(l.name.as_str()))
            .collect();
        match roots.as_slice() {
            [] if !self.links.is_empty() => {
                return Err(tree("the joints form a cycle: no root link".into()))
            }
            [] => return Err(tree("the robot has no links".into())),
            [_] => {}
            many => {
                let names: Vec<&str> = many.iter().map(|l| l.name.as_str()).collect();
                return Err(tree(format!(
                    "several root links ({}): join them into one tree",
                    names.join(", ")
                )));
            }
        }
        // Every link must be reached from the root (each has one parent, so a link that is
        // not is on a cycle of joints): one walk down the tree, O(n).
        let mut reached: std::collections::HashSet<&str> = std::collections::HashSet::new();
        let mut stack = vec![roots[0].name.as_str()];
        while let Some(l) = stack.pop() {
            reached.insert(l);
            stack.extend(children_of.get(l).into_iter().flatten().copied());
        }
        if let Some(l) = self
            .links
            .iter()
            .find(|l| !reached.contains(l.name.as_str()))
        {
            return Err(tree(format!("link `{}` is on a cycle of joints", l.name)));
        }
        for j in self.joints.iter().filter(|j| j.kind != JointKind::Fixed) {
            let Some(child) = link_of.get(j.child.as_str()) else {
                continue;
            };
            if !child.inertial.is_some_and(|i| i.mass_kg > 0.0) {
                return Err(UrdfError::MissingInertial {
                    at: child.at.clone(),
                    link: child.name.clone(),
                    why: format!("child of the {:?} joint `{}`", j.kind, j.name).to_lowercase(),
                });
            }
        }
        Ok(())
    }

    /// Checks that the root link, or a link fixed to it, has mass: needed when the root moves
    /// (pinned or free-floating), not when it is bolted to the world.
    pub fn check_movable_root(&self) -> Result<(), UrdfError> {
        let Some(root_link) = self.root_link() else {
            return Err(UrdfError::Tree {
                file: self.file.clone(),
                message: "no root link".into(),
            });
        };
        let has_mass = |l: &LinkDesc| l.inertial.is_some_and(|i| i.mass_kg > 0.0);
        let link_of: HashMap<&str, &LinkDesc> =
            self.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut fixed_children: HashMap<&str, Vec<&str>> = HashMap::new();
        for j in self.joints.iter().filter(|j| j.kind == JointKind::Fixed) {
            fixed_children.entry(&j.parent).or_default().push(&j.child);
        }
        let mut group = vec![root_link.name.as_str()];
        let mut k = 0;
        while k < group.len() {
            let parent = group[k];
            group.extend(fixed_children.get(parent).into_iter().flatten().copied());
            k += 1;
        }
        if !group
            .iter()
            .any(|n| link_of.get(n).is_some_and(|l| has_mass(l)))
        {
            return Err(UrdfError::MissingInertial {
                at: root_link.at.clone(),
                link: root_link.name.clone(),
                why: "it is the root, pinned or free-floating, and no link fixed to it has mass"
                    .into(),
            });
        }
        Ok(())
    }

    /// The link of this name.
    pub fn link(&self, name: &str) -> Option<&LinkDesc> {
        self.links.iter().find(|l| l.name == name)
    }

    /// The joint whose child is `link` (none for the root).
    pub fn parent_joint(&self, link: &str) -> Option<&JointDesc> {
        self.joints.iter().find(|j| j.child == link)
    }

    /// The root link (the one no joint moves). A checked document has exactly one.
    pub fn root_link(&self) -> Option<&LinkDesc> {
        let children: std::collections::HashSet<&str> =
            self.joints.iter().map(|j| j.child.as_str()).collect();
        self.links
            .iter()
            .find(|l| !children.contains(l.name.as_str()))
    }

    /// The document's tree, computed once in time linear in the links: each link's parent
    /// joint, children and pose in the root. Use it wherever many links are looked up (the
    /// per-link [`Self::parent_joint`] and [`Self::link_pose_in_root`] search the joints: a
    /// loop over them is quadratic, 2.85 s for 1,000 fixed links).
    pub fn tree(&self) -> KinematicTree<'_> {
        let mut parent: HashMap<&str, &JointDesc> = HashMap::with_capacity(self.joints.len());
        let mut children: HashMap<&str, Vec<&JointDesc>> = HashMap::new();
        for j in &self.joints {
            parent.insert(j.child.as_str(), j);
            children.entry(j.parent.as_str()).or_default().push(j);
        }
        let mut pose: HashMap<&str, Isometry3<f64>> = HashMap::with_capacity(self.links.len());
        let mut stack: Vec<&str> = self
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent.contains_key(l))
            .collect();
        for &r in &stack {
            pose.insert(r, Isometry3::identity());
        }
        while let Some(link) = stack.pop() {
            let at = pose[link];
            for j in children.get(link).into_iter().flatten() {
                // A checked document is a tree: every child is reached once.
                if pose
                    .insert(j.child.as_str(), at * j.origin.isometry())
                    .is_none()
                {
                    stack.push(j.child.as_str());
                }
            }
        }
        KinematicTree {
            parent,
            children,
            pose,
        }
    }

    /// The pose of `link`'s frame in the root link's frame, all joints at zero displacement.
    pub fn link_pose_in_root(&self, link: &str) -> Isometry3<f64> {
        let mut pose = Isometry3::identity();
        let mut cur = link;
        let mut steps = 0;
        while let Some(j) = self.parent_joint(cur) {
            pose = j.origin.isometry() * pose;
            cur = &j.parent;
            steps += 1;
            if steps > self.links.len() {
                break;
            }
        }
        pose
    }
}

/// A unit 3-vector from an array (the axis of a checked joint is already unit).
pub(super) fn vector(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// What a number beyond single precision is told: rapier holds every length, mass and inertia
/// as an `f32`.
const SINGLE: &str = "numbers finite in single precision (|x| <= 3.4e38: rapier holds them as f32)";

/// Finite as an `f32`.
fn single(x: f64) -> bool {
    x.is_finite() && x.abs() <= f32::MAX as f64
}

/// A document's tree ([`UrdfDocument::tree`]): lookups by link name in constant time.
#[derive(Clone, Debug)]
pub struct KinematicTree<'a> {
    parent: HashMap<&'a str, &'a JointDesc>,
    children: HashMap<&'a str, Vec<&'a JointDesc>>,
    pose: HashMap<&'a str, Isometry3<f64>>,
}

impl<'a> KinematicTree<'a> {
    /// The joint whose child is `link` (`None` for the root).
    pub fn parent_joint(&self, link: &str) -> Option<&'a JointDesc> {
        self.parent.get(link).copied()
    }

    /// The joints whose parent is `link`.
    pub fn child_joints(&self, link: &str) -> &[&'a JointDesc] {
        self.children.get(link).map_or(&[], Vec::as_slice)
    }

    /// `link`'s frame in the root's, all joints at zero (identity for a link not in the tree).
    pub fn pose_in_root(&self, link: &str) -> Isometry3<f64> {
        self.pose
            .get(link)
            .copied()
            .unwrap_or_else(Isometry3::identity)
    }

    /// `link` and every link below it.
    pub fn subtree(&self, link: &'a str) -> std::collections::HashSet<&'a str> {
        let mut out = std::collections::HashSet::new();
        let mut stack = vec![link];
        while let Some(l) = stack.pop() {
            if out.insert(l) {
                stack.extend(self.child_joints(l).iter().map(|j| j.child.as_str()));
            }
        }
        out
    }
}
