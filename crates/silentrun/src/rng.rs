//! Deterministic random streams. Each (run, purpose, vehicle) gets its own
//! ChaCha stream of the one seed, so results never depend on thread count or
//! on the order in which runs are scheduled.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// What a random stream is used for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Drawing the random blocks of a scenario.
    Scenario = 1,
    /// Sensor noise N_i seen by one vehicle.
    SensorNoise = 2,
    /// A vehicle's random-walk escapes.
    Escape = 3,
}

/// The stream for `purpose` in run `run`, for vehicle `vehicle` (0 when not per vehicle).
pub fn stream(seed: u64, run: u64, purpose: Purpose, vehicle: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // 64-bit stream id: 40 bits of run, 8 of purpose, 16 of vehicle.
    rng.set_stream((run << 24) | ((purpose as u64) << 16) | (vehicle & 0xffff));
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_and_repeat() {
        let a: u64 = stream(1, 0, Purpose::Scenario, 0).random();
        let b: u64 = stream(1, 1, Purpose::Scenario, 0).random();
        let c: u64 = stream(1, 0, Purpose::SensorNoise, 0).random();
        let a2: u64 = stream(1, 0, Purpose::Scenario, 0).random();
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_eq!(a, a2);
    }
}
