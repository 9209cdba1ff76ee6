//! `ode-model`: the paper's linearised model (2.8) integrated directly for each controller mu
//! (Figure 8), one CSV of Z, V, theta against time per mu.

use clap::Args;
use std::path::PathBuf;
use surf_env::board::{LinearModel, OdeGains, DEFAULT_MU_0};
use surf_env::SimError;

#[derive(Args)]
pub struct OdeModelArgs {
    /// Controller mu values (comma-separated); default Table 1's set.
    #[arg(long, value_delimiter = ',')]
    mu: Vec<f64>,
    /// The system's actual mu of (2.8).
    #[arg(long, default_value_t = 20.0)]
    mu_actual: f64,
    /// mu_0 of (2.8) (not given by the paper); default g sin(pi/18).
    #[arg(long)]
    mu_0: Option<f64>,
    #[arg(long, default_value_t = -0.5, allow_hyphen_values = true)]
    target_z: f64,
    #[arg(long, default_value_t = -0.07, allow_hyphen_values = true)]
    theta_tilde: f64,
    /// Initial (Z, V, theta).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "-0.27,0,0",
        allow_hyphen_values = true
    )]
    start: Vec<f64>,
    #[arg(long, default_value_t = 10.0)]
    end: f64,
    #[arg(long, default_value_t = 1e-3)]
    dt: f64,
    #[arg(long, default_value = "out/ode_model")]
    out: PathBuf,
}

pub fn ode_model(args: OdeModelArgs) -> Result<(), SimError> {
    let OdeModelArgs {
        mu: ref mus,
        mu_actual,
        mu_0,
        target_z,
        theta_tilde,
        ref start,
        end,
        dt,
        ref out,
    } = args;
    if start.len() != 3 {
        return Err(SimError::argument(
            "--start",
            format!("expected Z,V,theta (3 values), got {}", start.len()),
        ));
    }
    let mus = if mus.is_empty() {
        vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
    } else {
        mus.to_vec()
    };
    std::fs::create_dir_all(out)
        .map_err(|e| SimError::io(format!("creating {}", out.display()), e))?;
    println!("linearised model (2.8): mu_actual = {mu_actual}, Z~ = {target_z}, theta~ = {theta_tilde}, mu_0 = {}", mu_0.unwrap_or(DEFAULT_MU_0));
    println!(
        "{:>6} {:>10} {:>10} {:>12} {:>12} {:>10}",
        "mu", "a", "b", "Z* (stat.)", "Z(end)", "theta*"
    );
    for &mu in &mus {
        let gains = OdeGains::from_poles([-3.0, -4.0, -5.0], mu)?;
        let model = LinearModel::new(
            mu_actual,
            0.0,
            0.0,
            mu_0.unwrap_or(DEFAULT_MU_0),
            gains,
            target_z,
            theta_tilde,
        )?;
        let samples = model.integrate_rk4([start[0], start[1], start[2]], dt, end)?;
        let stationary = model.stationary_point()?;
        let mut csv = String::from("t,z,v,theta\n");
        for s in &samples {
            csv += &format!("{},{},{},{}\n", s.t, s.z, s.v, s.theta);
        }
        let path = out.join(format!("mu_{mu}.csv"));
        std::fs::write(&path, csv)
            .map_err(|e| SimError::io(format!("writing {}", path.display()), e))?;
        let last = samples.last().expect("at least the start");
        println!(
            "{:>6} {:>10.4} {:>10.4} {:>12.5} {:>12.5} {:>10.5}",
            mu, gains.a, gains.b, stationary[0], last.z, stationary[2]
        );
    }
    println!("wrote {}", out.display());
    Ok(())
}
