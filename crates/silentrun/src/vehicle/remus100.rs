//! REMUS 100 dynamics in the horizontal plane, after T. Prestero, "Verification
//! of a Six-Degree of Freedom Simulation Model for the REMUS Autonomous
//! Underwater Vehicle", MIT/WHOI S.M. thesis, 2001 (coefficients of its
//! Appendix B), at constant depth.
//!
//! # Model
//!
//! States through the water: surge `u`, sway `v`, yaw rate `r`; position north
//! and east; heading `ψ`. Inside this module the heading is a COMPASS angle
//! (radians clockwise from north) and `r` is positive clockwise seen from
//! above, as in the thesis; the [`Vehicle`] boundary converts to the
//! simulator's mathematical angles (`math = π/2 − ψ`). The origin of the body
//! frame is the centre of buoyancy, with `x_g = y_g = 0`:
//!
//! ```text
//! (m − X_u̇)·u̇            = X_u|u|·u|u| + (X_vr + m)·v·r + X_rr·r² + X_prop(n)
//! (m − Y_v̇)·v̇ − Y_ṙ·ṙ      = Y_v|v|·v|v| + Y_r|r|·r|r| + Y_uv·u·v + (Y_ur − m)·u·r + Y_uuδr·u²·δr
//! −N_v̇·v̇ + (I_zz − N_ṙ)·ṙ = N_v|v|·v|v| + N_r|r|·r|r| + N_uv·u·v + N_ur·u·r + N_uuδr·u²·δr
//! ṅorth = u·cos ψ − v·sin ψ + υ_N,   ėast = u·sin ψ + v·cos ψ + υ_E,   ψ̇ = r
//! ```
//!
//! The sway and yaw equations are coupled through the added masses; the 2×2
//! system is solved for `v̇, ṙ` at every evaluation. A positive rudder angle
//! turns the vehicle to port (negative `r`).
//!
//! The hydrodynamic and rigid-body terms use velocities through the water; the
//! local current `υ` (looked up at the vehicle's position and time once per
//! planner step, and held over its sub-steps) enters only the position
//! kinematics.
//!
//! Assumption (not in the thesis, which gives a single test point): the
//! propeller thrust scales with the square of the shaft speed,
//! `X_prop(n) = X_prop,ref·(n/n_ref)·|n/n_ref|` with `X_prop,ref = 3.86 N` at
//! `n_ref = 1500 rpm`. The steady straight speed through the water is then
//! linear in `n`: `u = (n/1500)·sqrt(3.86/1.62) = 1.029070e-3·n` m/s.
//!
//! # Autopilots
//!
//! The planner commands a course over ground and a speed over ground (as for
//! the kinematic model). At every sub-step:
//!
//! * guidance: the desired velocity through the water is
//!   `w = V_c·(sin χ_c, cos χ_c) − υ` (east, north); the desired heading is its
//!   direction (crab-angle compensation) and the desired water speed `|w|`;
//! * speed: feed-forward rpm from the open-loop steady-speed law for `|w|`,
//!   plus a PID on the speed-over-ground error along the commanded course,
//!   with conditional integration (anti-windup), rpm limited to `[0, n_max]`;
//! * heading: PID on the wrapped heading error, derivative on the measured yaw
//!   rate, conditional integration, rudder limited to `±δ_max`.
//!
//! The actuator commands are held over each sub-step (zero-order hold); the
//! dynamics are integrated with classical RK4. The heading's sine and cosine
//! come from libm once per planner step and are then rotated through the
//! stages' and sub-steps' small turns (within 10⁻¹⁵ of libm's, tested).

use serde::{Deserialize, Serialize};

use super::{Command, Telemetry, Vehicle, VehicleInit, VehicleModel};
use crate::currents::{CurrentField, UniformCurrent};
use crate::error::FieldError;
use crate::geometry::Vec2;
use crate::units::{rem_euclid_tau, wrap_angle};

use std::f64::consts::FRAC_PI_2;

/// Interval of the trajectory samples of [`Remus100::turn`], seconds.
pub const TURN_RECORD_EVERY_S: f64 = 1.0;

/// RK4's stability limit on the negative real axis, |λ·h| ≤ 2.785.
pub const RK4_STABILITY_LIMIT: f64 = 2.785;

/// A speed through the water above this multiple of the top speed is
/// divergence: no current or turn makes the vehicle faster through the water
/// than its propeller can.
pub const DIVERGED_SPEED_FACTOR: f64 = 2.0;

/// A yaw rate above this is divergence, rad/s (3 rad/s ≈ 172°/s; the full
/// rudder turn at top speed is about 30°/s).
pub const DIVERGED_YAW_RATE_RAD_S: f64 = 3.0;

/// Every coefficient, limit and gain of the model: the vehicle is data.
///
/// [`Default`] is the REMUS 100 of Prestero (2001), Appendix B ("Final Model
/// Coefficients"), with the SI units given on each field. Another vehicle of
/// the same form is described by another table. Missing fields of a
/// serialized table take the REMUS 100 values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Remus100Params {
    /// Weight W, N. Prestero Table B.1: 299 N.
    pub weight_n: f64,
    /// Acceleration of gravity used to turn W into the mass, m/s². 9.81.
    pub gravity_mps2: f64,
    /// Yaw moment of inertia I_zz about the centre of buoyancy, kg·m². Prestero Table B.1: 3.45.
    pub izz_kg_m2: f64,

    /// Axial drag X_u|u|, kg/m. Prestero Table B.2: −1.62.
    pub x_uu: f64,
    /// Surge added mass X_u̇, kg. Prestero Table B.2: −0.93.
    pub x_udot: f64,
    /// Added-mass cross term X_vr, kg/rad. Prestero Table B.2: 35.5.
    pub x_vr: f64,
    /// Added-mass cross term X_rr, kg·m/rad. Prestero Table B.2: −1.93.
    pub x_rr: f64,

    /// Cross-flow drag Y_v|v|, kg/m. Prestero Table B.2: −1310.
    pub y_vv: f64,
    /// Cross-flow drag Y_r|r|, kg·m/rad². Prestero Table B.2: 0.632.
    pub y_rr: f64,
    /// Body lift and fin lift Y_uv, kg/m. Prestero Table B.2: −28.6.
    pub y_uv: f64,
    /// Added mass cross term and fin lift Y_ur, kg/rad. Prestero Table B.2: 5.22.
    pub y_ur: f64,
    /// Sway added mass Y_v̇, kg. Prestero Table B.2: −35.5.
    pub y_vdot: f64,
    /// Added mass Y_ṙ, kg·m/rad. Prestero Table B.2: 1.93.
    pub y_rdot: f64,
    /// Rudder (fin) lift Y_uuδr, kg/(m·rad). Prestero Table B.2: 9.64.
    pub y_uu_delta: f64,

    /// Cross-flow drag N_v|v|, kg. Prestero Table B.2: −3.18.
    pub n_vv: f64,
    /// Cross-flow drag N_r|r|, kg·m²/rad². Prestero Table B.2: −94.0.
    pub n_rr: f64,
    /// Body and fin lift and Munk moment N_uv, kg. Prestero Table B.2: −24.0.
    pub n_uv: f64,
    /// Added mass cross term and fin lift N_ur, kg·m/rad. Prestero Table B.2: −2.00.
    pub n_ur: f64,
    /// Added mass N_v̇, kg·m. Prestero Table B.2: 1.93.
    pub n_vdot: f64,
    /// Yaw added mass N_ṙ, kg·m²/rad. Prestero Table B.2: −4.88.
    pub n_rdot: f64,
    /// Rudder (fin) moment N_uuδr, kg/rad. Prestero Table B.2: −6.15.
    pub n_uu_delta: f64,

    /// Propeller thrust at the reference shaft speed, N. Prestero Sec. 4.6 / Table B.2: 3.86 N.
    pub prop_ref_thrust_n: f64,
    /// Reference shaft speed of `prop_ref_thrust_n`, rpm. Prestero: 1500 rpm (test point, 1.54 m/s).
    pub prop_ref_rpm: f64,
    /// Largest propeller speed, rpm. Default: the speed at which the steady
    /// straight speed law gives REMUS 100's published top speed of 2.5 m/s,
    /// `2.5 / 1.029070e-3 = 2429.4` rpm (an assumption: Prestero gives no limit).
    pub max_rpm: f64,
    /// Largest rudder deflection, degrees. Prestero Sec. 4.4: ±13.6°.
    pub max_rudder_deg: f64,
    /// First-order lag of the propeller speed, s (0 = the shaft follows the command at once). Default 0.
    pub rpm_time_constant_s: f64,
    /// First-order lag of the rudder angle, s (0 = the rudder follows the command at once). Default 0.
    pub rudder_time_constant_s: f64,

    /// Speed autopilot proportional gain, rpm per m/s of speed-over-ground error. Default 1000.
    pub speed_kp: f64,
    /// Speed autopilot integral gain, rpm per (m/s·s). Default 200.
    pub speed_ki: f64,
    /// Speed autopilot derivative gain (on the measured speed), rpm per m/s². Default 0.
    pub speed_kd: f64,
    /// Heading autopilot proportional gain, rad of rudder per rad of heading error. Default 2.0.
    pub heading_kp: f64,
    /// Heading autopilot integral gain, rad of rudder per (rad·s). Default 0.1.
    pub heading_ki: f64,
    /// Heading autopilot derivative gain (on the measured yaw rate), rad of rudder per rad/s. Default 3.0.
    pub heading_kd: f64,

    /// RK4 and autopilot sub-step, s. Default 0.05 s here, for the
    /// manoeuvres; scenarios default to 0.1 s (`vehicles.sub_step_s`). The stiffest sway-yaw
    /// mode at top speed, damped by the heading loop, decays at about 12.6 s⁻¹;
    /// RK4 stays stable to 0.221 s: [`Remus100::max_stable_sub_step_s`]).
    pub sub_step_s: f64,
}

impl Default for Remus100Params {
    fn default() -> Self {
        let x_uu: f64 = -1.62;
        let prop_ref_thrust_n = 3.86;
        let prop_ref_rpm = 1500.0;
        let speed_per_rpm = (prop_ref_thrust_n / -x_uu).sqrt() / prop_ref_rpm;
        Self {
            weight_n: 299.0,
            gravity_mps2: 9.81,
            izz_kg_m2: 3.45,
            x_uu,
            x_udot: -0.93,
            x_vr: 35.5,
            x_rr: -1.93,
            y_vv: -1310.0,
            y_rr: 0.632,
            y_uv: -28.6,
            y_ur: 5.22,
            y_vdot: -35.5,
            y_rdot: 1.93,
            y_uu_delta: 9.64,
            n_vv: -3.18,
            n_rr: -94.0,
            n_uv: -24.0,
            n_ur: -2.00,
            n_vdot: 1.93,
            n_rdot: -4.88,
            n_uu_delta: -6.15,
            prop_ref_thrust_n,
            prop_ref_rpm,
            max_rpm: 2.5 / speed_per_rpm,
            max_rudder_deg: 13.6,
            rpm_time_constant_s: 0.0,
            rudder_time_constant_s: 0.0,
            speed_kp: 1000.0,
            speed_ki: 200.0,
            speed_kd: 0.0,
            heading_kp: 2.0,
            heading_ki: 0.1,
            heading_kd: 3.0,
            sub_step_s: 0.05,
        }
    }
}

impl Remus100Params {
    /// Mass m = W / g, kg.
    pub fn mass_kg(&self) -> f64 {
        self.weight_n / self.gravity_mps2
    }

    /// Propeller thrust X_prop(n) = X_prop,ref·(n/n_ref)·|n/n_ref|, N (assumed quadratic law).
    pub fn thrust_n(&self, rpm: f64) -> f64 {
        let j = rpm / self.prop_ref_rpm;
        self.prop_ref_thrust_n * j * j.abs()
    }

    /// Largest rudder deflection, radians.
    pub fn max_rudder_rad(&self) -> f64 {
        self.max_rudder_deg.to_radians()
    }

    /// Checks the table for values the model cannot run with; `prefix` is the
    /// dotted path of the table in the scenario (for the messages).
    pub fn validate(&self, prefix: &str) -> Vec<FieldError> {
        let mut errors = Vec::new();
        let mut positive = |name: &str, value: f64, fix: &str| {
            if !(value.is_finite() && value > 0.0) {
                errors.push(FieldError::new(format!("{prefix}.{name}"), format!("is {value}"), fix.to_string()));
            }
        };
        positive("weight_n", self.weight_n, "give a positive weight in newtons");
        positive("gravity_mps2", self.gravity_mps2, "give a positive acceleration of gravity");
        positive("prop_ref_thrust_n", self.prop_ref_thrust_n, "give the positive thrust at the reference rpm");
        positive("prop_ref_rpm", self.prop_ref_rpm, "give the positive reference rpm");
        positive("max_rpm", self.max_rpm, "give a positive propeller limit in rpm");
        positive("max_rudder_deg", self.max_rudder_deg, "give a positive rudder limit in degrees");
        positive("sub_step_s", self.sub_step_s, "give a positive integration sub-step, e.g. 0.05 s");
        positive("-x_uu", -self.x_uu, "the axial drag x_uu must be negative");
        let limit = Remus100::new(self.clone()).max_stable_sub_step_s();
        if self.sub_step_s.is_finite() && self.sub_step_s > limit {
            errors.push(FieldError::new(
                format!("{prefix}.sub_step_s"),
                format!("{} s exceeds the RK4 stability limit of this table, {limit:.3} s", self.sub_step_s),
                format!("give a sub-step in (0, {:.3}] s", (limit * 1000.0).floor() / 1000.0),
            ));
        }
        let m = self.mass_kg();
        let (a, b, c, d) = (m - self.y_vdot, -self.y_rdot, -self.n_vdot, self.izz_kg_m2 - self.n_rdot);
        if !(m - self.x_udot > 0.0 && (a * d - b * c) > 0.0 && a > 0.0) {
            errors.push(FieldError::new(
                format!("{prefix}.y_vdot"),
                "the mass matrix (rigid body plus added mass) is not positive definite".to_string(),
                "check the signs of the added-mass coefficients (x_udot, y_vdot, y_rdot, n_vdot, n_rdot)".to_string(),
            ));
        }
        for (name, tau) in
            [("rpm_time_constant_s", self.rpm_time_constant_s), ("rudder_time_constant_s", self.rudder_time_constant_s)]
        {
            if !(tau.is_finite() && tau >= 0.0) {
                errors.push(FieldError::new(
                    format!("{prefix}.{name}"),
                    format!("is {tau}"),
                    "give 0 (no lag) or a positive time constant in seconds".to_string(),
                ));
            }
        }
        errors
    }
}

/// The REMUS 100 (or any vehicle described by a [`Remus100Params`] table):
/// its dynamics and autopilots, and the registered [`VehicleModel`]
/// `remus100` (whose vehicles take the scenario's `vehicles.sub_step_s`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Remus100 {
    /// Coefficients, limits and gains.
    pub params: Remus100Params,
}

/// State of a REMUS 100: body velocities through the water, pose, actuators
/// and autopilot memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Remus100State {
    /// Position north of the origin, m.
    pub north_m: f64,
    /// Position east of the origin, m.
    pub east_m: f64,
    /// Heading, COMPASS convention: radians clockwise from north, in [0, 2π).
    pub psi_rad: f64,
    /// Surge velocity through the water, m/s.
    pub u: f64,
    /// Sway velocity through the water, m/s (positive to starboard).
    pub v: f64,
    /// Yaw rate, rad/s (positive clockwise seen from above).
    pub r: f64,
    /// Propeller speed, rpm.
    pub rpm: f64,
    /// Rudder angle, radians (positive turns to port).
    pub rudder_rad: f64,
    /// Integral of the speed-over-ground error, m.
    pub speed_integral: f64,
    /// Integral of the wrapped heading error, rad·s.
    pub heading_integral: f64,
    /// Speed over ground along the commanded course at the previous sub-step
    /// (for the speed loop's derivative term), m/s; None before the first.
    pub last_speed_along_course: Option<f64>,
    /// Velocity over ground (x = east, y = north, m/s) at the end of the last sub-step.
    pub ground_velocity: Vec2,
    /// Seconds of the last `step()` during which the propeller ran at its rpm
    /// limit (feed-forward or PI loop: the commanded ground speed out of reach).
    pub saturated_s: f64,
    /// Set when the integration diverged (non-finite state, or speeds the
    /// vehicle cannot reach): what went wrong, at what time. The state keeps
    /// its last sound values and the vehicle no longer moves.
    pub diverged: Option<String>,
}

/// Result of an open-loop turn ([`Remus100::turn`]).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TurnResult {
    /// Propeller speed held, rpm.
    pub rpm: f64,
    /// Rudder angle held, degrees (positive turns to port).
    pub rudder_deg: f64,
    /// Final surge velocity through the water, m/s.
    pub u_mps: f64,
    /// Final sway velocity through the water, m/s (positive to starboard).
    pub v_mps: f64,
    /// Final yaw rate, degrees per second (positive clockwise).
    pub r_deg_s: f64,
    /// Final speed through the water sqrt(u² + v²), m/s.
    pub speed_mps: f64,
    /// Turning diameter 2·V/|r| from the final state, m (infinite when r = 0).
    pub turning_diameter_m: f64,
    /// East coordinate of the centre of the turning circle at the end of the run (ground frame), m.
    pub centre_east_m: f64,
    /// North coordinate of the centre of the turning circle at the end of the run (ground frame), m.
    pub centre_north_m: f64,
    /// Trajectory every [`TURN_RECORD_EVERY_S`] seconds, from t = 0.
    pub samples: Vec<TurnSample>,
}

/// One trajectory sample of an open-loop turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TurnSample {
    /// Time since the rudder was put over, s.
    pub t_s: f64,
    /// Position north, m.
    pub north_m: f64,
    /// Position east, m.
    pub east_m: f64,
    /// Compass heading, degrees clockwise from north (continuous, not wrapped).
    pub psi_deg: f64,
}

/// One sample (every second) of a closed-loop run ([`Remus100::closed_loop`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ClosedLoopSample {
    /// Time, s.
    pub t_s: f64,
    /// Position north, m.
    pub north_m: f64,
    /// Position east, m.
    pub east_m: f64,
    /// Speed over ground, m/s.
    pub ground_speed_mps: f64,
    /// Course over ground, compass degrees in [0, 360).
    pub course_deg: f64,
    /// Heading, compass degrees in [0, 360).
    pub heading_deg: f64,
    /// Surge velocity through the water, m/s.
    pub u_mps: f64,
    /// Sway velocity through the water, m/s.
    pub v_mps: f64,
    /// Propeller speed, rpm.
    pub rpm: f64,
    /// Rudder angle, degrees (positive turns to port).
    pub rudder_deg: f64,
    /// Seconds of the last second with the propeller at its limit.
    pub saturated_s: f64,
}

// Indices of the integrated state vector.
const N: usize = 0;
const E: usize = 1;
const PSI: usize = 2;
const U: usize = 3;
const V: usize = 4;
const R: usize = 5;
const RPM: usize = 6;
const RUD: usize = 7;

/// The integrated state: north, east, ψ, u, v, r, rpm, rudder.
type X = nalgebra::SVector<f64, 8>;

/// Actuator commands held over one sub-step.
#[derive(Debug, Clone, Copy)]
struct Actuation {
    rpm: f64,
    rudder_rad: f64,
}

/// The components of the integrated state that its rates depend on (RK4's
/// stages are built for these alone).
#[derive(Debug, Clone, Copy)]
struct Rated {
    u: f64,
    v: f64,
    r: f64,
    rpm: f64,
    rudder: f64,
}

/// Guidance over a planner step, from the command and the current the
/// vehicle believes (both held over the step): the commanded course over
/// ground as a unit vector (east, north), the commanded ground speed (m/s,
/// ≥ 0), and the feed-forward — the heading through the water that makes
/// good that course (None without water speed: hold the heading) and the rpm
/// for the water speed it needs.
#[derive(Debug, Clone, Copy)]
struct Guidance {
    along: Vec2,
    vc: f64,
    psi_d: Option<f64>,
    n_ff: f64,
}

impl Guidance {
    fn of(model: &Remus100, cmd: Command, believed: Vec2) -> Guidance {
        let chi = math_to_compass(cmd.heading);
        let along = Vec2::new(chi.sin(), chi.cos());
        let vc = cmd.ground_speed.max(0.0);
        // The feed-forward (crab angle, water speed) uses the current the vehicle believes;
        // the speed over ground it measures (water track plus the true current, as a DVL
        // sees it) uses the truth, so the PI loop corrects a wrong belief along the course.
        let w = along * vc - believed;
        let water_speed = w.norm();
        let psi_d = (water_speed > 1e-9).then(|| w.x.atan2(w.y));
        Guidance { along, vc, psi_d, n_ff: model.rpm_for_speed(water_speed) }
    }
}

/// Sub-step lengths covering `dt`: whole sub-steps of `h`, then a last
/// partial one for the remainder (if any).
fn sub_steps(dt: f64, h: f64) -> impl Iterator<Item = f64> {
    let (n_full, rem) = if dt > 0.0 && h > 0.0 && h.is_finite() {
        let n = (dt / h + 1e-9).floor();
        let rem = dt - n * h;
        (n as usize, if rem > 1e-9 * h { rem } else { 0.0 })
    } else if dt > 0.0 {
        (0, dt)
    } else {
        (0, 0.0)
    };
    std::iter::repeat_n(h, n_full).chain((rem > 0.0).then_some(rem))
}

/// Compass angle (clockwise from north) to math angle (counter-clockwise from east).
fn compass_to_math(psi: f64) -> f64 {
    wrap_angle(FRAC_PI_2 - psi)
}

/// Math angle to compass angle in [0, 2π).
fn math_to_compass(a: f64) -> f64 {
    rem_euclid_tau(FRAC_PI_2 - a)
}

/// Turns below this use the Taylor series in [`turned_by`], rad: their
/// remainders, δ⁹/9! and δ¹⁰/10!, are then below 6·10⁻¹⁸.
const SERIES_TURN_RAD: f64 = 0.05;

/// The Taylor coefficients of sin δ / δ − 1 and cos δ − 1 in powers of δ²
/// (−1/3!, 1/5!, −1/7! and −1/2!, 1/4!, −1/6!, 1/8!), each rounded once: the
/// series multiplies by them, where dividing by the factorials' ratios cost
/// 24 divisions a sub-step, each several multiplications' time.
const SIN_SERIES: [f64; 3] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0];
const COS_SERIES: [f64; 4] = [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0];

/// (sin(ψ + δ), cos(ψ + δ)) from (sin ψ, cos ψ): the rotation by δ, whose
/// sine and cosine come from their Taylor series when δ is small (as an RK4
/// stage's turn is) and from libm otherwise.
#[inline]
fn turned_by((s, c): (f64, f64), delta: f64) -> (f64, f64) {
    let (sd, cd) = if delta.abs() <= SERIES_TURN_RAD {
        let d2 = delta * delta;
        let [s1, s2, s3] = SIN_SERIES;
        let [c1, c2, c3, c4] = COS_SERIES;
        let sd = delta + delta * d2 * (s1 + d2 * (s2 + d2 * s3));
        let cd = 1.0 + d2 * (c1 + d2 * (c2 + d2 * (c3 + d2 * c4)));
        (sd, cd)
    } else {
        delta.sin_cos()
    };
    (s * cd + c * sd, c * cd - s * sd)
}

/// The model's constant factors, computed once per planner step (the
/// parameters are public and may change between steps): RK4 multiplies by
/// them instead of dividing at each of its 40 evaluations a step.
#[derive(Debug, Clone, Copy)]
struct Factors {
    mass: f64,
    /// X_prop,ref / n_ref²: X_prop(n) = this·n·|n| ([`Remus100Params::thrust_n`]'s law).
    thrust_per_rpm2: f64,
    /// 1 / (m − X_u̇).
    inv_surge_mass: f64,
    /// The sway–yaw added-mass system [a b; c d]·[v̇; ṙ] = [Y; N] solved once:
    /// v̇ = (d/det)·Y − (b/det)·N, ṙ = (a/det)·N − (c/det)·Y.
    v_per_y: f64,
    v_per_n: f64,
    r_per_n: f64,
    r_per_y: f64,
    /// 1/τ of the actuators' lags (0: no lag, the command is taken at once).
    inv_rpm_tau: f64,
    inv_rudder_tau: f64,
    /// The rudder limit, rad, and the integrators' limits (the limit over the
    /// integral gain; unused when that gain is not positive).
    max_rudder_rad: f64,
    speed_integral_limit: f64,
    heading_integral_limit: f64,
}

impl Factors {
    fn of(p: &Remus100Params) -> Factors {
        let m = p.mass_kg();
        let (a, b, c, d) = (m - p.y_vdot, -p.y_rdot, -p.n_vdot, p.izz_kg_m2 - p.n_rdot);
        let det = a * d - b * c;
        let inv = |tau: f64| if tau > 0.0 { 1.0 / tau } else { 0.0 };
        let max_rudder_rad = p.max_rudder_rad();
        Factors {
            mass: m,
            thrust_per_rpm2: p.prop_ref_thrust_n / (p.prop_ref_rpm * p.prop_ref_rpm),
            inv_surge_mass: 1.0 / (m - p.x_udot),
            v_per_y: d / det,
            v_per_n: b / det,
            r_per_n: a / det,
            r_per_y: c / det,
            inv_rpm_tau: inv(p.rpm_time_constant_s),
            inv_rudder_tau: inv(p.rudder_time_constant_s),
            max_rudder_rad,
            speed_integral_limit: p.max_rpm / p.speed_ki,
            heading_integral_limit: max_rudder_rad / p.heading_ki,
        }
    }
}

impl Remus100 {
    /// A vehicle described by `params`.
    pub fn new(params: Remus100Params) -> Self {
        Self { params }
    }

    /// Steady straight speed through the water at `rpm` (analytic):
    /// X_u|u|·u|u| + X_prop(n) = 0, m/s (negative for reverse rpm).
    pub fn steady_speed(&self, rpm: f64) -> f64 {
        let t = self.params.thrust_n(rpm);
        t.signum() * (t.abs() / -self.params.x_uu).sqrt()
    }

    /// Propeller speed whose steady straight speed through the water is `u`, rpm
    /// (the inverse of [`Remus100::steady_speed`]).
    pub fn rpm_for_speed(&self, u: f64) -> f64 {
        let t = -self.params.x_uu * u * u.abs();
        t.signum() * self.params.prop_ref_rpm * (t.abs() / self.params.prop_ref_thrust_n).sqrt()
    }

    /// Propeller limit, rpm.
    pub fn max_rpm(&self) -> f64 {
        self.params.max_rpm
    }

    /// Body accelerations (u̇, v̇, ṙ) through the water for velocities `u, v, r`
    /// and actuators `rpm`, `rudder_rad`.
    pub fn accelerations(&self, u: f64, v: f64, r: f64, rpm: f64, rudder_rad: f64) -> (f64, f64, f64) {
        self.accelerations_with(&Factors::of(&self.params), u, v, r, rpm, rudder_rad)
    }

    /// [`Self::accelerations`] with the model's constant factors given.
    #[inline(always)]
    fn accelerations_with(&self, k: &Factors, u: f64, v: f64, r: f64, rpm: f64, rudder_rad: f64) -> (f64, f64, f64) {
        let p = &self.params;
        let m = k.mass;
        let x = p.x_uu * u * u.abs() + (p.x_vr + m) * v * r + p.x_rr * r * r + k.thrust_per_rpm2 * rpm * rpm.abs();
        let y = p.y_vv * v * v.abs()
            + p.y_rr * r * r.abs()
            + p.y_uv * u * v
            + (p.y_ur - m) * u * r
            + p.y_uu_delta * u * u * rudder_rad;
        let n = p.n_vv * v * v.abs()
            + p.n_rr * r * r.abs()
            + p.n_uv * u * v
            + p.n_ur * u * r
            + p.n_uu_delta * u * u * rudder_rad;
        (x * k.inv_surge_mass, k.v_per_y * y - k.v_per_n * n, k.r_per_n * n - k.r_per_y * y)
    }

    /// Time derivative of the integrated state, given (sin ψ, cos ψ) of its
    /// heading: the rates of [`X`]'s components, in its order, from the
    /// components the rates depend on (not the position).
    // Inlined into RK4: returned through memory, the state's eight values were
    // stored one by one and loaded two at a time, a store-forwarding stall
    // that cost more than the arithmetic (perf annotate).
    #[inline(always)]
    fn derivative_turned(&self, k: &Factors, x: &Rated, act: Actuation, c: Vec2, (s, co): (f64, f64)) -> [f64; 8] {
        let (u_dot, v_dot, r_dot) = self.accelerations_with(k, x.u, x.v, x.r, x.rpm, x.rudder);
        let lag = |cmd: f64, now: f64, inv_tau: f64| (cmd - now) * inv_tau;
        [
            x.u * co - x.v * s + c.y,
            x.u * s + x.v * co + c.x,
            x.r,
            u_dot,
            v_dot,
            r_dot,
            lag(act.rpm, x.rpm, k.inv_rpm_tau),
            lag(act.rudder_rad, x.rudder, k.inv_rudder_tau),
        ]
    }

    /// One classical RK4 step of length `h` with the actuator commands and the
    /// current `c` held (in a simulation the current is looked up once per
    /// planner step, where it starts: over ts = 1 s the vehicle moves about
    /// 2 m, far below the scale on which any current field varies). Actuators
    /// without a lag take their command at once.
    fn rk4(&self, x: X, act: Actuation, c: Vec2, h: f64) -> X {
        self.rk4_turned(&Factors::of(&self.params), x, act, c, h, x[PSI].sin_cos()).0
    }

    /// [`Self::rk4`] given (sin ψ, cos ψ) of `x`'s heading; returns the new
    /// state and (sin, cos) of its heading.
    ///
    /// Each later stage's heading is ψ turned by a few hundredths of a radian
    /// (h/2·r), and so is the new state's: their sines and cosines come from
    /// rotating (sin ψ, cos ψ) by that angle ([`turned_by`]) rather than from
    /// libm's `sincos`, which took a quarter of a REMUS run's time.
    // Inlined into the step for the same reason as the derivative: its state returned through memory.
    #[inline(always)]
    fn rk4_turned(&self, k: &Factors, x: X, act: Actuation, c: Vec2, h: f64, sc: (f64, f64)) -> (X, (f64, f64)) {
        // An actuator without a lag (1/τ = 0) takes its command at once.
        let rpm = if k.inv_rpm_tau == 0.0 { act.rpm } else { x[RPM] };
        let rudder = if k.inv_rudder_tau == 0.0 { act.rudder_rad } else { x[RUD] };
        let x0 = Rated { u: x[U], v: x[V], r: x[R], rpm, rudder };
        // A stage's state, x + f·k, only where the rates read it (the position
        // and the heading's angle are not read; its sine and cosine are turned).
        let stage = |kk: &[f64; 8], f: f64| Rated {
            u: x0.u + kk[U] * f,
            v: x0.v + kk[V] * f,
            r: x0.r + kk[R] * f,
            rpm: x0.rpm + kk[RPM] * f,
            rudder: x0.rudder + kk[RUD] * f,
        };
        let k1 = self.derivative_turned(k, &x0, act, c, sc);
        let k2 = self.derivative_turned(k, &stage(&k1, 0.5 * h), act, c, turned_by(sc, k1[PSI] * (0.5 * h)));
        let k3 = self.derivative_turned(k, &stage(&k2, 0.5 * h), act, c, turned_by(sc, k2[PSI] * (0.5 * h)));
        let k4 = self.derivative_turned(k, &stage(&k3, h), act, c, turned_by(sc, k3[PSI] * h));
        let start = [x[N], x[E], x[PSI], x0.u, x0.v, x0.r, x0.rpm, x0.rudder];
        let next: [f64; 8] =
            std::array::from_fn(|i| start[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0));
        let turn = (k1[PSI] + k2[PSI] * 2.0 + k3[PSI] * 2.0 + k4[PSI]) * (h / 6.0);
        (X::from(next), turned_by(sc, turn))
    }

    /// Velocity over ground (x = east, y = north) of the integrated state,
    /// given (sin ψ, cos ψ) of its heading.
    fn ground_velocity_turned(&self, x: &X, c: Vec2, (s, co): (f64, f64)) -> Vec2 {
        Vec2::new(x[U] * s + x[V] * co + c.x, x[U] * co - x[V] * s + c.y)
    }

    /// The autopilots for one sub-step of length `h`: returns the actuator
    /// commands and whether the propeller command is at its limit, and updates
    /// the integrators.
    fn autopilot(
        &self,
        k: &Factors,
        st: &mut Remus100State,
        guide: &Guidance,
        cur: Vec2,
        h: f64,
        (s, co): (f64, f64),
    ) -> (Actuation, bool) {
        let p = &self.params;
        let Guidance { along, vc, n_ff, .. } = *guide;
        let psi_d = guide.psi_d.unwrap_or(st.psi_rad);

        // Speed over ground along the commanded course ((s, co): sin and cos of ψ).
        let ground = Vec2::new(st.u * s + st.v * co + cur.x, st.u * co - st.v * s + cur.y);
        let measured = ground.dot(&along);
        let e_speed = vc - measured;
        let d_meas = st.last_speed_along_course.map_or(0.0, |prev| (measured - prev) / h);
        st.last_speed_along_course = Some(measured);
        let n_raw = n_ff + p.speed_kp * e_speed + p.speed_ki * st.speed_integral - p.speed_kd * d_meas;
        let n_max = p.max_rpm;
        let rpm = n_raw.clamp(0.0, n_max);
        // "Saturated": the propeller runs at its limit, whether the
        // feed-forward alone asks for more (the water speed needed exceeds the
        // top speed) or the PI loop does (a head current the feed-forward
        // underestimates): either way the commanded ground speed is out of reach.
        let saturated = n_raw >= n_max;
        // Conditional integration: integrate only when it does not push further into a limit.
        if (n_raw < n_max || e_speed < 0.0) && (n_raw > 0.0 || e_speed > 0.0) {
            st.speed_integral += e_speed * h;
            if p.speed_ki > 0.0 {
                let lim = k.speed_integral_limit;
                st.speed_integral = st.speed_integral.clamp(-lim, lim);
            }
        }

        // Heading: positive rudder turns to port (decreases ψ), hence the signs.
        let e_psi = wrap_angle(psi_d - st.psi_rad);
        let d_max = k.max_rudder_rad;
        let d_raw = -(p.heading_kp * e_psi + p.heading_ki * st.heading_integral) + p.heading_kd * st.r;
        let rudder = d_raw.clamp(-d_max, d_max);
        if (d_raw < d_max || e_psi > 0.0) && (d_raw > -d_max || e_psi < 0.0) {
            st.heading_integral += e_psi * h;
            if p.heading_ki > 0.0 {
                let lim = k.heading_integral_limit;
                st.heading_integral = st.heading_integral.clamp(-lim, lim);
            }
        }
        (Actuation { rpm, rudder_rad: rudder }, saturated)
    }

    fn to_x(st: &Remus100State) -> X {
        X::from([st.north_m, st.east_m, st.psi_rad, st.u, st.v, st.r, st.rpm, st.rudder_rad])
    }

    /// Holds `rpm` and rudder `rudder_deg` from a steady straight run at that
    /// rpm (heading north, at the origin), in still water, integrating with
    /// RK4 at `sub_step_s` for `duration_s`. The actuator limits bound the
    /// autopilots, not this manoeuvre: `rpm` and `rudder_deg` are used as given.
    pub fn turn(&self, rpm: f64, rudder_deg: f64, duration_s: f64, sub_step_s: f64) -> TurnResult {
        self.turn_in_current(rpm, rudder_deg, duration_s, sub_step_s, (0.0, 0.0))
    }

    /// As [`Remus100::turn`], in a uniform current `current_east_north` (m/s).
    pub fn turn_in_current(
        &self,
        rpm: f64,
        rudder_deg: f64,
        duration_s: f64,
        sub_step_s: f64,
        current_east_north: (f64, f64),
    ) -> TurnResult {
        let current = Vec2::new(current_east_north.0, current_east_north.1);
        let act = Actuation { rpm, rudder_rad: rudder_deg.to_radians() };
        // Rudder starts at zero (it lags to the command if it has a time constant).
        let mut x = X::from([0.0, 0.0, 0.0, self.steady_speed(rpm), 0.0, 0.0, rpm, 0.0]);
        let sample = |t: f64, x: &X| TurnSample { t_s: t, north_m: x[N], east_m: x[E], psi_deg: x[PSI].to_degrees() };
        let mut samples = vec![sample(0.0, &x)];
        let mut t = 0.0;
        let mut next_record = TURN_RECORD_EVERY_S;
        for h in sub_steps(duration_s, sub_step_s) {
            x = self.rk4(x, act, current, h);
            t += h;
            if t >= next_record - 1e-6 * sub_step_s.max(1e-9) {
                samples.push(sample(t, &x));
                next_record += TURN_RECORD_EVERY_S;
            }
        }
        let speed = x[U].hypot(x[V]);
        let diameter = if x[R] != 0.0 { 2.0 * speed / x[R].abs() } else { f64::INFINITY };
        // Centre of curvature of the water-relative path, placed in the ground frame.
        let (s, co) = x[PSI].sin_cos();
        let w = Vec2::new(x[U] * s + x[V] * co, x[U] * co - x[V] * s); // east, north
        let omega_math = -x[R];
        let centre = if omega_math != 0.0 {
            Vec2::new(x[E], x[N]) + Vec2::new(-w.y, w.x) / omega_math
        } else {
            Vec2::new(f64::NAN, f64::NAN)
        };
        TurnResult {
            rpm,
            rudder_deg,
            u_mps: x[U],
            v_mps: x[V],
            r_deg_s: x[R].to_degrees(),
            speed_mps: speed,
            turning_diameter_m: diameter,
            centre_east_m: centre.x,
            centre_north_m: centre.y,
            samples,
        }
    }

    /// Closed loop: commanded course over ground `course_deg` (compass) and
    /// speed over ground `ground_speed` (m/s) in a uniform current
    /// `current_east_north` (m/s), from rest at the origin pointing at the
    /// course, for `duration_s`, through [`Remus100::step`] with 1 s steps.
    /// Sampled every second from t = 0.
    pub fn closed_loop(
        &self,
        course_deg: f64,
        ground_speed: f64,
        current_east_north: (f64, f64),
        duration_s: f64,
    ) -> Vec<ClosedLoopSample> {
        let current = UniformCurrent(Vec2::new(current_east_north.0, current_east_north.1));
        let heading = compass_to_math(course_deg.to_radians());
        let cmd = Command { heading, ground_speed };
        let mut st = self.initial_state(Vec2::zeros(), heading);
        let sample = |t: f64, st: &Remus100State| ClosedLoopSample {
            t_s: t,
            north_m: st.north_m,
            east_m: st.east_m,
            ground_speed_mps: st.ground_velocity.norm(),
            course_deg: st.ground_velocity.x.atan2(st.ground_velocity.y).to_degrees().rem_euclid(360.0),
            heading_deg: st.psi_rad.to_degrees().rem_euclid(360.0),
            u_mps: st.u,
            v_mps: st.v,
            rpm: st.rpm,
            rudder_deg: st.rudder_rad.to_degrees(),
            saturated_s: st.saturated_s,
        };
        let mut out = vec![sample(0.0, &st)];
        let mut t = 0.0;
        while t < duration_s - 1e-9 {
            let dt = (duration_s - t).min(1.0);
            self.step(&mut st, cmd, &current, t, dt);
            t += dt;
            out.push(sample(t, &st));
        }
        out
    }
}

impl Remus100 {
    /// At rest in the water (u = v = r = 0, propeller stopped, rudder amidships)
    /// at `position`, pointing at the math angle `heading`.
    pub fn initial_state(&self, position: Vec2, heading: f64) -> Remus100State {
        Remus100State {
            north_m: position.y,
            east_m: position.x,
            psi_rad: math_to_compass(heading),
            u: 0.0,
            v: 0.0,
            r: 0.0,
            rpm: 0.0,
            rudder_rad: 0.0,
            speed_integral: 0.0,
            heading_integral: 0.0,
            last_speed_along_course: None,
            ground_velocity: Vec2::zeros(),
            saturated_s: 0.0,
            diverged: None,
        }
    }

    /// Runs the autopilots and RK4 at `params.sub_step_s` over `dt` (whole
    /// sub-steps, then a partial one for the remainder); the current is looked
    /// up once, where the step starts.
    pub fn step(&self, st: &mut Remus100State, command: Command, current: &dyn CurrentField, t: f64, dt: f64) {
        self.step_believing(st, command, current, current, t, dt);
    }

    /// As [`Remus100::step`], the autopilot's feed-forward computed from the
    /// `believed` current (the planners' belief) while the vehicle moves in
    /// `current` (the truth) and measures its ground speed in it.
    pub fn step_believing(
        &self,
        st: &mut Remus100State,
        command: Command,
        current: &dyn CurrentField,
        believed: &dyn CurrentField,
        t: f64,
        dt: f64,
    ) {
        // The same field twice (no belief): one lookup serves both.
        let same = std::ptr::addr_eq(current as *const dyn CurrentField, believed as *const dyn CurrentField);
        st.saturated_s = 0.0;
        if st.diverged.is_some() {
            return;
        }
        let mut tk = t;
        // The current is looked up once per planner step, where the step starts, and held
        // over its sub-steps: over ts = 1 s the vehicle moves about 2 m, against the
        // kilometres over which any current field varies. So the command, the current and
        // the feed-forward they give are computed once, not at every sub-step.
        let at = Vec2::new(st.east_m, st.north_m);
        let c = current.velocity(at, t);
        let c_believed = if same { c } else { believed.velocity(at, t) };
        let guide = Guidance::of(self, command, c_believed);
        let mut last = None;
        // sin and cos of the heading, shared by the autopilot and RK4's first stage: from
        // libm once per planner step, then carried through the sub-steps' turns.
        let mut turned = st.psi_rad.sin_cos();
        let top_speed = self.steady_speed(self.params.max_rpm);
        let factors = Factors::of(&self.params);
        for h in sub_steps(dt, self.params.sub_step_s) {
            let (act, saturated) = self.autopilot(&factors, st, &guide, c, h, turned);
            let (x, next) = self.rk4_turned(&factors, Self::to_x(st), act, c, h, turned);
            tk += h;
            if let Some(why) = self.unsound(&x, top_speed) {
                // Keep the last sound state: no NaN leaves the vehicle.
                st.diverged = Some(format!("at t = {tk:.2} s {why}"));
                if let Some((x, c, sc)) = last {
                    st.ground_velocity = self.ground_velocity_turned(&x, c, sc);
                }
                return;
            }
            turned = next;
            st.north_m = x[N];
            st.east_m = x[E];
            st.psi_rad = rem_euclid_tau(x[PSI]);
            st.u = x[U];
            st.v = x[V];
            st.r = x[R];
            st.rpm = x[RPM];
            st.rudder_rad = x[RUD];
            // The ground velocity is read after the step only, at the end.
            last = Some((x, c, turned));
            if saturated {
                st.saturated_s += h;
            }
        }
        if let Some((x, c, sc)) = last {
            st.ground_velocity = self.ground_velocity_turned(&x, c, sc);
        }
    }

    /// Why the integrated state `x` cannot be a motion of this vehicle (None
    /// when it can): a non-finite value, a speed through the water above
    /// [`DIVERGED_SPEED_FACTOR`] × top speed, or a yaw rate above
    /// [`DIVERGED_YAW_RATE_RAD_S`]. Either is RK4 blowing up, not physics.
    /// `top` is the top speed through the water, [`Remus100::steady_speed`] at the rpm limit.
    fn unsound(&self, x: &X, top: f64) -> Option<String> {
        if x.iter().any(|v| !v.is_finite()) {
            return Some("the state became non-finite (NaN or infinite)".to_string());
        }
        let limit = DIVERGED_SPEED_FACTOR * top;
        // Squares first: the root only for the message.
        if x[U] * x[U] + x[V] * x[V] > limit * limit {
            let speed = x[U].hypot(x[V]);
            return Some(format!(
                "the speed through the water reached {speed:.3e} m/s, over {DIVERGED_SPEED_FACTOR} x the top speed of {top:.2} m/s"
            ));
        }
        if x[R].abs() > DIVERGED_YAW_RATE_RAD_S {
            return Some(format!(
                "the yaw rate reached {:.3e} deg/s, over {:.0} deg/s",
                x[R].to_degrees(),
                DIVERGED_YAW_RATE_RAD_S.to_degrees()
            ));
        }
        None
    }

    /// Largest RK4 sub-step for which the closed loop (dynamics plus
    /// autopilots) is stable, s: RK4's real-axis stability limit
    /// [`RK4_STABILITY_LIMIT`] over the fastest rate of the model linearised
    /// about a straight run at top speed (with the autopilot gains and any
    /// actuator lags). For the REMUS 100 table the fastest mode is the
    /// sway-yaw mode damped by the heading loop's derivative term, about
    /// 12.6 s⁻¹, giving 0.221 s.
    pub fn max_stable_sub_step_s(&self) -> f64 {
        let rate = self.fastest_rate();
        if rate.is_finite() && rate > 0.0 { RK4_STABILITY_LIMIT / rate } else { 0.0 }
    }

    /// Largest |λ| of the Jacobian of the linearised closed loop, s⁻¹.
    fn fastest_rate(&self) -> f64 {
        let p = &self.params;
        let n0 = p.max_rpm;
        let u0 = self.steady_speed(n0);
        // Closed-loop field of (u, v, r, ψ) about a straight run north at u0,
        // with the proportional and derivative paths of the autopilots (the
        // integrators are slow and do not set the sub-step).
        let f = |z: nalgebra::Vector4<f64>| {
            let rpm = self.rpm_for_speed(u0) + p.speed_kp * (u0 - z[0]);
            let rudder = p.heading_kp * z[3] + p.heading_kd * z[2];
            let (du, dv, dr) = self.accelerations(z[0], z[1], z[2], rpm, rudder);
            nalgebra::Vector4::new(du, dv, dr, z[2])
        };
        let z0 = nalgebra::Vector4::new(u0, 0.0, 0.0, 0.0);
        let eps = 1e-6;
        let mut jac = nalgebra::Matrix4::<f64>::zeros();
        for k in 0..4 {
            let mut dz = nalgebra::Vector4::zeros();
            dz[k] = eps;
            jac.set_column(k, &((f(z0 + dz) - f(z0 - dz)) / (2.0 * eps)));
        }
        let mut rate = jac.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max);
        for tau in [p.rpm_time_constant_s, p.rudder_time_constant_s] {
            if tau > 0.0 {
                rate = rate.max(1.0 / tau);
            }
        }
        rate
    }

    /// Position (east, north), metres.
    pub fn position(&self, st: &Remus100State) -> Vec2 {
        Vec2::new(st.east_m, st.north_m)
    }

    /// Course over ground of the last sub-step's ground velocity when moving
    /// (faster than 1e-6 m/s), else the body heading; both as math angles
    /// (radians counter-clockwise from east).
    pub fn heading(&self, st: &Remus100State) -> f64 {
        let g = st.ground_velocity;
        if g.norm() > 1e-6 { g.y.atan2(g.x) } else { compass_to_math(st.psi_rad) }
    }

    /// Actuators and body velocities of `st`.
    pub fn telemetry(&self, st: &Remus100State) -> Option<Telemetry> {
        Some(Telemetry {
            rpm: st.rpm,
            rudder_deg: st.rudder_rad.to_degrees(),
            u_mps: st.u,
            v_mps: st.v,
            r_deg_s: st.r.to_degrees(),
            saturated_s: st.saturated_s,
        })
    }
}

/// The model's name in scenarios.
pub const NAME: &str = "remus100";

impl VehicleModel for Remus100 {
    fn name(&self) -> &str {
        NAME
    }

    fn label(&self) -> &str {
        "REMUS 100"
    }

    /// The sub-step must keep RK4 stable ([`Remus100::max_stable_sub_step_s`])
    /// and the commanded ground speed must be within the top speed through
    /// the water (in still water it could not be reached at all).
    fn validate(&self, init: &VehicleInit) -> crate::checks::Check {
        let limit = self.max_stable_sub_step_s();
        let h = init.sub_step_s;
        crate::checks::positive("vehicles.sub_step_s", h)?;
        if h > limit {
            return Err(FieldError::new(
                "vehicles.sub_step_s",
                format!(
                    "{h} s exceeds the RK4 stability limit of this model, {limit:.3} s (2.785 / the fastest closed-loop rate, {:.2} 1/s): the integration would diverge",
                    RK4_STABILITY_LIMIT / limit.max(f64::MIN_POSITIVE)
                ),
                format!("give sub_step_s in (0, {:.3}] s (default 0.1 s)", (limit * 1000.0).floor() / 1000.0),
            ));
        }
        let top = self.steady_speed(self.params.max_rpm);
        if !(init.speed.is_finite() && init.speed > 0.0 && init.speed <= top) {
            return Err(FieldError::new(
                "vehicles.speed_mps",
                format!(
                    "{} m/s is out of reach: the REMUS 100's top speed through the water is {top:.2} m/s",
                    init.speed
                ),
                format!("give a speed over ground in (0, {:.2}] m/s (the paper: 2.0)", (top * 100.0).floor() / 100.0),
            ));
        }
        Ok(())
    }

    fn build(&self, init: &VehicleInit) -> Box<dyn Vehicle> {
        // The turn rate comes from the dynamics; max_turn_rate_deg_s does not apply.
        let dynamics = Remus100::new(Remus100Params { sub_step_s: init.sub_step_s, ..self.params.clone() });
        let state = dynamics.initial_state(init.position, init.heading);
        Box::new(Remus100Vehicle { dynamics, state })
    }
}

/// One simulated REMUS 100: the dynamics and the state they advance.
#[derive(Debug, Clone)]
pub struct Remus100Vehicle {
    /// Coefficients, limits, gains and sub-step.
    pub dynamics: Remus100,
    /// Body velocities, pose, actuators and autopilot memory.
    pub state: Remus100State,
}

impl Vehicle for Remus100Vehicle {
    fn step(&mut self, command: Command, current: &dyn CurrentField, t: f64, dt: f64) {
        self.dynamics.step(&mut self.state, command, current, t, dt);
    }

    fn step_believing(
        &mut self,
        command: Command,
        current: &dyn CurrentField,
        believed: &dyn CurrentField,
        t: f64,
        dt: f64,
    ) {
        self.dynamics.step_believing(&mut self.state, command, current, believed, t, dt);
    }

    fn position(&self) -> Vec2 {
        self.dynamics.position(&self.state)
    }

    fn heading(&self) -> f64 {
        self.dynamics.heading(&self.state)
    }

    fn telemetry(&self) -> Option<Telemetry> {
        self.dynamics.telemetry(&self.state)
    }

    fn diverged(&self) -> Option<FieldError> {
        let why = self.state.diverged.as_ref()?;
        let limit = self.dynamics.max_stable_sub_step_s();
        Some(FieldError::new(
            "vehicles.sub_step_s",
            format!("the REMUS 100 integration diverged {why} (sub-step {} s)", self.dynamics.params.sub_step_s),
            format!("give a smaller sub_step_s, at most {:.3} s (default 0.1 s)", (limit * 1000.0).floor() / 1000.0),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::currents::NoCurrent;
    use std::f64::consts::TAU;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Integrates a straight run from rest at `rpm` for `duration_s` (no rudder).
    fn straight_from_rest(v: &Remus100, rpm: f64, duration_s: f64) -> X {
        let act = Actuation { rpm, rudder_rad: 0.0 };
        let mut x = X::zeros();
        for h in sub_steps(duration_s, v.params.sub_step_s) {
            x = v.rk4(x, act, Vec2::zeros(), h);
        }
        x
    }

    #[test]
    fn steady_straight_speed_by_integration() {
        let v = Remus100::default();
        let k = (3.86f64 / 1.62).sqrt() / 1500.0;
        assert!((k - 1.029069e-3).abs() < 1e-8);
        for rpm in [500.0, 1000.0, 1500.0, 2000.0, 2500.0] {
            let x = straight_from_rest(&v, rpm, 600.0);
            assert!(rel(x[U], k * rpm) < 0.005, "rpm {rpm}: u {}", x[U]);
            assert!(rel(x[U], v.steady_speed(rpm)) < 1e-6, "rpm {rpm}: u {}", x[U]);
            assert!(x[V].abs() < 1e-12 && x[R].abs() < 1e-12);
        }
        let x = straight_from_rest(&v, 1500.0, 600.0);
        assert!((x[U] - 1.5436).abs() < 1e-4, "{}", x[U]);
        assert!(rel(v.rpm_for_speed(v.steady_speed(1234.0)), 1234.0) < 1e-12);
        assert!((v.steady_speed(v.max_rpm()) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn ten_degree_turn_matches_prestero_model() {
        let v = Remus100::default();
        let t = v.turn(1500.0, 10.0, 300.0, 0.05);
        assert!(rel(t.u_mps, 1.3251) < 0.005, "u {}", t.u_mps);
        assert!(rel(t.v_mps, 0.0721) < 0.005, "v {}", t.v_mps);
        assert!(rel(t.r_deg_s, -11.322) < 0.005, "r {}", t.r_deg_s);
        assert!(rel(t.turning_diameter_m, 13.43) < 0.005, "D {}", t.turning_diameter_m);
        // Port turn: heading decreases, track goes west of the start line.
        assert!(t.samples[5].psi_deg < 0.0 && t.samples[5].east_m < 0.0);
        for rpm in [1000.0, 2000.0] {
            let o = v.turn(rpm, 10.0, 300.0, 0.05);
            assert!(rel(o.turning_diameter_m, t.turning_diameter_m) < 0.005, "rpm {rpm}: {}", o.turning_diameter_m);
        }
        assert_eq!(t.samples.len(), 301);
        assert!((t.samples[300].t_s - 300.0).abs() < 1e-9);
    }

    #[test]
    fn uniform_current_only_drifts_the_turn() {
        let v = Remus100::default();
        let still = v.turn(1500.0, 10.0, 200.0, 0.05);
        let cur = (0.3 * 0.6, 0.3 * 0.8);
        let a = v.turn_in_current(1500.0, 10.0, 200.0, 0.05, cur);
        let b = v.turn_in_current(1500.0, 10.0, 260.0, 0.05, cur);
        assert!((a.u_mps - still.u_mps).abs() < 1e-12);
        assert!((a.v_mps - still.v_mps).abs() < 1e-12);
        assert!((a.r_deg_s - still.r_deg_s).abs() < 1e-12);
        // The centre of the circle drifts at the current.
        let drift = ((b.centre_east_m - a.centre_east_m) / 60.0, (b.centre_north_m - a.centre_north_m) / 60.0);
        assert!((drift.0 - cur.0).abs() < 1e-6 && (drift.1 - cur.1).abs() < 1e-6, "{drift:?}");
        assert!((a.centre_east_m - still.centre_east_m - cur.0 * 200.0).abs() < 1e-6);
        assert!((a.centre_north_m - still.centre_north_m - cur.1 * 200.0).abs() < 1e-6);
    }

    #[test]
    fn coarse_sub_step_reproduces_full_rudder_turn() {
        let v = Remus100::default();
        let fine = v.turn(v.max_rpm(), 13.6, 200.0, 0.05);
        let coarse = v.turn(v.max_rpm(), 13.6, 200.0, 0.2);
        assert!(coarse.r_deg_s.is_finite() && coarse.u_mps.is_finite());
        assert!(rel(coarse.r_deg_s, fine.r_deg_s) < 0.01, "{} vs {}", coarse.r_deg_s, fine.r_deg_s);
        assert!(rel(coarse.turning_diameter_m, fine.turning_diameter_m) < 0.01);
        assert!(fine.r_deg_s < 0.0);
    }

    fn check_closed_loop(current: (f64, f64), course_deg: f64) {
        let v = Remus100::default();
        let out = v.closed_loop(course_deg, 2.0, current, 400.0);
        let last = out.last().unwrap();
        assert!(rel(last.ground_speed_mps, 2.0) < 0.01, "{current:?}: {last:?}");
        let course_err = wrap_angle((last.course_deg - course_deg).to_radians()).to_degrees();
        assert!(course_err.abs() < 1.0, "{current:?}: {last:?}");
        let chi = course_deg.to_radians();
        let w = Vec2::new(2.0 * chi.sin() - current.0, 2.0 * chi.cos() - current.1);
        let need = v.rpm_for_speed(w.norm());
        assert!(rel(last.rpm, need) < 0.01, "{current:?}: rpm {} vs {need}", last.rpm);
        assert_eq!(last.saturated_s, 0.0);
    }

    #[test]
    fn closed_loop_following_head_and_cross_current() {
        // Course 090 (east): following, head, and cross (from the south) currents.
        check_closed_loop((0.3, 0.0), 90.0);
        check_closed_loop((-0.3, 0.0), 90.0);
        check_closed_loop((0.0, 0.3), 90.0);
        check_closed_loop((0.0, -0.3), 30.0);
    }

    #[test]
    fn unreachable_speed_saturates_and_is_reported() {
        let v = Remus100::default();
        let out = v.closed_loop(0.0, 2.0, (0.0, -0.8), 200.0);
        let last = out.last().unwrap();
        assert!((last.rpm - v.max_rpm()).abs() < 1e-9);
        assert!((last.saturated_s - 1.0).abs() < 1e-9);
        assert!((last.ground_speed_mps - (2.5 - 0.8)).abs() < 0.02, "{last:?}");
    }

    /// A track with 90° course changes, in a cross current, through the trait.
    fn track(sub_step_s: f64) -> Vec<Vec2> {
        let v = Remus100::new(Remus100Params { sub_step_s, ..Default::default() });
        let current = UniformCurrent(Vec2::new(0.1, -0.2));
        let mut st = v.initial_state(Vec2::zeros(), 0.0);
        let mut out = Vec::new();
        for k in 0..240 {
            let heading = match k / 60 {
                0 => 0.0,
                1 => FRAC_PI_2,
                2 => std::f64::consts::PI,
                _ => -FRAC_PI_2,
            };
            v.step(&mut st, Command { heading, ground_speed: 2.0 }, &current, k as f64, 1.0);
            out.push(v.position(&st));
        }
        out
    }

    #[test]
    fn sub_step_halving_keeps_the_closed_loop_track() {
        let a = track(0.05);
        let b = track(0.025);
        let dist: f64 = a.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let worst = a.iter().zip(&b).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
        assert!(worst / dist < 1e-3, "worst {worst} m over {dist} m");
    }

    #[test]
    fn trait_step_keeps_speed_and_turns() {
        let v = Remus100::default();
        let mut st = v.initial_state(Vec2::new(10.0, -5.0), 0.0);
        assert!(v.heading(&st).abs() < 1e-12);
        let east = Command { heading: 0.0, ground_speed: 2.0 };
        for k in 0..90 {
            v.step(&mut st, east, &NoCurrent, k as f64, 1.0);
        }
        let p = v.position(&st);
        assert!(p.x > 150.0 && (p.y + 5.0).abs() < 1.0, "{p:?}");
        assert!(v.heading(&st).abs() < 1e-3);
        assert!(rel(st.ground_velocity.norm(), 2.0) < 0.01);
        let tel = v.telemetry(&st).unwrap();
        assert!(rel(tel.u_mps, 2.0) < 0.01 && tel.saturated_s == 0.0);
        assert!(rel(tel.rpm, v.rpm_for_speed(2.0)) < 0.01);
        // Turn to north (math π/2): a port turn, r negative, then moving +y.
        let north = Command { heading: FRAC_PI_2, ground_speed: 2.0 };
        v.step(&mut st, north, &NoCurrent, 90.0, 1.0);
        let tel = v.telemetry(&st).unwrap();
        assert!(tel.rudder_deg > 0.0 && tel.r_deg_s < 0.0, "{tel:?}");
        for k in 91..180 {
            v.step(&mut st, north, &NoCurrent, k as f64, 1.0);
        }
        let q = v.position(&st);
        assert!(q.y > p.y + 150.0, "{q:?}");
        assert!((v.heading(&st) - FRAC_PI_2).abs() < 1e-3);
        assert!(rel(st.ground_velocity.norm(), 2.0) < 0.01);
        assert!(st.psi_rad.abs() < 1e-3 || (st.psi_rad - TAU).abs() < 1e-3);
        // A partial step integrates exactly dt.
        let before = v.position(&st);
        v.step(&mut st, north, &NoCurrent, 180.0, 0.33);
        assert!(((v.position(&st) - before).norm() - 0.66).abs() < 0.01);
    }

    #[test]
    fn a_small_turn_rotates_sine_and_cosine_as_libm_does() {
        for psi in [0.0, 0.3, 1.2, 2.9, -2.0, 5.5] {
            for delta in [0.0, 1e-9, -3e-4, 0.01, -0.03, 0.05, -0.0501, 0.2, -1.5] {
                let (s, c) = turned_by(f64::sin_cos(psi), delta);
                let (s_ref, c_ref) = (psi + delta).sin_cos();
                assert!((s - s_ref).abs() < 1e-15 && (c - c_ref).abs() < 1e-15, "{psi} + {delta}");
            }
        }
    }

    #[test]
    fn sub_steps_cover_dt() {
        let s: Vec<f64> = sub_steps(1.0, 0.05).collect();
        assert_eq!(s.len(), 20);
        let s: Vec<f64> = sub_steps(1.03, 0.05).collect();
        assert_eq!(s.len(), 21);
        assert!((s.iter().sum::<f64>() - 1.03).abs() < 1e-12);
    }

    #[test]
    fn params_round_trip_and_validate() {
        let p = Remus100Params::default();
        assert!(p.validate("vehicle").is_empty());
        let json = serde_json::to_string(&p).unwrap();
        let q: Remus100Params = serde_json::from_str(&json).unwrap();
        assert_eq!(p, q);
        let partial: Remus100Params = serde_json::from_str(r#"{"sub_step_s": 0.1}"#).unwrap();
        assert_eq!(partial.sub_step_s, 0.1);
        assert_eq!(partial.x_uu, p.x_uu);
        let bad = Remus100Params { sub_step_s: 0.0, ..p };
        assert_eq!(bad.validate("v").len(), 1);
    }

    #[test]
    fn closed_loop_stable_from_1_to_2_5_mps_with_turns() {
        let v = Remus100::default();
        for speed in [1.0, 1.5, 2.0, 2.45] {
            let mut st = v.initial_state(Vec2::zeros(), 0.0);
            let mut worst_after_settling: f64 = 0.0;
            for k in 0..480 {
                let heading = [0.0, FRAC_PI_2, -2.5, 0.7][k / 120];
                v.step(&mut st, Command { heading, ground_speed: speed }, &NoCurrent, k as f64, 1.0);
                if k % 120 >= 80 {
                    let course_err = wrap_angle(v.heading(&st) - heading).abs();
                    let speed_err = (st.ground_velocity.norm() - speed).abs() / speed;
                    worst_after_settling = worst_after_settling.max(course_err.to_degrees()).max(speed_err * 100.0);
                }
            }
            assert!(worst_after_settling < 0.5, "speed {speed}: {worst_after_settling}");
        }
    }

    #[test]
    fn stability_limit_is_derived_and_the_limit_itself_is_stable() {
        let v = Remus100::default();
        let limit = v.max_stable_sub_step_s();
        // The fastest closed-loop rate is the heading-damped sway-yaw mode, ≈ 13 s⁻¹.
        assert!((0.18..0.27).contains(&limit), "limit {limit}");
        // At the limit itself: turns in a cross current, a saturating head
        // current and a full-rudder turn at top speed all stay finite and sound.
        let at = Remus100::new(Remus100Params { sub_step_s: limit, ..Default::default() });
        let mut st = at.initial_state(Vec2::zeros(), 0.0);
        let current = UniformCurrent(Vec2::new(0.1, -0.2));
        for k in 0..480 {
            let heading = [0.0, FRAC_PI_2, -2.5, 0.7][k / 120];
            at.step(&mut st, Command { heading, ground_speed: 2.0 }, &current, k as f64, 1.0);
        }
        assert!(st.diverged.is_none(), "{:?}", st.diverged);
        assert!(st.u.is_finite() && (st.ground_velocity.norm() - 2.0).abs() < 0.05, "{st:?}");
        let head = at.closed_loop(90.0, 2.0, (-1.0, 0.0), 600.0);
        assert!(head.iter().all(|s| s.u_mps.is_finite() && s.u_mps < 2.6), "{:?}", head.last());
        let turn = at.turn(at.max_rpm(), 13.6, 200.0, limit);
        assert!(turn.r_deg_s.is_finite() && turn.u_mps.is_finite() && turn.u_mps < 2.6);
        // Well past it the integration blows up, and is caught, not propagated.
        let past = Remus100::new(Remus100Params { sub_step_s: 0.5, ..Default::default() });
        let mut st = past.initial_state(Vec2::zeros(), 0.0);
        for k in 0..600 {
            let heading = if k < 300 { 0.0 } else { FRAC_PI_2 };
            past.step(&mut st, Command { heading, ground_speed: 2.0 }, &NoCurrent, k as f64, 1.0);
        }
        let why = st.diverged.as_ref().expect("a 0.5 s sub-step diverges");
        assert!(why.contains("t = "), "{why}");
        assert!([st.north_m, st.east_m, st.u, st.v, st.r].iter().all(|x| x.is_finite()), "{st:?}");
    }

    #[test]
    fn saturated_time_counts_the_propeller_at_its_limit() {
        let v = Remus100::default();
        // 2 m/s over ground against a 1 m/s head current needs 3 m/s through
        // the water, over the 2.5 m/s top speed: saturated almost throughout.
        let head = v.closed_loop(90.0, 2.0, (-1.0, 0.0), 1500.0);
        let saturated: f64 = head.iter().map(|s| s.saturated_s).sum();
        assert!(saturated > 1400.0, "saturated {saturated} s of 1500 s");
        // 0.3 m/s of head current needs 2.3 m/s: never at the limit once settled.
        let easy = v.closed_loop(90.0, 2.0, (-0.3, 0.0), 1500.0);
        let late: f64 = easy.iter().filter(|s| s.t_s > 300.0).map(|s| s.saturated_s).sum();
        assert!(late < 1e-9, "saturated {late} s");
    }

    /// Prints the figures of the acceptance items (`cargo test -p silentrun remus100 -- --ignored --nocapture`).
    #[test]
    #[ignore]
    fn print_acceptance_figures() {
        let v = Remus100::default();
        println!("max_rpm {:.6}", v.max_rpm());
        for rpm in [500.0, 1000.0, 1500.0, 2000.0, 2500.0] {
            let x = straight_from_rest(&v, rpm, 600.0);
            println!("straight rpm {rpm}: u {:.6} law {:.6}", x[U], 1.029069e-3 * rpm);
        }
        for rpm in [1000.0, 1500.0, 2000.0] {
            let t = v.turn(rpm, 10.0, 300.0, 0.05);
            println!(
                "turn10 rpm {rpm}: u {:.6} v {:.6} r {:.6} D {:.6}",
                t.u_mps, t.v_mps, t.r_deg_s, t.turning_diameter_m
            );
        }
        let still = v.turn(1500.0, 10.0, 200.0, 0.05);
        let a = v.turn_in_current(1500.0, 10.0, 200.0, 0.05, (0.18, 0.24));
        let b = v.turn_in_current(1500.0, 10.0, 260.0, 0.05, (0.18, 0.24));
        println!(
            "current turn: du {:e} dv {:e} dr {:e} drift ({:.9},{:.9})",
            a.u_mps - still.u_mps,
            a.v_mps - still.v_mps,
            a.r_deg_s - still.r_deg_s,
            (b.centre_east_m - a.centre_east_m) / 60.0,
            (b.centre_north_m - a.centre_north_m) / 60.0
        );
        for h in [0.025, 0.05, 0.1, 0.2, 0.25] {
            let t = v.turn(v.max_rpm(), 13.6, 200.0, h);
            println!(
                "full rudder h {h}: u {:.6} v {:.6} r {:.6} D {:.6}",
                t.u_mps, t.v_mps, t.r_deg_s, t.turning_diameter_m
            );
        }
        for (cur, course) in [((0.3, 0.0), 90.0), ((-0.3, 0.0), 90.0), ((0.0, 0.3), 90.0), ((0.0, -0.3), 30.0)] {
            let out = v.closed_loop(course, 2.0, cur, 400.0);
            let l = out.last().unwrap();
            let chi: f64 = f64::to_radians(course);
            let w = Vec2::new(2.0 * chi.sin() - cur.0, 2.0 * chi.cos() - cur.1);
            let settle = out.iter().rposition(|s| (s.ground_speed_mps - 2.0).abs() > 0.02).map_or(0, |i| i + 1);
            println!(
                "closed {cur:?} course {course}: V {:.6} course {:.6} heading {:.4} rpm {:.4} need {:.4} settle(1%) {} s",
                l.ground_speed_mps,
                l.course_deg,
                l.heading_deg,
                l.rpm,
                v.rpm_for_speed(w.norm()),
                settle
            );
        }
        let a = track(0.05);
        let b = track(0.025);
        let dist: f64 = a.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let worst = a.iter().zip(&b).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
        for speed in [1.0, 2.0, 2.45] {
            let mut st = v.initial_state(Vec2::zeros(), 0.0);
            let (mut overshoot, mut settle, mut sat): (f64, usize, f64) = (0.0, 0, 0.0);
            for k in 0..300 {
                let heading = if k < 150 { 0.0 } else { FRAC_PI_2 };
                v.step(&mut st, Command { heading, ground_speed: speed }, &NoCurrent, k as f64, 1.0);
                if k >= 150 {
                    sat += st.saturated_s;
                    let err = wrap_angle(v.heading(&st) - FRAC_PI_2).to_degrees();
                    overshoot = overshoot.max(err);
                    if err.abs() > 1.0 {
                        settle = k + 1 - 150;
                    }
                }
            }
            println!(
                "90 deg turn at {speed} m/s: course overshoot {overshoot:.3} deg, within 1 deg after {settle} s, saturated {sat:.2} s"
            );
        }
        println!("track: worst {worst:.6} m over {dist:.3} m = {:e}", worst / dist);
    }
}
