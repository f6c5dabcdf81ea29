//! The exact planar model: the paper's double-rod robot with a corrected derivation.
//!
//! Joint 1 joins the foot (fixed) to the leg, a uniform rod of mass `m1` and length `2 l1`; the
//! body is a point mass `m3` at its top; the tail, a uniform rod of mass `m2` and length `2 l2`,
//! is pinned at its midpoint to the body (joint 2, motor driven). `θ1` is measured from hanging
//! (upright is `π`), `θ2` is the tail relative to the leg, `φ = θ1 + θ2` the tail's absolute angle.
//!
//! | quantity | formula | unit |
//! | --- | --- | --- |
//! | tail inertia about its pin | `It = m2 l2²/3 + IR` | kg·m² |
//! | body inertia about the foot | `Jb = (4/3) m1 l1² + 4 (m2 + m3 + mR) l1²` | kg·m² |
//! | gravity torque | `τg,1 = −g l1 (m1 + 2 (m2 + m3 + mR)) sin θ1` | N·m |
//! | body | `Jb θ̈1 = τg,1 − τ_motor` | rad/s² |
//! | tail | `It φ̈ = τ_motor − τ_aero(φ̇)` | rad/s² |
//! | massless AeroTail | `τ_motor = τ_aero(φ̇)`, so `φ̇ = sign(τ) √(\|τ\|/K)` | rad/s |
//!
//! The mass matrix `[[Jb + It, It], [It, It]]` is constant, so there is no Coriolis term; the
//! two rows above are its difference and second row. The massless AeroTail makes it singular:
//! its limit is taken exactly, as an algebraic constraint, never with a tiny mass.
//!
//! A motor's rotor of inertia `I` behind a gear of ratio `N` ([`GearedRotor`]) turns at
//! `ψ̇ = ω1 + N ω2`. It adds `½ I ψ̇²` to the kinetic energy, so the mass matrix in `(θ1, φ)`
//! becomes `[[Jb + (N−1)² I, −N(N−1) I], [−N(N−1) I, It + N² I]]` (with `τ` the motor torque
//! at the tail's side, `N k_t i`). The body then feels `−τ + (N − 1) I ψ̈`, not `−τ`: the
//! rotor's reaction is its own term. With `N = 1` the coupling vanishes and the rotor is part
//! of `It`, as before.

mod dynamics;
mod params;
#[cfg(test)]
mod tests;

pub use dynamics::{Integrator, PlanarModel, PlanarState, RunError, Sample};
pub use params::{EquationSet, GearedRotor, PlanarError, RobotParams, TailKind, TailParams};
