//! Writing the monopod-and-tail URDF from parameters.
//!
//! The robot of docs/model.md §4, in REP 103 axes (x forward, y left, z up), upright at zero joint
//! displacement:
//!
//! | link | frame origin | inertial (about its centre of mass) | geometry |
//! | --- | --- | --- | --- |
//! | `foot` (root) | the pivot and knife edge | none (massless) | collision: cylinder along `y` |
//! | `leg` | the foot (fixed joint `foot_to_leg`) | `m1` at `z = l1`; `Ixx = Iyy = m1 l1²/3`, `Izz = m1 r_leg²/2` | visual rod |
//! | `body` | top of the leg, `z = 2 l1` (fixed joint `leg_to_body`) | `m3`, a solid sphere of radius `r_b`: `2/5 m3 r_b²` about every axis (`r_b = 0`: a point mass) | visual sphere |
//! | `tail` | the tail axle, at the body (joint `tail_joint`, continuous, axis `y`) | `m2` at the axle; `Iyy = Izz = m2 l2²/3`, `Ixx = m2 r_tail²/2` | visual rod along `x` |
//!
//! The root is a massless `foot` link whose centre of mass is its origin: rapier 0.36 mishandles
//! contacts on a free-floating multibody root whose centre of mass is away from its frame origin
//! (the foot slid 1 cm and sank 2 mm in a 0.2 s fall when the leg was the root; see `urdf/README.md`).
//!
//! The pitch-plane entries (masses, centres of mass, `Iyy`) are exactly the planar model's; the
//! axial moments (`Izz` of the leg, `Ixx` of the tail) use the visual radius: they do not enter
//! the planar model, and rapier needs every principal moment of a body with rotational
//! inertia to be positive (it drops the whole inverse inertia when one is zero).
//!
//! The AeroTail variant carries two inducers on the tail, one at each end, whose normals point
//! along the direction of travel for a positive tail speed about `+y`, so `cd_front` applies
//! when `φ̇ > 0`. A lumped inducer sits at the tip (`x = ±l2`); one with a span has its outer
//! edge at the tip and its centre at `l2 − span/2`, its span along the radius.

use crate::check::require;
use std::fmt::Write as _;

use super::error::UrdfError;
use super::xml::INDUCER_NAMESPACE;
use crate::aero::{Air, DragCoefficients, Inducer, RotaryDrag, TipInducer};
use crate::planar::{EquationSet, RobotParams, TailKind, TailParams};

/// Which tail a monopod carries (the generated URDF, the Bevy monopod, the viewer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MonopodTail {
    /// A reaction-wheel rod (mass, no drag).
    Rw,
    /// A light rod with two drag inducers at its ends (default).
    #[default]
    Aerotail,
}

impl MonopodTail {
    /// `rw` or `aerotail`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rw => "rw",
            Self::Aerotail => "aerotail",
        }
    }
}

/// The parameters of a monopod variant. `Default` is the reference robot of docs/model.md §4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonopodSpec {
    /// The tail. Default [`MonopodTail::Rw`].
    pub tail: MonopodTail,
    /// Tail rod mass `m2`, kg. Default `None`: 10 g for RW, [`crate::reference::AEROTAIL_MASS_KG`] (0.1 g) for AeroTail.
    pub tail_mass_kg: Option<f64>,
    /// The tail's moment about its axle, kg·m², when it is not the uniform rod's `m2 l2²/3`: a
    /// designed tail's rod, plates and motor rotor, or a wheel's `m r²/2` and rotor
    /// ([`crate::design`]). At least the rod's. Default `None`: the rod's.
    pub tail_inertia_kg_m2: Option<f64>,
    /// Body point mass `m3`, kg. Default 0.020.
    pub body_mass_kg: f64,
    /// Leg length `2 l1`, m. Default 0.0812.
    pub leg_length_m: f64,
    /// Leg mass `m1`, kg. Default [`crate::reference::LEG_MASS_KG`] (0.001).
    pub leg_mass_kg: f64,
    /// Tail half length `l2` (axle to tip), m. Default 0.05.
    pub tail_half_length_m: f64,
    /// Area of each of the two inducers, m² (AeroTail only). Default 5e-4.
    pub inducer_area_m2: f64,
    /// `C_D` with the face's `+z` side leading (tail turning `+y`). Default 2.0.
    pub cd_front: f64,
    /// `C_D` with the `−z` side leading. Default 2.0.
    pub cd_back: f64,
    /// Inducer span along the tail for strip integration, m. Default `None` (lumped at the tip).
    pub inducer_span_m: Option<f64>,
    /// Strips when a span is set, 1..=8. Default 4.
    pub inducer_span_samples: usize,
    /// Foot (knife edge) radius, m. Default 0.001.
    pub foot_radius_m: f64,
    /// Foot width along `y`, m. Default 0.03.
    pub foot_width_m: f64,
    /// Leg rod radius (visual, and its axial inertia), m. Default 0.002.
    pub leg_radius_m: f64,
    /// Tail rod radius (visual, and its axial inertia), m. Default 0.0015.
    pub tail_radius_m: f64,
    /// Tails: 1 (pitch, the paper's robot, on a knife-edge foot) or 2 (a pitch tail about `y`
    /// and a roll tail about `x`, on a spherical foot of radius `foot_radius_m`: a point foot
    /// that must balance both axes). Default 1.
    pub tails: usize,
    /// Two tails: the roll tail's axle above the body, m (on a massless mast, so that the two
    /// spinning rods never cross). Default `None`: `2 l2 + 1 cm`.
    pub roll_tail_height_m: Option<f64>,
    /// Radius of the body, a uniform solid sphere (`I = 2/5 m3 r²` about every axis), m; 0 makes
    /// it the paper's point mass. Default [`crate::reference::BODY_RADIUS_M`] (1.5 cm: a 20 g body of
    /// about 1.4 g/cm³, plastic and electronics).
    pub body_radius_m: f64,
}

impl Default for MonopodSpec {
    /// The reference robot with a reaction-wheel tail: [`MonopodSpec::reference`].
    fn default() -> Self {
        Self::reference(MonopodTail::Rw)
    }
}

fn positive(option: &'static str, value: f64) -> Result<(), UrdfError> {
    Ok(require(option, value, value > 0.0, "a finite value > 0")?)
}

/// A number written so that it parses back to the same f64 (shortest round-trip form).
pub(super) fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() < 1e-3 {
        format!("{x:?}")
    } else {
        format!("{x}")
    }
}

impl MonopodSpec {
    /// The reference robot with the given tail: every number from [`crate::reference`], the one
    /// place they are written.
    pub fn reference(tail: MonopodTail) -> Self {
        use crate::reference as r;
        Self {
            tail,
            tail_mass_kg: None,
            tail_inertia_kg_m2: None,
            body_mass_kg: r::BODY_MASS_KG,
            leg_length_m: r::LEG_LENGTH_M,
            leg_mass_kg: r::LEG_MASS_KG,
            tail_half_length_m: r::TAIL_HALF_LENGTH_M,
            inducer_area_m2: r::INDUCER.area_m2,
            cd_front: r::INDUCER.cd.front,
            cd_back: r::INDUCER.cd.back,
            inducer_span_m: r::INDUCER.span_m,
            inducer_span_samples: r::INDUCER.span_samples,
            foot_radius_m: r::FOOT_RADIUS_M,
            foot_width_m: r::FOOT_WIDTH_M,
            leg_radius_m: r::LEG_RADIUS_M,
            tail_radius_m: r::TAIL_RADIUS_M,
            body_radius_m: r::BODY_RADIUS_M,
            tails: 1,
            roll_tail_height_m: None,
        }
    }

    /// The two-tail reference robot (a pitch and a roll AeroTail on a ball foot), its roll tail
    /// `roll_tail_height_m` above the body (`None`: `2 l2 + 1 cm`). `urdf/monopod_aerotail_2tails.urdf`
    /// is its URDF with the default height.
    pub fn reference_two_tails(roll_tail_height_m: Option<f64>) -> Self {
        Self {
            tails: 2,
            roll_tail_height_m,
            ..Self::reference(MonopodTail::Aerotail)
        }
    }

    /// The tail rod mass `m2` actually used, kg.
    pub fn tail_mass(&self) -> f64 {
        self.tail_mass_kg.unwrap_or(match self.tail {
            MonopodTail::Rw => crate::reference::RW_MASS_KG,
            MonopodTail::Aerotail => crate::reference::AEROTAIL_MASS_KG,
        })
    }

    /// Two tails: the roll tail's axle above the body, m.
    pub fn roll_tail_height(&self) -> f64 {
        self.roll_tail_height_m
            .unwrap_or(2.0 * self.tail_half_length_m + 0.01)
    }

    /// The tail's moment about its axle actually used, kg·m².
    pub fn tail_inertia(&self) -> f64 {
        let l = self.tail_half_length_m;
        self.tail_inertia_kg_m2
            .unwrap_or(self.tail_mass() * l * l / 3.0)
    }

    /// Half leg length `l1`, m.
    pub fn leg_half_length(&self) -> f64 {
        0.5 * self.leg_length_m
    }

    /// One inducer's face, m² and coefficients.
    pub fn inducer(&self) -> Inducer {
        Inducer {
            area_m2: self.inducer_area_m2,
            cd: DragCoefficients {
                front: self.cd_front,
                back: self.cd_back,
            },
            span_m: self.inducer_span_m,
            span_samples: self.inducer_span_samples,
        }
    }

    /// The body's moment about its centre (every axis), kg·m²: `2/5 m3 r²`.
    pub fn body_pitch_inertia_kg_m2(&self) -> f64 {
        0.4 * self.body_mass_kg * self.body_radius_m * self.body_radius_m
    }

    /// Distance from the axle to each inducer's centre, m.
    pub fn inducer_lever_m(&self) -> f64 {
        self.tail_half_length_m - 0.5 * self.inducer_span_m.unwrap_or(0.0)
    }

    /// Checks every field; the error names the command-line option.
    pub fn validate(&self) -> Result<(), UrdfError> {
        positive("--tail-mass", self.tail_mass())?;
        let rod = self.tail_mass() * self.tail_half_length_m.powi(2) / 3.0;
        if let Some(it) = self.tail_inertia_kg_m2 {
            require(
                "--tail-inertia",
                it,
                it >= rod * (1.0 - 1e-12),
                "a moment >= the uniform rod's m2 l2^2/3",
            )?;
        }
        positive("--body-mass", self.body_mass_kg)?;
        positive("--leg-length", self.leg_length_m)?;
        positive("--leg-mass", self.leg_mass_kg)?;
        positive("--tail-half-length", self.tail_half_length_m)?;
        positive("--foot-radius", self.foot_radius_m)?;
        positive("--foot-width", self.foot_width_m)?;
        positive("--leg-radius", self.leg_radius_m)?;
        positive("--tail-radius", self.tail_radius_m)?;
        let r = self.body_radius_m;
        let point_or_sphere = "a finite radius >= 0 m (0: a point mass)";
        require("--body-radius", r, r >= 0.0, point_or_sphere)?;
        let n = self.tails as f64;
        require(
            "--tails",
            n,
            self.tails == 1 || self.tails == 2,
            "1 or 2 tails",
        )?;
        if self.tails == 2 {
            let h = self.roll_tail_height();
            let clear = "a height >= 2 l2 (the two tails' discs must not cross)";
            require(
                "--roll-tail-height",
                h,
                h >= 2.0 * self.tail_half_length_m,
                clear,
            )?;
        }
        if self.tail == MonopodTail::Aerotail {
            positive("--inducer-area", self.inducer_area_m2)?;
            positive("--cd-front", self.cd_front)?;
            positive("--cd-back", self.cd_back)?;
            if let Some(s) = self.inducer_span_m {
                positive("--inducer-span", s)?;
                if s > self.tail_half_length_m {
                    return Err(UrdfError::Option {
                        option: "--inducer-span",
                        value: s,
                        expected: "a span no longer than the tail half length",
                    });
                }
            }
            self.inducer().validate().map_err(|_| UrdfError::Option {
                option: "--inducer-span-samples",
                value: self.inducer_span_samples as f64,
                expected: "between 1 and 8 strips",
            })?;
        }
        Ok(())
    }

    /// The planar model of this robot, computed from the parameters directly (not from a URDF).
    pub fn robot_params(&self) -> RobotParams {
        let drag = match self.tail {
            MonopodTail::Rw => RotaryDrag::default(),
            MonopodTail::Aerotail => {
                let tip = TipInducer {
                    inducer: self.inducer(),
                    lever_m: self.inducer_lever_m(),
                };
                RotaryDrag::from_inducers(&[tip, tip], Air::default())
            }
        };
        RobotParams {
            leg_mass_kg: self.leg_mass_kg,
            leg_half_length_m: self.leg_half_length(),
            body_mass_kg: self.body_mass_kg,
            body_pitch_inertia_kg_m2: self.body_pitch_inertia_kg_m2(),
            gravity_m_s2: 9.81,
            tail: TailParams {
                kind: match self.tail {
                    MonopodTail::Rw => TailKind::Rw,
                    MonopodTail::Aerotail => TailKind::MassDrag,
                },
                mass_kg: self.tail_mass(),
                half_length_m: self.tail_half_length_m,
                rotor_mass_kg: 0.0,
                // The moment beyond the rod's (plates, rotor): the planar model's `IR`.
                rotor_inertia_kg_m2: (self.tail_inertia()
                    - self.tail_mass() * self.tail_half_length_m.powi(2) / 3.0)
                    .max(0.0),
                drag,
                geared_rotor: crate::planar::GearedRotor::NONE,
            },
            equations: EquationSet::Corrected,
        }
    }

    /// The URDF text of this variant.
    pub fn to_urdf_string(&self) -> Result<String, UrdfError> {
        self.validate()?;
        let mut s = String::new();
        let w = &mut s;
        self.write_header(w);
        self.write_foot(w);
        self.write_leg(w);
        self.write_body(w);
        self.write_tail_rod(w, "tail", true, "");
        if self.tail == MonopodTail::Aerotail {
            self.write_pitch_tail_inducers(w);
        }
        // `write!` to a String cannot fail.
        let _ = writeln!(w, "  </link>");
        if self.tails == 2 {
            self.write_roll_tail(w);
        }
        let _ = writeln!(w, "</robot>");
        check_generated(&s)?;
        Ok(s)
    }
}

/// Every derived number must be finite and every tensor possible: the generated file goes
/// through the same checks as any user's URDF.
fn check_generated(s: &str) -> Result<(), UrdfError> {
    let doc = super::document::UrdfDocument::parse(s, "generated.urdf")
        .map_err(|e| UrdfError::Generated { inner: Box::new(e) })?;
    for link in &doc.links {
        if let Some(i) = &link.inertial {
            i.check_plausible(&link.at.file, &link.name)
                .map_err(|e| UrdfError::Generated { inner: Box::new(e) })?;
        }
    }
    Ok(())
}

impl MonopodSpec {
    /// The XML declaration, the comment with the parameters, the `<robot>` element's opening
    /// and the materials.
    fn write_header(&self, w: &mut String) {
        let name = match self.tails {
            2 => format!("monopod_{}_2tails", self.tail.name()),
            _ => format!("monopod_{}", self.tail.name()),
        };
        let _ = writeln!(w, r#"<?xml version="1.0"?>"#);
        let _ = writeln!(
            w,
            "<!-- Generated by `aerotail urdf` (tail kind {}); edit the parameters, not this file.\n     \
             m1 = {} kg, 2 l1 = {} m, m3 = {} kg, m2 = {} kg, l2 = {} m. See urdf/README.md. -->",
            self.tail.name(),
            num(self.leg_mass_kg),
            num(self.leg_length_m),
            num(self.body_mass_kg),
            num(self.tail_mass()),
            num(self.tail_half_length_m)
        );
        let _ = writeln!(
            w,
            r#"<robot name="{name}" xmlns:aerotail="{INDUCER_NAMESPACE}">"#
        );
        for (mat, rgba) in [
            ("leg", "0.55 0.55 0.6 1"),
            ("body", "0.85 0.35 0.2 1"),
            ("tail", "0.2 0.4 0.8 1"),
            ("inducer", "0.95 0.8 0.2 1"),
        ] {
            let _ = writeln!(
                w,
                r#"  <material name="{mat}"><color rgba="{rgba}"/></material>"#
            );
        }
    }

    /// Foot: the root, massless, its frame at the pivot; the leg hangs on it by a fixed joint.
    /// One tail: a knife edge along y (it cannot roll). Two tails: a sphere, a point foot,
    /// centred a radius above the pivot so that the pivot is the contact point.
    fn write_foot(&self, w: &mut String) {
        let rf = self.foot_radius_m;
        let half_pi = num(std::f64::consts::FRAC_PI_2);
        let foot_shape = if self.tails == 2 {
            format!(
                r#"<origin xyz="0 0 {rf}" rpy="0 0 0"/>
      <geometry><sphere radius="{rf}"/></geometry>"#,
                rf = num(rf)
            )
        } else {
            format!(
                r#"<origin xyz="0 0 0" rpy="{half_pi} 0 0"/>
      <geometry><cylinder radius="{rf}" length="{fw}"/></geometry>"#,
                rf = num(rf),
                fw = num(self.foot_width_m),
            )
        };
        let foot_name = if self.tails == 2 {
            "ball"
        } else {
            "knife_edge"
        };
        let _ = writeln!(
            w,
            r#"  <link name="foot">
    <visual>
      {foot_shape}
      <material name="leg"/>
    </visual>
    <collision name="{foot_name}">
      {foot_shape}
    </collision>
  </link>
  <joint name="foot_to_leg" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="foot"/>
    <child link="leg"/>
  </joint>"#
        );
    }

    /// The leg: a uniform rod of mass `m1` and length `2 l1` standing on the foot.
    fn write_leg(&self, w: &mut String) {
        let (m1, l1, rl) = (self.leg_mass_kg, self.leg_half_length(), self.leg_radius_m);
        let _ = writeln!(
            w,
            r#"  <link name="leg">
    <inertial>
      <origin xyz="0 0 {l1}" rpy="0 0 0"/>
      <mass value="{m1}"/>
      <inertia ixx="{it}" ixy="0" ixz="0" iyy="{it}" iyz="0" izz="{ia}"/>
    </inertial>
    <visual>
      <origin xyz="0 0 {l1}" rpy="0 0 0"/>
      <geometry><cylinder radius="{rl}" length="{len}"/></geometry>
      <material name="leg"/>
    </visual>
  </link>"#,
            l1 = num(l1),
            m1 = num(m1),
            it = num(m1 * l1 * l1 / 3.0),
            ia = num(m1 * rl * rl / 2.0),
            rl = num(rl),
            len = num(self.leg_length_m),
        );
    }

    /// The body on top of the leg (fixed joint `leg_to_body`), a sphere of mass `m3` (its
    /// faces with two tails), and the pitch tail's hinge `tail_joint` at its centre.
    fn write_body(&self, w: &mut String) {
        let _ = writeln!(
            w,
            r#"  <joint name="leg_to_body" type="fixed">
    <origin xyz="0 0 {h}" rpy="0 0 0"/>
    <parent link="leg"/>
    <child link="body"/>
  </joint>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="{m3}"/>
      <inertia ixx="{ib}" ixy="0" ixz="0" iyy="{ib}" iyz="0" izz="{ib}"/>
    </inertial>
    <visual>
      <geometry><sphere radius="{rb}"/></geometry>
      <material name="body"/>
    </visual>{body_faces}
  </link>
  <joint name="tail_joint" type="continuous">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="body"/>
    <child link="tail"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>"#,
            h = num(self.leg_length_m),
            m3 = num(self.body_mass_kg),
            ib = num(self.body_pitch_inertia_kg_m2()),
            body_faces = self.body_faces(),
            rb = num(if self.body_radius_m > 0.0 {
                self.body_radius_m
            } else {
                0.006
            }),
        );
    }

    /// The pitch tail's two inducers, at the ends of its rod along `x`.
    fn write_pitch_tail_inducers(&self, w: &mut String) {
        let [pos, neg] = pitch_tips(self.inducer_lever_m());
        let tips = [
            ("tail_tip_pos_x", pos.0, pos.1),
            ("tail_tip_neg_x", neg.0, neg.1),
        ];
        write_tip_inducers(w, &self.inducer(), "aerotail", Some("inducer"), tips);
    }
}

/// A tail's rod: a uniform cylinder about its middle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rod {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Half length, m.
    pub half_length_m: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// The moment across it when it is not the uniform rod's (a designed tail's), kg·m².
    pub across_kg_m2: Option<f64>,
}

impl Rod {
    /// Its moments about its own axis and across it, kg·m²: `m r²/2`, `m l²/3` (or the given one).
    pub fn moments_kg_m2(&self) -> (f64, f64) {
        let (m, l, r) = (self.mass_kg, self.half_length_m, self.radius_m);
        (
            m * r * r / 2.0,
            self.across_kg_m2.unwrap_or(m * l * l / 3.0),
        )
    }
}

/// A tail's link `name`: its rod along `x` or `y` about the link's origin, the inertial and the
/// rod's visual (with `material`, a material of the file's header, if any), after `extra`
/// visuals; the link is left open for the inducers.
pub(super) fn write_rod_link(
    w: &mut String,
    name: &str,
    rod: Rod,
    along_x: bool,
    extra: &str,
    material: Option<&str>,
) {
    let (ia, it) = rod.moments_kg_m2();
    let (ia, it) = (num(ia), num(it));
    let half_pi = num(std::f64::consts::FRAC_PI_2);
    let (ixx, iyy, rpy) = if along_x {
        (&ia, &it, format!("0 {half_pi} 0"))
    } else {
        (&it, &ia, format!("{half_pi} 0 0"))
    };
    let material = material
        .map(|m| format!("\n      <material name=\"{m}\"/>"))
        .unwrap_or_default();
    let _ = writeln!(
        w,
        r#"  <link name="{name}">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="{m2}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{it}"/>
    </inertial>{extra}
    <visual>
      <origin xyz="0 0 0" rpy="{rpy}"/>
      <geometry><cylinder radius="{rt}" length="{len}"/></geometry>{material}
    </visual>"#,
        m2 = num(rod.mass_kg),
        rt = num(rod.radius_m),
        len = num(2.0 * rod.half_length_m),
    );
}

/// The two ends of a rod along `x` turning about `y`, `(xyz, rpy)` of each end's inducer frame
/// (`x` radial out, `z` the face normal along the travel of a positive spin): the `+x` end moves
/// along `−z`, so its frame is `Rx(π)`; the `−x` end along `+z`, so `Rz(π)`.
pub(super) fn pitch_tips(lever_m: f64) -> [(String, String); 2] {
    let pi = num(std::f64::consts::PI);
    let lever = num(lever_m);
    [
        (format!("{lever} 0 0"), format!("{pi} 0 0")),
        (format!("-{lever} 0 0"), format!("0 0 {pi}")),
    ]
}

/// A tail's two inducers, each `(name, xyz, rpy)` in the tail's frame: a visual plate (with
/// `material`, if any) and the `<PREFIX:inducer>` of the face `ind`, `prefix` bound to the
/// inducer namespace.
pub(super) fn write_tip_inducers(
    w: &mut String,
    ind: &Inducer,
    prefix: &str,
    material: Option<&str>,
    tips: [(&str, String, String); 2],
) {
    let (sx, sy) = match ind.span_m {
        Some(sp) => (sp, ind.area_m2 / sp),
        None => (ind.area_m2.sqrt(), ind.area_m2.sqrt()),
    };
    let span = match ind.span_m {
        Some(sp) => format!(r#" span="{}" span_samples="{}""#, num(sp), ind.span_samples),
        None => String::new(),
    };
    let material = material
        .map(|m| format!("\n      <material name=\"{m}\"/>"))
        .unwrap_or_default();
    for (tip, xyz, rpy) in tips {
        let _ = writeln!(
            w,
            r#"    <visual>
      <origin xyz="{xyz}" rpy="{rpy}"/>
      <geometry><box size="{sx} {sy} 0.001"/></geometry>{material}
    </visual>
    <{prefix}:inducer name="{tip}" area="{a}" cd_front="{f}" cd_back="{b}"{span}>
      <origin xyz="{xyz}" rpy="{rpy}"/>
    </{prefix}:inducer>"#,
            sx = num(sx),
            sy = num(sy),
            a = num(ind.area_m2),
            f = num(ind.cd.front),
            b = num(ind.cd.back),
        );
    }
}

/// Drag coefficient of a sphere (subcritical Reynolds number), for the two-tail robot's body.
pub const SPHERE_CD: f64 = 0.47;

impl MonopodSpec {
    /// Two tails: the body's own drag, so that wind and the body's motion push on it. The
    /// sphere is two faces of its frontal area `π r²` and `C_D` [`SPHERE_CD`], normal to `x`
    /// and to `y`: exact for horizontal motion along either axis, and `(|v_x| v_x, |v_y| v_y)`
    /// instead of `|v| v` otherwise (at 45° the force is 1/√2 of a sphere's). The one-tail
    /// robots have none (the paper's body has no drag).
    fn body_faces(&self) -> String {
        if self.tails != 2 || self.body_radius_m <= 0.0 {
            return String::new();
        }
        let area = num(std::f64::consts::PI * self.body_radius_m * self.body_radius_m);
        let cd = num(SPHERE_CD);
        let half_pi = num(std::f64::consts::FRAC_PI_2);
        let mut out = String::new();
        for (name, rpy) in [
            ("body_face_x", format!("0 {half_pi} 0")),
            ("body_face_y", format!("-{half_pi} 0 0")),
        ] {
            let _ = write!(
                out,
                r#"
    <aerotail:inducer name="{name}" area="{area}" cd_front="{cd}" cd_back="{cd}">
      <origin xyz="0 0 0" rpy="{rpy}"/>
    </aerotail:inducer>"#
            );
        }
        out
    }

    /// A tail's link: its rod (mass `m2`, half length `l2`, about its centre) along `x` or `y`,
    /// the inertial and the rod's visual, after `extra` visuals; the link is left open for the
    /// inducers.
    fn write_tail_rod(&self, w: &mut String, name: &str, along_x: bool, extra: &str) {
        let rod = Rod {
            mass_kg: self.tail_mass(),
            half_length_m: self.tail_half_length_m,
            radius_m: self.tail_radius_m,
            across_kg_m2: self.tail_inertia_kg_m2,
        };
        write_rod_link(w, name, rod, along_x, extra, Some("tail"));
    }

    /// The second tail of a two-tail robot: `roll_tail_joint` about `x` on a massless mast
    /// `roll_tail_height` above the body, the rod along `y`, its inducers at `±y` (frame `x`
    /// radial out, `z` along the travel of a positive spin about `x`).
    fn write_roll_tail(&self, w: &mut String) {
        let half_pi = num(std::f64::consts::FRAC_PI_2);
        let pi = num(std::f64::consts::PI);
        let h = num(self.roll_tail_height());
        let _ = writeln!(
            w,
            r#"  <joint name="roll_tail_joint" type="continuous">
    <origin xyz="0 0 {h}" rpy="0 0 0"/>
    <parent link="body"/>
    <child link="roll_tail"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>"#
        );
        let mast = format!(
            r#"
    <visual>
      <origin xyz="0 0 {mast_mid}" rpy="0 0 0"/>
      <geometry><cylinder radius="{rm}" length="{h}"/></geometry>
      <material name="leg"/>
    </visual>"#,
            mast_mid = num(-0.5 * self.roll_tail_height()),
            rm = num(0.5 * self.leg_radius_m),
        );
        self.write_tail_rod(w, "roll_tail", false, &mast);
        if self.tail == MonopodTail::Aerotail {
            let lever = num(self.inducer_lever_m());
            // +y end: a positive spin about x moves it along +z: the frame is Rz(π/2).
            // −y end: it moves along −z: the frame is Rz(−π/2) Rx(π) (x → −y, z → −z).
            write_tip_inducers(
                w,
                &self.inducer(),
                "aerotail",
                Some("inducer"),
                [
                    (
                        "roll_tail_tip_pos_y",
                        format!("0 {lever} 0"),
                        format!("0 0 {half_pi}"),
                    ),
                    (
                        "roll_tail_tip_neg_y",
                        format!("0 -{lever} 0"),
                        format!("{pi} 0 -{half_pi}"),
                    ),
                ],
            );
        }
        let _ = writeln!(w, "  </link>");
    }
}
