//! The balancer for any robot on its support (`aerotail::robots::balance`): its model against
//! the two-axis robot's that it generalises and against closed forms, its runs against the
//! planar twins, and its refusals.

use aerotail::robots::balance::{BalanceOptions, BalanceSim, Support};
use aerotail::robots::two_axis::{TwoAxisOptions, TwoAxisSim};

const TWO_TAILS: &str = include_str!("../urdf/monopod_aerotail_2tails.urdf");

/// On the two-tail monopod's own foot, the balancer's model is the two-axis robot's: `J` on the
/// tails' axes, `G` and each `It` to 1e-5 relative (both read rapier's f32 body poses, loaded
/// at the tilt by two different rotations: 7e-7 measured), and the two runs from 10° agree.
#[test]
fn on_the_two_tail_monopod_it_is_the_two_axis_robot() {
    let o = BalanceOptions {
        tilt_deg: 10.0,
        azimuth_deg: 30.0,
        ..Default::default()
    };
    let b =
        BalanceSim::from_urdf_str(TWO_TAILS, "2tails", Support::Point("foot".into()), o).unwrap();
    let t = TwoAxisSim::from_urdf_str(
        TWO_TAILS,
        "2tails",
        TwoAxisOptions {
            tilt_deg: 10.0,
            azimuth_deg: 30.0,
            ..Default::default()
        },
    )
    .unwrap();
    let m = b.model();
    let tm = t.controller().model;
    eprintln!(
        "balance model {m:?}\ntwo-axis model {tm:?}\nwarnings {:?}",
        b.warnings()
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert!(rel(m.gravity_coefficient_nm, tm.gravity_coefficient_nm) < 1e-5);
    for r in 0..2 {
        for c in 0..2 {
            let want = tm.inertia_kg_m2.col(c)[r];
            assert!((m.inertia_kg_m2[r][c] - want).abs() < 1e-5 * tm.inertia_kg_m2.col(0)[0]);
        }
        assert!(rel(m.spin_inertia_kg_m2[r], tm.spin_inertia_kg_m2[r]) < 1e-5);
    }
    let rb = b.run(3.0).unwrap();
    let rt = t.run(3.0).unwrap();
    assert!(rb.fell_at_s.is_none() && rt.fell_at_s.is_none());
    let n = rb.samples.len().min(rt.samples.len());
    let rms = (rb.samples[..n]
        .iter()
        .zip(&rt.samples[..n])
        .map(|(a, b)| (a.tilt_deg - b.tilt_deg).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let last = rb.samples.last().unwrap();
    eprintln!(
        "tilt rms between the two runs {rms:.4} deg; end tilt {:.4} deg, energy {:?}, slip {:.3} mm",
        last.tilt_deg,
        last.energy_abs_j,
        last.contact_slip_m * 1e3
    );
    assert!(rms < 0.01, "rms {rms}");
    assert!(last.tilt_deg < 1.0);
}
