//! True mass properties on rapier bodies: the mass, centre of mass and full inertia tensor you
//! give are the ones rapier integrates, at any scale.
//!
//! # Why
//!
//! rapier 0.36 keeps a body's inertia as principal moments and a principal frame, and finds them
//! by diagonalising a 3×3 tensor with glamx 0.3 (`MassProperties::with_inertia_matrix`, and every
//! sum of two mass properties, e.g. a collider's and the body's own). That eigenvector step
//! falls back to the unturned axes when its cross products fall below an absolute `1e-20`,
//! which they do for any tensor whose eigenvalue gaps are below about 1e-5 kg·m²: the moments
//! come back sorted on `x, y, z`, whatever their true axes. A thin upright 1 g leg,
//! `diag(5.5e-7, 5.5e-7, 2e-9)`, becomes `2e-9` about `x`; `diag(3, 2, 1)·1e-6` is out by 67 %;
//! a rotated gram-scale tensor loses its rotation (test `upstream_rapier_permutes_small_inertias`
//! shows the upstream behaviour, so it can be reported and this module dropped).
//!
//! # How
//!
//! [`set_body_mass_properties`] (and [`TrueMassProperties`] for bodies whose colliders change)
//! computes the body's total mass properties in f64 (its own, plus each attached collider's
//! density-derived mass, by the parallel-axis theorem), diagonalises the tensor in f64
//! (nalgebra), and hands rapier the principal moments and frame directly
//! (`MassProperties::with_principal_inertia_frame`, which does not diagonalise). To keep rapier
//! from summing again, every attached collider is made massless *and* placed at the body
//! origin: rapier's sum returns the other operand unchanged only when one is exactly zero, and a
//! massless collider away from the origin is not (its centre of mass is its position). A collider
//! with a non-identity pose keeps its geometry exactly: its shape becomes a one-part compound
//! holding the original shape at the original pose (a compound collider has its parts' poses
//! premultiplied instead; a triangle mesh has its vertices moved).
//!
//! | quantity | formula | unit |
//! | --- | --- | --- |
//! | total mass | `m = Σ mᵢ` | kg |
//! | centre of mass (body frame) | `c = Σ mᵢ cᵢ / m` | m |
//! | inertia about `c` (body axes) | `I = Σ Rᵢ Iᵢ Rᵢᵀ + mᵢ (\|dᵢ\|² 1 − dᵢ dᵢᵀ)`, `dᵢ = cᵢ − c` | kg·m² |
//! | principal frame | `I = Q diag(λ) Qᵀ`, `det Q = +1` (f64 symmetric eigen) | kg·m², rad |
//!
//! Plausibility, checked by [`BodyMassProperties::validate`]: every value finite, `m ≥ 0`, the
//! tensor symmetric, its eigenvalues `λ ≥ 0` (positive semi-definite, to a relative 1e-9 of the
//! trace) and the triangle inequality `λᵢ + λⱼ ≥ λₖ` (to the same tolerance).
//!
//! What it cannot fix: a collider whose shape mass properties parry itself computes with the
//! same eigen step (a convex polyhedron or triangle mesh *with a density*) enters the sum with
//! parry's principal frame; primitive shapes (ball, cuboid, cylinder, capsule, cone) are exact.
//!
//! # Example
//! ```
//! use aerotail::rapier::{set_body_mass_properties, BodyMassProperties};
//! use rapier3d::glamx::{DMat3, DVec3};
//! use rapier3d::prelude::*;
//!
//! let mut bodies = RigidBodySet::new();
//! let mut colliders = ColliderSet::new();
//! let leg = bodies.insert(RigidBodyBuilder::dynamic());
//! // A collider 4 cm up the leg: rapier alone would re-diagonalise and lose the axes.
//! colliders.insert_with_parent(
//!     ColliderBuilder::capsule_z(0.04, 0.002).density(0.0).translation(Vector::new(0.0, 0.0, 0.04)),
//!     leg,
//!     &mut bodies,
//! );
//! let thin_rod = BodyMassProperties::new(
//!     0.001,
//!     DVec3::new(0.0, 0.0, 0.04),
//!     DMat3::from_diagonal(DVec3::new(5.5e-7, 5.5e-7, 2e-9)),
//! )?;
//! set_body_mass_properties(&mut bodies, &mut colliders, leg, &thin_rod)?;
//! let back = BodyMassProperties::of_body(&bodies[leg]);
//! assert!((back.inertia_com_local_kg_m2.z_axis.z - 2e-9).abs() < 1e-15); // yaw stays yaw
//! # Ok::<(), aerotail::rapier::InertiaError>(())
//! ```

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, SymmetricEigen, UnitQuaternion, Vector3};
use rapier3d::dynamics::RigidBodyAdditionalMassProps;
use rapier3d::glamx::{DMat3, DPose3, DQuat, DVec3};
use rapier3d::math::{Pose, Real, Rotation, Vector};
use rapier3d::parry::shape::{ShapeType, TriMesh};
use rapier3d::prelude::{
    ColliderHandle, ColliderSet, MassProperties, RigidBody, RigidBodyHandle, RigidBodySet,
    SharedShape,
};

/// Relative tolerance of the plausibility checks (of the tensor's trace).
const PLAUSIBLE_REL: f64 = 1e-9;

/// Why mass properties were refused or could not be kept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InertiaError {
    /// A value is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NotFinite {
        /// Which value (`mass_kg`, `com_local_m`, `inertia_kg_m2`).
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The mass is negative.
    #[error("mass {mass_kg} kg is negative: expected a mass >= 0")]
    NegativeMass {
        /// The mass, kg.
        mass_kg: f64,
    },
    /// The tensor is not symmetric.
    #[error("inertia tensor is not symmetric: entry ({row}, {col}) differs from ({col}, {row})")]
    NotSymmetric {
        /// Row of the first differing entry.
        row: usize,
        /// Column of the first differing entry.
        col: usize,
    },
    /// An eigenvalue is negative: no body has such an inertia.
    #[error("inertia tensor is not positive semi-definite: principal moments {moments:?} kg m^2")]
    NotPositiveDefinite {
        /// The principal moments, ascending, kg·m².
        moments: [f64; 3],
    },
    /// `λᵢ + λⱼ < λₖ`: no mass distribution has these moments.
    #[error(
        "principal moments {moments:?} kg m^2 break the triangle inequality (each must be <= the sum of the other two)"
    )]
    TriangleInequality {
        /// The principal moments, ascending, kg·m².
        moments: [f64; 3],
    },
    /// The body handle is not in the set.
    #[error("rigid body {0:?} is not in the set")]
    NoBody(RigidBodyHandle),
    /// The body's additional mass was given as a mass only (`RigidBodyBuilder::additional_mass`),
    /// whose inertia rapier derives from the shapes: set full mass properties instead.
    #[error(
        "rigid body {0:?} has an additional mass without an inertia; set its full mass properties"
    )]
    MassOnly(RigidBodyHandle),
    /// A collider's shape cannot be moved to the body origin without changing it.
    #[error("collider {collider:?} ({shape:?}) away from its body's origin cannot be re-expressed at the origin")]
    UnsupportedCollider {
        /// The collider.
        collider: ColliderHandle,
        /// Its shape type.
        shape: ShapeType,
    },
}

/// Mass properties in f64: a mass, a centre of mass and the inertia tensor about it, in glam's
/// f64 types (rapier's and Bevy's). The maths (sums, rotations, the eigen-decomposition) is
/// nalgebra's inside, on exact copies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the body frame, m.
    pub com_local_m: DVec3,
    /// Inertia tensor about the centre of mass, in body axes, kg·m².
    pub inertia_com_local_kg_m2: DMat3,
}

impl Default for BodyMassProperties {
    fn default() -> Self {
        Self::ZERO
    }
}

impl BodyMassProperties {
    /// No mass.
    pub const ZERO: Self = Self {
        mass_kg: 0.0,
        com_local_m: DVec3::ZERO,
        inertia_com_local_kg_m2: DMat3::ZERO,
    };

    /// Checked mass properties (see [`Self::validate`]).
    pub fn new(
        mass_kg: f64,
        com_local_m: DVec3,
        inertia_com_local_kg_m2: DMat3,
    ) -> Result<Self, InertiaError> {
        let p = Self {
            mass_kg,
            com_local_m,
            inertia_com_local_kg_m2,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks that every value is finite and the mass `>= 0`.
    pub fn check_finite(&self) -> Result<(), InertiaError> {
        let finite = |what, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(InertiaError::NotFinite { what, value: v })
            }
        };
        finite("mass_kg", self.mass_kg)?;
        for v in self.com_local_m.to_array() {
            finite("com_local_m", v)?;
        }
        for v in self.inertia_com_local_kg_m2.to_cols_array() {
            finite("inertia_kg_m2", v)?;
        }
        if self.mass_kg < 0.0 {
            return Err(InertiaError::NegativeMass {
                mass_kg: self.mass_kg,
            });
        }
        Ok(())
    }

    /// Checks finiteness, `m ≥ 0`, symmetry, positive semi-definiteness and the triangle
    /// inequality (each to a relative 1e-9 of the trace).
    pub fn validate(&self) -> Result<(), InertiaError> {
        self.check_finite()?;
        let i = &self.inertia();
        let scale = i.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        for r in 0..3 {
            for c in r + 1..3 {
                if (i[(r, c)] - i[(c, r)]).abs() > PLAUSIBLE_REL * scale {
                    return Err(InertiaError::NotSymmetric { row: r, col: c });
                }
            }
        }
        let moments = self.principal().0;
        let tol = PLAUSIBLE_REL * (moments[0].abs() + moments[1].abs() + moments[2].abs());
        if moments[0] < -tol {
            return Err(InertiaError::NotPositiveDefinite { moments });
        }
        if moments[0] + moments[1] < moments[2] - tol {
            return Err(InertiaError::TriangleInequality { moments });
        }
        Ok(())
    }

    /// A point mass at `com_local_m`.
    pub fn point(mass_kg: f64, com_local_m: DVec3) -> Self {
        Self {
            mass_kg,
            com_local_m,
            inertia_com_local_kg_m2: DMat3::ZERO,
        }
    }

    /// The centre of mass as nalgebra computes with it (an exact copy).
    pub(crate) fn com(&self) -> Vector3<f64> {
        self.com_local_m.into()
    }

    /// The inertia tensor as nalgebra computes with it (an exact copy).
    pub(crate) fn inertia(&self) -> Matrix3<f64> {
        self.inertia_com_local_kg_m2.into()
    }

    /// Mass properties of nalgebra values.
    pub(crate) fn of_na(mass_kg: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self {
            mass_kg,
            com_local_m: com.into(),
            inertia_com_local_kg_m2: inertia.into(),
        }
    }

    /// The same mass distribution seen from a frame in which the current frame has the pose
    /// `pose` (centre of mass moved, tensor rotated: `R I Rᵀ`).
    pub fn transformed(&self, pose: &DPose3) -> Self {
        self.transformed_na(&na_isometry(pose))
    }

    /// [`Self::transformed`] by an nalgebra isometry.
    pub(crate) fn transformed_na(&self, pose: &Isometry3<f64>) -> Self {
        let r = pose.rotation.to_rotation_matrix();
        Self::of_na(
            self.mass_kg,
            pose.transform_point(&self.com().into()).coords,
            r.matrix() * self.inertia() * r.matrix().transpose(),
        )
    }

    /// The sum of two mass distributions in the same frame (parallel-axis theorem).
    pub fn add(&self, other: &Self) -> Self {
        let m = self.mass_kg + other.mass_kg;
        if m <= 0.0 {
            return Self::of_na(self.mass_kg, self.com(), self.inertia() + other.inertia());
        }
        let c = (self.com() * self.mass_kg + other.com() * other.mass_kg) / m;
        let shift = |p: &Self| {
            let d = p.com() - c;
            p.inertia() + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass_kg
        };
        Self::of_na(m, c, shift(self) + shift(other))
    }

    /// Principal moments (ascending, kg·m²) and the rotation `Q` whose columns are the principal
    /// axes in the body frame (`det Q = +1`), in f64.
    pub fn principal(&self) -> ([f64; 3], DQuat) {
        let (moments, q) = self.principal_na();
        (moments, q.into())
    }

    /// [`Self::principal`] as nalgebra's rotation.
    pub(crate) fn principal_na(&self) -> ([f64; 3], UnitQuaternion<f64>) {
        let i = &self.inertia();
        let sym = (i + i.transpose()) * 0.5;
        let eigen = SymmetricEigen::new(sym);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
        let mut axes = Matrix3::zeros();
        let mut moments = [0.0; 3];
        for (k, &o) in order.iter().enumerate() {
            moments[k] = eigen.eigenvalues[o];
            axes.set_column(k, &eigen.eigenvectors.column(o));
        }
        if axes.determinant() < 0.0 {
            let c = -axes.column(2);
            axes.set_column(2, &c);
        }
        let rotation = UnitQuaternion::from_matrix(&axes);
        (moments, rotation)
    }

    /// Principal moments and frame as [`Self::principal`], but with the axes ordered and signed
    /// to lie closest to the body's own (each principal axis on the body axis it is nearest,
    /// pointing the same way), so a diagonal tensor gets the identity frame exactly. A frame of
    /// permuted axes is a quaternion of `√½` components, which f32 cannot hold: rapier's world
    /// inertia then carries cross terms of 2e-7 of the moments and a rotor spun about one of
    /// its principal axes wobbles about an axis 2e-7 rad off it.
    pub fn principal_near_identity(&self) -> ([f64; 3], DQuat) {
        let (moments, q) = self.principal_near_identity_na();
        (moments, q.into())
    }

    /// [`Self::principal_near_identity`] as nalgebra's rotation.
    pub(crate) fn principal_near_identity_na(&self) -> ([f64; 3], UnitQuaternion<f64>) {
        let i = &self.inertia();
        let sym = (i + i.transpose()) * 0.5;
        let off_diagonal_zero = sym[(0, 1)] == 0.0 && sym[(0, 2)] == 0.0 && sym[(1, 2)] == 0.0;
        if off_diagonal_zero {
            return (
                [sym[(0, 0)], sym[(1, 1)], sym[(2, 2)]],
                UnitQuaternion::identity(),
            );
        }
        let eigen = SymmetricEigen::new(sym);
        // The permutation of the eigenvectors onto the axes with the largest |diagonal|.
        let perms = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let v = &eigen.eigenvectors;
        let best = perms
            .iter()
            .max_by(|a, b| {
                let score = |p: &[usize; 3]| (0..3).map(|k| v[(k, p[k])].abs()).product::<f64>();
                score(a).total_cmp(&score(b))
            })
            .expect("six permutations");
        let mut axes = Matrix3::zeros();
        let mut moments = [0.0; 3];
        for k in 0..3 {
            let o = best[k];
            moments[k] = eigen.eigenvalues[o];
            let c = v.column(o);
            let c = if c[k] < 0.0 { -c } else { c.into_owned() };
            axes.set_column(k, &c);
        }
        if axes.determinant() < 0.0 {
            // Flip the axis least aligned with its body axis.
            let k = (0..3)
                .min_by(|&a, &b| axes[(a, a)].abs().total_cmp(&axes[(b, b)].abs()))
                .expect("three axes");
            let c = -axes.column(k);
            axes.set_column(k, &c);
        }
        (moments, UnitQuaternion::from_matrix(&axes))
    }

    /// rapier's mass properties, built from the f64 principal frame (no f32 diagonalisation),
    /// the frame nearest the body's axes ([`Self::principal_near_identity`]).
    pub fn to_rapier(&self) -> MassProperties {
        let (moments, q) = self.principal_near_identity_na();
        let q = q.quaternion();
        let c = self.com_local_m;
        MassProperties::with_principal_inertia_frame(
            Vector::new(c.x as Real, c.y as Real, c.z as Real),
            self.mass_kg as Real,
            Vector::new(
                moments[0].max(0.0) as Real,
                moments[1].max(0.0) as Real,
                moments[2].max(0.0) as Real,
            ),
            Rotation::from_xyzw(q.i as Real, q.j as Real, q.k as Real, q.w as Real).normalize(),
        )
    }

    /// rapier's mass properties read back in f64 (`Q diag(λ) Qᵀ` from its principal frame).
    pub fn from_rapier(mp: &MassProperties) -> Self {
        let f = mp.principal_inertia_local_frame;
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            f.w as f64, f.x as f64, f.y as f64, f.z as f64,
        ));
        let p = mp.principal_inertia();
        let d = Matrix3::from_diagonal(&Vector3::new(p.x as f64, p.y as f64, p.z as f64));
        let r = q.to_rotation_matrix();
        let c = mp.local_com;
        Self::of_na(
            mp.mass() as f64,
            Vector3::new(c.x as f64, c.y as f64, c.z as f64),
            r.matrix() * d * r.matrix().transpose(),
        )
    }

    /// What rapier holds for a body now (its local mass properties), in f64.
    pub fn of_body(rb: &RigidBody) -> Self {
        Self::from_rapier(&rb.mass_properties().local_mprops)
    }

    /// Centre of mass (m) and inertia about it (kg·m²) in world axes, for a body at `pose`.
    pub fn world(&self, pose: &DPose3) -> (DVec3, DMat3) {
        let w = self.transformed(pose);
        (w.com_local_m, w.inertia_com_local_kg_m2)
    }

    /// [`Self::world`] in nalgebra's types, for a body at an nalgebra `pose`.
    pub(crate) fn world_na(&self, pose: &Isometry3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let w = self.transformed_na(pose);
        (w.com(), w.inertia())
    }
}

/// An f64 pose of glam as an nalgebra isometry (an exact copy): where the crate's public f64
/// poses cross into its nalgebra maths.
pub(crate) fn na_isometry(p: &DPose3) -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::from(Vector3::from(p.translation)),
        UnitQuaternion::from(p.rotation),
    )
}

/// An nalgebra isometry as glam's f64 pose (an exact copy).
pub(crate) fn dpose_of(i: &Isometry3<f64>) -> DPose3 {
    DPose3::from_parts(i.translation.vector.into(), i.rotation.into())
}

/// rapier's pose in f64 (exact: every f32 is an f64).
pub fn pose_f64(pose: &Pose) -> DPose3 {
    dpose_of(&isometry_of(pose))
}

/// An f64 isometry from rapier's pose.
pub(crate) fn isometry_of(pose: &Pose) -> Isometry3<f64> {
    let t = pose.translation;
    let r = pose.rotation;
    Isometry3::from_parts(
        nalgebra::Translation3::new(t.x as f64, t.y as f64, t.z as f64),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            r.w as f64, r.x as f64, r.y as f64, r.z as f64,
        )),
    )
}

/// Sets a body's mass properties so that rapier keeps them (see the module docs): `own` is the
/// body's own mass distribution (body frame); every collider attached now adds its density's
/// mass, and is then made massless and re-expressed at the body origin with its geometry kept.
///
/// Returns the total rapier now holds. Colliders attached later are summed by rapier again
/// (and, away from the origin, re-diagonalised): call this again after attaching them, or keep
/// the body in a [`TrueMassProperties`], whose `sync` does it.
pub fn set_body_mass_properties(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    body: RigidBodyHandle,
    own: &BodyMassProperties,
) -> Result<BodyMassProperties, InertiaError> {
    let mut keeper = TrueMassProperties::default();
    keeper.set(bodies, colliders, body, *own)?;
    Ok(keeper.entries[&body].total)
}

/// Keeps true mass properties on a set of bodies while colliders come and go.
///
/// [`Self::set`] records a body's own mass properties; [`Self::sync`] (call it before each step,
/// or after attaching or removing colliders) folds in the mass of any collider attached since,
/// takes out that of any collider removed, and puts the total back if rapier changed it. A body
/// already in sync costs one comparison of its collider list.
#[derive(Clone, Debug, Default)]
pub struct TrueMassProperties {
    entries: HashMap<RigidBodyHandle, Entry>,
}

#[derive(Clone, Debug)]
struct Entry {
    own: BodyMassProperties,
    /// The colliders folded in, with their mass properties in the body frame.
    colliders: Vec<(ColliderHandle, BodyMassProperties)>,
    total: BodyMassProperties,
    applied: MassProperties,
}

impl TrueMassProperties {
    /// Sets `body`'s own mass properties (body frame), folds in its colliders and applies the
    /// total. Replaces an earlier `set` of the same body (colliders already folded stay folded).
    pub fn set(
        &mut self,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        body: RigidBodyHandle,
        own: BodyMassProperties,
    ) -> Result<(), InertiaError> {
        // Finite and a mass >= 0; plausibility is [`BodyMassProperties::new`]'s (a loader of
        // real files may take an implausible tensor as given, with a warning).
        own.check_finite()?;
        let folded = self
            .entries
            .get(&body)
            .map(|e| e.colliders.clone())
            .unwrap_or_default();
        let mut entry = Entry {
            own,
            colliders: folded,
            total: own,
            applied: zero_mass(),
        };
        apply(bodies, colliders, body, &mut entry)?;
        self.entries.insert(body, entry);
        Ok(())
    }

    /// Stops keeping `body` (its current mass properties stay).
    pub fn remove(&mut self, body: RigidBodyHandle) {
        self.entries.remove(&body);
    }

    /// The total mass properties kept for `body`, if it is kept.
    pub fn get(&self, body: RigidBodyHandle) -> Option<&BodyMassProperties> {
        self.entries.get(&body).map(|e| &e.total)
    }

    /// Re-applies where a body's colliders or rapier's mass properties changed since the last
    /// `set` or `sync`; drops bodies no longer in the set. Returns how many bodies it re-applied.
    pub fn sync(
        &mut self,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<usize, InertiaError> {
        self.entries.retain(|h, _| bodies.contains(*h));
        let mut count = 0;
        for (&h, entry) in self.entries.iter_mut() {
            let rb = &bodies[h];
            let same = rb.colliders().len() == entry.colliders.len()
                && rb
                    .colliders()
                    .iter()
                    .zip(&entry.colliders)
                    .all(|(a, (b, _))| a == b)
                && rb.mass_properties().local_mprops == entry.applied;
            if !same {
                apply(bodies, colliders, h, entry)?;
                count += 1;
            }
        }
        Ok(count)
    }
}

/// Folds the body's colliders into `entry` and hands rapier the total.
fn apply(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    body: RigidBodyHandle,
    entry: &mut Entry,
) -> Result<(), InertiaError> {
    let rb = bodies.get(body).ok_or(InertiaError::NoBody(body))?;
    if let Some(add) = &rb.mass_properties().additional_local_mprops {
        if matches!(**add, RigidBodyAdditionalMassProps::Mass(_)) {
            return Err(InertiaError::MassOnly(body));
        }
    }
    let attached: Vec<ColliderHandle> = rb.colliders().to_vec();
    // Keep what was folded for colliders still attached, in attachment order; fold new ones.
    let mut folded = Vec::with_capacity(attached.len());
    for &c in &attached {
        if let Some(&(_, mp)) = entry.colliders.iter().find(|(h, _)| *h == c) {
            folded.push((c, mp));
            continue;
        }
        let Some(co) = colliders.get_mut(c) else {
            continue;
        };
        let pose = co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
        let mp = BodyMassProperties::from_rapier(&co.mass_properties())
            .transformed_na(&isometry_of(&pose));
        folded.push((
            c,
            if mp.mass_kg > 0.0 {
                mp
            } else {
                BodyMassProperties::ZERO
            },
        ));
        if pose != Pose::IDENTITY {
            let shape =
                at_origin(co.shared_shape(), &pose).ok_or(InertiaError::UnsupportedCollider {
                    collider: c,
                    shape: co.shape().shape_type(),
                })?;
            co.set_shape(shape);
            co.set_position_wrt_parent(Pose::IDENTITY);
        }
        co.set_mass_properties(zero_mass());
    }
    entry.colliders = folded;
    let mut total = entry.own;
    for (_, mp) in &entry.colliders {
        if mp.mass_kg > 0.0 {
            total = total.add(mp);
        }
    }
    total.check_finite()?;
    let rb = bodies.get_mut(body).ok_or(InertiaError::NoBody(body))?;
    let mp = total.to_rapier();
    rb.set_additional_mass_properties(mp, true);
    rb.recompute_mass_properties_from_colliders(colliders);
    entry.total = total;
    entry.applied = rb.mass_properties().local_mprops;
    Ok(())
}

/// The shape `shape` placed at `pose`, as a shape at the identity: a one-part compound, a
/// compound with its parts moved, or a moved triangle mesh. A ball needs only its translation.
fn at_origin(shape: &SharedShape, pose: &Pose) -> Option<SharedShape> {
    match shape.shape_type() {
        ShapeType::Compound => {
            let c = shape.as_compound()?;
            let parts = c
                .shapes()
                .iter()
                .map(|(p, s)| (*pose * *p, s.clone()))
                .collect();
            Some(SharedShape::compound(parts))
        }
        ShapeType::TriMesh => {
            let m: &TriMesh = shape.as_trimesh()?;
            let mut m = m.clone();
            m.transform_vertices(pose);
            Some(SharedShape::new(m))
        }
        ShapeType::HeightField | ShapeType::Polyline | ShapeType::Voxels | ShapeType::Custom => {
            None
        }
        _ => Some(SharedShape::compound(vec![(*pose, shape.clone())])),
    }
}

/// parry's zero mass properties (its `Zero` impl): what rapier's sum returns the other operand for.
fn zero_mass() -> MassProperties {
    nalgebra::zero()
}

#[cfg(test)]
mod tests;
