//! The sensors' settings as written in a scenario (`[[sensors.list]]`,
//! `[detection]`): the paper's model E = K/d^α (d in km) + N(0, σ²) on a
//! known path, and the network's detection rule.

use super::{PowerLawSensor, Sensor, SensorTrajectory};
use crate::checks::{Check, finite, non_negative, point, positive};
use crate::error::FieldError;
use crate::geometry::Vec2;
use crate::units::km_point as km;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Detection threshold θ and the exposure metric's cap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DetectionSpec {
    /// θ: a vehicle is detected when its noisy E_tot ≥ θ.
    #[serde(default = "one")]
    pub threshold: f64,
    /// E_tot is capped at this value in the exposure metric (`inf`: no cap).
    #[serde(default = "default_cap")]
    pub exposure_cap: f64,
    /// Absolute error allowed in E_tot (energy units) and in ∇E_tot (energy
    /// units per km) as the simulator sums them: with a value > 0, networks
    /// of 2048 fused sensors or more put them on a cell list and leave out
    /// far cells within an a-priori bound of this size. 0 (the default): every
    /// sensor summed (left out of written scenarios when 0, so outputs do not change).
    #[serde(default, skip_serializing_if = "is_exact")]
    pub energy_tolerance: f64,
}

/// Whether a tolerance is the default, exact 0 (not written out).
fn is_exact(tolerance: &f64) -> bool {
    *tolerance == 0.0
}

impl Default for DetectionSpec {
    fn default() -> Self {
        Self { threshold: 1.0, exposure_cap: default_cap(), energy_tolerance: 0.0 }
    }
}

impl DetectionSpec {
    /// Checks θ, the cap and the tolerance (`detection.*`).
    pub fn validate(&self) -> Check {
        positive("detection.threshold", self.threshold)?;
        non_negative("detection.energy_tolerance", self.energy_tolerance).map_err(|mut e| {
            e.fix = "give the absolute error allowed in E_tot (energy units), e.g. 1e-3 × detection.threshold, \
                     or 0 to sum every sensor exactly"
                .into();
            e
        })?;
        if self.exposure_cap.is_nan() || self.exposure_cap <= 0.0 {
            return Err(FieldError::new(
                "detection.exposure_cap",
                format!("{} is not a positive cap", self.exposure_cap),
                "give a value > 0, or inf for no cap",
            ));
        }
        Ok(())
    }
}

/// Checks a sensor's K and α (fields `{f}.k`, `{f}.alpha`) against their
/// physical ranges ([`crate::limits::MAX_SENSOR_K`], [`crate::limits::MAX_SENSOR_ALPHA`]).
pub(crate) fn check_constants(f: &str, k: f64, alpha: f64) -> Check {
    use crate::limits::{MAX_SENSOR_ALPHA, MAX_SENSOR_K};
    positive(&format!("{f}.k"), k)?;
    positive(&format!("{f}.alpha"), alpha)?;
    if k > MAX_SENSOR_K {
        return Err(FieldError::new(
            format!("{f}.k"),
            format!("{k} is above {MAX_SENSOR_K:e} energy·km^α"),
            "give K in (0, 1e12] (the default scenario's sensors use K = 1500)",
        ));
    }
    if alpha > MAX_SENSOR_ALPHA {
        return Err(FieldError::new(
            format!("{f}.alpha"),
            format!("{alpha} is above {MAX_SENSOR_ALPHA}: no medium attenuates that steeply"),
            "give α in (0, 8] (free space 2, the paper's 2 and 4)",
        ));
    }
    Ok(())
}

/// One sensor: the paper's model E = K/d^α (d in km) + N(0, σ²).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// K (energy units · km^α).
    #[serde(default = "default_k")]
    pub k: f64,
    /// α.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// σ of the sensor's AWGN (energy units).
    #[serde(default = "default_noise")]
    pub noise_sigma: f64,
    /// The sensor's trajectory.
    pub path: SensorPathSpec,
}

/// A sensor trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SensorPathSpec {
    /// Fixed at a point.
    Fixed {
        /// Position, km.
        #[serde(deserialize_with = "crate::checks::pair::one")]
        at_km: [f64; 2],
    },
    /// Straight line at constant velocity through `from_km` at `t_ref_s`.
    Linear {
        /// Position at `t_ref_s`, km.
        #[serde(deserialize_with = "crate::checks::pair::one")]
        from_km: [f64; 2],
        /// Velocity, m/s (east, north).
        #[serde(deserialize_with = "crate::checks::pair::one")]
        velocity_mps: [f64; 2],
        /// Reference time, s.
        #[serde(default)]
        t_ref_s: f64,
    },
    /// Piecewise-linear through timed waypoints (held before the first and after the last).
    Waypoints {
        /// Waypoints in increasing time.
        points: Vec<WaypointSpec>,
    },
}

/// A timed waypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// Time, s.
    pub t_s: f64,
    /// Position, km.
    #[serde(deserialize_with = "crate::checks::pair::one")]
    pub at_km: [f64; 2],
}

impl SensorSpec {
    /// The runtime sensor (SI units).
    pub fn to_sensor(&self) -> Sensor {
        Sensor {
            model: Arc::new(PowerLawSensor { k: self.k, alpha: self.alpha, noise_sigma: self.noise_sigma }),
            trajectory: match &self.path {
                SensorPathSpec::Fixed { at_km } => SensorTrajectory::Fixed(km(*at_km)),
                SensorPathSpec::Linear { from_km, velocity_mps, t_ref_s } => SensorTrajectory::Linear {
                    origin: km(*from_km),
                    velocity: Vec2::new(velocity_mps[0], velocity_mps[1]),
                    t_ref: *t_ref_s,
                },
                SensorPathSpec::Waypoints { points } => {
                    SensorTrajectory::Waypoints(points.iter().map(|w| (w.t_s, km(w.at_km))).collect())
                }
            },
        }
    }

    /// Checks the model constants and the path; `f` is the field's path
    /// (e.g. `sensors.list[3]`).
    pub fn validate(&self, f: &str) -> Check {
        check_constants(f, self.k, self.alpha)?;
        non_negative(&format!("{f}.noise_sigma"), self.noise_sigma)?;
        match &self.path {
            SensorPathSpec::Fixed { at_km } => point(&format!("{f}.path.at_km"), *at_km),
            SensorPathSpec::Linear { from_km, velocity_mps, t_ref_s } => {
                point(&format!("{f}.path.from_km"), *from_km)?;
                point(&format!("{f}.path.velocity_mps"), *velocity_mps)?;
                let speed = velocity_mps[0].hypot(velocity_mps[1]);
                if speed > crate::limits::MAX_SPEED_MPS {
                    return Err(FieldError::new(
                        format!("{f}.path.velocity_mps"),
                        format!("the speed {speed} m/s exceeds the limit of {} m/s", crate::limits::MAX_SPEED_MPS),
                        format!("give a velocity (east, north) in m/s of at most {} m/s", crate::limits::MAX_SPEED_MPS),
                    ));
                }
                finite(&format!("{f}.path.t_ref_s"), *t_ref_s)
            }
            SensorPathSpec::Waypoints { points } => {
                if points.is_empty() {
                    return Err(FieldError::new(
                        format!("{f}.path.points"),
                        "no waypoints",
                        "list at least one waypoint",
                    ));
                }
                for (j, w) in points.iter().enumerate() {
                    finite(&format!("{f}.path.points[{j}].t_s"), w.t_s)?;
                    point(&format!("{f}.path.points[{j}].at_km"), w.at_km)?;
                    if j > 0 && w.t_s <= points[j - 1].t_s {
                        return Err(FieldError::new(
                            format!("{f}.path.points[{j}].t_s"),
                            "waypoint times do not increase",
                            "list waypoints in strictly increasing t_s",
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

fn one() -> f64 {
    1.0
}
fn default_cap() -> f64 {
    1.5
}
/// The paper's K (Section V leaves it open; K = 10 gives E = 1 at √10 km).
pub(crate) fn default_k() -> f64 {
    10.0
}
/// The paper's free-space exponent α = 2.
pub(crate) fn default_alpha() -> f64 {
    2.0
}
/// σ of each sensor's noise.
pub(crate) fn default_noise() -> f64 {
    0.03
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_energy_tolerance_is_finite_and_not_negative() {
        for bad in [-1e-3, f64::NAN, f64::INFINITY] {
            let spec = DetectionSpec { energy_tolerance: bad, ..DetectionSpec::default() };
            let e = spec.validate().expect_err("refused");
            assert_eq!(e.field, "detection.energy_tolerance", "{bad}");
            assert!(e.fix.contains("1e-3"), "{}", e.fix);
        }
        for good in [0.0, 1e-3, 10.0] {
            assert!(DetectionSpec { energy_tolerance: good, ..DetectionSpec::default() }.validate().is_ok());
        }
    }
}
