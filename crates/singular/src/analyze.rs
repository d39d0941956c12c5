//! `singular analyze`: one state's kinematics, dynamics and singularity analysis.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Args;
use kinematics::{
    coriolis_and_gravity, mass_matrix, update_kinematics, DynamicsData, KinematicsData,
};
use nalgebra::DVector;
use robot_model::{ModelOptions, RobotModel};
use serde_json::{json, Value};

/// Arguments of `singular analyze`.
#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    /// URDF file of the arm.
    #[arg(long)]
    pub robot: PathBuf,
    /// Tip link (default: the end of the single chain).
    #[arg(long)]
    pub tip: Option<String>,
    /// Joint positions, comma separated, radians (or metres for prismatic joints).
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities, comma separated (default zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Parses `a,b,c` into `n` finite numbers; the message names the argument.
pub fn parse_vector(arg: &str, text: &str, n: usize) -> Result<DVector<f64>> {
    let mut v = Vec::with_capacity(n);
    for (i, part) in text.split(',').enumerate() {
        let part = part.trim();
        let x: f64 = part
            .parse()
            .with_context(|| format!("--{arg}: value {} (\"{part}\") is not a number", i + 1))?;
        if !x.is_finite() {
            bail!("--{arg}: value {} is not finite ({x})", i + 1);
        }
        v.push(x);
    }
    if v.len() != n {
        bail!(
            "--{arg}: expected {n} values (one per joint), got {}",
            v.len()
        );
    }
    Ok(DVector::from_vec(v))
}

fn rows(m: impl Iterator<Item = Vec<f64>>) -> Value {
    Value::Array(m.map(|r| json!(r)).collect())
}

/// Runs the subcommand.
pub fn run(args: &AnalyzeArgs) -> Result<ExitCode> {
    let model = RobotModel::from_file(
        &args.robot,
        &ModelOptions {
            tip: args.tip.clone(),
        },
    )?;
    let n = model.dof();
    let q = parse_vector("q", &args.q, n)?;
    let qd = match &args.qd {
        Some(t) => parse_vector("qd", t, n)?,
        None => DVector::zeros(n),
    };
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    update_kinematics(&model, &mut kin, &q, &qd);
    mass_matrix(&model, &kin, &mut dy);
    coriolis_and_gravity(&model, &kin, &mut dy, &qd);

    let tip = kin.world_from_tip;
    let r = tip.rotation.to_rotation_matrix();
    let report = json!({
        "robot": model.name(),
        "tip": model.link(model.tip()).name,
        "joint_names": model.joint_names().collect::<Vec<_>>(),
        "q": q.as_slice(),
        "qd": qd.as_slice(),
        "tip_position": tip.translation.vector.as_slice(),
        "tip_rotation": rows((0..3).map(|i| (0..3).map(|j| r[(i, j)]).collect())),
        "jacobian": rows((0..6).map(|i| (0..n).map(|j| kin.jacobian[(i, j)]).collect())),
        "mass_matrix": rows((0..n).map(|i| (0..n).map(|j| dy.mass_matrix[(i, j)]).collect())),
        "gravity_torque": dy.gravity.as_slice(),
        "coriolis_torque": dy.coriolis.as_slice(),
        "bias_acceleration": kin.bias_acceleration.as_slice(),
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "robot {} ({} dof), tip {}",
        model.name(),
        n,
        model.link(model.tip()).name
    );
    println!(
        "{:<14} {:>12} {:>12} {:>12} {:>12}",
        "joint", "q", "qd", "g(q)", "b(q,qd)"
    );
    for (i, name) in model.joint_names().enumerate() {
        println!(
            "{:<14} {:>12.6} {:>12.6} {:>12.6} {:>12.6}",
            name, q[i], qd[i], dy.gravity[i], dy.coriolis[i]
        );
    }
    let p = tip.translation.vector;
    println!(
        "tip position (world) [m]: {:>10.6} {:>10.6} {:>10.6}",
        p.x, p.y, p.z
    );
    println!("tip rotation (world_from_tip):");
    for i in 0..3 {
        println!(
            "  {:>10.6} {:>10.6} {:>10.6}",
            r[(i, 0)],
            r[(i, 1)],
            r[(i, 2)]
        );
    }
    println!("jacobian (world, rows v_x v_y v_z w_x w_y w_z):");
    for i in 0..6 {
        let row: Vec<String> = (0..n)
            .map(|j| format!("{:>10.5}", kin.jacobian[(i, j)]))
            .collect();
        println!("  {}", row.join(" "));
    }
    println!("mass matrix [kg m²]:");
    for i in 0..n {
        let row: Vec<String> = (0..n)
            .map(|j| format!("{:>10.5}", dy.mass_matrix[(i, j)]))
            .collect();
        println!("  {}", row.join(" "));
    }
    let b = kin.bias_acceleration;
    println!(
        "bias acceleration J̇q̇ (world): {:.6} {:.6} {:.6} | {:.6} {:.6} {:.6}",
        b[0], b[1], b[2], b[3], b[4], b[5]
    );
    Ok(ExitCode::SUCCESS)
}
