//! Wind: the air's own velocity, uniform or varying in space and time.

use rapier3d::glamx::DVec3;

/// The air's velocity (m/s, world frame) at a world position (m) and time (s).
pub trait WindField: Send + Sync {
    /// Wind velocity at `position_world` and time `t_s`.
    fn wind_at(&self, position_world: DVec3, t_s: f64) -> DVec3;

    /// `Some(w)` when the wind at time `t_s` is `w` at every position, so that a caller placing
    /// many inducers samples it once; `None` (the default) when it varies, or is not known not
    /// to. Must agree with [`wind_at`](Self::wind_at) where it answers.
    fn uniform(&self, t_s: f64) -> Option<DVec3> {
        let _ = t_s;
        None
    }
}

/// Still air.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoWind;

impl WindField for NoWind {
    fn wind_at(&self, _: DVec3, _: f64) -> DVec3 {
        DVec3::ZERO
    }

    fn uniform(&self, _: f64) -> Option<DVec3> {
        Some(DVec3::ZERO)
    }
}

/// The same wind everywhere, always.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UniformWind(
    /// Wind velocity, m/s, world frame.
    pub DVec3,
);

impl WindField for UniformWind {
    fn wind_at(&self, _: DVec3, _: f64) -> DVec3 {
        self.0
    }

    fn uniform(&self, _: f64) -> Option<DVec3> {
        Some(self.0)
    }
}

/// Gusty wind: a mean wind plus frozen turbulence carried along by it.
///
/// The turbulence is a sum of `modes` random Fourier modes (wavelengths between
/// `min_wavelength_m` and `max_wavelength_m`, directions and phases drawn from `seed`), each of
/// amplitude `intensity · |mean| · √(6/modes)` (a random unit direction puts 1/3 of a mode on each axis, the sine ½) so that the gust's RMS per axis is about
/// `intensity · |mean|` (the turbulence intensity). The field is a pure function of position and
/// time: identical seeds give identical wind, whatever the step.
#[derive(Clone, Debug, PartialEq)]
pub struct GustWind {
    /// Mean wind, m/s, world frame.
    pub mean: DVec3,
    /// Turbulence intensity (gust RMS / mean speed), dimensionless.
    pub intensity: f64,
    modes: Vec<GustMode>,
}

#[derive(Clone, Debug, PartialEq)]
struct GustMode {
    wave: DVec3,
    direction: DVec3,
    phase: f64,
}

impl GustWind {
    /// A gust field with `modes` Fourier modes between the two wavelengths (m), from `seed`.
    pub fn new(
        mean: DVec3,
        intensity: f64,
        modes: usize,
        min_wavelength_m: f64,
        max_wavelength_m: f64,
        seed: u64,
    ) -> Self {
        let mut state = seed ^ 0x9E37_79B9_7F4A_7C15;
        let mut uniform = move || {
            // splitmix64: a small, well-mixed, dependency-free generator.
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64
        };
        let unit = move |u: f64, v: f64| {
            let z = 2.0 * u - 1.0;
            let a = std::f64::consts::TAU * v;
            let r = (1.0 - z * z).max(0.0).sqrt();
            DVec3::new(r * a.cos(), r * a.sin(), z)
        };
        let modes = (0..modes)
            .map(|i| {
                let f = if modes > 1 {
                    i as f64 / (modes - 1) as f64
                } else {
                    0.0
                };
                let wavelength = max_wavelength_m * (min_wavelength_m / max_wavelength_m).powf(f);
                let k = std::f64::consts::TAU / wavelength;
                let wave = unit(uniform(), uniform()) * k;
                let direction = unit(uniform(), uniform());
                GustMode {
                    wave,
                    direction,
                    phase: std::f64::consts::TAU * uniform(),
                }
            })
            .collect();
        Self {
            mean,
            intensity,
            modes,
        }
    }
}

impl WindField for GustWind {
    fn wind_at(&self, position_world: DVec3, t_s: f64) -> DVec3 {
        let speed = self.mean.length();
        if self.modes.is_empty() || speed == 0.0 {
            return self.mean;
        }
        let amp = self.intensity * speed * (6.0 / self.modes.len() as f64).sqrt();
        let carried = position_world - self.mean * t_s;
        let gust: DVec3 = self
            .modes
            .iter()
            .map(|m| m.direction * (m.wave.dot(carried) + m.phase).sin())
            .sum();
        self.mean + gust * amp
    }

    fn uniform(&self, _: f64) -> Option<DVec3> {
        (self.modes.is_empty() || self.mean.length() == 0.0).then_some(self.mean)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gusts_are_deterministic_and_have_the_asked_intensity() {
        let mean = DVec3::new(5.0, 0.0, 0.0);
        let a = GustWind::new(mean, 0.2, 64, 0.5, 50.0, 7);
        let b = GustWind::new(mean, 0.2, 64, 0.5, 50.0, 7);
        let p = DVec3::new(1.0, 2.0, 0.5);
        assert_eq!(a.wind_at(p, 1.3), b.wind_at(p, 1.3));
        // RMS of the gust over many points, per axis, near intensity·|mean| = 1 m/s.
        let n = 4000;
        let mut sq = 0.0;
        for i in 0..n {
            let q = DVec3::new(i as f64 * 0.37, (i % 17) as f64 * 1.3, (i % 5) as f64);
            let g = a.wind_at(q, 0.0) - mean;
            sq += g.length_squared() / 3.0;
        }
        let rms = (sq / n as f64).sqrt();
        assert!((rms - 1.0).abs() < 0.25, "gust rms {rms}");
    }

    #[test]
    fn uniform_answers_only_where_the_wind_is_the_same_everywhere() {
        let (p, q) = (DVec3::new(1.0, 2.0, 0.5), DVec3::new(-40.0, 3.0, 7.0));
        let w = DVec3::new(2.0, -1.0, 0.5);
        let fields: [(&dyn WindField, bool); 5] = [
            (&NoWind, true),
            (&UniformWind(w), true),
            (&GustWind::new(w, 0.2, 16, 0.5, 50.0, 3), false),
            (&GustWind::new(w, 0.2, 0, 0.5, 50.0, 3), true),
            (&GustWind::new(DVec3::ZERO, 0.2, 16, 0.5, 50.0, 3), true),
        ];
        for (i, (field, uniform)) in fields.into_iter().enumerate() {
            match field.uniform(1.3) {
                Some(u) => {
                    assert!(uniform, "field {i} claims to be uniform");
                    assert_eq!(u, field.wind_at(p, 1.3), "field {i}");
                    assert_eq!(u, field.wind_at(q, 1.3), "field {i}");
                }
                None => {
                    assert!(!uniform, "field {i} should be uniform");
                    assert_ne!(field.wind_at(p, 1.3), field.wind_at(q, 1.3), "field {i}");
                }
            }
        }
    }
}
