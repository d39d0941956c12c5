//! `singular analyze`: one state's kinematics, dynamics and singularity analysis.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Args;
use nalgebra::DVector;
use serde_json::{json, Value};
use singular_analysis::{
    adjugate_from_svd, analyze, AnalysisParams, Factor, Region, SingularityData, SingularityKind,
    TaskSpace,
};
use singular_kinematics::{
    coriolis_and_gravity, mass_matrix, update_kinematics, DynamicsData, KinematicsData,
};
use singular_model::RobotModel;

/// Arguments of `singular analyze`.
#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    /// URDF file of the arm.
    #[arg(long)]
    pub robot: PathBuf,
    /// Tip link (default: the end of the single chain).
    #[arg(long)]
    pub tip: Option<String>,
    #[command(flatten)]
    pub flags: crate::robot_args::RobotFlags,
    /// Joint positions, comma separated, radians (or metres for prismatic joints).
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities, comma separated (default zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Task rows: full (6) or planar (v_x, v_y, ω_z).
    #[arg(long, default_value = "full")]
    pub task: String,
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

/// The `analyze --json` object of state `(q, qd)` of `model` for `task` (`full` or `planar`).
pub fn report(
    model: &RobotModel,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    task: &str,
) -> Result<Value> {
    let n = model.dof();
    let task = match task {
        "full" => TaskSpace::full(),
        "planar" => TaskSpace::planar(),
        other => bail!("--task: unknown task \"{other}\" (full or planar)"),
    };
    let mut kin = KinematicsData::new(model);
    let mut dy = DynamicsData::new(model);
    update_kinematics(model, &mut kin, q, qd);
    mass_matrix(model, &kin, &mut dy);
    coriolis_and_gravity(model, &kin, &mut dy, qd);
    let params = AnalysisParams::for_model(model);
    let mut sdata = SingularityData::new(model, task);
    analyze(model, &kin, &params, &mut sdata);
    let sing = singularity_json(&sdata, model, q, task, &params);

    let tip = kin.world_from_tip;
    let r = tip.rotation.to_rotation_matrix();
    let mut report = json!({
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
    if let (Value::Object(a), Value::Object(b)) = (&mut report, sing) {
        a.extend(b);
    }
    Ok(report)
}

/// Runs the subcommand.
pub fn run(args: &AnalyzeArgs) -> Result<ExitCode> {
    let model = args.flags.load(&args.robot, args.tip.clone())?;
    let n = model.dof();
    let q = parse_vector("q", &args.q, n)?;
    let qd = match &args.qd {
        Some(t) => parse_vector("qd", t, n)?,
        None => DVector::zeros(n),
    };
    let report = report(&model, &q, &qd, &args.task)?;
    let num = |k: &str, i: usize| report[k][i].as_f64().unwrap_or(f64::NAN);
    let mat = |k: &str, i: usize, j: usize| report[k][i][j].as_f64().unwrap_or(f64::NAN);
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
            name,
            q[i],
            qd[i],
            num("gravity_torque", i),
            num("coriolis_torque", i)
        );
    }
    println!(
        "tip position (world) [m]: {:>10.6} {:>10.6} {:>10.6}",
        num("tip_position", 0),
        num("tip_position", 1),
        num("tip_position", 2)
    );
    println!("tip rotation (world_from_tip):");
    for i in 0..3 {
        println!(
            "  {:>10.6} {:>10.6} {:>10.6}",
            mat("tip_rotation", i, 0),
            mat("tip_rotation", i, 1),
            mat("tip_rotation", i, 2)
        );
    }
    println!("jacobian (world, rows v_x v_y v_z w_x w_y w_z):");
    for i in 0..6 {
        let row: Vec<String> = (0..n)
            .map(|j| format!("{:>10.5}", mat("jacobian", i, j)))
            .collect();
        println!("  {}", row.join(" "));
    }
    println!("mass matrix [kg m²]:");
    for i in 0..n {
        let row: Vec<String> = (0..n)
            .map(|j| format!("{:>10.5}", mat("mass_matrix", i, j)))
            .collect();
        println!("  {}", row.join(" "));
    }
    print_singularity(&report);
    let b = |i| num("bias_acceleration", i);
    println!(
        "bias acceleration J̇q̇ (world): {:.6} {:.6} {:.6} | {:.6} {:.6} {:.6}",
        b(0),
        b(1),
        b(2),
        b(3),
        b(4),
        b(5)
    );
    Ok(ExitCode::SUCCESS)
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn factor_name(f: Factor) -> &'static str {
    match f {
        Factor::Shoulder => "shoulder",
        Factor::Wrist => "wrist",
        Factor::ElbowBoundary => "elbow_boundary",
        Factor::ElbowInternal => "elbow_internal",
    }
}

/// The singularity keys of `analyze --json`.
fn singularity_json(
    sdata: &SingularityData,
    model: &RobotModel,
    q: &DVector<f64>,
    task: TaskSpace,
    params: &AnalysisParams,
) -> Value {
    let r = &sdata.report;
    let c = &r.classification;
    let n = model.dof();
    let m = task.dim();
    let adjugate = (m == n).then(|| {
        let mut adj = nalgebra::DMatrix::zeros(n, n);
        adjugate_from_svd(&r.raw, &mut adj);
        rows((0..n).map(|i| (0..n).map(|j| adj[(i, j)]).collect()))
    });
    let kind = match c.region {
        Region::Regular => "regular",
        Region::NearSingular => "near_singular",
        Region::Singular => "singular",
    };
    let controllability = match c.region {
        Region::Regular => Value::Null,
        _ => match singular_analysis::controllability(model, q, task, params).kind {
            singular_analysis::ControllabilityType::Type1 => json!("type1"),
            singular_analysis::ControllabilityType::Type2 => json!("type2"),
            singular_analysis::ControllabilityType::Degenerate => json!("degenerate"),
            singular_analysis::ControllabilityType::NotSingular => Value::Null,
        },
    };
    json!({
        "singular_values": r.raw.sigma.as_slice(),
        "scaled_singular_values": r.scaled.sigma.as_slice(),
        "characteristic_length": params.characteristic_length,
        "rank": r.rank,
        "sigma_min": r.sigma_min,
        "sigma_min_scaled": r.sigma_min_scaled,
        "manipulability": r.manipulability,
        "manipulability_scaled": r.manipulability_scaled,
        "condition_number": finite_or_null(r.condition_number),
        "inverse_condition_scaled": r.inverse_condition_scaled,
        "det_jacobian": r.det.map_or(Value::Null, finite_or_null),
        "singular_directions": r.singular_task_directions().map(|u| u.iter().copied().collect::<Vec<f64>>()).collect::<Vec<_>>(),
        "null_space": r.null_joint_directions().map(|v| v.iter().copied().collect::<Vec<f64>>()).collect::<Vec<_>>(),
        "adjugate": adjugate,
        "classification": {
            "kind": kind,
            "singularity": c.kind.map(|k| match k { SingularityKind::Boundary => "boundary", SingularityKind::Internal => "internal" }),
            "factors": c.factors.iter().flatten().map(|f| factor_name(*f)).collect::<Vec<_>>(),
            "det_factors": c.det_factors.iter().flatten().map(|(f, v)| (factor_name(*f).to_string(), json!(v))).collect::<serde_json::Map<String, Value>>(),
            "boundary_indicator": c.boundary_indicator,
        },
        "controllability": controllability,
    })
}

/// Names an axis-aligned 6-vector in words (e.g. "+v_y"), else None.
fn in_words(v: &[f64]) -> Option<String> {
    const NAMES: [&str; 6] = ["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"];
    let big: Vec<usize> = (0..v.len().min(6)).filter(|&i| v[i].abs() > 1e-6).collect();
    match big.as_slice() {
        [i] => Some(format!(
            "{}{}",
            if v[*i] > 0.0 { "+" } else { "-" },
            NAMES[*i]
        )),
        _ => None,
    }
}

fn print_singularity(report: &Value) {
    let f = |k: &str| {
        report[k]
            .as_f64()
            .map_or("∞ / n.a.".to_string(), |x| format!("{x:.6}"))
    };
    let list = |k: &str| {
        report[k]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_f64())
                    .map(|x| format!("{x:.6}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .unwrap_or_default()
    };
    println!("singular values (raw):    {}", list("singular_values"));
    println!(
        "singular values (scaled): {}   (L = {} m)",
        list("scaled_singular_values"),
        f("characteristic_length")
    );
    println!(
        "rank {}   manipulability {}   condition number {}   det J {}",
        report["rank"],
        f("manipulability"),
        f("condition_number"),
        f("det_jacobian")
    );
    let c = &report["classification"];
    println!(
        "classification: {} {}  factors near zero: [{}]  boundary indicator {:.4}",
        c["kind"].as_str().unwrap_or(""),
        c["singularity"].as_str().unwrap_or(""),
        c["factors"]
            .as_array()
            .map(|a| a
                .iter()
                .filter_map(|x| x.as_str())
                .collect::<Vec<_>>()
                .join(", "))
            .unwrap_or_default(),
        c["boundary_indicator"].as_f64().unwrap_or(f64::NAN)
    );
    if let Some(d) = c["det_factors"].as_object() {
        if !d.is_empty() {
            let parts: Vec<String> = d
                .iter()
                .map(|(k, v)| format!("{k} = {:.6}", v.as_f64().unwrap_or(f64::NAN)))
                .collect();
            println!("det J factors: {}", parts.join(", "));
        }
    }
    if let Some(ctl) = report["controllability"].as_str() {
        println!("controllability: {ctl}");
    }
    for (i, u) in report["singular_directions"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
    {
        let v: Vec<f64> = u
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|x| x.as_f64())
            .collect();
        let words = in_words(&v).map(|w| format!("  ({w})")).unwrap_or_default();
        println!(
            "singular task direction {}: {}{}",
            i + 1,
            v.iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(" "),
            words
        );
    }
    for (i, u) in report["null_space"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
    {
        let v: Vec<f64> = u
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|x| x.as_f64())
            .collect();
        println!(
            "null joint direction {}: {}",
            i + 1,
            v.iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
}
