//! Rotors: tails and wheels whose spin is a state of the plugin, carried by a rapier rigid body.
//!
//! A rotor is a *balanced wheel*, as spacecraft simulators model reaction wheels: an axisymmetric
//! body on an axle fixed in its carrier. The carrier holds the rotor's mass at the axle's centre
//! and its transverse moment `I_t` (about any diameter: the angle average of a rod's, `It/2`), so
//! rapier integrates only the carrier. The rotor's spin `s` (absolute, about the axle `a`) and its
//! angle relative to the carrier are states of the [`RotorSet`], integrated here. An AeroTail is
//! such a rotor whose drag faces ([`RotorFace`]) make drag at its angle; a reaction wheel is one
//! without faces.
//!
//! | quantity | formula |
//! | --- | --- |
//! | angular momentum of carrier and rotor | `H = I_b ω + J_s s a` (`I_b`: the carrier with the rotor's mass and `I_t`) |
//! | rotor | `J_s ṡ = u + τ_a`, `τ_a = a · M_c` the faces' drag moment about the axle |
//! | carrier | `I_b ω̇ + ω × I_b ω = τ_ext + M_c − τ_a a − u a − J_s s (ω × a)` and the faces' force at the centre |
//! | motor | torque `u` on the rotor, `−u a` on the carrier; its speed `s − a · ω` |
//!
//! with `M_c` the faces' moment about the centre. A step is [`RotorSet::begin_step`], rapier's
//! step, [`RotorSet::end_step`] ([`RotorSet::step_world`] does the three). The first evaluates
//! the faces at the step's start, advances the spin linearly implicitly in the drag
//! (`s' = s + h (u + τ_a) / (J_s − h ∂τ_a/∂s)`, stable at any step, exact at the terminal speed
//! `√(u/K)`), and gives the carrier the impulse of its row with half of the gyroscopic kick
//! `−ω × (I_b ω + J_s s a)`; rapier turns the carrier; the second gives the other half at the
//! new pose. Each half is an implicit midpoint that does no work, so the carrier's energy is
//! kept exactly, and the kick–turn–kick is second order in the step. The spin never passes through rapier's multibody, whose first-order treatment of a
//! fast-spinning link loses its angular momentum (`upstream_rapier_multibody_loses_the_angular_
//! momentum_of_a_spinning_link`): a rotor keeps it exactly in free space.
//!
//! The carrier's own gyroscopic term `ω × I_b ω` is in the kick, and rapier's correction is turned off on it (it adds energy to a body turned from
//! outside: `upstream_rapier_gyroscopic_correction_adds_energy_to_a_turned_ball`); removing the
//! last rotor of a carrier turns it back on.
//!
//! A carrier that is a multibody link is refused: its velocities are the multibody's, which an
//! impulse on the link's rigid body does not reach.

#[cfg(test)]
mod tests;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector6};
use rapier3d::prelude::*;

use crate::aero::{Air, Inducer, InducerError};
use crate::check::require;
use crate::rapier::inertia::isometry_of;
use crate::rapier::BodyMassProperties;

/// Why a rotor was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RotorError {
    /// A figure of the rotor is non-finite or out of range.
    #[error("invalid rotor {field} = {}: expected {expected}", crate::files::short(*value))]
    Invalid {
        /// The field of [`RotorSpec`].
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A face's inducer is invalid.
    #[error("rotor face {index}: {source}")]
    Face {
        /// The face's index in [`RotorSpec::faces`].
        index: usize,
        /// The inducer's error.
        source: InducerError,
    },
    /// The carrier is not in the body set.
    #[error("the rotor's carrier {0:?} is not in the rigid-body set")]
    NoCarrier(RigidBodyHandle),
    /// The carrier is a link of a multibody.
    #[error(
        "the rotor's carrier {0:?} is a multibody link: a rotor needs a rigid body that rapier \
         integrates on its own (an impulse on a link does not reach the multibody's velocities)"
    )]
    MultibodyCarrier(RigidBodyHandle),
    /// The carrier has an additional mass without moments (`RigidBody::set_additional_mass`).
    #[error(
        "the rotor's carrier {0:?} has an additional mass without moments, which rapier spreads \
         over its colliders: give it additional mass properties instead"
    )]
    AdditionalMass(RigidBodyHandle),
    /// No rotor has this handle.
    #[error("no rotor {0:?} in the set")]
    NoRotor(RotorHandle),
    /// The carrier's mass properties with the rotor's could not be set.
    #[error("the rotor's carrier {0:?}: {1}")]
    Inertia(RigidBodyHandle, String),
}

impl From<crate::check::Invalid> for RotorError {
    fn from(e: crate::check::Invalid) -> Self {
        RotorError::Invalid {
            field: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}

/// A drag face fixed to a rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorFace {
    /// The face (its normal is its local `z`, its span along local `x`).
    pub inducer: Inducer,
    /// Its pose in the rotor's frame (origin at the axle's centre, `z` along the axle) at spin
    /// angle 0.
    pub pose: Isometry3<f64>,
}

/// What a rotor is, in its carrier's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorSpec {
    /// The axle's direction in the carrier's frame (normalised on insertion).
    pub axis: Vector3<f64>,
    /// The axle's centre (the rotor's centre of mass) in the carrier's frame, m.
    pub centre_m: Vector3<f64>,
    /// Mass, kg (carried by the carrier at the centre).
    pub mass_kg: f64,
    /// `J_s`, the moment about the axle, kg·m² (> 0).
    pub spin_inertia_kg_m2: f64,
    /// `I_t`, the moment about a diameter through the centre, angle-averaged, kg·m² (carried
    /// by the carrier).
    pub transverse_inertia_kg_m2: f64,
    /// The drag faces (none: a reaction wheel).
    pub faces: Vec<RotorFace>,
}

impl RotorSpec {
    /// A reaction wheel: no faces.
    pub fn wheel(axis: Vector3<f64>, centre_m: Vector3<f64>, mass_kg: f64, spin: f64) -> Self {
        Self {
            axis,
            centre_m,
            mass_kg,
            spin_inertia_kg_m2: spin,
            transverse_inertia_kg_m2: 0.5 * spin,
            faces: Vec::new(),
        }
    }

    /// Checks every figure; the error names the field.
    pub fn validate(&self) -> Result<(), RotorError> {
        let n = self.axis.norm();
        require("axis", n, n > 0.0, "a finite, non-zero direction")?;
        for (field, v) in [
            ("centre_m.x", self.centre_m.x),
            ("centre_m.y", self.centre_m.y),
            ("centre_m.z", self.centre_m.z),
        ] {
            require(field, v, v.is_finite(), "a finite position in m")?;
        }
        require(
            "mass_kg",
            self.mass_kg,
            self.mass_kg >= 0.0,
            "a finite mass >= 0 kg",
        )?;
        require(
            "spin_inertia_kg_m2",
            self.spin_inertia_kg_m2,
            self.spin_inertia_kg_m2 > 0.0,
            "a finite moment > 0 kg m^2",
        )?;
        require(
            "transverse_inertia_kg_m2",
            self.transverse_inertia_kg_m2,
            self.transverse_inertia_kg_m2 >= 0.0,
            "a finite moment >= 0 kg m^2",
        )?;
        for (index, f) in self.faces.iter().enumerate() {
            f.inducer
                .validate()
                .map_err(|source| RotorError::Face { index, source })?;
            let t = f.pose.translation.vector;
            let q = f.pose.rotation.coords;
            if !(t.iter().chain(q.iter()).all(|x| x.is_finite())) {
                return Err(RotorError::Invalid {
                    field: "faces[].pose",
                    value: f64::NAN,
                    expected: "a finite pose",
                });
            }
        }
        Ok(())
    }

    /// The mass properties the carrier gets, in its frame: the mass at the centre and
    /// `I_t (1 − a aᵀ)` about it (the moment about the axle is the rotor's own state).
    fn carried(&self, axis: &Vector3<f64>) -> BodyMassProperties {
        let m = (Matrix3::identity() - axis * axis.transpose()) * self.transverse_inertia_kg_m2;
        BodyMassProperties::of_na(self.mass_kg, self.centre_m, m)
    }
}

/// `a − b`: the mass distribution `a` without its part `b` (same frame), by the parallel-axis
/// theorem about the frame's origin.
fn without(a: &BodyMassProperties, b: &BodyMassProperties) -> BodyMassProperties {
    let about_origin = |p: &BodyMassProperties| {
        let c = p.com();
        p.inertia() + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * p.mass_kg
    };
    let m = a.mass_kg - b.mass_kg;
    if m <= 0.0 {
        return BodyMassProperties::ZERO;
    }
    let c = (a.com() * a.mass_kg - b.com() * b.mass_kg) / m;
    let j = about_origin(a) - about_origin(b);
    BodyMassProperties::of_na(
        m,
        c,
        j - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m,
    )
}

/// A rotor's handle in its [`RotorSet`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RotorHandle(usize);

/// One rotor: its spec, carrier and state.
#[derive(Clone, Debug)]
pub struct Rotor {
    carrier: RigidBodyHandle,
    spec: RotorSpec,
    /// The axle, unit, carrier frame.
    axis: Vector3<f64>,
    /// The rotor frame at angle 0 in the carrier's frame (`z` along the axle).
    frame: Isometry3<f64>,
    /// The spin angle relative to the carrier, rad.
    angle_rad: f64,
    /// The absolute spin about the axle, rad/s.
    spin_rad_s: f64,
    /// The motor torque on the rotor (its reaction on the carrier), N·m.
    motor_torque_nm: f64,
    /// What the last step measured.
    last: RotorStep,
}

/// What a rotor's last step saw.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorStep {
    /// The faces' drag moment about the axle at the step's start, N·m.
    pub drag_torque_nm: f64,
    /// The motor's speed `s − a · ω` at the step's start, rad/s.
    pub motor_speed_rad_s: f64,
    /// The motor torque over the step, N·m.
    pub motor_torque_nm: f64,
    /// The faces' drag force at the step's start, world, N.
    pub drag_force_n: Vector3<f64>,
    /// The faces' drag moment about the rotor's centre at the step's start, world, N·m.
    pub drag_moment_nm: Vector3<f64>,
    /// The rotor's centre at the step's start, world, m.
    pub centre_m: Vector3<f64>,
}

impl Rotor {
    /// The carrier.
    pub fn carrier(&self) -> RigidBodyHandle {
        self.carrier
    }

    /// The spec, as given (axis as given).
    pub fn spec(&self) -> &RotorSpec {
        &self.spec
    }

    /// The axle, unit, in the carrier's frame.
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// The spin angle relative to the carrier, rad.
    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    /// The absolute spin `s` about the axle, rad/s.
    pub fn spin_rad_s(&self) -> f64 {
        self.spin_rad_s
    }

    /// The motor torque set for the next step, N·m.
    pub fn motor_torque_nm(&self) -> f64 {
        self.motor_torque_nm
    }

    /// What the last step saw.
    pub fn last_step(&self) -> RotorStep {
        self.last
    }

    /// The rotor's angular momentum about its axle, world frame: `J_s s a`, kg·m²/s.
    pub fn momentum_world(&self, bodies: &RigidBodySet) -> Option<Vector3<f64>> {
        let (a, _) = self.axle_world(bodies)?;
        Some(a * (self.spec.spin_inertia_kg_m2 * self.spin_rad_s))
    }

    /// The motor's speed `s − a · ω`, rad/s.
    pub fn motor_speed_rad_s(&self, bodies: &RigidBodySet) -> Option<f64> {
        let (a, omega) = self.axle_world(bodies)?;
        Some(self.spin_rad_s - a.dot(&omega))
    }

    /// The axle in the world and the carrier's angular velocity (`None`: the carrier is gone).
    fn axle_world(&self, bodies: &RigidBodySet) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let rb = bodies.get(self.carrier)?;
        Some((
            isometry_of(rb.position()).rotation * self.axis,
            v64(rb.angvel()),
        ))
    }

    /// The rotor's spin kinetic energy `½ J_s s²`, J (its share carried by the carrier is in
    /// the carrier's).
    pub fn spin_energy_j(&self) -> f64 {
        0.5 * self.spec.spin_inertia_kg_m2 * self.spin_rad_s * self.spin_rad_s
    }

    /// Each face's pose in the world at the current angle.
    pub fn face_poses(&self, bodies: &RigidBodySet) -> Vec<Isometry3<f64>> {
        let Some(rb) = bodies.get(self.carrier) else {
            return Vec::new();
        };
        let body = isometry_of(rb.position());
        let spin = self.spun();
        self.spec
            .faces
            .iter()
            .map(|f| body * spin * f.pose)
            .collect()
    }

    /// The rotor frame at its current angle, in the carrier's frame.
    fn spun(&self) -> Isometry3<f64> {
        self.frame * Isometry3::rotation(Vector3::z() * self.angle_rad)
    }
}

/// The rotors of a world, stepped with it ([`Self::begin_step`], the physics step,
/// [`Self::end_step`]; or [`Self::step_world`]).
#[derive(Clone, Debug, Default)]
pub struct RotorSet {
    rotors: Vec<Option<Rotor>>,
    air: Air,
}

impl RotorSet {
    /// An empty set in still air of the default density.
    pub fn new() -> Self {
        Self::default()
    }

    /// The air the faces move in.
    pub fn air(&self) -> Air {
        self.air
    }

    /// Sets the air.
    pub fn set_air(&mut self, air: Air) {
        self.air = air;
    }

    /// Puts a rotor on `carrier` at rest: the carrier gains its mass and transverse moment
    /// (added to its additional mass properties, its mass properties recomputed now).
    pub fn insert(
        &mut self,
        carrier: RigidBodyHandle,
        spec: RotorSpec,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        multibodies: &MultibodyJointSet,
    ) -> Result<RotorHandle, RotorError> {
        spec.validate()?;
        if multibodies.rigid_body_link(carrier).is_some() {
            return Err(RotorError::MultibodyCarrier(carrier));
        }
        let rb = bodies
            .get_mut(carrier)
            .ok_or(RotorError::NoCarrier(carrier))?;
        let axis = spec.axis.normalize();
        let turn = UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let frame = Isometry3::from_parts(Translation3::from(spec.centre_m), turn);
        let extra = additional(rb).ok_or(RotorError::AdditionalMass(carrier))?;
        // In f64, through the plugin's true mass properties: rapier's own sum re-diagonalises
        // in f32 and puts moments below about 1e-5 kg·m² on the wrong axes
        // (`crate::rapier::inertia`); the carrier's colliders' masses are folded in once.
        let total = BodyMassProperties::from_rapier(&extra).add(&spec.carried(&axis));
        crate::rapier::set_body_mass_properties(bodies, colliders, carrier, &total)
            .map_err(|e| RotorError::Inertia(carrier, e.to_string()))?;
        let rb = bodies
            .get_mut(carrier)
            .ok_or(RotorError::NoCarrier(carrier))?;
        // Upstream: rapier's implicit gyroscopic correction adds energy to a body whose rate
        // is turned from outside (`upstream_rapier_gyroscopic_correction_adds_energy_to_a_
        // turned_ball`); the rotor's step integrates the carrier's `ω × I ω` instead.
        rb.enable_gyroscopic_forces(false);
        self.rotors.push(Some(Rotor {
            carrier,
            spec,
            axis,
            frame,
            angle_rad: 0.0,
            spin_rad_s: 0.0,
            motor_torque_nm: 0.0,
            last: RotorStep::default(),
        }));
        Ok(RotorHandle(self.rotors.len() - 1))
    }

    /// Takes a rotor off, and its mass and moment off its carrier (if still there).
    pub fn remove(
        &mut self,
        h: RotorHandle,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<Rotor, RotorError> {
        let r = self
            .rotors
            .get_mut(h.0)
            .and_then(Option::take)
            .ok_or(RotorError::NoRotor(h))?;
        let others = self.rotors.iter().flatten().any(|o| o.carrier == r.carrier);
        if let Some(rb) = bodies.get(r.carrier) {
            let extra = BodyMassProperties::from_rapier(&additional(rb).unwrap_or_default());
            let rest = without(&extra, &r.spec.carried(&r.axis));
            crate::rapier::set_body_mass_properties(bodies, colliders, r.carrier, &rest)
                .map_err(|e| RotorError::Inertia(r.carrier, e.to_string()))?;
            if !others {
                if let Some(rb) = bodies.get_mut(r.carrier) {
                    rb.enable_gyroscopic_forces(true);
                }
            }
        }
        Ok(r)
    }

    /// The rotor of `h`.
    pub fn get(&self, h: RotorHandle) -> Option<&Rotor> {
        self.rotors.get(h.0).and_then(Option::as_ref)
    }

    /// The rotor of `h`, to change.
    fn rotor_mut(&mut self, h: RotorHandle) -> Result<&mut Rotor, RotorError> {
        self.rotors
            .get_mut(h.0)
            .and_then(Option::as_mut)
            .ok_or(RotorError::NoRotor(h))
    }

    /// Every rotor with its handle.
    pub fn iter(&self) -> impl Iterator<Item = (RotorHandle, &Rotor)> {
        self.rotors
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.as_ref().map(|r| (RotorHandle(i), r)))
    }

    /// Sets the motor torque `u` (N·m) on the rotor for the next steps.
    pub fn set_motor_torque(&mut self, h: RotorHandle, torque_nm: f64) -> Result<(), RotorError> {
        let r = self.rotor_mut(h)?;
        require(
            "motor torque (N m)",
            torque_nm,
            torque_nm.is_finite(),
            "a finite torque",
        )?;
        r.motor_torque_nm = torque_nm;
        Ok(())
    }

    /// Sets a rotor's spin (absolute, rad/s) and angle (rad), e.g. to start spinning.
    pub fn set_state(
        &mut self,
        h: RotorHandle,
        spin_rad_s: f64,
        angle_rad: f64,
    ) -> Result<(), RotorError> {
        let r = self.rotor_mut(h)?;
        require(
            "spin (rad/s)",
            spin_rad_s,
            spin_rad_s.is_finite(),
            "a finite spin",
        )?;
        require(
            "angle (rad)",
            angle_rad,
            angle_rad.is_finite(),
            "a finite angle",
        )?;
        r.spin_rad_s = spin_rad_s;
        r.angle_rad = angle_rad;
        Ok(())
    }

    /// The first half of a step of `dt` s, before rapier's: each rotor's drag at the step's
    /// start, its spin advanced over the whole step, and its carrier's impulse: the faces'
    /// force and transmitted moment, the motor's reaction, and half the gyroscopic kick
    /// (module docs). Rotors whose carrier is gone are skipped. Then step rapier and call
    /// [`Self::end_step`] (or use [`Self::step_world`]).
    pub fn begin_step(&mut self, bodies: &mut RigidBodySet, dt: f64) {
        let air = self.air;
        for r in self.rotors.iter_mut().flatten() {
            let Some(rb) = bodies.get_mut(r.carrier) else {
                continue;
            };
            let body = isometry_of(rb.position());
            let a = body.rotation * r.axis;
            let omega = v64(rb.angvel());
            let v_com = v64(rb.linvel());
            let com = v64(rb.center_of_mass());
            let spun = body * r.spun();
            let c = spun.translation.vector;
            let motor_speed = r.spin_rad_s - a.dot(&omega);
            // The faces' force, moment about the centre and `∂τ_a/∂s` at a motor speed.
            let faces_at = |motor_speed: f64| {
                let omega_rotor = omega + a * motor_speed;
                let (mut force, mut moment, mut d_axial) =
                    (Vector3::zeros(), Vector3::zeros(), 0.0);
                for f in &r.spec.faces {
                    let pose = spun * f.pose;
                    let p = pose.translation.vector;
                    let v = v_com + omega.cross(&(p - com)) + (a * motor_speed).cross(&(p - c));
                    let inv = pose.rotation.inverse();
                    let w = f.inducer.wrench(inv * v, inv * omega_rotor, air);
                    let fw = pose.rotation * w.force;
                    force += fw;
                    moment += (p - c).cross(&fw) + pose.rotation * w.torque;
                    // ∂τ_a/∂s: the twist of the face's origin per unit spin is (a × (p − c), a).
                    let (g_lin, g_ang) = (inv * a.cross(&(p - c)), inv * a);
                    let g = Vector6::new(g_lin.x, g_lin.y, g_lin.z, g_ang.x, g_ang.y, g_ang.z);
                    d_axial += (g.transpose() * w.jacobian * g)[(0, 0)];
                }
                (force, moment, d_axial)
            };
            let (force, moment, d_axial) = faces_at(motor_speed);
            let axial = moment.dot(&a);
            let u = r.motor_torque_nm;
            let js = r.spec.spin_inertia_kg_m2;
            let s0 = r.spin_rad_s;
            let s1 = match r.spec.faces.is_empty() {
                true => s0 + dt * u / js,
                false => {
                    // The drag about the axle as `c − K s|s|` through two spins: the spin then
                    // follows `J_s ṡ = u + c − K s|s|` exactly over the step (module docs).
                    let step = if s0 < 0.0 { -1.0 } else { 1.0 } * (0.25 * s0.abs()).max(1.0);
                    let axial_p = faces_at(motor_speed + step).1.dot(&a);
                    let sp = s0 + step;
                    let k = (axial - axial_p) / (sp * sp.abs() - s0 * s0.abs());
                    if k.is_finite() && k > 0.0 {
                        spin_under_quadratic_drag(s0, u + axial + k * s0 * s0.abs(), k, js, dt)
                    } else {
                        s0 + dt * (u + axial) / (js - dt * d_axial.min(0.0))
                    }
                }
            };
            let inertia = world_inertia(rb, &body);
            let applied = (moment - a * axial - a * u) * dt;
            let kick = gyroscopic_kick(&inertia, omega, a * (js * s0), 0.5 * dt);
            rb.apply_impulse_at_point(v_to(force * dt), v_to(c), true);
            rb.apply_torque_impulse(v_to(applied + kick), true);
            r.last = RotorStep {
                drag_torque_nm: axial,
                motor_speed_rad_s: motor_speed,
                motor_torque_nm: u,
                drag_force_n: force,
                drag_moment_nm: moment,
                centre_m: c,
            };
            r.spin_rad_s = s1;
        }
    }

    /// The second half of the step, after rapier's: the other half of each carrier's
    /// gyroscopic kick at the carrier's new pose and rate, and the rotor's angle advanced by
    /// its relative spin. Together with [`Self::begin_step`] around rapier's step (which
    /// turns the carrier by its new rate) the kicks make a symmetric kick–turn–kick: second
    /// order, the carrier's energy kept exactly.
    pub fn end_step(&mut self, bodies: &mut RigidBodySet, dt: f64) {
        for r in self.rotors.iter_mut().flatten() {
            let Some(rb) = bodies.get_mut(r.carrier) else {
                continue;
            };
            let body = isometry_of(rb.position());
            let a = body.rotation * r.axis;
            let omega = v64(rb.angvel());
            let inertia = world_inertia(rb, &body);
            let kick = gyroscopic_kick(
                &inertia,
                omega,
                a * (r.spec.spin_inertia_kg_m2 * r.spin_rad_s),
                0.5 * dt,
            );
            rb.apply_torque_impulse(v_to(kick), true);
            let omega = v64(rb.angvel());
            r.angle_rad += dt * (r.spin_rad_s - a.dot(&omega));
        }
    }

    /// One step of `world` with its rotors: [`Self::begin_step`], rapier's step,
    /// [`Self::end_step`], at the world's `dt`.
    pub fn step_world(&mut self, world: &mut PhysicsWorld) {
        let dt = world.integration_parameters.dt as f64;
        self.begin_step(&mut world.bodies, dt);
        world.step();
        self.end_step(&mut world.bodies, dt);
    }

    /// The total angular momentum of the rotors' spins, world frame, kg·m²/s.
    pub fn momentum_world(&self, bodies: &RigidBodySet) -> Vector3<f64> {
        self.rotors
            .iter()
            .flatten()
            .filter_map(|r| r.momentum_world(bodies))
            .sum()
    }
}

/// The torque impulse that turns a carrier's rate over `h` s under its gyroscopic term alone,
/// implicit midpoint with the axle held: `I (ω' − ω) = −h ω_m × (I ω_m + J_s s a)`,
/// `ω_m = (ω + ω')/2`. The term does no work on `ω_m`, so the carrier's energy is kept
/// exactly, however fast the wheel (an explicit term grows `|ω|` by `√(1 + (J_s s h / I)²)`
/// a step). Solved by fixed point: each pass gains the factor `h |J_s s + I ω| / 2I`.
fn gyroscopic_kick(
    inertia: &Matrix3<f64>,
    omega: Vector3<f64>,
    wheel: Vector3<f64>,
    h: f64,
) -> Vector3<f64> {
    let Some(inv) = inertia.try_inverse() else {
        return Vector3::zeros();
    };
    let mut next = omega;
    for _ in 0..FIXED_POINT_ITERATIONS {
        let om = 0.5 * (omega + next);
        next = omega - inv * (om.cross(&(inertia * om + wheel)) * h);
    }
    inertia * (next - omega)
}

/// Fixed-point passes of [`gyroscopic_kick`] (under 0.1 a pass at the steps it is meant for:
/// eight leave 1e-8 of the kick).
const FIXED_POINT_ITERATIONS: usize = 8;

/// The spin after `dt` s of `J ṡ = b − K s|s|` from `s0` (`K > 0`, `J > 0`), exactly: the spin
/// moves monotonically towards `sign(b) √(|b|/K)` without crossing it, along `tanh` or `coth`
/// where it speeds up or slows down within its sign, along `tan` where the drag and `b` both
/// slow it, through zero and on in the other sign.
pub fn spin_under_quadratic_drag(s0: f64, b: f64, k: f64, j: f64, dt: f64) -> f64 {
    let (mut s, mut t) = (s0, dt);
    // At most one pass through zero.
    for _ in 0..2 {
        // Mirror the negative side: −s follows J ṡ = −b − K s|s| too.
        let flip = s < 0.0 || (s == 0.0 && b < 0.0);
        let (x, c) = if flip { (-s, -b) } else { (s, b) };
        if c > 0.0 {
            let v = (c / k).sqrt();
            let rate = k * v / j;
            let y = if x < v {
                v * ((x / v).atanh() + rate * t).tanh()
            } else if x > v {
                v / ((v / x).atanh() + rate * t).tanh()
            } else {
                v
            };
            return if flip { -y } else { y };
        }
        if c == 0.0 {
            let y = x / (1.0 + k * x * t / j);
            return if flip { -y } else { y };
        }
        // Both slow it: x = w tan(atan(x0/w) − K w t / J), zero at t0.
        let w = (-c / k).sqrt();
        let rate = k * w / j;
        let phase = (x / w).atan();
        let t0 = phase / rate;
        if t0 >= t {
            let y = w * (phase - rate * t).tan();
            return if flip { -y } else { y };
        }
        t -= t0;
        s = 0.0;
        // From rest, b pulls it the other way: the next pass is the `c > 0` branch of the
        // other side (with s = 0 the sign of b picks it).
        if b == 0.0 {
            return 0.0;
        }
    }
    s
}

/// The carrier's additional mass properties as they stand (none: zero); `None` for an
/// additional mass alone, which rapier spreads over the colliders' inertia and a rotor's
/// moments cannot be added to.
fn additional(rb: &RigidBody) -> Option<MassProperties> {
    match rb.mass_properties().additional_local_mprops.as_deref() {
        Some(RigidBodyAdditionalMassProps::MassProps(m)) => Some(*m),
        Some(RigidBodyAdditionalMassProps::Mass(_)) => None,
        None => Some(MassProperties::default()),
    }
}

/// The carrier's inertia about its centre of mass in world axes, kg·m².
pub(crate) fn world_inertia(rb: &RigidBody, body: &Isometry3<f64>) -> Matrix3<f64> {
    let m = crate::rapier::inertia::BodyMassProperties::of_body(rb).inertia_com_local_kg_m2;
    let local = Matrix3::new(
        m.x_axis.x, m.y_axis.x, m.z_axis.x, m.x_axis.y, m.y_axis.y, m.z_axis.y, m.x_axis.z,
        m.y_axis.z, m.z_axis.z,
    );
    let r = body.rotation.to_rotation_matrix();
    r.matrix() * local * r.matrix().transpose()
}

fn v64(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

fn v_to(v: Vector3<f64>) -> Vector {
    Vector::new(v.x as Real, v.y as Real, v.z as Real)
}
