//! The planner's settings (`[planner]`): which strategy `run` uses, the
//! weights of U (eq. 15 with eq. 10), the repulsion terms, the
//! local-minimum escape and the guided strategy's planning.

use super::guided::GuidedSpec;
use super::local_minima::LocalMinimaSpec;
use super::potential_field::PotentialFieldSpec;
use crate::checks::{Check, non_negative, positive};
use crate::potential::RepulsionParams;
use serde::{Deserialize, Serialize};

/// The planner's strategy, weights and safety terms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Name of the strategy used by `run` (compare runs all): a registered
    /// strategy, see [`crate::registry::Registry`].
    #[serde(default = "default_strategy")]
    pub strategy: String,
    /// w_E, weight of E_tot in U (eq. 15).
    #[serde(default = "default_w_exposure")]
    pub w_exposure: f64,
    /// w_E', weight of the current-following force (per km per m/s).
    #[serde(default = "default_w_current")]
    pub w_current: f64,
    /// ε of eq. 10 (per km²).
    #[serde(default = "default_goal_gain")]
    pub goal_gain: f64,
    /// Pull along `course_deg` for vehicles without a goal (per km).
    #[serde(default = "default_course_gain")]
    pub course_gain: f64,
    /// Repulsion between vehicles (eq. 11).
    #[serde(default = "default_repulsion")]
    pub vehicle_repulsion: RepulsionParams,
    /// Repulsion from obstacles (eq. 8, 13).
    #[serde(default = "default_repulsion")]
    pub obstacle_repulsion: RepulsionParams,
    /// Repulsion from the sides of S.
    #[serde(default = "default_repulsion")]
    pub boundary_repulsion: RepulsionParams,
    /// The potential-field strategy's additions to the paper's terms.
    #[serde(default)]
    pub potential_field: PotentialFieldSpec,
    /// Stall and oscillation detection, escapes.
    #[serde(default)]
    pub local_minima: LocalMinimaSpec,
    /// The guided strategy's planning and path following.
    #[serde(default)]
    pub guided: GuidedSpec,
}

impl Default for PlannerSpec {
    fn default() -> Self {
        toml::from_str("").expect("every planner field has a default")
    }
}

impl PlannerSpec {
    /// The potential field as the paper publishes it: every addition of
    /// `[planner.potential_field]` off ([`PotentialFieldSpec::PAPER`]) and local minima left by a
    /// random walk. The weights are kept (the paper leaves them to the user).
    pub fn use_paper_terms_only(&mut self) {
        self.potential_field = PotentialFieldSpec::PAPER;
        self.local_minima.escape = super::local_minima::EscapeMode::RandomWalk;
    }

    /// Checks every weight and nested block (`planner.*`).
    pub fn validate(&self) -> Check {
        non_negative("planner.w_exposure", self.w_exposure)?;
        non_negative("planner.w_current", self.w_current)?;
        non_negative("planner.goal_gain", self.goal_gain)?;
        non_negative("planner.course_gain", self.course_gain)?;
        for (name, r) in [
            ("planner.vehicle_repulsion", &self.vehicle_repulsion),
            ("planner.obstacle_repulsion", &self.obstacle_repulsion),
            ("planner.boundary_repulsion", &self.boundary_repulsion),
        ] {
            positive(&format!("{name}.eta"), r.eta)?;
            positive(&format!("{name}.rho0_km"), r.rho0_km)?;
        }
        self.potential_field.validate("planner.potential_field")?;
        self.guided.validate("planner.guided")?;
        self.local_minima.validate("planner.local_minima")
    }
}

fn default_strategy() -> String {
    super::potential_field::NAME.to_string()
}
fn default_w_exposure() -> f64 {
    5000.0
}
fn default_w_current() -> f64 {
    1.0
}
fn default_goal_gain() -> f64 {
    0.5
}
fn default_course_gain() -> f64 {
    1.0
}
fn default_repulsion() -> RepulsionParams {
    RepulsionParams { eta: 200.0, rho0_km: 5.0 }
}
