//! The wheel group of one leg: a single axle carrying N wheels side by side (a bogie will
//! be the other kind of wheel group).
//!
//! The axle is a point mass m_u — the leg's unsprung mass: piston, axle, brakes, wheels and
//! tyres — moving in earth axes (x forward, y right, z down). It is pushed by the ground
//! through its tyres and by the strut and the leg's bending spring from the airframe:
//! m_u·a = F_ground + F_strut·e_s − F_bend·e_p + m_u·g. Under a planar airframe its lateral
//! freedom is locked, and its states are `[x, z, u, w]`; free, `[x, y, z, u, v, w]`.
//!
//! Ground forces on the axle: each tyre's vertical force F_z pushes it up (−z), its drag D
//! pushes it aft (−x), and on a sloped surface (h′ = dh/dx) the stylus force, normal to
//! the surface, adds −F_z·h′ fore and aft (aft on a rising slope).

use nalgebra::Vector3;

use super::{ChannelDecl, StateDecl, Subsystem};

/// The built axle.
#[derive(Debug, Clone)]
pub struct Axle {
    /// Total unsprung mass moving with the axle (kg).
    pub mass: f64,
    /// Whether the lateral freedom is locked (planar airframe).
    pub planar: bool,
}

/// What one evaluation of the wheel group found.
#[derive(Debug, Clone, Copy, Default)]
pub struct AxleEval {
    /// Sum of tyre vertical forces (N), positive up on the gear.
    pub vertical_load: f64,
    /// Sum of tyre drag (N), positive aft on the gear.
    pub drag_load: f64,
    /// Fore–aft part of the tyres' surface-normal force on a slope, Σ F_z·h′ (N),
    /// positive aft on the gear.
    pub slope_load: f64,
    /// The tyres' yaw moment about the vertical through the axle (the swivel axis of a
    /// steered leg) (N·m, positive turning right): the drags' couple over the wheels'
    /// offsets, the aligning and tread moments and, with a trail, the side force's.
    pub yaw_moment: f64,
}

const PLANAR: &[StateDecl] = &[
    StateDecl { name: "x", unit: "m" },
    StateDecl { name: "z", unit: "m" },
    StateDecl { name: "u", unit: "m/s" },
    StateDecl { name: "w", unit: "m/s" },
];
const SPATIAL: &[StateDecl] = &[
    StateDecl { name: "x", unit: "m" },
    StateDecl { name: "y", unit: "m" },
    StateDecl { name: "z", unit: "m" },
    StateDecl { name: "u", unit: "m/s" },
    StateDecl { name: "v", unit: "m/s" },
    StateDecl { name: "w", unit: "m/s" },
];

impl Subsystem for Axle {
    type Eval = AxleEval;
    const STATES: &'static [StateDecl] = PLANAR;
    const CHANNELS: &'static [ChannelDecl<AxleEval>] = &[
        ChannelDecl { name: "vertical_load", unit: "N", get: |e| e.vertical_load },
        ChannelDecl { name: "drag_load", unit: "N", get: |e| e.drag_load },
        ChannelDecl { name: "slope_load", unit: "N", get: |e| e.slope_load },
        ChannelDecl { name: "yaw_moment", unit: "N·m", get: |e| e.yaw_moment },
    ];
}

impl Axle {
    /// The states of this axle: planar or spatial.
    pub fn states(&self) -> &'static [StateDecl] {
        if self.planar {
            PLANAR
        } else {
            SPATIAL
        }
    }

    /// Position and velocity (earth axes) from the axle's state slice.
    #[inline(always)]
    pub fn motion(&self, s: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        if self.planar {
            (Vector3::new(s[0], 0.0, s[1]), Vector3::new(s[2], 0.0, s[3]))
        } else {
            (Vector3::new(s[0], s[1], s[2]), Vector3::new(s[3], s[4], s[5]))
        }
    }

    /// Writes position and velocity into the axle's state slice.
    pub fn set_motion(&self, s: &mut [f64], r: &Vector3<f64>, v: &Vector3<f64>) {
        if self.planar {
            s[..4].copy_from_slice(&[r.x, r.z, v.x, v.z]);
        } else {
            s[..6].copy_from_slice(&[r.x, r.y, r.z, v.x, v.y, v.z]);
        }
    }

    /// Index of the vertical position z within the slice.
    pub fn z_index(&self) -> usize {
        if self.planar {
            1
        } else {
            2
        }
    }

    /// Derivatives of the slice given the velocity and the total force on the axle (N,
    /// gravity excluded).
    #[inline(always)]
    pub fn derivatives(&self, v: &Vector3<f64>, force: &Vector3<f64>, d: &mut [f64]) {
        let g = super::G;
        if self.planar {
            d[0] = v.x;
            d[1] = v.z;
            d[2] = force.x / self.mass;
            d[3] = g + force.z / self.mass;
        } else {
            d[0] = v.x;
            d[1] = v.y;
            d[2] = v.z;
            d[3] = force.x / self.mass;
            d[4] = force.y / self.mass;
            d[5] = g + force.z / self.mass;
        }
    }

    /// The acceleration in the derivatives `d` (earth axes; a planar axle's y is 0).
    #[inline]
    pub fn acceleration(&self, d: &[f64]) -> Vector3<f64> {
        if self.planar {
            Vector3::new(d[2], 0.0, d[3])
        } else {
            Vector3::new(d[3], d[4], d[5])
        }
    }

    /// Adds a force's acceleration to the derivatives `d`.
    #[inline]
    pub fn add_force(&self, force: &Vector3<f64>, d: &mut [f64]) {
        if self.planar {
            d[2] += force.x / self.mass;
            d[3] += force.z / self.mass;
        } else {
            d[3] += force.x / self.mass;
            d[4] += force.y / self.mass;
            d[5] += force.z / self.mass;
        }
    }

    /// Kinetic and potential energy of the unsprung mass (J), potential datum z = 0.
    pub fn mechanical_energy(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        0.5 * self.mass * (v.x.powi(2) + v.y.powi(2) + v.z.powi(2)) - self.mass * super::G * r.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar axle's state slice round-trips position and velocity, and a free axle
    /// under no force falls at g.
    #[test]
    fn slice_round_trip_and_free_fall() {
        for planar in [true, false] {
            let a = Axle { mass: 500.0, planar };
            let mut s = vec![0.0; a.states().len()];
            let (r, v) = (Vector3::new(1.0, 0.0, -2.0), Vector3::new(70.0, 0.0, 3.0));
            a.set_motion(&mut s, &r, &v);
            assert_eq!(a.motion(&s), (r, v));
            assert_eq!(s[a.z_index()], -2.0);
            let mut d = vec![0.0; s.len()];
            a.derivatives(&v, &Vector3::zeros(), &mut d);
            assert_eq!(d[d.len() - 1], super::super::G);
        }
    }
}
