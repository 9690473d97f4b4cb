//! Longitudinal aerodynamics of the whole aircraft: lift, drag and pitching moment against
//! angle of attack, elevator, spoiler and pitch rate, with ground effect.
//!
//! Coefficients are either linear derivatives (the form of the seed's aircraft model) or
//! tables against angle of attack for the lift and drag, in the same file:
//!
//! C_L = [C_L0 + C_Lα·α (or the table C_L(α))]·k_L(h/b) + C_Lδe·δe + C_Lsp·s
//! C_D = C_D0 + [C_Di·C_L² (or the table ΔC_D(α))]·k_D(h/b) + C_D|δe|·|δe| + C_Dsp·s + C_Dgear
//! C_m = C_m0 + C_mα·α + C_mδe·δe + C_mq·q·c̄/(2V) + C_msp·s
//!
//! with α the angle of attack (rad), δe the elevator (rad, trailing edge down positive), s
//! the spoiler deployment (0–1), q the pitch rate and k_L, k_D the ground-effect factors
//! against height over span (1 out of ground effect). Lift is normal to the flight path in
//! the plane of symmetry, drag along it, both at the aerodynamic reference point; C_m is
//! the moment about that point, so a CG shift moves the moment by the lever arm.
//! Forces are ½ρV²·S·C; the moment ½ρV²·S·c̄·C_m.

use serde::{Deserialize, Serialize};

use super::Checks;
use crate::table::Table1;

/// A coefficient against angle of attack.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaTable {
    /// Angle of attack (deg).
    pub alpha: Vec<f64>,
    pub value: Vec<f64>,
}

/// Ground-effect factors against height over span.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundEffect {
    /// Height of the reference point above the runway over the span (–).
    pub height_over_span: Vec<f64>,
    /// Factor on the α-dependent lift (–).
    pub lift_factor: Vec<f64>,
    /// Factor on the α-dependent drag (–).
    pub drag_factor: Vec<f64>,
}

/// Aerodynamic data of one flap setting (the landing or take-off configuration).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroParams {
    /// Wing reference area S (m²).
    pub reference_area: f64,
    /// Wing span b (m), for ground effect.
    pub span: f64,
    /// Mean aerodynamic chord c̄ (m).
    pub mean_chord: f64,
    /// Aerodynamic reference point, in the same axes as the CG (m).
    pub reference_point: [f64; 3],
    /// Air density ρ (kg/m³); 1.225 is ISA sea level.
    #[serde(default = "isa_density")]
    pub air_density: f64,
    /// The flap setting these data describe (free text, e.g. "full, 40°").
    #[serde(default)]
    pub flap_setting: String,
    #[serde(default)]
    pub cl0: f64,
    /// Lift-curve slope (per rad).
    #[serde(default)]
    pub cl_alpha: f64,
    /// Lift against α, replacing cl0 + cl_alpha·α.
    #[serde(default)]
    pub cl_table: Option<AlphaTable>,
    /// Per rad of elevator.
    #[serde(default)]
    pub cl_elevator: f64,
    /// At full spoiler deployment (usually negative).
    #[serde(default)]
    pub cl_spoiler: f64,
    #[serde(default)]
    pub cd0: f64,
    /// Induced-drag factor: C_D = cd0 + cd_induced·C_L².
    #[serde(default)]
    pub cd_induced: f64,
    /// Drag due to α, added to cd0 in place of cd_induced·C_L².
    #[serde(default)]
    pub cd_table: Option<AlphaTable>,
    /// Per rad of elevator magnitude.
    #[serde(default)]
    pub cd_elevator: f64,
    /// At full spoiler deployment.
    #[serde(default)]
    pub cd_spoiler: f64,
    /// Gear down.
    #[serde(default)]
    pub cd_gear: f64,
    #[serde(default)]
    pub cm0: f64,
    /// Per rad of α (negative for a stable aircraft).
    #[serde(default)]
    pub cm_alpha: f64,
    /// Per rad of elevator.
    #[serde(default)]
    pub cm_elevator: f64,
    /// Pitch damping, per unit q·c̄/(2V).
    #[serde(default)]
    pub cm_q: f64,
    #[serde(default)]
    pub cm_spoiler: f64,
    #[serde(default)]
    pub ground_effect: Option<GroundEffect>,
    /// Lateral derivatives, for a 6-DOF airframe (per rad; rates per unit p·b/(2V),
    /// r·b/(2V)): side force C_Y, rolling moment C_l and yawing moment C_n.
    #[serde(default)]
    pub side_beta: f64,
    #[serde(default)]
    pub side_rudder: f64,
    #[serde(default)]
    pub roll_beta: f64,
    #[serde(default)]
    pub roll_p: f64,
    #[serde(default)]
    pub roll_r: f64,
    #[serde(default)]
    pub roll_aileron: f64,
    #[serde(default)]
    pub roll_rudder: f64,
    #[serde(default)]
    pub yaw_beta: f64,
    #[serde(default)]
    pub yaw_p: f64,
    #[serde(default)]
    pub yaw_r: f64,
    #[serde(default)]
    pub yaw_aileron: f64,
    #[serde(default)]
    pub yaw_rudder: f64,
}

fn isa_density() -> f64 {
    1.225
}

impl super::NumberFields for AeroParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        Some(match path {
            "air_density" => &mut self.air_density,
            "cl0" => &mut self.cl0,
            "cl_alpha" => &mut self.cl_alpha,
            "cl_elevator" => &mut self.cl_elevator,
            "cl_spoiler" => &mut self.cl_spoiler,
            "cd0" => &mut self.cd0,
            "cd_induced" => &mut self.cd_induced,
            "cd_elevator" => &mut self.cd_elevator,
            "cd_spoiler" => &mut self.cd_spoiler,
            "cd_gear" => &mut self.cd_gear,
            "cm0" => &mut self.cm0,
            "cm_alpha" => &mut self.cm_alpha,
            "cm_elevator" => &mut self.cm_elevator,
            "cm_q" => &mut self.cm_q,
            "cm_spoiler" => &mut self.cm_spoiler,
            _ => return None,
        })
    }
}

impl AeroParams {
    /// The top of the lift curve out of ground effect, (α (rad), C_L): the table's largest
    /// value (its first, where it is reached twice). None for the linear form, which does
    /// not stall.
    pub fn lift_curve_peak(&self) -> Option<(f64, f64)> {
        let t = self.cl_table.as_ref()?;
        let k = (0..t.value.len()).fold(0, |k, i| if t.value[i] > t.value[k] { i } else { k });
        Some((t.alpha[k].to_radians(), t.value[k]))
    }

    /// The angle of attack (rad) whose lift coefficient out of ground effect is `cl`, on the
    /// rising side of the lift curve (below its peak); None where `cl` is above the peak. A
    /// `cl` below the table's first value gives its first α.
    pub fn alpha_for_lift(&self, cl: f64) -> Option<f64> {
        let Some(t) = &self.cl_table else {
            return (self.cl_alpha > 0.0).then(|| (cl - self.cl0) / self.cl_alpha);
        };
        let (peak, top) = self.lift_curve_peak()?;
        if cl > top {
            return None;
        }
        if cl <= t.value[0] {
            return Some(t.alpha[0].to_radians());
        }
        let rising = t.alpha.iter().zip(&t.value).take_while(|(a, _)| a.to_radians() <= peak);
        let pts: Vec<(f64, f64)> = rising.map(|(&a, &v)| (a.to_radians(), v)).collect();
        // The first segment that reaches cl (the curve may dip before its peak).
        pts.windows(2)
            .find(|w| w[1].1 >= cl && w[0].1 < cl)
            .map(|w| w[0].0 + (cl - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
            .or(Some(peak))
    }

    /// The 1-g stall speed (m/s) of a weight (N) out of ground effect: √(2W/(ρ·S·C_L,max)),
    /// with the lift curve's peak; None for the linear form.
    pub fn stall_speed(&self, weight: f64) -> Option<f64> {
        let (_, top) = self.lift_curve_peak()?;
        (top > 0.0).then(|| (2.0 * weight / (self.air_density * self.reference_area * top)).sqrt())
    }

    pub fn check(&self, c: &mut Checks) {
        c.positive("aero.reference_area", self.reference_area);
        c.positive("aero.span", self.span);
        c.positive("aero.mean_chord", self.mean_chord);
        c.positive("aero.air_density", self.air_density);
        for (k, v) in self.reference_point.iter().enumerate() {
            c.finite(&format!("aero.reference_point[{k}]"), *v);
        }
        for (name, v) in [
            ("cl0", self.cl0),
            ("cl_alpha", self.cl_alpha),
            ("cl_elevator", self.cl_elevator),
            ("cl_spoiler", self.cl_spoiler),
            ("cd_elevator", self.cd_elevator),
            ("cm0", self.cm0),
            ("cm_alpha", self.cm_alpha),
            ("cm_elevator", self.cm_elevator),
            ("cm_q", self.cm_q),
            ("cm_spoiler", self.cm_spoiler),
        ] {
            c.finite(&format!("aero.{name}"), v);
        }
        for (name, v) in [("cd0", self.cd0), ("cd_induced", self.cd_induced), ("cd_spoiler", self.cd_spoiler), ("cd_gear", self.cd_gear)] {
            c.non_negative(&format!("aero.{name}"), v);
        }
        if let Some(t) = &self.cl_table {
            c.table("aero.cl_table", "alpha", &t.alpha, "value", &t.value);
        }
        if let Some(t) = &self.cd_table {
            c.table("aero.cd_table", "alpha", &t.alpha, "value", &t.value);
        }
        if let Some(g) = &self.ground_effect {
            c.table("aero.ground_effect", "height_over_span", &g.height_over_span, "lift_factor", &g.lift_factor);
            c.table("aero.ground_effect", "height_over_span", &g.height_over_span, "drag_factor", &g.drag_factor);
        }
    }
}

/// Lateral force and moments of one evaluation (body axes, about the reference point).
#[derive(Debug, Clone, Copy, Default)]
pub struct LateralForces {
    /// Side force (N), positive to the right.
    pub side_force: f64,
    /// Rolling moment (N·m), right wing down positive.
    pub roll_moment: f64,
    /// Yawing moment (N·m), nose right positive.
    pub yaw_moment: f64,
}

/// The built aerodynamic model: tables ready for the step loop.
#[derive(Debug, Clone)]
pub struct Aero {
    p: AeroParams,
    cl: Option<Table1>,
    cd: Option<Table1>,
    ge_lift: Option<Table1>,
    ge_drag: Option<Table1>,
}

/// The aircraft's flight state as the aerodynamics see it.
#[derive(Debug, Clone, Copy)]
pub struct FlightState {
    /// Airspeed (m/s).
    pub airspeed: f64,
    /// Angle of attack (rad).
    pub alpha: f64,
    /// Pitch rate (rad/s).
    pub pitch_rate: f64,
    /// Height of the reference point above the runway (m).
    pub height: f64,
    /// Elevator (rad).
    pub elevator: f64,
    /// Spoiler deployment (0–1).
    pub spoiler: f64,
}

/// Coefficients and forces of one evaluation, in wind axes.
#[derive(Debug, Clone, Copy, Default)]
pub struct AeroForces {
    pub cl: f64,
    pub cd: f64,
    pub cm: f64,
    /// Lift (N), normal to the flight path.
    pub lift: f64,
    /// Drag (N), against the flight path.
    pub drag: f64,
    /// Pitching moment about the reference point (N·m), nose up positive.
    pub moment: f64,
}

impl Aero {
    pub fn build(p: &AeroParams) -> Self {
        let deg = |t: &AlphaTable| Table1::new(t.alpha.iter().map(|a| a.to_radians()).collect(), t.value.clone()).expect("checked table");
        let ge = p.ground_effect.as_ref();
        Self {
            p: p.clone(),
            cl: p.cl_table.as_ref().map(deg),
            cd: p.cd_table.as_ref().map(deg),
            ge_lift: ge.map(|g| Table1::new(g.height_over_span.clone(), g.lift_factor.clone()).expect("checked table")),
            ge_drag: ge.map(|g| Table1::new(g.height_over_span.clone(), g.drag_factor.clone()).expect("checked table")),
        }
    }

    pub fn params(&self) -> &AeroParams {
        &self.p
    }

    /// Reference point (m), in the CG's axes.
    pub fn reference_point(&self) -> [f64; 3] {
        self.p.reference_point
    }

    #[inline]
    pub fn forces(&self, s: &FlightState) -> AeroForces {
        let p = &self.p;
        let h_b = s.height / p.span;
        let (kl, kd) = (self.ge_lift.as_ref().map_or(1.0, |t| t.eval(h_b)), self.ge_drag.as_ref().map_or(1.0, |t| t.eval(h_b)));
        let cl_alpha = match &self.cl {
            Some(t) => t.eval(s.alpha),
            None => p.cl0 + p.cl_alpha * s.alpha,
        };
        let cl = cl_alpha * kl + p.cl_elevator * s.elevator + p.cl_spoiler * s.spoiler;
        let cd_alpha = match &self.cd {
            Some(t) => t.eval(s.alpha),
            None => p.cd_induced * cl_alpha * cl_alpha,
        };
        let cd = p.cd0 + cd_alpha * kd + p.cd_elevator * s.elevator.abs() + p.cd_spoiler * s.spoiler + p.cd_gear;
        let qbar = 0.5 * p.air_density * s.airspeed * s.airspeed;
        let cm_static = p.cm0 + p.cm_alpha * s.alpha + p.cm_elevator * s.elevator + p.cm_spoiler * s.spoiler;
        // The damping term q·c̄/(2V) times ½ρV² is ¼ρV·c̄·q: no division at low speed.
        let damping = 0.25 * p.air_density * s.airspeed * p.mean_chord * p.cm_q * s.pitch_rate;
        let sc = p.reference_area * p.mean_chord;
        AeroForces {
            cl,
            cd,
            cm: cm_static,
            lift: qbar * p.reference_area * cl,
            drag: qbar * p.reference_area * cd,
            moment: qbar * sc * cm_static + damping * sc,
        }
    }
}

impl Aero {
    /// Side force, rolling and yawing moment at airspeed V, sideslip β, body roll and yaw
    /// rates p, r, aileron and rudder (rad): C_Y = C_Yβ·β + C_Yδr·δr,
    /// C_l = C_lβ·β + C_lp·p̂ + C_lr·r̂ + C_lδa·δa + C_lδr·δr,
    /// C_n = C_nβ·β + C_np·p̂ + C_nr·r̂ + C_nδa·δa + C_nδr·δr, with p̂ = p·b/(2V).
    #[inline]
    pub fn lateral(&self, speed: f64, beta: f64, p: f64, r: f64, aileron: f64, rudder: f64) -> LateralForces {
        let a = &self.p;
        let qbar = 0.5 * a.air_density * speed * speed;
        let (s, b) = (a.reference_area, a.span);
        // ½ρV²·S·b·C·(ω b/(2V)) = ¼ρV·S·b²·C·ω: no division at low speed.
        let rate = 0.25 * a.air_density * speed * s * b * b;
        LateralForces {
            side_force: qbar * s * (a.side_beta * beta + a.side_rudder * rudder),
            roll_moment: qbar * s * b * (a.roll_beta * beta + a.roll_aileron * aileron + a.roll_rudder * rudder)
                + rate * (a.roll_p * p + a.roll_r * r),
            yaw_moment: qbar * s * b * (a.yaw_beta * beta + a.yaw_aileron * aileron + a.yaw_rudder * rudder)
                + rate * (a.yaw_p * p + a.yaw_r * r),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear() -> AeroParams {
        AeroParams {
            reference_area: 122.4,
            span: 34.0,
            mean_chord: 4.3,
            reference_point: [0.0; 3],
            air_density: 1.225,
            flap_setting: String::new(),
            cl0: 0.75,
            cl_alpha: 5.2,
            cl_table: None,
            cl_elevator: 0.19,
            cl_spoiler: -0.6,
            cd0: 0.06,
            cd_induced: 0.04,
            cd_table: None,
            cd_elevator: 0.05,
            cd_spoiler: 0.04,
            cd_gear: 0.04,
            cm0: -0.1,
            cm_alpha: -4.0,
            cm_elevator: -1.5,
            cm_q: -10.0,
            cm_spoiler: 0.0,
            ground_effect: None,
            side_beta: 0.0,
            side_rudder: 0.0,
            roll_beta: 0.0,
            roll_p: 0.0,
            roll_r: 0.0,
            roll_aileron: 0.0,
            roll_rudder: 0.0,
            yaw_beta: 0.0,
            yaw_p: 0.0,
            yaw_r: 0.0,
            yaw_aileron: 0.0,
            yaw_rudder: 0.0,
        }
    }

    /// The linear form evaluates the textbook expressions term by term.
    #[test]
    fn linear_derivatives() {
        let a = Aero::build(&linear());
        let s = FlightState { airspeed: 70.0, alpha: 0.05, pitch_rate: 0.1, height: 100.0, elevator: -0.1, spoiler: 0.5 };
        let f = a.forces(&s);
        let cl = 0.75 + 5.2 * 0.05 - 0.019 - 0.3;
        assert!((f.cl - cl).abs() < 1e-12);
        let qbar = 0.5 * 1.225 * 70.0 * 70.0;
        assert!((f.lift - qbar * 122.4 * cl).abs() < 1e-6);
        let cla: f64 = 0.75 + 5.2 * 0.05;
        let cd = 0.06 + 0.04 * cla * cla + 0.005 + 0.02 + 0.04;
        assert!((f.cd - cd).abs() < 1e-12);
        let cm = -0.1 - 0.2 + 0.15;
        let m = qbar * 122.4 * 4.3 * (cm + -10.0 * 0.1 * 4.3 / (2.0 * 70.0));
        assert!((f.moment - m).abs() < 1e-6 * m.abs());
    }

    /// The lift curve's peak, the rising-side α of a lift coefficient and the stall speed,
    /// on a table that rises to 2.4 at 16° and falls after it: C_L 1.5 lies a third of the
    /// way from 6° (1.2) to 12° (2.1) on the rising side, 8°, not on the falling one; above
    /// the peak there is none; V_s = √(2W/(ρ S C_L,max)).
    #[test]
    fn lift_curve_peak_and_stall_speed() {
        let mut p = linear();
        assert_eq!(p.lift_curve_peak(), None);
        assert!((p.alpha_for_lift(1.27).unwrap() - 0.1).abs() < 1e-12);
        p.cl_table = Some(AlphaTable { alpha: vec![0.0, 6.0, 12.0, 16.0, 20.0], value: vec![0.75, 1.2, 2.1, 2.4, 1.2] });
        let (a, top) = p.lift_curve_peak().unwrap();
        assert_eq!((a, top), (16f64.to_radians(), 2.4));
        assert!((p.alpha_for_lift(1.5).unwrap() - 8f64.to_radians()).abs() < 1e-12);
        assert_eq!(p.alpha_for_lift(2.5), None);
        assert_eq!(p.alpha_for_lift(0.5), Some(0.0));
        let w = 627e3;
        assert!((p.stall_speed(w).unwrap() - (2.0 * w / (1.225 * 122.4 * 2.4)).sqrt()).abs() < 1e-12);
    }

    /// Ground effect scales the α-dependent lift by the table's factor at h/b.
    #[test]
    fn ground_effect_scales_lift() {
        let mut p = linear();
        p.ground_effect = Some(GroundEffect {
            height_over_span: vec![0.0, 0.1, 1.0],
            lift_factor: vec![1.3, 1.1, 1.0],
            drag_factor: vec![0.7, 0.9, 1.0],
        });
        let a = Aero::build(&p);
        let s = FlightState { airspeed: 70.0, alpha: 0.05, pitch_rate: 0.0, height: 1.7, elevator: 0.0, spoiler: 0.0 };
        let f = a.forces(&s);
        let k = 1.1 + (1.3 - 1.1) * (0.1 - 0.05) / 0.1;
        assert!((f.cl - (0.75 + 0.26) * k).abs() < 1e-12);
    }
}
