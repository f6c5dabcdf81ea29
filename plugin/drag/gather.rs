//! Reading one body and its inducers into the solve's inputs, and its outputs back out
//! (read-only on the `RigidBodySet`, so bodies can be solved in parallel).

use nalgebra::{Matrix3, Vector3, Vector6};
use rapier3d::data::Arena;
use rapier3d::dynamics::RigidBody;
use rapier3d::glamx::DVec3;

use super::attached::Slot;
use super::frame::{into_solve, out_of_solve, rotate};
use super::solve::{solve_body, BodySolve, BodyState, InducerEval, PlacedInducer, SolveOptions};
use super::telemetry::InducerTelemetry;
use crate::aero::{Air, WindField};

/// What every body's solve shares in one step.
pub(crate) struct StepInputs<'a> {
    pub air: Air,
    pub wind: &'a dyn WindField,
    /// The wind when it is the same everywhere this step ([`WindField::uniform`]): sampled once.
    pub uniform_wind: Option<DVec3>,
    pub options: &'a SolveOptions,
    /// m/s², world.
    pub gravity: DVec3,
    /// s.
    pub dt: f64,
    /// s.
    pub time_s: f64,
}

/// Per-thread scratch of the Newton path.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    placed: Vec<PlacedInducer>,
    evals: Vec<InducerEval>,
}

/// What became of one body this step.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Outcome {
    /// The body is no longer in the set.
    Missing,
    /// Not dynamic, or no inducers: nothing to apply.
    Inactive,
    /// Its state, the wind or the result was not finite: nothing applied.
    NonFinite,
    /// The drag to apply.
    Solved(BodySolve),
}

/// One body's result: the outcome, its inducers' telemetry in member order, and the history
/// the next step's constraint estimate needs.
#[derive(Clone, Debug)]
pub(crate) struct GroupOutput {
    pub outcome: Outcome,
    pub telemetry: Telemetry,
    pub history: Option<History>,
}

/// The twist a body's applied forces alone (known + drag) would have given it by the end of the
/// last step, `u_prev + dt W(F_k + D)_prev`, for estimating next step what joints and contacts
/// did. f32 (rapier's precision) to stay small: it is read and written for every body every step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct History {
    /// m/s, rad/s.
    predicted: [f32; 6],
    /// 1/s.
    inv_dt: f32,
}

impl History {
    /// From the start-of-step twist `(v, ω)` and the acceleration the applied forces gave it.
    #[inline(always)]
    pub(crate) fn new(v: DVec3, w: DVec3, a_lin: DVec3, a_ang: DVec3, dt: f64) -> Self {
        let pl = v + a_lin * dt;
        let pa = w + a_ang * dt;
        let f = |x: f64| x as f32;
        Self {
            predicted: [f(pl.x), f(pl.y), f(pl.z), f(pa.x), f(pa.y), f(pa.z)],
            inv_dt: f(1.0 / dt),
        }
    }

    /// What the forces outside the solve did, `(u − u_predicted)/dt`, linear and angular. A
    /// steady constraint at most cancels what the known forces would do (acceleration
    /// `known_lin`, `known_ang`); bounding the estimate by that keeps an impact or a velocity
    /// set by hand from steering the solve (zero if the estimate is not finite).
    #[inline(always)]
    pub(crate) fn capped_other_accel(
        &self,
        v: DVec3,
        w: DVec3,
        known_lin: DVec3,
        known_ang: DVec3,
    ) -> (DVec3, DVec3) {
        let inv_dt = self.inv_dt as f64;
        let p = &self.predicted;
        let d = |x: f64, i: usize| (x - p[i] as f64) * inv_dt;
        let ol = DVec3::new(d(v.x, 0), d(v.y, 1), d(v.z, 2));
        let oa = DVec3::new(d(w.x, 3), d(w.y, 4), d(w.z, 5));
        let bound2 = known_lin.length_squared() + known_ang.length_squared();
        let norm2 = ol.length_squared() + oa.length_squared();
        if norm2 <= bound2 {
            (ol, oa)
        } else if norm2.is_finite() {
            let k = (bound2 / norm2).sqrt();
            (ol * k, oa * k)
        } else {
            (DVec3::ZERO, DVec3::ZERO)
        }
    }
}

/// Telemetry of a body's inducers (the Newton path's), in member order.
#[derive(Clone, Debug)]
pub(crate) enum Telemetry {
    /// Nothing applied: every inducer's telemetry is reset.
    None,
    /// One per inducer.
    Many(Vec<InducerTelemetry>),
}

/// The linear and angular halves of a twist or wrench of the solve.
#[inline(always)]
pub(crate) fn halves(x: &Vector6<f64>) -> (DVec3, DVec3) {
    (
        out_of_solve(&x.fixed_rows::<3>(0).into_owned()),
        out_of_solve(&x.fixed_rows::<3>(3).into_owned()),
    )
}

fn telemetry_of(e: &InducerEval) -> InducerTelemetry {
    let (force_world, torque_com_world) = halves(&e.wrench);
    InducerTelemetry {
        active: true,
        airspeed_world: out_of_solve(&e.airspeed),
        normal_airspeed_m_s: e.normal_airspeed,
        force_world,
        torque_com_world,
        power_w: e.power,
    }
}

fn body_state(rb: &RigidBody, gravity: DVec3) -> BodyState {
    let mprops = rb.mass_properties();
    let ii = mprops.effective_world_inv_inertia;
    let inv_inertia = Matrix3::new(
        ii.m11 as f64,
        ii.m12 as f64,
        ii.m13 as f64,
        ii.m12 as f64,
        ii.m22 as f64,
        ii.m23 as f64,
        ii.m13 as f64,
        ii.m23 as f64,
        ii.m33 as f64,
    );
    let v = rb.linvel().as_dvec3();
    let w = rb.angvel().as_dvec3();
    let f = rb.user_force().as_dvec3() + gravity * (rb.mass() as f64 * rb.gravity_scale() as f64);
    let t = rb.user_torque().as_dvec3();
    BodyState {
        u: Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z),
        inv_mass: into_solve(mprops.effective_inv_mass.as_dvec3()),
        inv_inertia,
        known: Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z),
        other_accel: Vector6::zeros(),
    }
}

/// A sleeping body in still air: no drag (its predicted fall under gravity is not real: the
/// ground holds it), so it is left to sleep.
const INACTIVE: GroupOutput = GroupOutput {
    outcome: Outcome::Inactive,
    telemetry: Telemetry::None,
    history: None,
};

const NON_FINITE: GroupOutput = GroupOutput {
    outcome: Outcome::NonFinite,
    telemetry: Telemetry::None,
    history: None,
};

/// Solves one body: its drag for the step and its inducers' telemetry.
#[inline]
pub(crate) fn solve_group(
    rb: Option<&RigidBody>,
    history: Option<&History>,
    members: &[u32],
    slots: &Arena<Slot>,
    inputs: &StepInputs<'_>,
    scratch: &mut Scratch,
) -> GroupOutput {
    let Some(rb) = rb else {
        return GroupOutput {
            outcome: Outcome::Missing,
            telemetry: Telemetry::None,
            history: None,
        };
    };
    if !rb.is_dynamic() || members.is_empty() {
        return INACTIVE;
    }
    let mut body = body_state(rb, inputs.gravity);
    if let (Some(h), true) = (history, inputs.options.estimate_constraint_forces) {
        let ((v, w), (k_lin, k_ang)) = (
            halves(&body.u),
            halves(&body.force_accel(&Vector6::zeros())),
        );
        let (ol, oa) = h.capped_other_accel(v, w, k_lin, k_ang);
        body.other_accel = Vector6::new(ol.x, ol.y, ol.z, oa.x, oa.y, oa.z);
    }
    let com = rb.center_of_mass().as_dvec3();
    let pose = rb.position();
    let q = pose.rotation.as_dquat();
    let p_body = pose.translation.as_dvec3();
    let attached =
        |m: u32| (slots.get_unknown_gen(m)).map(|(slot, _)| (&slot.attached, &slot.frame));

    scratch.placed.clear();
    for (a, local) in members.iter().filter_map(|&m| attached(m)) {
        // The frame in f64 (as the fast path places it): `X_body · X_local`.
        let origin = p_body + rotate(q, local.origin);
        let rot = Matrix3::from_columns(&local.axes.map(|axis| into_solve(rotate(q, axis))));
        scratch.placed.push(PlacedInducer {
            inducer: a.inducer,
            lift: a.lift,
            rot,
            r: into_solve(origin - com),
            wind: into_solve(inputs.wind.wind_at(origin, inputs.time_s)),
        });
    }
    if rb.is_sleeping() && scratch.placed.iter().all(|p| p.wind == Vector3::zeros()) {
        return INACTIVE;
    }
    let finite = (body.u.sum() + body.known.sum()).is_finite()
        && scratch
            .placed
            .iter()
            .all(|p| (p.wind.sum() + p.r.sum()).is_finite());
    if !finite {
        return NON_FINITE;
    }
    scratch.evals.clear();
    scratch.evals.resize(
        scratch.placed.len(),
        InducerEval {
            airspeed: Vector3::zeros(),
            normal_airspeed: 0.0,
            wrench: Vector6::zeros(),
            power: 0.0,
        },
    );
    let solved = solve_body(
        &body,
        &scratch.placed,
        inputs.dt,
        inputs.air,
        inputs.options,
        &mut scratch.evals,
    );
    if !solved.wrench.sum().is_finite() {
        return NON_FINITE;
    }
    GroupOutput {
        outcome: Outcome::Solved(solved),
        telemetry: Telemetry::Many(scratch.evals.iter().map(telemetry_of).collect()),
        history: Some({
            let ((v, w), (a_lin, a_ang)) =
                (halves(&body.u), halves(&body.force_accel(&solved.wrench)));
            History::new(v, w, a_lin, a_ang, inputs.dt)
        }),
    }
}
