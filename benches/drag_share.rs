//! Drag's share of a rapier step on 10,000 free bodies with one inducer each, measured
//! interleaved (rapier step, drag, rapier step, drag, …) so that a busy machine slows both alike.
//!
//! `cargo bench --bench drag_share`. Runs 600 steps of 1/60 s (10 s) and prints medians over
//! two windows: the first 2 s after ten warm-up steps, while the bodies still cross their 1 m
//! grid (rapier's broad phase is busy), and the last 5 s, when drag has slowed them and rapier's
//! step is cheaper (the steady state, where drag's share is largest). Fixed seed.
//! `ROUNDS=N` runs N steps instead; `NO_EST=1` turns off the constraint estimate
//! (`SolveOptions::estimate_constraint_forces`). (`SolveOptions::parallel` does not apply here:
//! it is for the Newton path; see `benches/drag.rs`.)

use std::time::{Duration, Instant};

use aerotail::drag::DragInducerSet;
use rapier3d::prelude::*;

mod support;

/// The drag bench's scene with one lumped face per body.
fn scene(n: usize) -> (PhysicsWorld, DragInducerSet) {
    support::scene(n, false)
}

fn median(v: &[Duration]) -> Duration {
    let mut v = v.to_vec();
    v.sort();
    v[v.len() / 2]
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo bench` probes benches with --list
    }
    let rounds = std::env::var("ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(600usize)
        .max(40);
    run(10_000, rounds);
}

/// One step's times.
#[derive(Clone, Copy, Default)]
struct Round {
    apply: Duration,
    finish: Duration,
    step: Duration,
    /// The plain world's step, and whether every body was touched before it.
    plain: Duration,
    touched: bool,
}

fn run(n: usize, rounds: usize) {
    // The drag world: each round times drag (apply + finish) and the rapier step of the same
    // world in the same state, so the ratio does not depend on how the bodies have moved.
    let (mut world, mut drag) = scene(n);
    drag.options.estimate_constraint_forces = std::env::var("NO_EST").is_err();
    // A plain world: alternate rounds step it untouched and with every body touched (what any
    // user force costs rapier: the body enters its modified set).
    let (mut plain, _) = scene(n);
    let handles: Vec<_> = plain.bodies.iter().map(|(h, _)| h).collect();
    let mut log = Vec::with_capacity(rounds);
    for round in 0..rounds {
        let dt = world.integration_parameters.dt;
        let t = Instant::now();
        drag.apply(&mut world.bodies, dt, world.gravity, 0.0)
            .unwrap();
        let apply = t.elapsed();
        let t = Instant::now();
        world.step();
        let step = t.elapsed();
        let t = Instant::now();
        drag.finish(&mut world.bodies);
        let finish = t.elapsed();
        let touched = round % 2 == 1;
        let t = Instant::now();
        if touched {
            for &h in &handles {
                plain.bodies[h].add_force(Vector::ZERO, true);
            }
        }
        plain.step();
        log.push(Round {
            apply,
            finish,
            step,
            plain: t.elapsed(),
            touched,
        });
    }
    println!("{n} free bodies, one lumped inducer each, 1/60 s steps:");
    let early = 10..(10 + 120).min(rounds / 2);
    let steady = rounds / 2..rounds;
    for (name, window) in [
        ("first 2 s (bodies crossing)", early),
        ("last 5 s (steady)", steady),
    ] {
        report(name, &log[window]);
    }
}

fn report(name: &str, log: &[Round]) {
    let pick = |f: fn(&Round) -> Duration| median(&log.iter().map(f).collect::<Vec<_>>());
    let (a, f) = (pick(|r| r.apply), pick(|r| r.finish));
    let d = pick(|r| r.apply + r.finish);
    let s = pick(|r| r.step);
    let plain = |touched: bool| {
        let v: Vec<_> = log
            .iter()
            .filter(|r| r.touched == touched)
            .map(|r| r.plain)
            .collect();
        median(&v)
    };
    let (p, t) = (plain(false), plain(true));
    let pct = |x: Duration, y: Duration| 100.0 * x.as_secs_f64() / y.as_secs_f64();
    let n = 10_000.0;
    println!("  {name}, medians of {} steps:", log.len());
    println!(
        "    drag apply + finish      {d:>10.3?}  ({:.0} ns per inducer; apply {a:.3?}, finish {f:.3?})",
        d.as_secs_f64() * 1e9 / n
    );
    println!(
        "    rapier step, same world  {s:>10.3?}  (drag adds {:.1}% to it)",
        pct(d, s)
    );
    println!(
        "    plain world, untouched   {p:>10.3?}; every body touched {t:>10.3?} (+{:.1}%: rapier's cost of any user force)",
        pct(t, p) - 100.0
    );
}
