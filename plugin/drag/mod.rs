//! The drag plugin: drag inducers on rapier rigid bodies, stable at game time steps.
//!
//! Why a module of its own: rapier knows no air. This module places the faces of
//! [`aero`](crate::aero) on rapier bodies, samples the wind, turns the drag law into one user
//! force and torque per body each step, and takes that contribution out again after the step
//! so that the user's own forces are never disturbed. The drag law itself is
//! [`aero::Inducer::wrench`](crate::aero::Inducer::wrench), written once; nothing here
//! restates it.
//!
//! # Why not a plain force
//!
//! A light tail makes drag stiff: near the terminal speed the drag torque `k ω²` relaxes the
//! tail speed with the time constant `I_t / (2 k ω)`, about 1 ms for a 0.1 g tail of the paper's
//! geometry. An explicit force at `dt = 1/60 s` then overshoots by a factor `dt · 2kω / I_t ≈ 15`
//! each step: it adds energy and diverges (test `explicit_force_fails_at_game_step`). So the
//! drag of a step is the drag at the *end-of-step* velocity (backward Euler), solved per body.
//!
//! # Formulas
//!
//! | quantity | formula | unit |
//! | --- | --- | --- |
//! | body twist (world, about the centre of mass `c`) | `u = (v, ω)` | m/s, rad/s |
//! | inducer frame (world) | `X = X_body · X_local`; origin `o`, lever `r = o − c` | m |
//! | airspeed at the inducer | `a = v + ω × r − wind(o, t)` | m/s |
//! | inducer wrench (local, about `o`) | `(F_l, τ_l, J_l) = Inducer::wrench(Rᵀa, Rᵀω, air)` | N, N·m |
//! | wrench about `c` (world) | `(F, τ) = (R F_l, R τ_l + r × F)` | N, N·m |
//! | its Jacobian | `J = Tᵀ J_l T`, `T = [Rᵀ, −Rᵀ[r]×; 0, Rᵀ]` (symmetric, ≤ 0) | N·s/m … |
//! | known forces of the step | `F_k = (user force + m g s_g, user torque)` | N, N·m |
//! | other forces, from the last step | `a_c = (u − u_prev)/dt − W(F_k + D)_prev`, `\|a_c\| ≤ \|W F_k\|` | m/s², rad/s² |
//! | backward Euler (per body) | `u⁺ = u + dt (W (F_k + D(u⁺)) + a_c)`, `W = diag(1/m, I⁻¹_world)` | m/s, rad/s |
//! | Newton step | `(1 − dt W J) δ = −R`, backtracking on `\|R\|` | |
//! | one lumped face (closed form) | `s = s₀ − β c s\|s\|`, `β = dt gᵀWg`, `g = (n, r × n)` | m/s |
//! | optional lift | [`FlatPlateLift`](crate::aero::FlatPlateLift), in `D` and `J` (power 0) | N |
//! | power (telemetry) | `P = F_l · Rᵀa + τ_l · Rᵀω = −Σ c \|v_n\|³ ≤ 0` | W |
//!
//! `D(u⁺)` is then added to the body as a user force and torque for the step.
//!
//! # Adding and removing only its own contribution
//!
//! rapier user forces persist until reset. [`DragInducerSet::apply`] records each body's user
//! force and torque, adds the drag, and records what it wrote; [`DragInducerSet::finish`] (after
//! the step) restores the recorded user values bit for bit if nothing changed them, and otherwise
//! subtracts the drag. Between steps a body carries only the user's own forces, so a controller
//! may `reset_torques` and `add_torque` freely. The whole order of a step, with the mass
//! properties of new bodies and the multibody velocity sync, is the set's
//! [step contract](DragInducerSet#the-step-contract): [`DragInducerSet::begin_step`], the
//! physics step, [`DragInducerSet::end_step`]; [`DragInducerSet::step_world`] is all of it for a
//! `PhysicsWorld`, and the Bevy plugin calls the same two around bevy_rapier's step.
//!
//! # What the per-body solve assumes
//!
//! - **Its fixed point is exact.** At a steady state `u⁺ = u`, so `F_k + D(u) = 0`: a motor torque
//!   balanced by drag gives `√(τ/k)` at any `dt`, not a `dt`-dependent speed.
//! - **It dissipates.** `D(u⁺) · u⁺_rel = P ≤ 0`; with no other forces the kinetic energy after
//!   the step is `E + dt P − ½|u⁺ − u|²_M ≤ E`, at any step.
//! - **It does not know the joint and contact forces of the step**: those are rapier's solver's,
//!   computed after. Left out, the solve would predict a body held by a joint falling freely
//!   (a tail on an axle sagging `g dt`), and the drag of that false sag is a spurious damping
//!   (`4 c g dt l²/It`: 12/s for a 0.1 g tail at 1/60 s). So, by default
//!   ([`SolveOptions::estimate_constraint_forces`]), the solve adds the acceleration that
//!   joints, contacts and damping gave the body in the *last* step,
//!   `a_c = (u − u_prev)/dt − W(F_k + D)_prev`, capped at `|W F_k|`. For a steady constraint
//!   this is exact (test `jointed_tail_is_not_damped_by_its_predicted_sag`); after an impact or a
//!   velocity set by hand it is one step late, and the cap bounds the harm. The drag stays
//!   dissipative on the predicted motion and exact at a steady state.
//! - **Gyroscopic terms, damping and multibody joints are rapier's**: the solve uses the body's
//!   world inverse inertia (zero on locked axes) but not `ω × Iω`, not linear or angular damping,
//!   and treats a multibody link as a free body.
//! - The wind is sampled once per step, at each inducer's origin, at the time passed to `apply`
//!   (once for all inducers when [`WindField::uniform`](crate::aero::WindField::uniform) says it
//!   is the same everywhere).
//! - Each body's solve is f64, and so is the placing of its inducer frames (`X_body · X_local`);
//!   rapier is f32, so the applied force is rounded once at the end.
//! - A body with one lumped face and no lift takes the closed form, read straight from the
//!   `RigidBody` (the fast path, `lumped.rs`); every other body the Newton path. The two agree
//!   (test `newton_and_closed_form_agree_on_a_lumped_face`).
//! - A dynamic body whose mass properties still read zero (rapier 0.36 computes them when a
//!   collider is attached) degenerates to the explicit force for that step
//!   ([`DragInducerSet::begin_step`] computes them for bodies new to the set first).
//! - rapier caps rotation at π/4 rad per step unless the body allows fast rotation
//!   (`RigidBodyBuilder::allow_fast_rotation`): a fast tail needs it, or rapier clamps its speed
//!   below the drag balance.
//! - Newton: at most [`SolveOptions::max_newton_iterations`], backtracking on the residual; the
//!   drag applied is the drag at the last iterate, which still dissipates on it. Non-converged
//!   bodies are counted in [`ApplyReport::unconverged`].
//! - With [`SolveOptions::parallel`] (off by default), scenes with [`PARALLEL_MIN_BODIES`] or
//!   more Newton-path bodies solve those on rayon's threads; every body's solve is independent,
//!   so results are the same bit for bit.
//!
//! # Example
//!
//! ```
//! use aerotail::drag::{DragInducerSet, InducerBuilder};
//! use rapier3d::prelude::*;
//!
//! let mut world = PhysicsWorld::new();
//! let (plate, _) = world.insert(
//!     RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 100.0, 0.0)),
//!     ColliderBuilder::cuboid(0.1, 0.005, 0.1).density(100.0),
//! );
//! let mut drag = DragInducerSet::new();
//! let area = 0.04;
//! // Face normal along the body's y: the plate falls face first.
//! let face = InducerBuilder::new(area).cd(2.0, 2.0).normal(Vector::Y);
//! drag.insert_with_parent(face, plate).unwrap();
//! for _ in 0..600 {
//!     drag.step_world(&mut world).unwrap();
//! }
//! let m = world.bodies[plate].mass() as f64;
//! let terminal = (2.0 * m * 9.81 / (1.225 * 2.0 * area)).sqrt();
//! assert!((world.bodies[plate].linvel().y as f64 + terminal).abs() < 0.01 * terminal);
//! ```

mod attached;
mod builder;
mod frame;
mod gather;
mod lumped;
mod set;
mod solve;
mod telemetry;
#[cfg(test)]
mod tests;

pub use builder::InducerBuilder;
pub use set::{
    Atmosphere, AttachedInducer, DragError, DragInducerSet, InducerHandle, PARALLEL_MIN_BODIES,
};
pub use solve::{Integration, SolveOptions};
pub use telemetry::{ApplyReport, InducerTelemetry};
