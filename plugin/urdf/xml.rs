//! The XML reading shared by the URDF's parts: where a node is (file, line, column), its
//! attributes read as checked numbers, `<origin>`, and the element names errors quote.
//!
//! The lowest file of the reader: the document, its links, joints and the inducer extension
//! all read through it, and it uses none of them.

use std::borrow::Cow;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use roxmltree::Node;

use super::error::{Location, UrdfError};

/// The XML namespace of the extension (bind it to a prefix, conventionally `aerotail`).
pub const INDUCER_NAMESPACE: &str = "urn:aerotail:urdf:1";

/// A URDF `<origin>`: translation (m) and fixed-axis roll, pitch, yaw (rad), `R = Rz(y) Ry(p) Rx(r)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Origin {
    /// Translation, m.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw about the fixed x, y, z axes, rad.
    pub rpy: [f64; 3],
}

impl Origin {
    /// The pose (child frame in parent frame), f64.
    pub fn pose(&self) -> rapier3d::glamx::DPose3 {
        crate::rapier::inertia::dpose_of(&self.isometry())
    }

    /// The pose as the loader's nalgebra isometry.
    pub(crate) fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.xyz;
        let [r, p, w] = self.rpy;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        )
    }
}

/// `xml` with a leading XML declaration blanked out when whitespace precedes it.
///
/// Whitespace before the XML declaration (pybullet_data's `diff_ring.urdf` has a blank line
/// there) is refused by XML, accepted by urdfdom, PyBullet and MuJoCo: blank the declaration
/// out (same length, so every line and column stays where it was).
pub(super) fn blank_late_declaration(xml: &str) -> Cow<'_, str> {
    let trimmed = xml.trim_start();
    let Some(rest) = trimmed.strip_prefix("<?xml") else {
        return Cow::Borrowed(xml);
    };
    if xml.len() == trimmed.len() {
        return Cow::Borrowed(xml);
    }
    let Some(end) = rest.find("?>") else {
        return Cow::Borrowed(xml);
    };
    let start = xml.len() - trimmed.len();
    let stop = start + "<?xml".len() + end + 2;
    let blank: String = xml[start..stop]
        .chars()
        .map(|c| if c == '\n' { '\n' } else { ' ' })
        .collect();
    Cow::Owned(format!("{}{blank}{}", &xml[..start], &xml[stop..]))
}

/// The XML tree of `xml`, or [`UrdfError::Xml`] at roxmltree's position in `file`.
pub(super) fn parse_xml<'i>(
    xml: &'i str,
    file: &str,
) -> Result<roxmltree::Document<'i>, UrdfError> {
    roxmltree::Document::parse(xml).map_err(|e| {
        let p = e.pos();
        UrdfError::Xml {
            at: Location {
                file: file.to_string(),
                line: p.row,
                column: p.col,
            },
            message: e.to_string(),
        }
    })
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

impl<'a, 'i> Ctx<'a, 'i> {
    /// The context of `doc`, whose errors name `file`.
    pub fn new(doc: &'a roxmltree::Document<'i>, file: &'a str) -> Self {
        let text = doc.input_text();
        Ctx {
            doc,
            file,
            line_starts: std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
            checkpoints: column_checkpoints(text),
        }
    }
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

    /// The location of the start of `n`.
    pub fn at_node(&self, n: Node) -> Location {
        self.at(n.range().start)
    }

    /// [`UrdfError::Attribute`] at the attribute `attribute` of `n` (at `n` without it).
    pub fn attr_err(&self, n: Node, attribute: &str, value: &str, expected: &str) -> UrdfError {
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

    /// The attribute `attr` of `n`, which must be present.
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

    /// The `<origin>` child of `parent` (identity without one).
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

/// What a number beyond single precision is told: rapier holds every length, mass and inertia
/// as an `f32`.
const SINGLE: &str = "numbers finite in single precision (|x| <= 3.4e38: rapier holds them as f32)";

/// Finite as an `f32`.
fn single(x: f64) -> bool {
    x.is_finite() && x.abs() <= f32::MAX as f64
}
