//! Equations of motion, integrators and the simulation loop.

use super::{EquationSet, GearedRotor, PlanarError, RobotParams, TailKind, TailParams};
use crate::blowup::{
    energy_out_of_envelope, initial_capacity, BlowUp, Diverged, MAX_RECORDED_STEPS,
};

/// The planar robot's state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PlanarState {
    /// Leg angle from hanging, rad (upright = π).
    pub theta1: f64,
    /// Leg angular velocity, rad/s.
    pub omega1: f64,
    /// Tail angle relative to the leg, rad.
    pub theta2: f64,
    /// Tail absolute angular velocity `φ̇ = ω1 + ω2`, rad/s. For the massless AeroTail it is not a
    /// state but the algebraic `sign(τ)√(|τ|/K)` of the current motor torque.
    pub tail_speed: f64,
    /// `∫ |τ_motor ω2| dt`, J.
    pub energy_abs: f64,
    /// `∫ τ_motor ω2 dt`, J.
    pub energy_signed: f64,
}

impl PlanarState {
    /// Motor shaft speed `ω2 = φ̇ − ω1`, rad/s.
    pub fn motor_speed(&self) -> f64 {
        self.tail_speed - self.omega1
    }

    /// At rest at `theta1` (rad), tail aligned with the leg.
    pub fn at_rest(theta1: f64) -> Self {
        Self {
            theta1,
            ..Default::default()
        }
    }
}

/// Time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Explicit (forward) Euler: the paper's scheme. Order 1.
    Euler,
    /// Semi-implicit (symplectic) Euler: velocities first, then positions with the new velocities. Order 1.
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta. Order 4. Default.
    #[default]
    Rk4,
}

/// One recorded instant of a run (the columns of the CSV files).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Leg angle from hanging, rad (upright = π).
    pub theta1: f64,
    /// Leg angular velocity, rad/s.
    pub omega1: f64,
    /// Tail angle relative to the leg, rad.
    pub theta2: f64,
    /// Motor shaft speed `ω2 = φ̇ − ω1`, rad/s.
    pub omega2: f64,
    /// Tail absolute speed `φ̇`, rad/s.
    pub tail_speed: f64,
    /// Motor torque on the tail (its reaction on the body), N·m.
    pub tau_motor: f64,
    /// Aerodynamic torque resisting the tail, `τ_aero = K φ̇|φ̇|`, N·m.
    pub tau_aero: f64,
    /// `∫ |τ ω2| dt` so far, J.
    pub energy_abs: f64,
    /// `∫ τ ω2 dt` so far, J.
    pub energy_signed: f64,
}

impl Sample {
    /// Every column is finite (a run whose state went NaN or infinite has failed).
    pub fn is_finite(&self) -> bool {
        [
            self.t,
            self.theta1,
            self.omega1,
            self.theta2,
            self.omega2,
            self.tail_speed,
            self.tau_motor,
            self.tau_aero,
            self.energy_abs,
            self.energy_signed,
        ]
        .iter()
        .all(|x| x.is_finite())
    }
}

/// The planar model ready to step: parameters validated and constants computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarModel {
    params: RobotParams,
    jb: f64,
    /// The tail's spin inertia with the body held (`It + N² I`).
    it: f64,
    /// The geared rotor as the equations use it ([`GearedRotor::NONE`] for the printed ones).
    rotor: GearedRotor,
    /// `true` when the body is held fixed (the stand-alone tail tests: motor fixed to the world).
    body_fixed: bool,
}

/// The time derivative of the integrated part of the state.
#[derive(Clone, Copy, Debug)]
struct Rates {
    d_theta1: f64,
    d_omega1: f64,
    d_theta2: f64,
    d_tail_speed: f64,
    power_abs: f64,
    power_signed: f64,
}

impl PlanarModel {
    /// A model of the robot of `params` (validated).
    pub fn new(params: RobotParams) -> Result<Self, PlanarError> {
        params.validate()?;
        Ok(Self {
            jb: params.body_inertia_kg_m2(),
            it: params.tail_inertia_kg_m2(),
            rotor: Self::rotor_of(&params),
            params,
            body_fixed: false,
        })
    }

    /// A tail alone, its motor fixed to the world (the paper's stand-alone tests, Fig. 3–5).
    pub fn standalone(tail: TailParams) -> Result<Self, PlanarError> {
        tail.validate()?;
        let params = RobotParams {
            leg_mass_kg: 0.0,
            leg_half_length_m: 1.0,
            body_mass_kg: 1.0,
            body_pitch_inertia_kg_m2: 0.0,
            gravity_m_s2: 0.0,
            tail,
            equations: EquationSet::Corrected,
        };
        Ok(Self {
            jb: f64::INFINITY,
            it: params.tail_inertia_kg_m2(),
            rotor: Self::rotor_of(&params),
            params,
            body_fixed: true,
        })
    }

    /// The geared rotor the equations carry: the tail's, in the corrected equations only.
    fn rotor_of(params: &RobotParams) -> GearedRotor {
        match params.equations {
            EquationSet::Corrected => params.tail.geared_rotor,
            EquationSet::AsPrinted => GearedRotor::NONE,
        }
    }

    /// The geared rotor the equations carry ([`GearedRotor::NONE`] when there is none).
    pub fn geared_rotor(&self) -> &GearedRotor {
        &self.rotor
    }

    /// The parameters.
    pub fn params(&self) -> &RobotParams {
        &self.params
    }

    /// `Jb`, kg·m² (infinite for a stand-alone tail).
    pub fn body_inertia_kg_m2(&self) -> f64 {
        self.jb
    }

    /// `It`, kg·m² (0 for the massless AeroTail).
    pub fn tail_inertia_kg_m2(&self) -> f64 {
        self.it
    }

    /// Whether the tail is the massless algebraic AeroTail.
    pub fn is_massless_tail(&self) -> bool {
        self.params.tail.kind == TailKind::Aerotail
    }

    /// The aerodynamic torque `K φ̇|φ̇|` at tail speed `tail_speed`, N·m.
    pub fn aero_torque(&self, tail_speed: f64) -> f64 {
        self.params.tail.drag.torque(tail_speed)
    }

    /// Mechanical energy `½ Jb ω1² + ½ It φ̇² + ½ I ψ̇² + U(θ1)`, J (corrected equations,
    /// robot mode; `ψ̇ = ω1 + N ω2` the geared rotor's rate, its `N² I` counted in `It` here).
    pub fn mechanical_energy_j(&self, s: &PlanarState) -> f64 {
        0.5 * self.jb * s.omega1 * s.omega1
            + 0.5 * self.it * s.tail_speed * s.tail_speed
            + self.rotor_cross_energy_j(s.omega1, s.tail_speed)
            + self.params.potential_energy_j(s.theta1)
    }

    /// What a geared rotor adds to `½ Jb ω1² + ½ (It + N² I) φ̇²`, J:
    /// `½ (N − 1)² I ω1² − N (N − 1) I ω1 φ̇` (zero for direct drive).
    #[inline]
    fn rotor_cross_energy_j(&self, omega1: f64, tail_speed: f64) -> f64 {
        if self.body_fixed || !self.rotor.is_coupled() {
            return 0.0;
        }
        0.5 * self.rotor.body_inertia_kg_m2() * omega1 * omega1
            - self.rotor.coupling_kg_m2() * omega1 * tail_speed
    }

    /// The massless tail's speed for motor torque `tau` and the tail speed in `s` otherwise.
    #[inline]
    fn tail_speed_for(&self, s: &PlanarState, tau: f64) -> f64 {
        if self.is_massless_tail() {
            self.params.tail.drag.speed_for_torque(tau)
        } else {
            s.tail_speed
        }
    }

    /// The gravity torque on joint 1 given `sin θ1`, N·m.
    #[inline]
    fn gravity_torque(&self, sin_theta1: f64) -> f64 {
        let g = self.params.gravity_coefficient_nm() * sin_theta1;
        match self.params.equations {
            EquationSet::Corrected => -g,
            EquationSet::AsPrinted => g,
        }
    }

    #[inline]
    fn rates(&self, s: &PlanarState, sin_theta1: f64, tau: f64) -> Rates {
        let tail_speed = self.tail_speed_for(s, tau);
        let (d_omega1, d_tail_speed) = if self.is_massless_tail() {
            let body = (self.gravity_torque(sin_theta1) - tau) / self.jb;
            (if self.body_fixed { 0.0 } else { body }, 0.0)
        } else if self.body_fixed {
            (0.0, (tau - self.aero_torque(tail_speed)) / self.it)
        } else if self.rotor.is_coupled() {
            // [[Jb + (N−1)² I, −c], [−c, It + N² I]] (ω̇1, φ̈) = (τg − τ, τ − τ_aero).
            let (jb, it, c) = (
                self.jb + self.rotor.body_inertia_kg_m2(),
                self.it,
                self.rotor.coupling_kg_m2(),
            );
            let (r1, r2) = (
                self.gravity_torque(sin_theta1) - tau,
                tau - self.aero_torque(tail_speed),
            );
            let det = jb * it - c * c;
            ((it * r1 + c * r2) / det, (c * r1 + jb * r2) / det)
        } else {
            (
                (self.gravity_torque(sin_theta1) - tau) / self.jb,
                (tau - self.aero_torque(tail_speed)) / self.it,
            )
        };
        let motor_speed = tail_speed - s.omega1;
        let power = tau * motor_speed;
        Rates {
            d_theta1: s.omega1,
            d_omega1,
            d_theta2: motor_speed,
            d_tail_speed,
            power_abs: power.abs(),
            power_signed: power,
        }
    }

    fn advance(s: &PlanarState, r: &Rates, h: f64) -> PlanarState {
        PlanarState {
            theta1: s.theta1 + h * r.d_theta1,
            omega1: s.omega1 + h * r.d_omega1,
            theta2: s.theta2 + h * r.d_theta2,
            tail_speed: s.tail_speed + h * r.d_tail_speed,
            energy_abs: s.energy_abs + h * r.power_abs,
            energy_signed: s.energy_signed + h * r.power_signed,
        }
    }

    /// One step of length `dt` (s) with the motor torque given by `torque(state, sin θ1)` (N·m),
    /// evaluated at every stage (a continuous-time controller). `sin θ1` is passed so that the
    /// law and the dynamics share one evaluation.
    pub fn step<F: FnMut(&PlanarState, f64) -> f64>(
        &self,
        s: &PlanarState,
        dt: f64,
        integrator: Integrator,
        mut torque: F,
    ) -> PlanarState {
        let sin = s.theta1.sin();
        let tau = torque(s, sin);
        self.step_from(s, sin, tau, dt, integrator, torque)
    }

    /// [`Self::step`] when the torque at `s` (and `sin θ1`) is already known.
    fn step_from<F: FnMut(&PlanarState, f64) -> f64>(
        &self,
        s: &PlanarState,
        sin: f64,
        tau: f64,
        dt: f64,
        integrator: Integrator,
        mut torque: F,
    ) -> PlanarState {
        let mut stage = |x: &PlanarState| {
            let sin = x.theta1.sin();
            self.rates(x, sin, torque(x, sin))
        };
        let mut next = match integrator {
            Integrator::Euler => Self::advance(s, &self.rates(s, sin, tau), dt),
            Integrator::SemiImplicitEuler => {
                let r = self.rates(s, sin, tau);
                let mut n = *s;
                n.omega1 += dt * r.d_omega1;
                n.tail_speed = self.tail_speed_for(s, tau) + dt * r.d_tail_speed;
                let motor_speed = n.tail_speed - n.omega1;
                n.theta1 += dt * n.omega1;
                n.theta2 += dt * motor_speed;
                n.energy_abs += dt * (tau * motor_speed).abs();
                n.energy_signed += dt * tau * motor_speed;
                n
            }
            Integrator::Rk4 => {
                let k1 = self.rates(s, sin, tau);
                let k2 = stage(&Self::advance(s, &k1, 0.5 * dt));
                let k3 = stage(&Self::advance(s, &k2, 0.5 * dt));
                let k4 = stage(&Self::advance(s, &k3, dt));
                let w = |a: f64, b: f64, c: f64, d: f64| (a + 2.0 * b + 2.0 * c + d) / 6.0;
                let r = Rates {
                    d_theta1: w(k1.d_theta1, k2.d_theta1, k3.d_theta1, k4.d_theta1),
                    d_omega1: w(k1.d_omega1, k2.d_omega1, k3.d_omega1, k4.d_omega1),
                    d_theta2: w(k1.d_theta2, k2.d_theta2, k3.d_theta2, k4.d_theta2),
                    d_tail_speed: w(
                        k1.d_tail_speed,
                        k2.d_tail_speed,
                        k3.d_tail_speed,
                        k4.d_tail_speed,
                    ),
                    power_abs: w(k1.power_abs, k2.power_abs, k3.power_abs, k4.power_abs),
                    power_signed: w(
                        k1.power_signed,
                        k2.power_signed,
                        k3.power_signed,
                        k4.power_signed,
                    ),
                };
                Self::advance(s, &r, dt)
            }
        };
        if self.body_fixed {
            next.theta1 = s.theta1;
            next.omega1 = 0.0;
        }
        next
    }

    /// The recorded sample of state `s` under motor torque `tau` (N·m) at time `t` (s); for the
    /// massless tail the speed is the algebraic one of `tau`.
    pub fn sample(&self, t: f64, s: &PlanarState, tau: f64) -> Sample {
        let tail_speed = self.tail_speed_for(s, tau);
        Sample {
            t,
            theta1: s.theta1,
            omega1: s.omega1,
            theta2: s.theta2,
            omega2: tail_speed - s.omega1,
            tail_speed,
            tau_motor: tau,
            tau_aero: self.aero_torque(tail_speed),
            energy_abs: s.energy_abs,
            energy_signed: s.energy_signed,
        }
    }

    /// Runs from `initial` for `duration` s at step `dt` s, recording every step; the motor torque
    /// is `torque(state, sin θ1)` (N·m).
    ///
    /// Refused before anything is allocated: a non-finite or non-positive `duration` or `dt`,
    /// and more than [`MAX_RECORDED_STEPS`] steps. The run stops with
    /// [`RunError::Diverged`] (keeping every sample before it) when the state goes non-finite or
    /// its mechanical energy leaves the envelope of [`crate::blowup`]: the explicit schemes are
    /// only conditionally stable, and a tail whose drag time constant `It / (2K|φ̇|)` is shorter
    /// than the step blows up (the rapier engine's drag is implicit and does not).
    pub fn simulate<F: FnMut(&PlanarState, f64) -> f64>(
        &self,
        initial: PlanarState,
        duration: f64,
        dt: f64,
        integrator: Integrator,
        mut torque: F,
    ) -> Result<Vec<Sample>, RunError> {
        let invalid = |field, value, expected| {
            RunError::Invalid(PlanarError::Invalid {
                field,
                value,
                expected,
            })
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid("run.dt_s", dt, "a finite step > 0 s"));
        }
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(invalid(
                "run.duration_s",
                duration,
                "a finite duration >= 0 s",
            ));
        }
        let steps_f = (duration / dt).round();
        if steps_f > MAX_RECORDED_STEPS as f64 {
            return Err(RunError::TooManySteps {
                steps: steps_f,
                duration_s: duration,
                dt_s: dt,
            });
        }
        let steps = steps_f as usize;
        let mut out = Vec::with_capacity(initial_capacity(steps));
        let mut s = initial;
        let e0 = self.mechanical_energy_for_envelope(s.theta1, s.omega1, s.tail_speed);
        let slack = self.energy_slack_j();
        for i in 0..=steps {
            let sin = s.theta1.sin();
            let tau = torque(&s, sin);
            if self.is_massless_tail() {
                s.tail_speed = self.tail_speed_for(&s, tau);
            }
            let sample = self.sample(i as f64 * dt, &s, tau);
            // Checked every ENVELOPE_EVERY steps (a check per step would cost a third of the
            // step); the first step out of the envelope is then found by going back. A state
            // gone non-finite stays so, and a non-finite energy is out of the envelope.
            if (i % ENVELOPE_EVERY == 0 || i == steps)
                && (!sample.is_finite() || self.out_of_envelope(&sample, e0, slack))
            {
                return Err(self.diverged(out, sample, i, dt, e0, slack));
            }
            out.push(sample);
            if i == steps {
                break;
            }
            s = self.step_from(&s, sin, tau, dt, integrator, &mut torque);
        }
        Ok(out)
    }

    /// Whether sample `s` is outside the energy envelope of [`crate::blowup`].
    #[inline]
    fn out_of_envelope(&self, s: &Sample, e0: f64, slack: f64) -> bool {
        let gain = self.mechanical_energy_for_envelope(s.theta1, s.omega1, s.tail_speed) - e0;
        energy_out_of_envelope(gain, s.energy_abs, slack)
    }

    /// The blow-up at step `i` (sample `bad`): the first recorded step since the last check
    /// that is already out of the envelope, if any, with the samples before it.
    #[cold]
    #[inline(never)]
    fn diverged(
        &self,
        mut out: Vec<Sample>,
        bad: Sample,
        i: usize,
        dt: f64,
        e0: f64,
        slack: f64,
    ) -> RunError {
        let since = out.len().saturating_sub(ENVELOPE_EVERY);
        let breach = |s: &Sample| !s.is_finite() || self.out_of_envelope(s, e0, slack);
        let (step, bad) = match (since..out.len()).find(|&j| breach(&out[j])) {
            Some(j) => {
                let first = out[j];
                out.truncate(j);
                (j, first)
            }
            None => (i, bad),
        };
        let what = if bad.is_finite() {
            let gain =
                self.mechanical_energy_for_envelope(bad.theta1, bad.omega1, bad.tail_speed) - e0;
            format!(
                "the mechanical energy rose {gain:.4e} J above its start, while the motor \
                 supplied {:.4e} J",
                bad.energy_abs
            )
        } else {
            format!(
                "the state went non-finite (theta1 = {}, omega1 = {}, tail speed = {}, motor \
                 torque = {})",
                crate::files::short(bad.theta1),
                crate::files::short(bad.omega1),
                crate::files::short(bad.tail_speed),
                crate::files::short(bad.tau_motor)
            )
        };
        let peak_tail_speed = out.iter().fold(0.0f64, |m, s| m.max(s.tail_speed.abs()));
        let peak_torque = out
            .iter()
            .fold(bad.tau_motor.abs(), |m, s| m.max(s.tau_motor.abs()));
        RunError::Diverged(Box::new(Diverged {
            blow_up: BlowUp {
                engine: "planar",
                step,
                t_s: step as f64 * dt,
                what,
                cause: self.stiffness_hint(dt, peak_tail_speed, peak_torque),
            },
            partial: out,
        }))
    }

    /// The tail's drag time constant `It / (2K|φ̇|)` at tail speed `tail_speed` (rad/s), s: the
    /// time scale of the drag ODE linearised there. `None` without drag or inertia.
    pub fn drag_time_constant_s(&self, tail_speed: f64) -> Option<f64> {
        let k = self
            .params
            .tail
            .drag
            .k_positive
            .max(self.params.tail.drag.k_negative);
        (k > 0.0 && self.it > 0.0 && tail_speed != 0.0)
            .then(|| self.it / (2.0 * k * tail_speed.abs()))
    }

    /// The likely cause of a blow-up at step `dt` after tail speeds up to `peak_tail_speed` and
    /// motor torques up to `peak_torque` (whose terminal speed `√(|τ|/K)` the tail heads for).
    fn stiffness_hint(&self, dt: f64, peak_tail_speed: f64, peak_torque: f64) -> String {
        let dt_ms = dt * 1e3;
        let k = self
            .params
            .tail
            .drag
            .k_positive
            .min(self.params.tail.drag.k_negative);
        let terminal = if k > 0.0 && peak_torque.is_finite() {
            (peak_torque / k).sqrt()
        } else {
            0.0
        };
        let peak_tail_speed = peak_tail_speed.max(terminal);
        match self.drag_time_constant_s(peak_tail_speed) {
            Some(tc) if dt > 0.5 * tc => format!(
                "dt {dt_ms:.3} ms is too coarse for this tail: its drag time constant \
                 It/(2K|w|) is {:.3} ms at {peak_tail_speed:.0} rad/s; use a run.dt_s well below \
                 it, or the rapier engine (its drag is implicit)",
                tc * 1e3
            ),
            _ => format!(
                "dt {dt_ms:.3} ms is too coarse for the body's dynamics and the controller's \
                 gains, or the inputs (masses, torques, gains) overflow the model: use a smaller \
                 run.dt_s or smaller inputs"
            ),
        }
    }

    /// The energy the envelope watches: kinetic plus the potential of the equations in use
    /// (the stand-alone tail has no body energy).
    fn mechanical_energy_for_envelope(&self, theta1: f64, omega1: f64, tail_speed: f64) -> f64 {
        let tail = 0.5 * self.it * tail_speed * tail_speed;
        if self.body_fixed {
            return tail;
        }
        let tail = tail + self.rotor_cross_energy_j(omega1, tail_speed);
        let u = self.params.gravity_coefficient_nm() * theta1.cos();
        let u = match self.params.equations {
            EquationSet::Corrected => -u,
            EquationSet::AsPrinted => u,
        };
        0.5 * self.jb * omega1 * omega1 + tail + u
    }

    /// The envelope's slack: the body's whole potential range `2G` (J), and a femtojoule floor.
    fn energy_slack_j(&self) -> f64 {
        let g = if self.body_fixed {
            0.0
        } else {
            self.params.gravity_coefficient_nm().abs()
        };
        2.0 * g + 1e-15
    }
}

/// Steps between two checks of the energy envelope in [`PlanarModel::simulate`].
const ENVELOPE_EVERY: usize = 16;

/// Why [`PlanarModel::simulate`] did not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The duration or the step is not a finite positive number.
    #[error(transparent)]
    Invalid(PlanarError),
    /// More steps than a run may record in memory.
    #[error(
        "run.duration_s / run.dt_s = {duration_s} / {dt_s} = {steps:.3e} steps: expected at most \
         {max:.0e} recorded steps (each sample is 80 bytes)",
        max = MAX_RECORDED_STEPS as f64
    )]
    TooManySteps {
        /// The steps asked for.
        steps: f64,
        /// The duration, s.
        duration_s: f64,
        /// The step, s.
        dt_s: f64,
    },
    /// The state went non-finite or left the energy envelope; the finite samples are kept.
    #[error(transparent)]
    Diverged(Box<Diverged<Vec<Sample>>>),
}

impl RunError {
    /// The samples recorded before a blow-up (empty for the other errors).
    pub fn partial(&self) -> &[Sample] {
        match self {
            RunError::Diverged(d) => &d.partial,
            _ => &[],
        }
    }
}
