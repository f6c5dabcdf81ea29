//! [`InducerBuilder`]: a drag inducer described field by field, checked once when it is built
//! or inserted, like rapier's `ColliderBuilder`.

use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::math::{Pose, Rotation, Vector};

use super::attached::AttachedInducer;
use super::set::DragError;
use crate::aero::{DragCoefficients, FlatPlateLift, Inducer, InducerError};

/// A drag inducer to put on a rigid body: a flat face of an area, with a drag coefficient per
/// side, optionally a span (strip integration) and flat-plate lift, and its frame on the body.
///
/// ```
/// use aerotail::drag::{DragInducerSet, InducerBuilder};
/// use rapier3d::prelude::*;
///
/// let mut world = PhysicsWorld::new();
/// let (body, _) = world.insert(RigidBodyBuilder::dynamic(), ColliderBuilder::ball(0.1));
/// let mut drag = DragInducerSet::new();
/// let face = InducerBuilder::new(0.04) // m²
///     .cd(2.0, 2.0) // C_D with the normal's side leading, and with the other side leading
///     .normal(Vector::Y); // the face normal in the body's frame
/// let handle = drag.insert_with_parent(face, body)?;
/// assert_eq!(drag.get(handle).unwrap().inducer.area_m2, 0.04);
/// # Ok::<(), aerotail::drag::DragError>(())
/// ```
///
/// Nothing is checked until [`build`](Self::build) (or
/// [`DragInducerSet::insert_with_parent`](super::DragInducerSet::insert_with_parent), which
/// builds): then every field is, and the first bad one is an error that names it and says what was
/// expected. Nothing is filled in silently, with two documented exceptions: the frame is the
/// body's own frame (identity: origin at the body's origin, normal along its `+z`) until
/// [`frame`](Self::frame), [`origin`](Self::origin) or [`normal`](Self::normal) says otherwise,
/// and a span is divided into [`Inducer::DEFAULT_SPAN_SAMPLES`] strips unless
/// [`span_samples`](Self::span_samples) says otherwise. The drag coefficients have no default:
/// a builder without [`cd`](Self::cd) is an error.
#[derive(Clone, Copy, Debug, PartialEq)]
#[must_use]
pub struct InducerBuilder {
    area_m2: f64,
    cd: Option<DragCoefficients>,
    span_m: Option<f64>,
    span_samples: Option<usize>,
    lift: Option<FlatPlateLift>,
    frame_local: Pose,
    /// Set by [`normal`](Self::normal): the frame's rotation turns `+z` onto it when built.
    normal: Option<Vector>,
}

impl InducerBuilder {
    /// A face of `area_m2` (m², finite and `>= 0`), lumped at its frame's origin.
    pub fn new(area_m2: f64) -> Self {
        Self {
            area_m2,
            cd: None,
            span_m: None,
            span_samples: None,
            lift: None,
            frame_local: Pose::IDENTITY,
            normal: None,
        }
    }

    /// The paper's face ([`Inducer::paper_face`]: 5 cm², `C_D = 2` on both sides, lumped), in
    /// the body's frame until [`frame`](Self::frame) or [`normal`](Self::normal) moves it.
    pub fn paper_face() -> Self {
        Self::from_inducer(Inducer::paper_face())
    }

    /// A builder holding `inducer`'s area, coefficients and span (checked when built).
    pub fn from_inducer(inducer: Inducer) -> Self {
        Self {
            area_m2: inducer.area_m2,
            cd: Some(inducer.cd),
            span_m: inducer.span_m,
            span_samples: inducer.span_m.map(|_| inducer.span_samples),
            ..Self::new(inducer.area_m2)
        }
    }

    /// The drag coefficients (dimensionless, each finite and `>= 0`): `front` when the face
    /// moves along its normal (`+z` of its frame, the normal's side leading), `back` when it
    /// moves the other way. A long flat plate has about 2.0 both ways; the paper's
    /// semi-circular prism about 2.3 with its hollow side leading and 1.2 the other way.
    pub fn cd(mut self, front: f64, back: f64) -> Self {
        self.cd = Some(DragCoefficients { front, back });
        self
    }

    /// Strip-integrates the face over `span_m` (m, finite and `> 0`) along its frame's `x`,
    /// centred on the origin (Gauss–Legendre, [`Inducer::DEFAULT_SPAN_SAMPLES`] strips unless
    /// [`span_samples`](Self::span_samples) is set).
    pub fn span(mut self, span_m: f64) -> Self {
        self.span_m = Some(span_m);
        self
    }

    /// The number of strips of the span (1..=8). Needs [`span`](Self::span).
    pub fn span_samples(mut self, samples: usize) -> Self {
        self.span_samples = Some(samples);
        self
    }

    /// Flat-plate lift on top of the normal drag (`cl_max` finite and `>= 0`): see
    /// [`FlatPlateLift`]. A face with lift takes the Newton path of the solve.
    pub fn lift(mut self, lift: FlatPlateLift) -> Self {
        self.lift = Some(lift);
        self
    }

    /// The inducer frame relative to the body's pose (its origin, not its centre of mass): the
    /// frame's `+z` is the face normal, its `x` the span. Translation in m; finite, with a
    /// non-degenerate rotation (normalised when built). Replaces an earlier
    /// [`normal`](Self::normal) and [`origin`](Self::origin).
    pub fn frame(mut self, frame_local: Pose) -> Self {
        self.frame_local = frame_local;
        self.normal = None;
        self
    }

    /// The frame's origin relative to the body's pose, m (keeps the frame's rotation).
    pub fn origin(mut self, origin_local: Vector) -> Self {
        self.frame_local.translation = origin_local;
        self
    }

    /// The face normal in the body's frame (finite and non-zero; its length does not matter):
    /// the frame's rotation becomes the shortest arc from `+z` onto it (so its span axis `x`
    /// follows from that arc; use [`frame`](Self::frame) to choose the span's direction).
    /// Replaces the rotation of an earlier [`frame`](Self::frame).
    pub fn normal(mut self, normal_local: Vector) -> Self {
        self.normal = Some(normal_local);
        self
    }

    /// Checks every field and returns the inducer as attached to `body`. The first bad field is
    /// an error naming it: `area_m2`, `cd` (not set), `cd_front`, `cd_back`, `span_m`,
    /// `span_samples`, `cl_max`, `normal` or `frame_local`.
    pub fn build(&self, body: RigidBodyHandle) -> Result<AttachedInducer, DragError> {
        let cd = self.cd.ok_or(DragError::Unset {
            field: "cd",
            expected: "the drag coefficients, .cd(front, back), each finite and >= 0",
        })?;
        if self.span_m.is_none() && self.span_samples.is_some() {
            return Err(DragError::Unset {
                field: "span_m",
                expected: "a span, .span(m), for span_samples to divide",
            });
        }
        let inducer = Inducer {
            area_m2: self.area_m2,
            cd,
            span_m: self.span_m,
            span_samples: (self.span_samples).unwrap_or(Inducer::DEFAULT_SPAN_SAMPLES),
        };
        inducer.validate()?;
        if let Some(lift) = self.lift {
            check_lift(lift)?;
        }
        let mut frame_local = self.frame_local;
        if let Some(n) = self.normal {
            let length = n.length();
            if !(n.is_finite() && length.is_finite() && length > 0.0) {
                return Err(DragError::Inducer(InducerError::Invalid {
                    field: "normal",
                    value: length as f64,
                    expected: "a finite, non-zero face normal in the body's frame",
                }));
            }
            frame_local.rotation = Rotation::from_rotation_arc(Vector::Z, n / length);
        }
        let frame_local = checked_frame(frame_local)?;
        Ok(AttachedInducer {
            body,
            frame_local,
            inducer,
            lift: self.lift,
        })
    }
}

impl From<Inducer> for InducerBuilder {
    fn from(inducer: Inducer) -> Self {
        Self::from_inducer(inducer)
    }
}

/// `Ok` for a lift coefficient that is finite and `>= 0`.
pub(crate) fn check_lift(lift: FlatPlateLift) -> Result<(), DragError> {
    if lift.cl_max.is_finite() && lift.cl_max >= 0.0 {
        Ok(())
    } else {
        Err(DragError::Inducer(InducerError::Invalid {
            field: "cl_max",
            value: lift.cl_max,
            expected: "a finite lift coefficient >= 0",
        }))
    }
}

/// The frame with its rotation normalised, or [`DragError::Frame`] if it is not finite.
pub(crate) fn checked_frame(frame_local: Pose) -> Result<Pose, DragError> {
    let p = frame_local;
    if !(p.translation.is_finite() && p.rotation.is_finite() && p.rotation.length_squared() > 0.5) {
        return Err(DragError::Frame);
    }
    let mut p = p;
    p.rotation = p.rotation.normalize();
    Ok(p)
}
