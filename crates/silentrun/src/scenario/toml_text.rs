//! A scenario as TOML text, written section by section.
//!
//! `toml::to_string_pretty` of a whole scenario builds the document tree of
//! every sensor before writing a byte: at 10⁵ sensors the tree, not the
//! sensors, was the run's peak memory. Here the tables before the sensors,
//! each `[[sensors.list]]` entry, `[sensors.random]` and the tables after
//! them are serialised one at a time (each through `toml`, so values are
//! written exactly as before) and joined as `to_string_pretty` joins
//! tables: one blank line between them. The text is the same bytes as the
//! whole document's (tested), and parses back to the same scenario.

use super::{ObstaclesSpec, RandomSensorsSpec, RegionSpec, ScenarioSpec, TimeSpec, VehiclesSpec};
use crate::currents::CurrentsSpec;
use crate::planner::PlannerSpec;
use crate::sensors::{DetectionSpec, SensorSpec};
use serde::Serialize;

/// The scalars and tables before `[sensors]` (ScenarioSpec's fields, in order).
#[derive(Serialize)]
struct Head<'a> {
    seed: u64,
    region: &'a RegionSpec,
    time: &'a TimeSpec,
    detection: &'a DetectionSpec,
}

/// One `[[sensors.list]]` entry.
#[derive(Serialize)]
struct OneSensor<'a> {
    sensors: SensorList<'a>,
}

#[derive(Serialize)]
struct SensorList<'a> {
    list: [&'a SensorSpec; 1],
}

/// `[sensors.random]`.
#[derive(Serialize)]
struct RandomSensors<'a> {
    sensors: RandomOnly<'a>,
}

#[derive(Serialize)]
struct RandomOnly<'a> {
    random: &'a RandomSensorsSpec,
}

/// The tables after `[sensors]` (ScenarioSpec's fields, in order, with its skip rule).
#[derive(Serialize)]
struct Tail<'a> {
    obstacles: &'a ObstaclesSpec,
    vehicles: &'a VehiclesSpec,
    planner: &'a PlannerSpec,
    currents: &'a CurrentsSpec,
    #[serde(skip_serializing_if = "Option::is_none")]
    planning_currents: &'a Option<CurrentsSpec>,
}

/// `spec` as pretty TOML into `w`: the bytes of `toml::to_string_pretty(spec)`.
pub(super) fn write_scenario_toml(spec: &ScenarioSpec, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let s = &spec.sensors;
    if s.list.is_empty() && s.random.is_none() {
        // An empty [sensors] table is written by toml as the whole document writes it.
        return w.write_all(whole(spec).as_bytes());
    }
    let head = Head { seed: spec.seed, region: &spec.region, time: &spec.time, detection: &spec.detection };
    let tail = Tail {
        obstacles: &spec.obstacles,
        vehicles: &spec.vehicles,
        planner: &spec.planner,
        currents: &spec.currents,
        planning_currents: &spec.planning_currents,
    };
    w.write_all(part(&head).as_bytes())?;
    // Tables are separated by one blank line, as in the whole document.
    let mut section = |text: String| -> std::io::Result<()> {
        w.write_all(b"\n")?;
        w.write_all(text.as_bytes())
    };
    for sensor in &s.list {
        section(part(&OneSensor { sensors: SensorList { list: [sensor] } }))?;
    }
    if let Some(random) = &s.random {
        section(part(&RandomSensors { sensors: RandomOnly { random } }))?;
    }
    section(part(&tail))
}

fn part<T: Serialize>(value: &T) -> String {
    toml::to_string_pretty(value).expect("a scenario always serialises")
}

fn whole(spec: &ScenarioSpec) -> String {
    toml::to_string_pretty(spec).expect("a scenario always serialises")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::SensorPathSpec;

    fn same_as_the_whole_document(spec: &ScenarioSpec) {
        let text = spec.to_toml();
        assert_eq!(text, whole(spec));
        assert_eq!(&ScenarioSpec::from_toml_str(&text, "t").unwrap(), spec);
    }

    #[test]
    fn the_sections_are_the_whole_documents_bytes() {
        let default = ScenarioSpec::paper_default();
        same_as_the_whole_document(&default);
        let resolved = super::super::resolve_named(&default, 3, "t").unwrap();
        same_as_the_whole_document(resolved.spec());
        let mut no_sensors = default.clone();
        no_sensors.sensors.list.clear();
        no_sensors.sensors.random = None;
        same_as_the_whole_document(&no_sensors);
        let mut fixed_and_random = resolved.spec().clone();
        fixed_and_random.sensors.list.push(SensorSpec {
            k: 2.0,
            alpha: 2.0,
            noise_sigma: 0.1,
            path: SensorPathSpec::Fixed { at_km: [1.0, 2.5] },
        });
        fixed_and_random.sensors.random = default.sensors.random.clone();
        fixed_and_random.planning_currents = Some(CurrentsSpec::Uniform { velocity_mps: [0.1, -0.2] });
        same_as_the_whole_document(&fixed_and_random);
    }
}
