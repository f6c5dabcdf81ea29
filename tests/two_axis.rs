use aerotail::experiments::two_axis;
#[test]
fn explore() {
    let t = std::time::Instant::now();
    let (s, _) = two_axis::run(30.0, 4.0, 60.0).unwrap();
    println!("took {:?}", t.elapsed());
    for r in s.runs.iter() {
        println!("{:17} {:6} az {:5} bal {} fell {:?} settle {:?} fin {:.3} max {:.1} tau [{:.4} {:.4}] w [{:.0} {:.0}] E [{:.3} {:.3}] slip {:.3} yaw {:.2} maxyaw {:.2}",
            r.variant, r.scenario, r.azimuth_deg, r.balanced, r.fell_at_s, r.settle_time_s, r.final_tilt_deg, r.max_tilt_deg,
            r.peak_torque_nm[0], r.peak_torque_nm[1], r.peak_tail_speed_rad_s[0], r.peak_tail_speed_rad_s[1], r.energy_abs_j[0], r.energy_abs_j[1], r.max_slip_mm, r.final_yaw_deg, r.max_yaw_deg);
    }
    for t in &s.twins { println!("{t:?}"); }
}
