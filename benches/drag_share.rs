//! Drag's share of a rapier step on 10,000 free bodies with one inducer each, measured
//! interleaved (rapier step, drag, rapier step, drag, …) so that a busy machine slows both alike.
//!
//! `cargo bench --bench drag_share`. Prints medians over 120 rounds (`ROUNDS=N`: N). Fixed seed. Set `NO_EST=1`
//! to turn off the constraint estimate (`SolveOptions::estimate_constraint_forces`).

use std::time::{Duration, Instant};

use aerotail::rapier::DragInducerSet;
use rapier3d::prelude::*;

mod support;

/// The drag bench's scene with one lumped face per body.
fn scene(n: usize) -> (PhysicsWorld, DragInducerSet) {
    support::scene(n, false)
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo bench` probes benches with --list
    }
    // `ROUNDS=N` measures N rounds (after ten to warm up) instead of 120; `SERIAL=1` skips the
    // two-thread run (both for profiling under valgrind).
    let rounds = std::env::var("ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(120);
    let serial_only = std::env::var("SERIAL").is_ok();
    for parallel in [false, true] {
        if !(parallel && serial_only) {
            run(10_000, parallel, rounds);
        }
    }
}

fn run(n: usize, parallel: bool, rounds: usize) {
    // The drag world: each round times drag (apply + finish) and the rapier step of the same
    // world in the same state, so the ratio does not depend on how the bodies have moved.
    let (mut world, mut drag) = scene(n);
    drag.options.parallel = parallel;
    drag.options.estimate_constraint_forces = std::env::var("NO_EST").is_err();
    // A plain world: alternate rounds step it untouched and with every body touched (what any
    // user force costs rapier: the body enters its modified set).
    let (mut plain, _) = scene(n);
    let handles: Vec<_> = plain.bodies.iter().map(|(h, _)| h).collect();
    let (mut drag_t, mut step_t, mut plain_t, mut touched_t) = (vec![], vec![], vec![], vec![]);
    let (mut apply_t, mut finish_t) = (vec![], vec![]);
    for round in 0..rounds + 10 {
        let dt = world.integration_parameters.dt;
        let t = Instant::now();
        drag.apply(&mut world.bodies, dt, world.gravity, 0.0)
            .unwrap();
        let d0 = t.elapsed();
        let t = Instant::now();
        world.step();
        let s = t.elapsed();
        let t = Instant::now();
        drag.finish(&mut world.bodies);
        let d1 = t.elapsed();
        let t = Instant::now();
        if round % 2 == 1 {
            for &h in &handles {
                plain.bodies[h].add_force(Vector::ZERO, true);
            }
        }
        plain.step();
        let p = t.elapsed();
        if round >= 10 {
            drag_t.push(d0 + d1);
            apply_t.push(d0);
            finish_t.push(d1);
            step_t.push(s);
            if round % 2 == 1 {
                touched_t.push(p)
            } else {
                plain_t.push(p)
            }
        }
    }
    let (d, s) = (median(drag_t), median(step_t));
    let (a, b) = (median(plain_t), median(touched_t));
    let pct = |x: Duration, y: Duration| 100.0 * x.as_secs_f64() / y.as_secs_f64();
    let threads = if parallel {
        rayon::current_num_threads()
    } else {
        1
    };
    println!("{n} free bodies, one lumped inducer each, drag on {threads} thread(s), medians of {rounds} interleaved rounds:");
    println!(
        "  drag apply + finish       {d:>10.3?}  ({:.0} ns per inducer)",
        d.as_secs_f64() * 1e9 / n as f64
    );
    println!(
        "    of which apply {:>10.3?}, finish {:>10.3?}",
        median(apply_t),
        median(finish_t)
    );
    println!(
        "  rapier step, same world   {s:>10.3?}  (drag adds {:.1}% to it)",
        pct(d, s)
    );
    println!("  plain world, untouched    {a:>10.3?}");
    println!(
        "  plain world, touched      {b:>10.3?}  (+{:.1}%: rapier's cost of any user force)",
        pct(b, a) - 100.0
    );
}
