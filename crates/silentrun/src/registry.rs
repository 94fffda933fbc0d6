//! The one place where strategies and vehicle models are looked up by name.
//!
//! [`Registry::builtin`] holds what silentrun ships ([`crate::planner::builtin`],
//! [`crate::vehicle::builtin`]); a program that embeds the library adds its
//! own with [`Registry::with_strategy`] and [`Registry::with_vehicle_model`]
//! and passes the registry to the world builder, `compare` and the output
//! readers. Nothing else in the library names a strategy or a model.

use crate::error::FieldError;
use crate::planner::Strategy;
use crate::vehicle::VehicleModel;
use std::sync::Arc;

/// Strategies and vehicle models, by name, in registration order.
#[derive(Debug, Clone)]
pub struct Registry {
    strategies: Vec<Arc<dyn Strategy>>,
    vehicle_models: Vec<Arc<dyn VehicleModel>>,
}

impl Default for Registry {
    fn default() -> Self {
        Self::builtin()
    }
}

impl Registry {
    /// The strategies and vehicle models shipped with silentrun.
    pub fn builtin() -> Self {
        Self { strategies: crate::planner::builtin(), vehicle_models: crate::vehicle::builtin() }
    }

    /// Adds (or replaces, by name) a strategy.
    pub fn with_strategy(mut self, strategy: Arc<dyn Strategy>) -> Self {
        self.strategies.retain(|s| s.name() != strategy.name());
        self.strategies.push(strategy);
        self
    }

    /// Adds (or replaces, by name) a vehicle model.
    pub fn with_vehicle_model(mut self, model: Arc<dyn VehicleModel>) -> Self {
        self.vehicle_models.retain(|m| m.name() != model.name());
        self.vehicle_models.push(model);
        self
    }

    /// Every strategy, in registration order.
    pub fn strategies(&self) -> &[Arc<dyn Strategy>] {
        &self.strategies
    }

    /// Every vehicle model, in registration order.
    pub fn vehicle_models(&self) -> &[Arc<dyn VehicleModel>] {
        &self.vehicle_models
    }

    /// The strategy called `name`; the error (for `field`) lists the registered ones.
    pub fn strategy(&self, name: &str, field: &str) -> Result<Arc<dyn Strategy>, FieldError> {
        self.strategies.iter().find(|s| s.name() == name).cloned().ok_or_else(|| {
            let names: Vec<&str> = self.strategies.iter().map(|s| s.name()).collect();
            FieldError::new(field, format!("unknown strategy `{name}`"), format!("use one of {}", names.join(", ")))
        })
    }

    /// The strategies called `names`, in that order, each once.
    pub fn strategies_named(&self, names: &[String], field: &str) -> Result<Vec<Arc<dyn Strategy>>, FieldError> {
        let mut out: Vec<Arc<dyn Strategy>> = Vec::new();
        for n in names {
            if out.iter().any(|s| s.name() == n) {
                return Err(FieldError::new(field, format!("`{n}` is listed twice"), "list each strategy once"));
            }
            out.push(self.strategy(n, field)?);
        }
        Ok(out)
    }

    /// The vehicle model called `name`; the error (for `field`) lists the registered ones.
    pub fn vehicle_model(&self, name: &str, field: &str) -> Result<Arc<dyn VehicleModel>, FieldError> {
        self.vehicle_models.iter().find(|m| m.name() == name).cloned().ok_or_else(|| {
            let names: Vec<&str> = self.vehicle_models.iter().map(|m| m.name()).collect();
            FieldError::new(
                field,
                format!("unknown vehicle model `{name}`"),
                format!("use one of {}", names.join(", ")),
            )
        })
    }
}
