//! Stand-alone tails in 3D (the paper's Fig. 4 and Fig. 5 set-ups): a tail rod on an axle fixed
//! to the world, driven by a constant motor torque, with or without drag inducers at its ends.
//!
//! The world: gravity `−z` (9.81 m/s²); a fixed body at the origin; the tail, a uniform rod of mass
//! `m` along world `x` from `−l2` to `+l2`, pinned at its middle by a revolute joint about world
//! `y` (the axle). Its inertia about the axle is `It = m l2²/3 + IR` (the rotor's inertia `IR`
//! spins with it). The motor torque `τ` is a constant rapier user torque about `+y` on the tail;
//! its reaction goes into the fixed world. With inducers, one face sits at each end of the rod
//! (lumped at the tip, as in the paper's eq. 13), its normal along the tip's direction of travel
//! for `ω > 0`, so the drag torque is `−k ω|ω|` with `k = ρ C_D A l2³`.
//!
//! Closed forms a run is held against (docs/model.md §1): `ω∞ = √(τ/k)`,
//! `ω(t) = ω∞ tanh(t/t_c)` with `t_c = It/√(τ k)`; without drag `ω̇ = τ/It`.
//!
//! # Scenes
//!
//! `scenes/rapier/standalone_*.toml` are ordinary scene files (`scenes/README.md`) with
//! `run.mode = "standalone"`, a constant-torque controller and a `[rapier]` section; the scene
//! loader builds a [`StandaloneScene`] from them, and `aerotail run SCENE --engine both` holds the
//! 3D run against the planar model.

use crate::check::require;
use rapier3d::prelude::*;

use crate::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use crate::drag::{DragError, DragInducerSet, Integration};

/// Error in a stand-alone scene: the file, the key and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StandaloneError {
    /// A value is out of range.
    #[error("{file}: invalid {key} = {}: expected {expected}", crate::files::short(*value))]
    Invalid {
        /// The scene file (`<code>` when built in code).
        file: String,
        /// The key, as `section.key`.
        key: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The drag set refused an inducer or a step.
    #[error("{0}")]
    Drag(#[from] DragError),
    /// More steps than a run may record in memory ([`crate::blowup::MAX_RECORDED_STEPS`]).
    #[error("run.duration_s / run.dt_s = {steps:.3e} steps: expected at most {max:.0e} recorded steps", max = crate::blowup::MAX_RECORDED_STEPS as f64)]
    TooManySteps {
        /// The steps asked for.
        steps: f64,
    },
    /// The tail's speed went non-finite or its energy exceeded what the motor supplied.
    #[error(transparent)]
    BlowUp(Box<crate::blowup::Diverged<Vec<TailSample>>>),
}

/// The tail rod.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TailSection {
    /// Rod mass `m2`, kg.
    pub mass_kg: f64,
    /// Half length `l2`, m.
    pub half_length_m: f64,
    /// Rotor inertia `IR` spinning with the tail, kg·m². Default 0.
    pub rotor_inertia_kg_m2: f64,
}

/// The motor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorSection {
    /// Constant torque about the axle, N·m.
    pub torque_nm: f64,
}

/// The two faces at the rod's ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InducersSection {
    /// Area of each face, m².
    pub area_m2: f64,
    /// Drag coefficient with the face's `+z` side leading (`ω > 0`), dimensionless.
    pub cd_front: f64,
    /// Drag coefficient the other way, dimensionless.
    pub cd_back: f64,
}

/// How the run is stepped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSection {
    /// Time step, s.
    pub dt_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Air density, kg/m³. Default 1.225.
    pub density_kg_m3: f64,
}

/// A stand-alone tail in 3D (built from a `scenes/rapier/standalone_*.toml` scene, or in code).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandaloneScene {
    /// The rod.
    pub tail: TailSection,
    /// The motor.
    pub motor: MotorSection,
    /// The faces; `None` for a reaction wheel.
    pub inducers: Option<InducersSection>,
    /// The stepping.
    pub run: RunSection,
}

/// One sample of a run, taken after each step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TailSample {
    /// Time, s.
    pub t_s: f64,
    /// Tail angle about `+y` from the start (unwrapped), rad.
    pub angle_rad: f64,
    /// Tail speed about `+y`, rad/s.
    pub speed_rad_s: f64,
    /// Motor torque on the tail, N·m.
    pub motor_torque_nm: f64,
    /// Aerodynamic resisting torque `τ_aero` (the tail feels `−τ_aero` about `+y`; `k ω|ω|` in
    /// the closed form), N·m, from the drag telemetry of the step.
    pub aero_torque_nm: f64,
    /// Motor energy `∫|τ ω| dt` so far, J.
    pub energy_abs_j: f64,
    /// Signed motor energy `∫τ ω dt` so far, J.
    pub energy_signed_j: f64,
}

impl StandaloneScene {
    /// The Fig. 4 set-up (Table I, from [`crate::reference`]): 10 g rod, `l2` = 5 cm,
    /// `IR` = 2.5e-7 kg·m², 0.01 N·m, two 5 cm² faces with `C_D` = 2, 1 ms steps for 1.5 s.
    pub fn table_one() -> Self {
        use crate::reference as r;
        Self {
            tail: TailSection {
                mass_kg: r::RW_MASS_KG,
                half_length_m: r::TAIL_HALF_LENGTH_M,
                rotor_inertia_kg_m2: r::ROTOR_INERTIA_KG_M2,
            },
            motor: MotorSection {
                torque_nm: r::STANDALONE_TORQUE_NM,
            },
            inducers: Some(InducersSection {
                area_m2: r::INDUCER.area_m2,
                cd_front: r::INDUCER.cd.front,
                cd_back: r::INDUCER.cd.back,
            }),
            run: RunSection {
                dt_s: 1e-3,
                duration_s: 1.5,
                density_kg_m3: crate::aero::AIR_DENSITY_SEA_LEVEL,
            },
        }
    }

    /// Checks every value, naming the key of the first bad one.
    pub fn validate(&self, file: &str) -> Result<(), StandaloneError> {
        let check = |key, value: f64, ok: bool, expected| {
            require(key, value, ok, expected).map_err(|e| StandaloneError::Invalid {
                file: file.to_owned(),
                key: e.field,
                value: e.value,
                expected: e.expected,
            })
        };
        let t = &self.tail;
        check("tail.mass_kg", t.mass_kg, t.mass_kg > 0.0, "a mass > 0 kg")?;
        check(
            "tail.half_length_m",
            t.half_length_m,
            t.half_length_m > 0.0,
            "a length > 0 m",
        )?;
        check(
            "tail.rotor_inertia_kg_m2",
            t.rotor_inertia_kg_m2,
            t.rotor_inertia_kg_m2 >= 0.0,
            "an inertia >= 0 kg m^2",
        )?;
        check(
            "motor.torque_nm",
            self.motor.torque_nm,
            true,
            "a finite torque (N m)",
        )?;
        if let Some(i) = &self.inducers {
            check(
                "inducers.area_m2",
                i.area_m2,
                i.area_m2 >= 0.0,
                "an area >= 0 m^2",
            )?;
            check(
                "inducers.cd_front",
                i.cd_front,
                i.cd_front >= 0.0,
                "a C_D >= 0",
            )?;
            check(
                "inducers.cd_back",
                i.cd_back,
                i.cd_back >= 0.0,
                "a C_D >= 0",
            )?;
        }
        let r = &self.run;
        check("run.dt_s", r.dt_s, r.dt_s > 0.0, "a time step > 0 s")?;
        check(
            "run.duration_s",
            r.duration_s,
            r.duration_s >= 0.0,
            "a duration >= 0 s",
        )?;
        check(
            "run.density_kg_m3",
            r.density_kg_m3,
            r.density_kg_m3 >= 0.0,
            "a density >= 0 kg/m^3",
        )?;
        Ok(())
    }

    /// Tail inertia about the axle, `It = m l2²/3 + IR`, kg·m².
    pub fn inertia_kg_m2(&self) -> f64 {
        let t = &self.tail;
        t.mass_kg * t.half_length_m * t.half_length_m / 3.0 + t.rotor_inertia_kg_m2
    }

    /// The two faces as `aero` sees them, with their levers.
    pub fn tip_inducers(&self) -> Vec<TipInducer> {
        self.inducers
            .iter()
            .flat_map(|i| {
                let tip = TipInducer {
                    inducer: Inducer {
                        area_m2: i.area_m2,
                        cd: DragCoefficients {
                            front: i.cd_front,
                            back: i.cd_back,
                        },
                        span_m: None,
                        span_samples: 4,
                    },
                    lever_m: self.tail.half_length_m,
                };
                [tip, tip]
            })
            .collect()
    }

    /// The rotary drag of the two faces (`k = ρ C_D A l2³` for `C_D` front and back).
    pub fn rotary_drag(&self) -> RotaryDrag {
        RotaryDrag::from_inducers(
            &self.tip_inducers(),
            Air {
                density_kg_m3: self.run.density_kg_m3,
            },
        )
    }

    /// Builds the world and the drag set: `(world, drag, tail body)`. The motor torque is already
    /// on the tail as a user torque.
    pub fn build(
        &self,
    ) -> Result<(PhysicsWorld, DragInducerSet, RigidBodyHandle), StandaloneError> {
        self.validate("<code>")?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt = self.run.dt_s as f32;
        let anchor = world.insert_body(RigidBodyBuilder::fixed());
        let t = &self.tail;
        let l = t.half_length_m as f32;
        let m = t.mass_kg as f32;
        let rod = m * l * l / 3.0;
        // A thin rod: a small inertia about its own axis (radius 2 mm) keeps rapier's inverse finite.
        let axial = 0.5 * m * 0.002f32.powi(2);
        let tail = world.insert_body(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    m,
                    Vector::new(axial, rod + t.rotor_inertia_kg_m2 as f32, rod),
                ))
                .can_sleep(false)
                // A tail at 255 rad/s turns 4 rad per 1/60 s step: above rapier's default cap of
                // π/4 rad per step, which would clamp its speed.
                .allow_fast_rotation(true),
        );
        world.insert_impulse_joint(anchor, tail, RevoluteJointBuilder::new(Vector::Y));
        // rapier computes mass properties at the next step; the drag solve needs them now.
        world.bodies[tail].recompute_mass_properties_from_colliders(&world.colliders);
        world.bodies[tail].add_torque(Vector::Y * self.motor.torque_nm as f32, true);
        let mut drag = DragInducerSet::new();
        drag.set_density(self.run.density_kg_m3)?;
        let faces = self.tip_inducers();
        // At +l2 x the tip moves along −z for ω > 0 (normal: π about x); at −l2 x along +z.
        let frames = [
            Pose::new(
                Vector::new(l, 0.0, 0.0),
                Vector::new(std::f32::consts::PI, 0.0, 0.0),
            ),
            Pose::from_translation(Vector::new(-l, 0.0, 0.0)),
        ];
        for (face, frame) in faces.iter().zip(frames) {
            drag.add(tail, frame, face.inducer)?;
        }
        Ok((world, drag, tail))
    }

    /// Runs the scene with the given drag integration, sampling after every step.
    pub fn simulate(&self, integration: Integration) -> Result<Vec<TailSample>, StandaloneError> {
        let (mut world, mut drag, tail) = self.build()?;
        drag.options.integration = integration;
        let steps_f = (self.run.duration_s / self.run.dt_s).round();
        if steps_f > crate::blowup::MAX_RECORDED_STEPS as f64 {
            return Err(StandaloneError::TooManySteps { steps: steps_f });
        }
        let steps = steps_f as usize;
        let dt = world.integration_parameters.dt as f64;
        let tau = self.motor.torque_nm;
        let mut out = Vec::with_capacity(crate::blowup::initial_capacity(steps));
        // The energy about the axle, from the tail's own inertia in f64 (rapier's kinetic energy
        // of a heavy tail carries f32 noise of the axle joint's drift).
        let inertia = self.inertia_kg_m2();
        let energy_of = |omega: f64| 0.5 * inertia * omega * omega;
        let energy_start = energy_of(world.bodies[tail].angvel().y as f64);
        let (mut angle, mut e_abs, mut e_signed) = (0.0, 0.0, 0.0);
        let mut last_q = world.bodies[tail].rotation().y as f64;
        let mut last_w = world.bodies[tail].rotation().w as f64;
        for i in 0..steps {
            drag.step_world(&mut world)?;
            let rb = &world.bodies[tail];
            let omega = rb.angvel().y as f64;
            // The angle step from the relative rotation about y (unwrapped by construction).
            let (qy, qw) = (rb.rotation().y as f64, rb.rotation().w as f64);
            let dq_y = last_w * qy - last_q * qw;
            let dq_w = last_w * qw + last_q * qy;
            angle += 2.0 * dq_y.atan2(dq_w);
            (last_q, last_w) = (qy, qw);
            e_abs += (tau * omega).abs() * dt;
            e_signed += tau * omega * dt;
            let aero: f64 = drag.iter().map(|(_, _, t)| -t.torque_com_world.y).sum();
            // Drag only takes energy out: the tail's energy is bounded by the motor's work.
            let gain = energy_of(omega) - energy_start;
            if !(omega.is_finite() && aero.is_finite())
                || crate::blowup::energy_out_of_envelope(gain, e_abs, 1e-12)
            {
                return Err(StandaloneError::BlowUp(Box::new(crate::blowup::Diverged {
                    blow_up: crate::blowup::BlowUp {
                        engine: "rapier",
                        step: i,
                        t_s: (i + 1) as f64 * dt,
                        what: format!(
                            "tail speed {omega} rad/s, energy gain {gain:.4e} J against {e_abs:.4e} J supplied"
                        ),
                        cause: format!(
                            "dt {:.3} ms is too coarse for this tail, or its torque overflows the \
                             model: use a smaller run.dt_s",
                            dt * 1e3
                        ),
                    },
                    partial: out,
                })));
            }
            out.push(TailSample {
                t_s: (i + 1) as f64 * dt,
                angle_rad: angle,
                speed_rad_s: omega,
                motor_torque_nm: tau,
                aero_torque_nm: aero,
                energy_abs_j: e_abs,
                energy_signed_j: e_signed,
            });
        }
        Ok(out)
    }
}
