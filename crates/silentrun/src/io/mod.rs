//! Output files: written to a temporary name in the target folder and renamed
//! into place, so a failed or interrupted run never leaves a partial file.
//!
//! Column meanings and units of every CSV are documented in the README
//! ("Output files"); they are enough to recompute exposure, power and
//! detections independently (`scripts/verify_metrics.py`).

use crate::error::{Error, Result};
use crate::sim::{TrajectoryRow, World};
use crate::units::math_rad_to_course_deg;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, "write the output file", e)
    })
}

/// Header of trajectories.csv.
pub const TRAJECTORY_HEADER: &str = "t_s,vehicle,x_m,y_m,course_deg,ground_speed_mps,vx_mps,vy_mps,current_u_mps,current_v_mps,e_tot,e_noisy,detection,escaping,known_obstacles,moving,rpm,rudder_deg,u_mps,v_mps,r_deg_s";

/// trajectories.csv: one row per vehicle and planner step (long format).
pub fn trajectories_csv(rows: &[TrajectoryRow]) -> String {
    let mut s = String::with_capacity(rows.len() * 120 + 200);
    s.push_str(TRAJECTORY_HEADER);
    s.push('\n');
    use std::fmt::Write as _;
    for r in rows {
        let noisy = if r.e_noisy.is_nan() { String::new() } else { format!("{:.6e}", r.e_noisy) };
        let dynamics = r.telemetry.map_or_else(
            || ",,,,".to_string(),
            |d| format!("{:.1},{:.3},{:.4},{:.4},{:.3}", d.rpm, d.rudder_deg, d.u_mps, d.v_mps, d.r_deg_s),
        );
        let _ = writeln!(
            s,
            "{},{},{:.3},{:.3},{:.3},{:.4},{:.5},{:.5},{:.5},{:.5},{:.6e},{},{},{},{},{},{}",
            r.t,
            r.vehicle,
            r.position.x,
            r.position.y,
            math_rad_to_course_deg(r.heading),
            r.velocity.norm(),
            r.velocity.x,
            r.velocity.y,
            r.current.x,
            r.current.y,
            r.e_tot,
            noisy,
            r.detection as u8,
            r.escaping as u8,
            r.known_obstacles,
            r.moving as u8,
            dynamics
        );
    }
    s
}

/// sensors.csv: each sensor's model and the waypoints that reproduce its
/// trajectory over [t0, tf] by linear interpolation.
pub fn sensors_csv(world: &World) -> String {
    let mut s = String::from("sensor,k,alpha,noise_sigma,t_s,x_m,y_m\n");
    let tf = world.t_final();
    for (i, sensor) in world.network.sensors.iter().enumerate() {
        let model = world.spec.sensors.list[i].clone();
        for (t, p) in sensor.trajectory.waypoints_over(world.t0, tf) {
            s.push_str(&format!("{i},{},{},{},{},{:.3},{:.3}\n", model.k, model.alpha, model.noise_sigma, t, p.x, p.y));
        }
    }
    s
}

/// obstacles.csv: the vertices of each obstacle, counter-clockwise.
pub fn obstacles_csv(world: &World) -> String {
    let mut s = String::from("obstacle,vertex,x_m,y_m\n");
    for (i, o) in world.obstacles.iter().enumerate() {
        for (k, v) in o.vertices().iter().enumerate() {
            s.push_str(&format!("{i},{k},{:.3},{:.3}\n", v.x, v.y));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("silentrun-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let bad = dir.join("missing-folder").join("x.txt");
        let err = write_atomic(&bad, b"x").unwrap_err().to_string();
        assert!(err.contains("missing-folder"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
