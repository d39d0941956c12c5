//! Pins every controller kind's step at random states (q, q̇, goal), most of them exactly on a
//! singular manifold (each 3-1-2 factor's zero set of both NTU arms, q = 0 of the ideal arm, the
//! planar 3R at θ2 = 0 and π, the PUMA 560 wrist at q5 = 0, the UR5 of example-robot-data at its
//! wrist (q5 = 0, ±π) and elbow (q3 = 0, ±π), and the Panda's joints 1 and 3 aligned (q2 = 0)
//! with the 6×6 Jacobian of its six distinct axes singular, found by bisection to rounding):
//! the command is finite and within the URDF limits, the analysis is finite (only κ may be
//! infinite), nothing panics, and the step allocates nothing.
//!
//! One test per controller kind; each prints one line with its count and outcome. CI runs
//! 2,000 states per kind; the long campaign is
//!
//! ```sh
//! SINGULAR_FUZZ_CASES=1000000 cargo test --release -p singular-tests --test fuzz_states -- --test-threads 1
//! ```
//!
//! (`SINGULAR_FUZZ_SEED=<u64>` explores another stream, and a failure prints its seed and case;
//! `SINGULAR_FUZZ_SECONDS=<s>` stops each kind at a wall-clock budget and reports the count run.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::PI;
use std::io::Write;
use std::time::Instant;

use nalgebra::{DVector, Matrix6, Rotation3, Vector3};
use singular_analysis::{ArmStructure, SingularityData, Sinusoid};
use singular_control::{
    goal::{Line, MinJerk, OrientationProfile},
    solution::CommandKind,
    spec::ControllerSpec,
    stack::ControlStack,
};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::{ModelOptions, RobotModel};
use singular_tests::{
    example_robot_data_share, fuzz_cases, fuzz_deadline, fuzz_seed, python_with, SplitMix,
};

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

struct Counting;
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

/// A singular set: the joints it pins and the exact values they take on it, or (when `pool` is
/// not empty) whole configurations on it, computed once, one of which is drawn.
struct Manifold {
    name: &'static str,
    pins: Vec<(usize, Vec<f64>)>,
    pool: Vec<DVector<f64>>,
}

struct Arm {
    name: &'static str,
    model: RobotModel,
    task_toml: &'static str,
    manifolds: Vec<Manifold>,
}

/// Angles θ in (−π, π] with `f(θ) = 0` exactly (up to rounding).
fn zeros_of(f: &Sinusoid) -> Vec<f64> {
    let r = f.cos.hypot(f.sin);
    if r == 0.0 || f.constant.abs() > r {
        return Vec::new();
    }
    let phi = f.sin.atan2(f.cos);
    let a = (-f.constant / r).acos();
    let wrap = |x: f64| (x + PI).rem_euclid(2.0 * PI) - PI;
    vec![wrap(phi + a), wrap(phi - a)]
}

fn load(rel: &str) -> RobotModel {
    RobotModel::from_file(
        singular_tests::workspace_root().join("robots").join(rel),
        &ModelOptions::default(),
    )
    .expect("robot loads")
}

fn ntu(name: &'static str, rel: &str, with_zero: bool) -> Arm {
    let model = load(rel);
    let arm = ArmStructure::detect(&model).expect("3-1-2 structure");
    let mut manifolds = vec![
        Manifold {
            name: "s2=0",
            pins: vec![(1, zeros_of(&arm.shoulder))],
            pool: Vec::new(),
        },
        Manifold {
            name: "c5=0",
            pins: vec![(4, zeros_of(&arm.wrist))],
            pool: Vec::new(),
        },
        Manifold {
            name: "f1=0",
            pins: vec![(3, zeros_of(&arm.elbow_internal))],
            pool: Vec::new(),
        },
        Manifold {
            name: "f2=0",
            pins: vec![(3, zeros_of(&arm.elbow_boundary))],
            pool: Vec::new(),
        },
    ];
    if with_zero {
        manifolds.push(Manifold {
            name: "q=0",
            pins: (0..6).map(|j| (j, vec![0.0])).collect(),

            pool: Vec::new(),
        });
    }
    for m in &manifolds {
        assert!(
            m.pins.iter().all(|(_, v)| !v.is_empty()),
            "{name} {}: no zero",
            m.name
        );
    }
    Arm {
        name,
        model,
        task_toml: "",
        manifolds,
    }
}

/// The UR5 and the Panda of example-robot-data (none, after a loud `SKIPPED` line, when pip
/// cannot install it; a panic instead under `SINGULAR_REQUIRE_PY=1`).
fn published_arms() -> Vec<Arm> {
    let what = "fuzz_states (UR5, Panda)";
    let Some(share) = python_with(&[], what).and_then(|py| example_robot_data_share(&py, what))
    else {
        return Vec::new();
    };
    let load = |rel: &str, tip: &str| {
        let path = share.join("example-robot-data/robots").join(rel);
        let options = ModelOptions {
            tip: Some(tip.to_string()),
            ..Default::default()
        };
        RobotModel::from_file(&path, &options).unwrap_or_else(|e| panic!("{e}"))
    };
    let panda = load("panda_description/urdf/panda.urdf", "panda_link8");
    let pool = panda_singular_pool(&panda, 64);
    vec![
        Arm {
            name: "ur5",
            model: load("ur_description/urdf/ur5_robot.urdf", "tool0"),
            task_toml: "",
            manifolds: vec![
                // wrist_2 = 0, ±π: wrist_1 and wrist_3 parallel
                Manifold {
                    name: "q5=0,π",
                    pins: vec![(4, vec![0.0, PI, -PI])],
                    pool: Vec::new(),
                },
                // elbow = 0, ±π: the arm stretched or folded
                Manifold {
                    name: "q3=0,π",
                    pins: vec![(2, vec![0.0, PI, -PI])],
                    pool: Vec::new(),
                },
            ],
        },
        Arm {
            name: "panda",
            model: panda,
            task_toml: "",
            manifolds: vec![Manifold {
                name: "q2=0 det=0",
                pins: Vec::new(),
                pool,
            }],
        },
    ]
}

/// det of the Panda's 6×6 Jacobian of its six distinct axes at `q` with q2 = 0 (joints 1 and 3
/// aligned, so their columns are equal and J has rank 6 exactly when this is non-zero).
fn panda_det(model: &RobotModel, kin: &mut KinematicsData, q: &DVector<f64>) -> f64 {
    update_kinematics(model, kin, q, &DVector::zeros(q.len()));
    let cols = [0, 1, 3, 4, 5, 6];
    Matrix6::from_fn(|r, c| kin.jacobian[(r, cols[c])]).determinant()
}

/// `count` Panda configurations with q2 = 0 on which the Jacobian loses rank: q4 is bisected
/// to rounding between grid points where the determinant of the six distinct axes changes
/// sign, the other joints drawn at random within their limits.
fn panda_singular_pool(model: &RobotModel, count: usize) -> Vec<DVector<f64>> {
    let mut rng = SplitMix(0x9a4d_a000);
    let mut kin = KinematicsData::new(model);
    let (lo, hi): (Vec<f64>, Vec<f64>) = model
        .joints()
        .iter()
        .map(|j| (j.limits.lower, j.limits.upper))
        .unzip();
    let grid = 24;
    let at = |k: usize| lo[3] + (hi[3] - lo[3]) * k as f64 / grid as f64;
    let mut pool = Vec::with_capacity(count);
    while pool.len() < count {
        let mut q = DVector::from_fn(model.dof(), |j, _| rng.range(lo[j], hi[j]));
        q[1] = 0.0;
        let mut sign_at = |q4: f64| {
            q[3] = q4;
            panda_det(model, &mut kin, &q).signum()
        };
        let Some(k) = (0..grid).find(|&k| sign_at(at(k)) != sign_at(at(k + 1))) else {
            continue;
        };
        let (mut a, mut b) = (at(k), at(k + 1));
        let sa = sign_at(a);
        loop {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if sign_at(m) == sa {
                a = m;
            } else {
                b = m;
            }
        }
        q[3] = a;
        pool.push(q);
    }
    pool
}

fn arms() -> Vec<Arm> {
    let mut arms = vec![
        ntu("ntu_arm", "ntu_arm/ntu_arm.urdf", false),
        ntu("ntu_arm_ideal", "ntu_arm/ntu_arm_ideal.urdf", true),
        Arm {
            name: "planar_3r",
            model: load("planar_3r/planar_3r.urdf"),
            task_toml: "task = \"planar\"",
            manifolds: vec![
                Manifold {
                    name: "θ2=0",
                    pins: vec![(1, vec![0.0])],
                    pool: Vec::new(),
                },
                Manifold {
                    name: "θ2=π",
                    pins: vec![(1, vec![PI, -PI])],
                    pool: Vec::new(),
                },
            ],
        },
        Arm {
            name: "puma560",
            model: load("puma560/puma560.urdf"),
            task_toml: "",
            manifolds: vec![Manifold {
                name: "q5=0",
                pins: vec![(4, vec![0.0])],
                pool: Vec::new(),
            }],
        },
    ];
    arms.extend(published_arms());
    arms
}

/// Fills `q`, `qd` and returns the goal and the manifold drawn (`None`: a generic state).
fn draw(
    rng: &mut SplitMix,
    arm: &Arm,
    q: &mut DVector<f64>,
    qd: &mut DVector<f64>,
) -> Option<usize> {
    for (j, joint) in arm.model.joints().iter().enumerate() {
        let l = &joint.limits;
        let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
            (l.lower, l.upper)
        } else {
            (-PI, PI)
        };
        let v = if l.velocity.is_finite() {
            l.velocity
        } else {
            10.0
        };
        q[j] = rng.range(lo, hi);
        qd[j] = match rng.below(10) {
            0 => 0.0,
            1 => rng.range(-3.0, 3.0) * v,
            _ => rng.range(-1.0, 1.0) * v,
        };
    }
    // 80 % exactly on a singular set
    if rng.below(5) == 0 {
        return None;
    }
    let k = rng.below(arm.manifolds.len());
    let pool = &arm.manifolds[k].pool;
    if !pool.is_empty() {
        q.copy_from(&pool[rng.below(pool.len())]);
    }
    for (j, values) in &arm.manifolds[k].pins {
        q[*j] = values[rng.below(values.len())];
    }
    if arm.manifolds[k].name == "q=0" && rng.below(2) == 0 {
        qd.fill(0.0);
    }
    Some(k)
}

fn random_rotation(rng: &mut SplitMix, scale: f64) -> Rotation3<f64> {
    let axis = Vector3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
    );
    Rotation3::new(axis * scale)
}

/// A minimum-jerk line from near the tip to an offset of random scale (up to far out of reach),
/// with a random orientation change, started at a random time so the step can land anywhere on
/// it.
fn goal(rng: &mut SplitMix, kin: &KinematicsData) -> Line {
    let p = kin.world_from_tip.translation.vector;
    let r = kin.world_from_tip.rotation.to_rotation_matrix();
    let scale = [0.0, 1e-6, 1e-3, 0.05, 0.5, 5.0][rng.below(6)];
    let off = |rng: &mut SplitMix| {
        Vector3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ) * scale
    };
    let from = p + off(rng) * 0.1;
    let to = p + off(rng);
    let s0 = [0.0, 0.01, 0.5, 3.0][rng.below(4)];
    let r0 = r * random_rotation(rng, s0);
    let s1 = [0.0, 0.3, 3.0][rng.below(3)];
    let r1 = r0 * random_rotation(rng, s1);
    Line {
        from,
        to,
        timing: MinJerk {
            start: rng.range(-0.5, 0.2),
            duration: [1e-3, 0.1, 1.0][rng.below(3)],
        },
        orientation: if rng.below(2) == 0 {
            OrientationProfile::Fixed(r0)
        } else {
            OrientationProfile::slerp(r0, r1)
        },
    }
}

fn analysis_is_finite(sd: &SingularityData) -> bool {
    let r = &sd.report;
    [
        r.sigma_min,
        r.sigma_min_scaled,
        r.manipulability,
        r.manipulability_scaled,
        r.inverse_condition_scaled,
    ]
    .iter()
    .chain(r.raw.sigma.iter())
    .chain(r.scaled.sigma.iter())
    .chain(r.raw.u.iter())
    .chain(r.raw.v.iter())
    .all(|x| x.is_finite())
        && r.det.is_none_or(|d| d.is_finite())
        && !r.condition_number.is_nan()
}

fn fuzz_kind(kind: &str) {
    let cases = fuzz_cases(2000);
    let seed = fuzz_seed() ^ kind.bytes().fold(0u64, |h, b| h.rotate_left(7) ^ b as u64);
    let mut rng = SplitMix(seed);
    let arms = arms();
    struct Live<'a> {
        arm: &'a Arm,
        stack: ControlStack<Line>,
        kin: KinematicsData,
        q: DVector<f64>,
        qd: DVector<f64>,
        hits: Vec<u64>,
    }
    let mut live: Vec<Live<'_>> = Vec::new();
    for arm in &arms {
        let spec: ControllerSpec =
            toml::from_str(&format!("kind = \"{kind}\"\n{}", arm.task_toml)).expect("spec");
        let Ok(ctrl) = spec.build(&arm.model) else {
            continue;
        };
        let n = arm.model.dof();
        let mut kin = KinematicsData::new(&arm.model);
        update_kinematics(&arm.model, &mut kin, &DVector::zeros(n), &DVector::zeros(n));
        let first_goal = goal(&mut SplitMix(1), &kin);
        let stack = ControlStack::new(&arm.model, ctrl, first_goal, 1e-3).expect("stack");
        live.push(Live {
            arm,
            stack,
            kin,
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            hits: vec![0; arm.manifolds.len()],
        });
    }
    assert!(
        live.len() >= 2,
        "{kind}: builds on only {} of the arms",
        live.len()
    );
    let started = Instant::now();
    let deadline = fuzz_deadline();
    let mut run = 0usize;
    let (mut failures, mut alloc_steps, mut singular, mut steps) = (0u64, 0u64, 0u64, 0u64);
    let mut first: Vec<String> = Vec::new();
    let warm_up = 4 * live.len();
    for case in 0..cases {
        if case % 1024 == 0 && deadline.is_some_and(|d| Instant::now() > d) {
            break;
        }
        run += 1;
        let which = case % live.len();
        let l = &mut live[which];
        let model = &l.arm.model;
        let on = draw(&mut rng, l.arm, &mut l.q, &mut l.qd);
        if let Some(k) = on {
            l.hits[k] += 1;
            singular += 1;
        }
        // the goal is drawn around the tip at q (the test's own FK); the tick does its own
        update_kinematics(model, &mut l.kin, &l.q, &l.qd);
        *l.stack.goal_mut() = goal(&mut rng, &l.kin);
        if rng.below(16) == 0 {
            l.stack.reset();
        }
        let mut problem: Option<String> = None;
        let t0 = rng.range(0.0, 1.0);
        for k in 0..3 {
            let before = allocs();
            let sol = l.stack.tick(t0 + 1e-3 * k as f64, &l.q, &l.qd);
            let allocated = allocs() - before;
            steps += 1;
            if allocated > 0 && case >= warm_up {
                alloc_steps += 1;
                problem.get_or_insert(format!("tick allocated {allocated} times"));
            }
            if let Some(j) = sol.command.iter().position(|x| !x.is_finite()) {
                problem.get_or_insert(format!("non-finite command[{j}]"));
            }
            for (j, c) in sol.command.iter().enumerate() {
                let lim = &model.joints()[j].limits;
                let lim = match sol.kind {
                    CommandKind::JointTorque => lim.effort,
                    CommandKind::JointVelocity => lim.velocity,
                };
                if c.abs() > lim * (1.0 + 1e-9) {
                    problem.get_or_insert(format!("command[{j}] = {c} beyond limit {lim}"));
                }
            }
        }
        if problem.is_none() && !analysis_is_finite(l.stack.analysis()) {
            problem = Some("analysis not finite".into());
        }
        if let Some(p) = problem {
            failures += 1;
            if first.len() < 5 {
                first.push(format!(
                    "case {case} ({} {}) q = {:?} q̇ = {:?}: {p}",
                    l.arm.name,
                    on.map_or("generic", |k| l.arm.manifolds[k].name),
                    l.q.as_slice(),
                    l.qd.as_slice()
                ));
            }
        }
    }
    let per_set: Vec<String> = live
        .iter()
        .flat_map(|l| {
            l.arm
                .manifolds
                .iter()
                .zip(&l.hits)
                .map(move |(m, h)| format!("{} {} {h}", l.arm.name, m.name))
        })
        .collect();
    let _ = writeln!(
        std::io::stderr(),
        "fuzz_states {kind}: {run} of {cases} states ({singular} exactly singular: {}), {steps} steps, {failures} failures, {alloc_steps} allocating steps, {:.1} s, seed {seed:#x}",
        per_set.join(", "),
        started.elapsed().as_secs_f64()
    );
    assert!(
        failures == 0,
        "{kind}: {failures} of {run} states failed (seed {seed:#x}); first: {}",
        first.join(" | ")
    );
    // the draw really is on the manifolds: 80 % ± a generous margin
    assert!(
        singular * 10 >= run as u64 * 7,
        "{kind}: only {singular} of {run} states singular"
    );
}

macro_rules! kinds {
    ($($kind:ident),*) => {
        $(
            #[test]
            fn $kind() {
                fuzz_kind(stringify!($kind));
            }
        )*
        #[test]
        fn every_kind_has_a_test() {
            let mut ours = vec![$(stringify!($kind)),*];
            let mut all = ControllerSpec::KINDS.to_vec();
            ours.sort();
            all.sort();
            assert_eq!(ours, all);
        }
    };
}

kinds!(
    pinv,
    dls,
    dls_variable,
    sr_inverse,
    dls_selective,
    svf,
    sc_adjoint,
    virtual_control,
    osc,
    osc_dls,
    osc_svf,
    osc_type2
);

#[test]
fn manifold_zeros_are_exact() {
    // the drawn angles make their factor vanish to rounding
    for arm in arms().iter().filter(|a| a.name.starts_with("ntu")) {
        let s = ArmStructure::detect(&arm.model).unwrap();
        for (f, name) in [
            (s.shoulder, "s2"),
            (s.wrist, "c5"),
            (s.elbow_internal, "f1"),
            (s.elbow_boundary, "f2"),
        ] {
            for th in zeros_of(&f) {
                assert!(
                    f.eval(th).abs() <= 1e-15 * f.amplitude().max(1.0),
                    "{} {name}({th}) = {}",
                    arm.name,
                    f.eval(th)
                );
            }
        }
    }
}

#[test]
fn published_manifolds_are_singular() {
    // every state drawn on a UR5 or Panda set has a rank-deficient Jacobian (to rounding), and
    // the generic ones do not
    let mut rng = SplitMix(fuzz_seed());
    for arm in arms().iter().filter(|a| ["ur5", "panda"].contains(&a.name)) {
        let n = arm.model.dof();
        let (mut q, mut qd) = (DVector::zeros(n), DVector::zeros(n));
        let mut kin = KinematicsData::new(&arm.model);
        let (mut on, mut off) = (0, 0);
        for _ in 0..400 {
            let drawn = draw(&mut rng, arm, &mut q, &mut qd);
            update_kinematics(&arm.model, &mut kin, &q, &DVector::zeros(n));
            let sv = kin.jacobian.clone().singular_values();
            let ratio = sv.min() / sv.max();
            match drawn {
                Some(k) => {
                    on += 1;
                    assert!(
                        ratio < 1e-12,
                        "{} {}: σ_min/σ_max = {ratio:e} at q = {:?}",
                        arm.name,
                        arm.manifolds[k].name,
                        q.as_slice()
                    );
                }
                None => off += usize::from(ratio > 1e-6),
            }
        }
        assert!(
            on >= 250 && off >= 40,
            "{}: {on} singular, {off} generic",
            arm.name
        );
    }
}
