//! A URDF `<link>`: its `<inertial>` (f64) and its `<collision>` shapes, read and checked.

use nalgebra::Matrix3;
use roxmltree::Node;

use super::error::{Location, UrdfError};
use super::xml::{urdf_children, Ctx, Origin};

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
            com_local_m: self.origin.isometry().translation.vector.into(),
            inertia_com_local_kg_m2: self.inertia_link_frame_na().into(),
        }
    }

    /// The inertia tensor about the centre of mass, in the link frame, kg·m².
    pub fn inertia_link_frame(&self) -> rapier3d::glamx::DMat3 {
        self.inertia_link_frame_na().into()
    }

    /// [`Self::inertia_link_frame`] as nalgebra's matrix.
    pub(crate) fn inertia_link_frame_na(&self) -> Matrix3<f64> {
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

/// The `<link>` `n` named `name` (its inducers are read by the document).
pub(super) fn read_link(cx: &Ctx, n: Node, name: String) -> Result<LinkDesc, UrdfError> {
    Ok(LinkDesc {
        inertial: read_inertial(cx, n)?,
        visuals: urdf_children(n, "visual").count(),
        collisions: urdf_children(n, "collision")
            .map(|c| read_collision(cx, c))
            .collect::<Result<_, _>>()?,
        at: cx.at_node(n),
        name,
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
    let geometry = match urdf_children(c, "geometry").next() {
        None => None,
        Some(g) => g
            .children()
            .find(|n| n.is_element() && n.tag_name().namespace().is_none())
            .map(|s| read_geometry(cx, s))
            .transpose()?,
    };
    Ok(CollisionDesc {
        name: c.attribute("name").map(str::to_string),
        origin: cx.origin(c)?,
        geometry,
        at: cx.at_node(c),
    })
}

/// The shape element `s` of a `<geometry>`.
fn read_geometry(cx: &Ctx, s: Node) -> Result<Geometry, UrdfError> {
    let positive = |n: Node, a: &str| cx.number(n, a, None, |x| x > 0.0, "a finite size > 0 m");
    // A cylinder's or capsule's radius (> 0) and length (>= 0), m.
    let round = |n: Node| -> Result<(f64, f64), UrdfError> {
        let length = cx.number(n, "length", None, |x| x >= 0.0, "a finite length >= 0 m")?;
        Ok((positive(n, "radius")?, length))
    };
    Ok(match s.tag_name().name() {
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
                message: "unknown geometry (known: box, cylinder, sphere, capsule, mesh)".into(),
            })
        }
    })
}
