//! State-space models of the seat (eq. 6–7), the floor filter (eq. 9) and the augmented plant
//! (eq. 10–11), with named outputs.

use super::params::Seat;
use crate::error::Result;
use crate::linalg::padded;
use crate::StateSpace;

/// Output indices of [`Seat::augmented_plant`], [`Seat::passive_plant`] and the closed loops.
pub mod output {
    /// Hip-point acceleration ÿ₂, m/s².
    pub const HIP_ACCEL: usize = 0;
    /// Seat-frame acceleration ÿ₁, m/s².
    pub const SEAT_ACCEL: usize = 1;
    /// Suspension stroke y₁ − z, m.
    pub const STROKE: usize = 2;
    /// Cushion deflection y₂ − y₁, m.
    pub const CUSHION: usize = 3;
    /// Actuator force u, N (zero when the actuator is removed).
    pub const FORCE: usize = 4;
    /// Motor voltage v, V.
    pub const VOLTAGE: usize = 5;
    /// Cab-floor acceleration z̈, m/s² (white-noise feedthrough: finite rms only over a band).
    pub const FLOOR_ACCEL: usize = 6;
    /// Names in index order, with units.
    pub const NAMES: [&str; 7] = [
        "hip acceleration ÿ2 [m/s²]",
        "seat-frame acceleration ÿ1 [m/s²]",
        "suspension stroke y1 − z [m]",
        "cushion deflection y2 − y1 [m]",
        "actuator force u [N]",
        "motor voltage v [V]",
        "floor acceleration z̈ [m/s²]",
    ];
}

/// Which seat: with the actuator, or with it removed (u ≡ 0, the paper's passive baseline).
#[derive(Clone, Copy, PartialEq)]
enum Mount {
    Actuator,
    Removed,
}

/// The 4-state seat's (A_s, b_s, d_s) of eq. 6, for either mount.
struct SeatMatrices {
    a: [[f64; 4]; 4],
    b_v: [f64; 4],
    d_floor: [[f64; 2]; 4],
}

impl Seat {
    fn seat_matrices(&self, mount: Mount) -> SeatMatrices {
        let (k1, c1, k2, c2, m1, m2) = (self.k1, self.c1, self.k2, self.c2, self.m1, self.m2);
        // The motor adds the damping 1/b between seat frame and floor, and the force (a/b) v.
        let (motor_damping, volt_gain) = match mount {
            Mount::Actuator => (1.0 / self.actuator.b, self.actuator.a / self.actuator.b),
            Mount::Removed => (0.0, 0.0),
        };
        SeatMatrices {
            a: [
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [
                    -(k1 + k2) / m1,
                    k2 / m1,
                    -(c1 + c2 + motor_damping) / m1,
                    c2 / m1,
                ],
                [k2 / m2, -k2 / m2, c2 / m2, -c2 / m2],
            ],
            b_v: [0.0, 0.0, volt_gain / m1, 0.0],
            d_floor: [
                [0.0, 0.0],
                [0.0, 0.0],
                [k1 / m1, (c1 + motor_damping) / m1],
                [0.0, 0.0],
            ],
        }
    }

    /// The seat alone (eq. 6): states [y₁, y₂, ẏ₁, ẏ₂], inputs [v, z, ż], outputs
    /// [ÿ₂, ÿ₁, y₁ − z, y₂ − y₁, u, v] (as [`output`] without the floor acceleration).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for an invalid parameter.
    pub fn plant(&self) -> Result<StateSpace> {
        self.validate()?;
        let s = self.seat_matrices(Mount::Actuator);
        let a = padded::from_fn(4, 4, |i, j| s.a[i][j]);
        let b = padded::from_fn(4, 3, |i, j| {
            if j == 0 {
                s.b_v[i]
            } else {
                s.d_floor[i][j - 1]
            }
        });
        // Output rows over [x (4) | v, z, ż].
        let row = |i: usize| -> [f64; 7] {
            let (ab, bb) = (1.0 / self.actuator.b, self.actuator.a / self.actuator.b);
            match i {
                0 => [s.a[3][0], s.a[3][1], s.a[3][2], s.a[3][3], 0.0, 0.0, 0.0],
                1 => [
                    s.a[2][0],
                    s.a[2][1],
                    s.a[2][2],
                    s.a[2][3],
                    s.b_v[2],
                    s.d_floor[2][0],
                    s.d_floor[2][1],
                ],
                2 => [1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
                3 => [-1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                4 => [0.0, 0.0, -ab, 0.0, bb, 0.0, ab],
                _ => [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            }
        };
        let c = padded::from_fn(6, 4, |i, j| row(i)[j]);
        let d = padded::from_fn(6, 3, |i, j| row(i)[4 + j]);
        StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref())
    }

    /// The floor shaping filter (eq. 9): states [z, ż], input w, outputs [z, ż, z̈].
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for an invalid floor model.
    pub fn floor_filter(&self) -> Result<StateSpace> {
        self.floor.validate()?;
        let (w2, two_zw) = (
            self.floor.omega.powi(2),
            2.0 * self.floor.zeta * self.floor.omega,
        );
        let a = faer::mat![[0.0, 1.0], [-w2, -two_zw]];
        let b = faer::mat![[0.0], [1.0]];
        let c = faer::mat![[1.0, 0.0], [0.0, 1.0], [-w2, -two_zw]];
        let d = faer::mat![[0.0], [0.0], [1.0]];
        StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref())
    }

    /// The augmented plant (eq. 10–11): states y = [y₁, y₂, ẏ₁, ẏ₂, z, ż], inputs [v, w],
    /// outputs as in [`output`] (force and voltage for an open loop; close it with
    /// [`StateSpace::with_state_feedback`] on input 0).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for an invalid parameter.
    pub fn augmented_plant(&self) -> Result<StateSpace> {
        self.validate()?;
        self.augmented(Mount::Actuator)
    }

    /// The seat without actuator (u ≡ 0; the paper's "without the actuator"): the same states,
    /// inputs [v, w] (v has no effect) and outputs (force and voltage identically zero).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for an invalid parameter.
    pub fn passive_plant(&self) -> Result<StateSpace> {
        self.validate()?;
        self.augmented(Mount::Removed)
    }

    fn augmented(&self, mount: Mount) -> Result<StateSpace> {
        let s = self.seat_matrices(mount);
        let (w2, two_zw) = (
            self.floor.omega.powi(2),
            2.0 * self.floor.zeta * self.floor.omega,
        );
        let mut a = padded::zeros(6, 6);
        for i in 0..4 {
            for j in 0..4 {
                a[(i, j)] = s.a[i][j];
            }
            a[(i, 4)] = s.d_floor[i][0];
            a[(i, 5)] = s.d_floor[i][1];
        }
        a[(4, 5)] = 1.0;
        a[(5, 4)] = -w2;
        a[(5, 5)] = -two_zw;
        let b = padded::from_fn(6, 2, |i, j| match (i, j) {
            (i, 0) if i < 4 => s.b_v[i],
            (5, 1) => 1.0,
            _ => 0.0,
        });
        let (force_damping, force_volt) = match mount {
            Mount::Actuator => (1.0 / self.actuator.b, self.actuator.a / self.actuator.b),
            Mount::Removed => (0.0, 0.0),
        };
        let voltage_passes = if mount == Mount::Actuator { 1.0 } else { 0.0 };
        // Rows over [y (6) | v, w].
        let rows: [[f64; 8]; 7] = [
            [
                a[(3, 0)],
                a[(3, 1)],
                a[(3, 2)],
                a[(3, 3)],
                a[(3, 4)],
                a[(3, 5)],
                0.0,
                0.0,
            ],
            [
                a[(2, 0)],
                a[(2, 1)],
                a[(2, 2)],
                a[(2, 3)],
                a[(2, 4)],
                a[(2, 5)],
                s.b_v[2],
                0.0,
            ],
            [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
            [-1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [
                0.0,
                0.0,
                -force_damping,
                0.0,
                0.0,
                force_damping,
                force_volt,
                0.0,
            ],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, voltage_passes, 0.0],
            [0.0, 0.0, 0.0, 0.0, -w2, -two_zw, 0.0, 1.0],
        ];
        let c = padded::from_fn(7, 6, |i, j| rows[i][j]);
        let d = padded::from_fn(7, 2, |i, j| rows[i][6 + j]);
        StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref())
    }
}
