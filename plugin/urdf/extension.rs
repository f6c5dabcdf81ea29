//! The drag-inducer extension: `<aerotail:inducer>` elements inside `<link>`.
//!
//! ```xml
//! <robot name="r" xmlns:aerotail="urn:aerotail:urdf:1">
//!   <link name="tail">
//!     <aerotail:inducer name="tip" area="5e-4" cd_front="2.0" cd_back="2.0">
//!       <origin xyz="0.05 0 0" rpy="3.141592653589793 0 0"/>
//!     </aerotail:inducer>
//!   </link>
//! </robot>
//! ```
//!
//! | attribute | meaning | unit | default |
//! | --- | --- | --- | --- |
//! | `name` | unique among inducers | | required |
//! | `area` | face area `A` | m² | required |
//! | `cd_front` | `C_D` when the face moves along its `+z` normal | 1 | required |
//! | `cd_back` | `C_D` when it moves along `−z` | 1 | `cd_front` |
//! | `span` | length along local `x` for strip integration | m | none (lumped) |
//! | `span_samples` | Gauss–Legendre strips, 1..=8 | | 4 |
//!
//! The child `<origin xyz rpy>` (plain URDF, no prefix) is the inducer frame in the link frame:
//! its `z` axis is the face normal, a span runs along its `x` axis, centred on its origin.
//! urdf-rs, urdfdom and other URDF tools skip elements they do not know inside `<link>`, so a
//! file with inducers stays a valid URDF. Its namespace, [`INDUCER_NAMESPACE`](super::xml::INDUCER_NAMESPACE), is in `xml.rs`
//! (the element names errors quote use it).

use roxmltree::Node;

use super::error::{Location, UrdfError};
use super::xml::{qualified, urdf_children, Ctx, Origin};
use crate::aero::{DragCoefficients, Inducer};

const ATTRIBUTES: [&str; 6] = [
    "name",
    "area",
    "cd_front",
    "cd_back",
    "span",
    "span_samples",
];

/// An inducer as declared in a URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct InducerDesc {
    /// Its name (unique in the file).
    pub name: String,
    /// The link that carries it.
    pub link: String,
    /// The inducer frame in the link frame (`z` = face normal).
    pub origin: Origin,
    /// The face: area, coefficients, span (validated).
    pub inducer: Inducer,
    /// Where it is declared.
    pub at: Location,
}

pub(super) fn parse_inducer(cx: &Ctx, n: Node, link: &str) -> Result<InducerDesc, UrdfError> {
    let at = cx.at_node(n);
    for a in n.attributes() {
        if a.namespace().is_some() || !ATTRIBUTES.contains(&a.name()) {
            return Err(UrdfError::Attribute {
                at: cx.at(a.range().start),
                element: qualified(n),
                attribute: a.name().to_string(),
                value: a.value().to_string(),
                expected: format!("one of the known attributes ({})", ATTRIBUTES.join(", ")),
            });
        }
    }
    let mut origins = 0;
    for c in n.children() {
        if c.is_text() && c.text().is_some_and(|t| t.trim().is_empty()) || c.is_comment() {
            continue;
        }
        let is_origin =
            c.is_element() && c.tag_name().namespace().is_none() && c.tag_name().name() == "origin";
        if is_origin {
            origins += 1;
        }
        if !is_origin || origins > 1 {
            return Err(UrdfError::Element {
                at: cx.at_node(c),
                element: qualified(n),
                message: if is_origin {
                    "more than one <origin>".into()
                } else {
                    "unexpected content: an inducer holds only one <origin>".into()
                },
            });
        }
    }
    let name = cx.required(n, "name")?.to_string();
    let any = |_: f64| true;
    let area_m2 = cx.number(n, "area", None, any, "a finite area, m^2")?;
    let front = cx.number(n, "cd_front", None, any, "a finite drag coefficient")?;
    let back = cx.number(n, "cd_back", Some(front), any, "a finite drag coefficient")?;
    let span_m = match n.attribute("span") {
        None => None,
        Some(_) => Some(cx.number(n, "span", None, any, "a finite length, m")?),
    };
    let span_samples = match n.attribute("span_samples") {
        None => Inducer::DEFAULT_SPAN_SAMPLES,
        Some(s) => s
            .trim()
            .parse::<usize>()
            .map_err(|_| UrdfError::Attribute {
                at: at.clone(),
                element: qualified(n),
                attribute: "span_samples".into(),
                value: s.to_string(),
                expected: "a whole number of strips, 1..=8".into(),
            })?,
    };
    let inducer = Inducer {
        area_m2,
        cd: DragCoefficients { front, back },
        span_m,
        span_samples,
    };
    inducer.validate().map_err(|reason| UrdfError::Inducer {
        at: at.clone(),
        name: name.clone(),
        link: link.to_string(),
        reason,
    })?;
    let origin = match urdf_children(n, "origin").next() {
        None => Origin::default(),
        Some(_) => cx.origin(n)?,
    };
    Ok(InducerDesc {
        name,
        link: link.to_string(),
        origin,
        inducer,
        at,
    })
}
