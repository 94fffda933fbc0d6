//! The network as a whole: E_tot (eq. 2), its gradient, and snapshots of the
//! sensors' positions at one time step (computed once, used by every vehicle).

use super::{Sensor, SensorModel};
use crate::geometry::Vec2;

/// The n sensors of the network.
#[derive(Debug, Clone, Default)]
pub struct SensorNetwork {
    /// The sensors, in scenario order.
    pub sensors: Vec<Sensor>,
}

/// The network frozen at one time: positions s_i(t) beside the models.
#[derive(Debug, Clone)]
pub struct SensorSnapshot<'a> {
    network: &'a SensorNetwork,
    positions: Vec<Vec2>,
    /// Standard deviation of the summed noise Σ N_i (independent AWGN).
    pub total_noise_sigma: f64,
}

impl SensorNetwork {
    /// Positions of all sensors at `t`.
    pub fn snapshot(&self, t: f64) -> SensorSnapshot<'_> {
        let mut snap = SensorSnapshot {
            network: self,
            positions: Vec::with_capacity(self.sensors.len()),
            total_noise_sigma: self.total_noise_sigma(),
        };
        self.snapshot_into(t, &mut snap);
        snap
    }

    /// Refreshes `snap` to time `t`, reusing its storage.
    pub fn snapshot_into<'a>(&'a self, t: f64, snap: &mut SensorSnapshot<'a>) {
        snap.positions.clear();
        snap.positions.extend(self.sensors.iter().map(|s| s.trajectory.position(t)));
    }
}

impl SensorNetwork {
    /// Standard deviation of the summed noise Σ N_i (independent AWGN).
    pub fn total_noise_sigma(&self) -> f64 {
        self.sensors.iter().map(|s| s.model.noise_sigma().powi(2)).sum::<f64>().sqrt()
    }

    /// Noise-free E_tot(q, t) and its gradient (per metre) without building a snapshot.
    pub fn total_energy_and_gradient_at(&self, q: Vec2, t: f64) -> (f64, Vec2) {
        let mut e = 0.0;
        let mut g = Vec2::zeros();
        for s in &self.sensors {
            let (ei, gi) = s.model.energy_and_gradient(q - s.trajectory.position(t));
            e += ei;
            g += gi;
        }
        (e, g)
    }

    /// Noise-free E_tot(q, t) without building a snapshot (for solvers that
    /// evaluate the field at arbitrary times).
    pub fn total_energy_at(&self, q: Vec2, t: f64) -> f64 {
        self.sensors.iter().map(|s| s.model.energy(q - s.trajectory.position(t))).sum()
    }
}

impl SensorSnapshot<'_> {
    /// Sensor positions at the snapshot's time.
    pub fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    /// Noise-free E_tot(q) (eq. 2 without N_i).
    #[inline]
    pub fn total_energy(&self, q: Vec2) -> f64 {
        self.network.sensors.iter().zip(&self.positions).map(|(s, p)| s.model.energy(q - p)).sum()
    }

    /// Noise-free E_tot(q) and its gradient, per metre.
    #[inline]
    pub fn total_energy_and_gradient(&self, q: Vec2) -> (f64, Vec2) {
        let mut e = 0.0;
        let mut g = Vec2::zeros();
        for (s, p) in self.network.sensors.iter().zip(&self.positions) {
            let (ei, gi) = s.model.energy_and_gradient(q - p);
            e += ei;
            g += gi;
        }
        (e, g)
    }

    /// The models, in the order of [`Self::positions`].
    pub fn models(&self) -> impl Iterator<Item = &dyn SensorModel> {
        self.network.sensors.iter().map(|s| s.model.as_ref())
    }

    /// The network whose positions these are (their trajectories are known).
    pub fn network(&self) -> &SensorNetwork {
        self.network
    }
}
