//! Tails and wheels from their geometry and materials.

use super::{DcMotor, DesignError, Material};
use crate::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use crate::check::require;
use crate::planar::{GearedRotor, TailKind, TailParams};
use std::f64::consts::PI;

/// A tail rod's section.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rod {
    /// A tube of a material: outer diameter and wall, m.
    Tube {
        /// Outer diameter `d`, m.
        outer_diameter_m: f64,
        /// Wall `w`, m (`2 w ≤ d`; `2 w = d` is a solid rod).
        wall_m: f64,
        /// Its material.
        material: &'static Material,
    },
    /// A rod of a known linear density (a datasheet's g/m), kg/m.
    Linear {
        /// Mass per metre, kg/m.
        kg_per_m: f64,
    },
}

impl Rod {
    /// Mass per metre, kg/m: `ρ π (d² − (d − 2w)²)/4` for a tube.
    pub fn linear_density_kg_m(&self) -> f64 {
        match *self {
            Rod::Tube {
                outer_diameter_m: d,
                wall_m: w,
                material,
            } => {
                let inner = d - 2.0 * w;
                material.density_kg_m3 * PI * (d * d - inner * inner) / 4.0
            }
            Rod::Linear { kg_per_m } => kg_per_m,
        }
    }

    fn validate(&self) -> Result<(), DesignError> {
        match *self {
            Rod::Tube {
                outer_diameter_m: d,
                wall_m: w,
                ..
            } => {
                require(
                    "rod.outer_diameter_m",
                    d,
                    d > 0.0,
                    "a finite diameter > 0 m",
                )?;
                require(
                    "rod.wall_m",
                    w,
                    w > 0.0 && 2.0 * w <= d,
                    "a finite wall > 0 m and at most half the outer diameter",
                )?;
            }
            Rod::Linear { kg_per_m } => require(
                "rod.kg_per_m",
                kg_per_m,
                kg_per_m > 0.0,
                "a finite linear density > 0 kg/m",
            )?,
        }
        Ok(())
    }
}

/// A sheet of a material for the inducer plates.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Sheet {
    /// Thickness `t`, m.
    pub thickness_m: f64,
    /// Its material.
    pub material: &'static Material,
}

impl Sheet {
    /// Areal density `σ = ρ t`, kg/m².
    pub fn areal_density_kg_m2(&self) -> f64 {
        self.material.density_kg_m3 * self.thickness_m
    }
}

/// An AeroTail: a rod pinned at its middle with a flat plate at each end, square to its travel.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AeroTailDesign {
    /// Half length `l` (axle to tip), m.
    pub half_length_m: f64,
    /// The rod.
    pub rod: Rod,
    /// Each plate's area `A`, m².
    pub inducer_area_m2: f64,
    /// Each plate's span along the rod, ending at the tip, m. `None`: a square plate (`√A`).
    pub inducer_span_m: Option<f64>,
    /// The plates' sheet.
    pub sheet: Sheet,
    /// The plates' drag coefficients.
    pub cd: DragCoefficients,
}

impl AeroTailDesign {
    /// Each plate's span along the rod, m.
    pub fn span_m(&self) -> f64 {
        self.inducer_span_m
            .unwrap_or_else(|| self.inducer_area_m2.sqrt())
    }

    /// The rod's mass, kg: `2 l λ`.
    pub fn rod_mass_kg(&self) -> f64 {
        2.0 * self.half_length_m * self.rod.linear_density_kg_m()
    }

    /// Both plates' mass, kg: `2 σ A`.
    pub fn plates_mass_kg(&self) -> f64 {
        2.0 * self.sheet.areal_density_kg_m2() * self.inducer_area_m2
    }

    /// The tail's mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.rod_mass_kg() + self.plates_mass_kg()
    }

    /// The tail's moment about its axle, kg·m²: `m_rod l²/3 + 2 σ a (l³ − (l − s)³)/3`.
    pub fn inertia_kg_m2(&self) -> f64 {
        let (l, s) = (self.half_length_m, self.span_m());
        let width = self.inducer_area_m2 / s;
        let plates =
            2.0 * self.sheet.areal_density_kg_m2() * width * (l.powi(3) - (l - s).powi(3)) / 3.0;
        self.rod_mass_kg() * l * l / 3.0 + plates
    }

    /// One plate as the drag law's inducer (two Gauss points: exact for the `r³` of eq. 12).
    pub fn inducer(&self) -> Inducer {
        Inducer {
            area_m2: self.inducer_area_m2,
            cd: self.cd,
            span_m: Some(self.span_m()),
            span_samples: 2,
        }
    }

    /// Distance from the axle to each plate's centre, m.
    pub fn lever_m(&self) -> f64 {
        self.half_length_m - 0.5 * self.span_m()
    }

    /// Both plates' drag: `K = ρ C_D a (l⁴ − (l − s)⁴)/4`.
    pub fn drag(&self, air: Air) -> RotaryDrag {
        let tip = TipInducer {
            inducer: self.inducer(),
            lever_m: self.lever_m(),
        };
        RotaryDrag::from_inducers(&[tip, tip], air)
    }

    /// Checks the geometry; the error names the field.
    pub fn validate(&self) -> Result<(), DesignError> {
        let l = self.half_length_m;
        require("half_length_m", l, l > 0.0, "a finite length > 0 m")?;
        self.rod.validate()?;
        let a = self.inducer_area_m2;
        require("inducer_area_m2", a, a > 0.0, "a finite area > 0 m^2")?;
        let t = self.sheet.thickness_m;
        require("sheet.thickness_m", t, t > 0.0, "a finite thickness > 0 m")?;
        let s = self.span_m();
        require(
            "inducer_span_m",
            s,
            s > 0.0 && s <= l,
            "a plate that fits on the half length (span <= half_length_m)",
        )?;
        for (field, cd) in [("cd_front", self.cd.front), ("cd_back", self.cd.back)] {
            require(field, cd, cd > 0.0, "a finite coefficient > 0")?;
        }
        Ok(())
    }

    /// The planar model's tail, with `motor`'s rotor behind its gear ([`GearedRotor`]). The
    /// plates are exact there: the planar model needs only the mass carried at the axle and
    /// the moment about it, so the rod is the rod (`mass_kg`, `I = m l²/3`) and the plates and
    /// rotor are `rotor_mass_kg` and `rotor_inertia_kg_m2`.
    pub fn tail_params(
        &self,
        motor: Option<&DcMotor>,
        air: Air,
    ) -> Result<TailParams, DesignError> {
        self.validate()?;
        let l = self.half_length_m;
        let rod = self.rod_mass_kg();
        Ok(TailParams {
            kind: TailKind::MassDrag,
            mass_kg: rod,
            half_length_m: l,
            rotor_mass_kg: self.plates_mass_kg(),
            rotor_inertia_kg_m2: self.inertia_kg_m2() - rod * l * l / 3.0,
            drag: self.drag(air),
            geared_rotor: motor.map_or(GearedRotor::NONE, DcMotor::geared_rotor),
        })
    }
}

/// A reaction wheel: a uniform disc on the motor's shaft.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WheelDesign {
    /// Radius `r`, m.
    pub radius_m: f64,
    /// Thickness `t`, m.
    pub thickness_m: f64,
    /// Its material.
    pub material: &'static Material,
}

impl WheelDesign {
    /// Mass, kg: `ρ π r² t`.
    pub fn mass_kg(&self) -> f64 {
        self.material.density_kg_m3 * PI * self.radius_m * self.radius_m * self.thickness_m
    }

    /// Moment about the axle, kg·m²: `m r²/2`.
    pub fn inertia_kg_m2(&self) -> f64 {
        0.5 * self.mass_kg() * self.radius_m * self.radius_m
    }

    /// The radius and thickness of a wheel of this material with mass `mass_kg` and the
    /// radius-to-thickness ratio `aspect` (`r/t`), m.
    pub fn of_mass(mass_kg: f64, aspect: f64, material: &'static Material) -> Self {
        // m = ρ π r² (r/aspect)  →  r = (m aspect / (ρ π))^(1/3)
        let r = (mass_kg * aspect / (material.density_kg_m3 * PI)).cbrt();
        Self {
            radius_m: r,
            thickness_m: r / aspect,
            material,
        }
    }

    /// Checks the geometry; the error names the field.
    pub fn validate(&self) -> Result<(), DesignError> {
        let (r, t) = (self.radius_m, self.thickness_m);
        require("wheel.radius_m", r, r > 0.0, "a finite radius > 0 m")?;
        require("wheel.thickness_m", t, t > 0.0, "a finite thickness > 0 m")?;
        Ok(())
    }

    /// The planar model's tail: a reaction wheel (no drag) whose disc turns on the axle
    /// (`rotor_mass_kg`, `rotor_inertia_kg_m2`; no rod), `motor`'s rotor behind its gear.
    pub fn tail_params(&self, motor: Option<&DcMotor>) -> Result<TailParams, DesignError> {
        self.validate()?;
        Ok(TailParams {
            kind: TailKind::Rw,
            mass_kg: 0.0,
            half_length_m: self.radius_m,
            rotor_mass_kg: self.mass_kg(),
            rotor_inertia_kg_m2: self.inertia_kg_m2(),
            drag: RotaryDrag::default(),
            geared_rotor: motor.map_or(GearedRotor::NONE, DcMotor::geared_rotor),
        })
    }
}
