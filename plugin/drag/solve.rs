//! The per-body implicit drag solve (f64, nalgebra): backward Euler for one body's free twist.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::aero::{Air, FlatPlateLift, Inducer};

/// How drag is integrated over a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integration {
    /// Backward Euler on each body's free 6-DOF twist (default): the drag of the step is the drag
    /// at the end-of-step velocity. Dissipative at any step, exact steady state.
    #[default]
    BackwardEuler,
    /// The plain explicit force at the start-of-step velocity. Unstable for light tails at game
    /// steps: kept only to compare against (and to show why it is not the default).
    Explicit,
}

/// Options of the implicit solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// The integration scheme. Default [`Integration::BackwardEuler`].
    pub integration: Integration,
    /// Most Newton iterations per body and step. Default 24.
    pub max_newton_iterations: u32,
    /// Convergence: the residual (m/s and rad/s) below `tolerance · (1 + |u⁺|)`. Default 1e-11.
    pub tolerance: f64,
    /// Estimate the acceleration that joints, contacts and damping gave each body in the last
    /// step (`(u − u_prev)/dt − W(F_k + D)_prev`) and include it in the prediction, so that a body
    /// held by a joint is not predicted to fall (which would add a spurious damping at low
    /// speeds). Exact for a steady constraint. Its size is capped at that of the known forces'
    /// acceleration `|W F_k|`, so an impact or a velocity set by hand cannot steer the solve
    /// further than a steady constraint would. Default `true`.
    pub estimate_constraint_forces: bool,
    /// Solve the Newton path's bodies (more than one face, strips, lift) on rayon's threads,
    /// ahead of the serial pass, when at least
    /// [`PARALLEL_MIN_BODIES`](super::PARALLEL_MIN_BODIES) of them carry inducers. Bodies with
    /// one lumped face stay in the serial pass: their closed form costs less than handing them
    /// over. The result is the same bit for bit either way (each body's solve is independent).
    /// Default `false`.
    pub parallel: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            integration: Integration::BackwardEuler,
            max_newton_iterations: 24,
            tolerance: 1e-11,
            estimate_constraint_forces: true,
            parallel: false,
        }
    }
}

/// One body's state at the start of a step, world frame, about its centre of mass.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyState {
    /// Twist `(v_com, ω)`, m/s and rad/s.
    pub u: Vector6<f64>,
    /// Inverse mass per axis (zero on locked axes), 1/kg.
    pub inv_mass: Vector3<f64>,
    /// World inverse inertia (zero rows on locked axes), 1/(kg·m²).
    pub inv_inertia: Matrix3<f64>,
    /// Known wrench of the step (user force + gravity, user torque), N and N·m.
    pub known: Vector6<f64>,
    /// Estimated acceleration from forces outside the solve (joints, contacts, damping), from
    /// the last step: m/s² and rad/s². Zero when unknown.
    pub other_accel: Vector6<f64>,
}

impl BodyState {
    /// The acceleration the forces of the step give (known plus drag `d`): `W (F_k + d)`.
    #[inline]
    pub fn force_accel(&self, d: &Vector6<f64>) -> Vector6<f64> {
        self.apply_w(&(self.known + d))
    }

    /// `W y` for the block-diagonal inverse mass matrix `W`.
    #[inline]
    fn apply_w(&self, y: &Vector6<f64>) -> Vector6<f64> {
        let lin = self
            .inv_mass
            .component_mul(&y.fixed_rows::<3>(0).into_owned());
        let ang = self.inv_inertia * y.fixed_rows::<3>(3);
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }
}

/// One inducer placed in the world for this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlacedInducer {
    /// The face.
    pub inducer: Inducer,
    /// Its optional flat-plate lift.
    pub lift: Option<FlatPlateLift>,
    /// Inducer frame → world rotation.
    pub rot: Matrix3<f64>,
    /// Inducer origin minus the body's centre of mass, m, world.
    pub r: Vector3<f64>,
    /// Wind at the inducer origin, m/s, world.
    pub wind: Vector3<f64>,
}

/// What one inducer does at a given body twist.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InducerEval {
    /// Velocity of the inducer origin relative to the air, m/s, world.
    pub airspeed: Vector3<f64>,
    /// Its component along the face normal, m/s.
    pub normal_airspeed: f64,
    /// `(F, τ about the centre of mass)`, N and N·m, world.
    pub wrench: Vector6<f64>,
    /// Power of the drag on the relative motion, W (≤ 0).
    pub power: f64,
}

#[inline]
fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

impl PlacedInducer {
    /// The inducer's wrench about the centre of mass, and (if asked) its Jacobian `∂wrench/∂u`.
    pub fn eval(&self, x: &Vector6<f64>, air: Air, jac: Option<&mut Matrix6<f64>>) -> InducerEval {
        let v = x.fixed_rows::<3>(0).into_owned();
        let w = x.fixed_rows::<3>(3).into_owned();
        let airspeed = v + w.cross(&self.r) - self.wind;
        let rt = self.rot.transpose();
        let v_l = rt * airspeed;
        let w_l = rt * w;
        let mut out = self.inducer.wrench(v_l, w_l, air);
        if let Some(lift) = self.lift {
            let l = self.inducer.lift_wrench(lift, v_l, w_l, air);
            out.force += l.force;
            out.torque += l.torque;
            out.jacobian += l.jacobian;
        }
        let f = self.rot * out.force;
        let t = self.rot * out.torque + self.r.cross(&f);
        if let Some(jac) = jac {
            // Twist at the inducer origin, local: T u with T = [Rᵀ, −Rᵀ[r]×; 0, Rᵀ];
            // the wrench about the centre of mass is Tᵀ (F_l, τ_l), so ∂/∂u = Tᵀ J_l T
            // (symmetric and ≤ 0 for drag; lift adds a part that is neither).
            let mut tm = Matrix6::zeros();
            tm.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
            tm.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-(rt * skew(&self.r))));
            tm.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
            *jac += tm.transpose() * out.jacobian * tm;
        }
        InducerEval {
            airspeed,
            normal_airspeed: v_l.z,
            wrench: Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z),
            power: out.force.dot(&v_l) + out.torque.dot(&w_l),
        }
    }
}

/// The result of one body's solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodySolve {
    /// Total drag wrench to apply this step, N and N·m, world, about the centre of mass.
    pub wrench: Vector6<f64>,
    /// Newton iterations used.
    pub iterations: u32,
    /// Whether the residual met the tolerance.
    pub converged: bool,
}

fn residual(
    body: &BodyState,
    inducers: &[PlacedInducer],
    x: &Vector6<f64>,
    dt: f64,
    air: Air,
    jac: Option<&mut Matrix6<f64>>,
    evals: &mut [InducerEval],
) -> (Vector6<f64>, Vector6<f64>) {
    let mut d = Vector6::zeros();
    match jac {
        Some(j) => {
            *j = Matrix6::zeros();
            for (p, e) in inducers.iter().zip(evals.iter_mut()) {
                *e = p.eval(x, air, Some(j));
                d += e.wrench;
            }
        }
        None => {
            for (p, e) in inducers.iter().zip(evals.iter_mut()) {
                *e = p.eval(x, air, None);
                d += e.wrench;
            }
        }
    }
    let r = x - body.u - (body.apply_w(&(body.known + d)) + body.other_accel) * dt;
    (r, d)
}

/// Solves one body's step. `evals` (one per inducer) receives each inducer's state at the
/// solution, for telemetry.
pub(crate) fn solve_body(
    body: &BodyState,
    inducers: &[PlacedInducer],
    dt: f64,
    air: Air,
    options: &SolveOptions,
    evals: &mut [InducerEval],
) -> BodySolve {
    if options.integration == Integration::Explicit {
        let (_, d) = residual(body, inducers, &body.u, dt, air, None, evals);
        return BodySolve {
            wrench: d,
            iterations: 0,
            converged: true,
        };
    }
    solve_newton(body, inducers, dt, air, options, evals)
}

fn solve_newton(
    body: &BodyState,
    inducers: &[PlacedInducer],
    dt: f64,
    air: Air,
    options: &SolveOptions,
    evals: &mut [InducerEval],
) -> BodySolve {
    let mut x = body.u;
    let mut jac = Matrix6::zeros();
    let (mut r, mut d) = residual(body, inducers, &x, dt, air, Some(&mut jac), evals);
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_newton_iterations {
        if r.amax() <= options.tolerance * (1.0 + x.amax()) {
            converged = true;
            break;
        }
        iterations += 1;
        // (I − dt W J) δ = −R; for drag W J has a non-negative real spectrum, so the matrix is
        // invertible (lift can make it singular: then the solve stops at the best point found).
        let mut a = Matrix6::identity();
        for c in 0..6 {
            let col = body.apply_w(&jac.column(c).into_owned());
            for i in 0..6 {
                a[(i, c)] -= dt * col[i];
            }
        }
        let Some(delta) = a.lu().solve(&(-r)) else {
            break;
        };
        // Backtracking on |R|: the Newton direction descends ½|R|².
        let norm = r.norm();
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let xt = x + delta * alpha;
            let (rt, _) = residual(body, inducers, &xt, dt, air, None, evals);
            if rt.norm() < norm {
                x = xt;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            // No descent along the Newton direction: keep x, and leave `evals` describing it.
            (r, d) = residual(body, inducers, &x, dt, air, None, evals);
            break;
        }
        (r, d) = residual(body, inducers, &x, dt, air, Some(&mut jac), evals);
    }
    if !converged {
        converged = r.amax() <= options.tolerance * (1.0 + x.amax());
    }
    BodySolve {
        wrench: d,
        iterations,
        converged,
    }
}
