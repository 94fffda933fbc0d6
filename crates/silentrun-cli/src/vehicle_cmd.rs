//! `silentrun vehicle`: standard manoeuvres of the REMUS 100 model.

use anyhow::Result;
use silentrun::currents::UniformCurrent;
use silentrun::geometry::Vec2;
use silentrun::vehicle::Command;
use silentrun::vehicle::remus100::{Remus100, Remus100Params};

/// Options of the manoeuvres.
#[derive(clap::Args)]
pub struct Manoeuvres {
    /// Propeller speed of the turning circle, rpm.
    #[arg(long, default_value_t = 1500.0)]
    pub rpm: f64,
    /// Rudder angle of the turning circle, degrees (positive turns to port).
    #[arg(long = "rudder", default_value_t = 10.0, allow_hyphen_values = true)]
    pub rudder_deg: f64,
    /// Ground speed of the closed-loop runs, m/s.
    #[arg(long, default_value_t = 2.0)]
    pub speed: f64,
    /// RK4 sub-step, s.
    #[arg(long = "sub-step", default_value_t = 0.05)]
    pub sub_step_s: f64,
}

/// Refuses options the model cannot run: a sub-step past the RK4 stability
/// limit, a speed past the top speed, an rpm or rudder past the actuators.
fn check(o: &Manoeuvres, remus: &Remus100) -> Result<()> {
    let limit = (remus.max_stable_sub_step_s() * 1000.0).floor() / 1000.0;
    anyhow::ensure!(
        o.sub_step_s.is_finite() && o.sub_step_s > 0.0 && o.sub_step_s <= limit,
        "--sub-step {}: outside (0, {limit}] s, the RK4 stability limit of the REMUS 100 closed loop (2.785 / its fastest rate); the integration would diverge; give e.g. --sub-step 0.05",
        o.sub_step_s
    );
    let top = remus.steady_speed(remus.max_rpm());
    anyhow::ensure!(
        o.speed.is_finite() && o.speed > 0.0 && o.speed <= top,
        "--speed {}: outside (0, {:.2}] m/s, the REMUS 100's top speed through the water; give e.g. --speed 2",
        o.speed,
        (top * 100.0).floor() / 100.0
    );
    anyhow::ensure!(
        o.rpm.is_finite() && o.rpm > 0.0 && o.rpm <= remus.max_rpm(),
        "--rpm {}: outside (0, {:.0}] rpm, the propeller limit; give e.g. --rpm 1500",
        o.rpm,
        remus.max_rpm().floor()
    );
    let rudder = remus.params.max_rudder_deg;
    anyhow::ensure!(
        o.rudder_deg.is_finite() && o.rudder_deg.abs() <= rudder,
        "--rudder {}: outside [-{rudder}, {rudder}] degrees, the rudder limit; give e.g. --rudder 10",
        o.rudder_deg
    );
    Ok(())
}

fn course_deg(v: Vec2) -> f64 {
    v.x.atan2(v.y).to_degrees().rem_euclid(360.0)
}

/// Prints steady speed against rpm, a turning circle, a heading step response
/// and the closed loop in following, head and cross currents.
pub fn run(o: &Manoeuvres) -> Result<()> {
    let remus = Remus100::new(Remus100Params { sub_step_s: o.sub_step_s, ..Remus100Params::default() });
    check(o, &remus)?;
    println!("REMUS 100 (Prestero 2001, horizontal plane), RK4 sub-step {} s", o.sub_step_s);
    println!(
        "  propeller limit {:.0} rpm (top speed {:.3} m/s), rudder limit ±{}°",
        remus.max_rpm(),
        remus.steady_speed(remus.max_rpm()),
        remus.params.max_rudder_deg
    );

    println!("\nsteady straight speed through the water (300 s of the dynamics at rudder 0):");
    println!("  {:>6}  {:>9}  {:>14}", "rpm", "u (m/s)", "u / rpm");
    for rpm in [500.0f64, 1000.0, 1500.0, 2000.0, 2429.0] {
        let rpm = rpm.min(remus.max_rpm());
        let t = remus.turn(rpm, 0.0, 300.0, o.sub_step_s);
        println!("  {rpm:>6.0}  {:>9.4}  {:>14.6e}", t.u_mps, t.u_mps / rpm);
    }

    println!("\nturning circle, {} rpm with {}° of rudder held from a steady straight run:", o.rpm, o.rudder_deg);
    let t = remus.turn(o.rpm, o.rudder_deg, 300.0, o.sub_step_s);
    println!(
        "  steady u {:.4} m/s, v {:.4} m/s, r {:.3} °/s, speed {:.4} m/s, turning diameter {:.2} m",
        t.u_mps, t.v_mps, t.r_deg_s, t.speed_mps, t.turning_diameter_m
    );
    let full = remus.turn(remus.max_rpm(), remus.params.max_rudder_deg, 300.0, o.sub_step_s);
    println!(
        "  full rudder at top speed: r {:.3} °/s, turning diameter {:.2} m",
        full.r_deg_s, full.turning_diameter_m
    );

    println!(
        "\nheading step response at {} m/s: course north for 60 s, then east (closed loop, 1 s planner steps):",
        o.speed
    );
    let mut st = remus.initial_state(Vec2::zeros(), std::f64::consts::FRAC_PI_2);
    let north = Command { heading: std::f64::consts::FRAC_PI_2, ground_speed: o.speed };
    let east = Command { heading: 0.0, ground_speed: o.speed };
    let still = UniformCurrent(Vec2::zeros());
    for k in 0..60 {
        remus.step(&mut st, north, &still, k as f64, 1.0);
    }
    let (mut reach, mut peak) = (None, 0.0f64);
    for k in 0..120 {
        remus.step(&mut st, east, &still, 60.0 + k as f64, 1.0);
        let c = course_deg(st.ground_velocity);
        let err = 90.0 - c;
        if reach.is_none() && err.abs() <= 2.0 {
            reach = Some(k + 1);
        }
        if reach.is_some() {
            peak = peak.max(c - 90.0);
        }
    }
    match reach {
        Some(s) => println!("  course within 2° of the command after {s} s; overshoot {peak:.2}°"),
        None => println!("  course did not come within 2° of the command in 120 s"),
    }

    println!("\nclosed loop in a 0.3 m/s current, course east at {} m/s (after 300 s):", o.speed);
    println!(
        "  {:>9}  {:>12}  {:>10}  {:>9}  {:>8}  {:>12}",
        "current", "ground (m/s)", "course (°)", "head (°)", "rpm", "open-loop rpm"
    );
    for (name, c) in [("following", (0.3, 0.0)), ("head", (-0.3, 0.0)), ("cross", (0.0, 0.3))] {
        let run = remus.closed_loop(90.0, o.speed, c, 300.0);
        let last = run.last().expect("samples");
        let water = Vec2::new(o.speed - c.0, -c.1).norm();
        println!(
            "  {name:>9}  {:>12.4}  {:>10.3}  {:>9.3}  {:>8.1}  {:>12.1}",
            last.ground_speed_mps,
            last.course_deg,
            last.heading_deg,
            last.rpm,
            remus.rpm_for_speed(water)
        );
    }
    Ok(())
}
