//! The fast path: a body whose only inducer is one lumped face (no span, no lift), under
//! backward Euler, solved in closed form straight from the `RigidBody` (f64, no intermediate
//! records). The formulas are the module table's "one lumped face" row; the Newton path of
//! [`solve`](super::solve) gives the same drag (test `newton_and_closed_form_agree_on_a_lumped_face`).

use rapier3d::dynamics::RigidBody;
use rapier3d::glamx::DVec3;

use super::attached::AttachedInducer;
use super::frame::{dot, rotate, LocalFrame};
use super::gather::{History, StepInputs};
use super::telemetry::InducerTelemetry;

/// A lumped face in its body's frame, cached when the inducer is attached: f64, so that placing
/// it each step is two quaternion rotations.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LumpedFace {
    /// Slot of the inducer in the set.
    pub slot: u32,
    /// Face origin relative to the body's pose, body frame, m.
    pub origin_local: DVec3,
    /// Face normal (`+z` of the inducer frame), body frame.
    pub normal_local: DVec3,
    /// `C_D A` of the front side (the side `+z` points to), m².
    pub cda_front: f64,
    /// `C_D A` of the back side, m².
    pub cda_back: f64,
}

impl LumpedFace {
    /// The face of `attached` (its frame `local`) if it is lumped and drag-only.
    pub fn of(slot: u32, attached: &AttachedInducer, local: &LocalFrame) -> Option<Self> {
        if attached.inducer.span_m.is_some() || attached.lift.is_some() {
            return None;
        }
        let i = &attached.inducer;
        Some(Self {
            slot,
            origin_local: local.origin,
            normal_local: local.axes[2],
            cda_front: i.cd.front * i.area_m2,
            cda_back: i.cd.back * i.area_m2,
        })
    }
}

/// What became of a body on the fast path.
#[derive(Clone, Copy, Debug)]
pub(crate) enum LumpedOutcome {
    /// Not dynamic, or asleep in still air: nothing to apply.
    Inactive,
    /// Its state, the wind or the result was not finite: nothing applied.
    NonFinite,
    /// The drag force (N) and torque about the centre of mass (N·m) to apply, world.
    Solved(DVec3, DVec3),
}

/// The side's `½ ρ C_D A` and the closed-form normal airspeed `s` of `s = s₀ − β c s|s|`
/// (`β ≥ 0`): the root with the sign of `s₀`, written without cancellation.
#[inline(always)]
pub(crate) fn closed_form(
    s0: f64,
    beta: f64,
    half_rho: f64,
    cda_front: f64,
    cda_back: f64,
) -> (f64, f64) {
    let c = half_rho * if s0 >= 0.0 { cda_front } else { cda_back };
    let bc = beta * c;
    let s = if bc > 0.0 {
        2.0 * s0 / (1.0 + (1.0 + 4.0 * bc * s0.abs()).sqrt())
    } else {
        s0
    };
    (c, s)
}

/// Solves one body's only, lumped, face: the drag at the end-of-step velocity of backward
/// Euler, with the known forces of the step (user force and torque, gravity) and the estimate
/// of the others from `history`. Writes the face's `telemetry` and the body's new `history`
/// in place (default and `None` when nothing is applied).
#[inline(always)]
pub(crate) fn solve(
    rb: &RigidBody,
    history: &mut Option<History>,
    face: &LumpedFace,
    inputs: &StepInputs<'_>,
    telemetry: &mut InducerTelemetry,
) -> LumpedOutcome {
    let outcome = solve_inner(rb, history, face, inputs, telemetry);
    if !matches!(outcome, LumpedOutcome::Solved(..)) {
        *history = None;
        *telemetry = InducerTelemetry::default();
    }
    outcome
}

#[inline(always)]
fn solve_inner(
    rb: &RigidBody,
    history: &mut Option<History>,
    face: &LumpedFace,
    inputs: &StepInputs<'_>,
    telemetry: &mut InducerTelemetry,
) -> LumpedOutcome {
    if !rb.is_dynamic() {
        return LumpedOutcome::Inactive;
    }
    let pose = rb.position();
    let q = pose.rotation.as_dquat();
    let origin = pose.translation.as_dvec3() + rotate(q, face.origin_local);
    let n = rotate(q, face.normal_local);
    let wind = match inputs.uniform_wind {
        Some(w) => w,
        None => inputs.wind.wind_at(origin, inputs.time_s),
    };
    if rb.is_sleeping() && wind == DVec3::ZERO {
        return LumpedOutcome::Inactive;
    }
    let dt = inputs.dt;
    let v = rb.linvel().as_dvec3();
    let w = rb.angvel().as_dvec3();
    let mprops = rb.mass_properties();
    let inv_m = mprops.effective_inv_mass.as_dvec3();
    let ii = mprops.effective_world_inv_inertia;
    let (i11, i12, i13) = (ii.m11 as f64, ii.m12 as f64, ii.m13 as f64);
    let (i22, i23, i33) = (ii.m22 as f64, ii.m23 as f64, ii.m33 as f64);
    let inv_i = |y: DVec3| {
        DVec3::new(
            i11 * y.x + i12 * y.y + i13 * y.z,
            i12 * y.x + i22 * y.y + i23 * y.z,
            i13 * y.x + i23 * y.y + i33 * y.z,
        )
    };
    let fk = rb.user_force().as_dvec3()
        + inputs.gravity * (rb.mass() as f64 * rb.gravity_scale() as f64);
    let tk = rb.user_torque().as_dvec3();
    let r = origin - rb.center_of_mass().as_dvec3();
    // A sum is finite only if every term is (an overflow is refused too: safe).
    if !(v.element_sum()
        + w.element_sum()
        + fk.element_sum()
        + tk.element_sum()
        + wind.element_sum()
        + r.element_sum())
    .is_finite()
    {
        return LumpedOutcome::NonFinite;
    }
    // The known forces' acceleration `W F_k`, and the others' from the last step.
    let ka_lin = inv_m * fk;
    let ka_ang = inv_i(tk);
    let (o_lin, o_ang) = match (history.as_ref(), inputs.options.estimate_constraint_forces) {
        (Some(h), true) => h.capped_other_accel(v, w, ka_lin, ka_ang),
        _ => (DVec3::ZERO, DVec3::ZERO),
    };
    // The face's generalised direction `g = (n, r × n)`: the drag is `f g`.
    let rxn = r.cross(n);
    let uf_lin = v + (ka_lin + o_lin) * dt;
    let uf_ang = w + (ka_ang + o_ang) * dt;
    let s0 = dot(n, uf_lin) + dot(rxn, uf_ang) - dot(n, wind);
    let wg_lin = inv_m * n;
    let wg_ang = inv_i(rxn);
    let beta = dt * (dot(n, wg_lin) + dot(rxn, wg_ang));
    let half_rho = 0.5 * inputs.air.density_kg_m3;
    let (c, s) = closed_form(s0, beta, half_rho, face.cda_front, face.cda_back);
    let f = -c * s * s.abs();
    let (da_lin, da_ang) = (wg_lin * f, wg_ang * f);
    let x_lin = uf_lin + da_lin * dt;
    let x_ang = uf_ang + da_ang * dt;
    let force = n * f;
    let torque = rxn * f;
    if !(force.element_sum() + torque.element_sum()).is_finite() {
        return LumpedOutcome::NonFinite;
    }
    *telemetry = InducerTelemetry {
        active: true,
        airspeed_world: x_lin + x_ang.cross(r) - wind,
        normal_airspeed_m_s: s,
        force_world: force,
        torque_com_world: torque,
        power_w: f * s,
    };
    *history = Some(History::new(v, w, ka_lin + da_lin, ka_ang + da_ang, dt));
    LumpedOutcome::Solved(force, torque)
}
