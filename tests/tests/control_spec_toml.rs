//! Pins the data side: every controller kind deserialises from a scenario TOML table
//! (`kind = "…"`, serde defaults for every omitted field, unknown fields rejected), builds on
//! the NTU arm, and invalid parameters fail at build time with an error naming the field;
//! non-finite or mismatched inputs (a NaN state, another task's or a stale analysis, a state
//! of the wrong length given to the stack) give `Status::InvalidInput`, never a panic.

mod common;

use common::*;
use nalgebra::DVector;
use singular_analysis::{analyze, AnalysisParams, SingularityData, TaskSpace};
use singular_control::{
    controller::StepContext,
    error::ControllerError,
    goal::{Goal, GoalSpec, Hold, Reference},
    solution::{ModeTracker, Status},
    spec::ControllerSpec,
    stack::ControlStack,
    torque::osc_type2::OscType2Params,
};

const EXAMPLES: &[&str] = &[
    "kind = \"pinv\"\nrank_tolerance = 1e-6\ngain = 20.0",
    "kind = \"dls\"\ndamping = 0.05\ngain = 20.0\ntask = \"full\"",
    "kind = \"dls_variable\"\nlambda_max = 0.1\nepsilon = 0.05",
    "kind = \"sr_inverse\"\nk0 = 0.01\nw0 = 0.01",
    "kind = \"dls_selective\"\nlambda_max = 0.1\nepsilon = 0.05\nall_small_modes = true",
    "kind = \"svf\"\nnu = 10.0\nsigma0 = 0.005",
    "kind = \"sc_adjoint\"\nv_max = 0.5\nomega_max = 2.0\nqd_max = 3.0\nvicinity = 0.035\ncancel = true",
    "kind = \"virtual_control\"\nepsilon = 0.035\nnull_input = \"align\"\nnull_gain = 2.0",
    "kind = \"osc\"\ngains = { k_p = 400.0, k_v = 40.0 }",
    "kind = \"osc_dls\"\nlambda_max = 0.1\nepsilon = 0.05\n[gains]\nk_p = 400.0\nk_v = 40.0",
    "kind = \"osc_svf\"\nnu = 10.0\nsigma0 = 0.005\ngains.k_p = 400.0\ngains.k_v = 40.0",
    "kind = \"osc_type2\"\nepsilon_boundary = 0.0872\nepsilon_internal = 0.035\nhysteresis = 1.2\nboundary_jacobian = \"last_full_rank\"\nnull_space_motion = true\nk_potential = 2.0\nblend = false",
];

#[test]
fn every_kind_deserialises_and_builds() {
    let model = ntu_ideal();
    assert_eq!(EXAMPLES.len(), ControllerSpec::KINDS.len());
    for (text, kind) in EXAMPLES.iter().zip(ControllerSpec::KINDS) {
        let spec: ControllerSpec = toml::from_str(text).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(spec.kind(), kind);
        let ctrl = spec.build(&model).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(ctrl.kind(), kind);
        assert_eq!(ctrl.command_kind(), spec.command_kind());
        assert_eq!(ctrl.task(), TaskSpace::full());
        // the bare kind alone uses the documented defaults
        let bare: ControllerSpec = toml::from_str(&format!("kind = \"{kind}\"")).unwrap();
        assert_eq!(bare, ControllerSpec::default_for(kind).unwrap());
        // round trip through serde
        let back: ControllerSpec = toml::from_str(&toml::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
    }
    assert!(ControllerSpec::default_for("nope").is_none());
}

#[test]
fn nested_in_a_scenario_table() {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Scenario {
        controller: ControllerSpec,
        goal: GoalSpec,
    }
    let s: Scenario = toml::from_str(
        r#"
        [controller]
        kind = "osc_type2"
        null_space_motion = false

        [controller.gains]
        k_p = 400.0
        k_v = 40.0

        [goal]
        kind = "line"
        frame = "base"
        to = [0.6, 0.0, 0.0]
        duration = 0.8
        "#,
    )
    .unwrap();
    assert!(matches!(
        s.controller,
        ControllerSpec::OscType2(OscType2Params {
            null_space_motion: false,
            ..
        })
    ));
    assert!(matches!(s.goal, GoalSpec::Line(_)));
}

#[test]
fn invalid_parameters_name_the_field() {
    let model = ntu_ideal();
    let cases = [
        ("kind = \"dls\"\ndamping = -0.1", "damping"),
        ("kind = \"dls\"\ndamping = nan", "damping"),
        ("kind = \"dls_variable\"\nepsilon = 0.0", "epsilon"),
        ("kind = \"svf\"\nsigma0 = 0.5", "sigma0"),
        ("kind = \"sr_inverse\"\nk0 = inf", "k0"),
        ("kind = \"sc_adjoint\"\nhysteresis = 0.5", "hysteresis"),
        ("kind = \"sc_adjoint\"\nv_max = -1.0", "v_max"),
        ("kind = \"virtual_control\"\nnull_gain = -2.0", "null_gain"),
        ("kind = \"osc\"\ngains.k_p = -1.0", "gains.k_p"),
        ("kind = \"osc_svf\"\nk_v = -1.0", "gains.k_v"),
        ("kind = \"osc_dls\"\nlambda_max = 0.0", "lambda_max"),
        (
            "kind = \"osc_type2\"\nepsilon_internal = nan",
            "epsilon_internal",
        ),
        ("kind = \"osc_type2\"\nelbow_joint = 9", "elbow_joint"),
        ("kind = \"osc_type2\"\nblend_low = 1.5", "blend_low"),
    ];
    for (text, field) in cases {
        let spec: ControllerSpec = toml::from_str(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        match spec.build(&model) {
            Err(ControllerError::InvalidParameter { field: f, .. }) => {
                assert_eq!(f, field, "{text}")
            }
            Err(e) => panic!("{text}: unexpected error {e}"),
            Ok(_) => panic!("{text}: must fail"),
        }
        let msg = spec.build(&model).err().unwrap().to_string();
        assert!(msg.contains(field), "{msg}");
    }
    // unknown fields and kinds are rejected by serde
    assert!(toml::from_str::<ControllerSpec>("kind = \"dls\"\ndampin = 0.1").is_err());
    assert!(toml::from_str::<ControllerSpec>("kind = \"magic\"").is_err());
    assert!(toml::from_str::<ControllerSpec>("kind = \"dls\"\ntask = \"spherical\"").is_err());
    // the SC method needs a square task Jacobian
    let planar = planar_3r();
    let sc: ControllerSpec = toml::from_str("kind = \"sc_adjoint\"").unwrap();
    assert!(matches!(
        sc.build(&planar),
        Err(ControllerError::NotSquare {
            rows: 6,
            dof: 3,
            ..
        })
    ));
    let sc: ControllerSpec = toml::from_str("kind = \"sc_adjoint\"\ntask = \"planar\"").unwrap();
    assert!(sc.build(&planar).is_ok());
}

#[test]
fn bad_inputs_are_a_status_not_a_panic() {
    let model = ntu_ideal();
    let params = AnalysisParams::for_model(&model);
    let goal = Goal::Hold(Hold {
        reference: Reference::at_rest(
            nalgebra::Vector3::new(0.3, 0.0, 0.0),
            nalgebra::Rotation3::identity(),
        ),
    });
    for kind in ControllerSpec::KINDS {
        let mut ctrl = ControllerSpec::default_for(kind)
            .unwrap()
            .build(&model)
            .unwrap();
        let mut kin = singular_kinematics::KinematicsData::new(&model);
        let mut data = SingularityData::new(&model, TaskSpace::full());
        // NaN state
        let q = DVector::from_element(6, f64::NAN);
        singular_kinematics::update_kinematics(&model, &mut kin, &q, &DVector::zeros(6));
        analyze(&model, &kin, &params, &mut data);
        let ctx = context(&model, &kin, &data, &params, &goal);
        let sol = ctrl.step(&ctx);
        assert_eq!(sol.status, Status::InvalidInput, "{kind} on NaN");
        assert!(sol.command.iter().all(|x| *x == 0.0));
        // an analysis for another task or another state is refused
        let mut other = SingularityData::new(&model, TaskSpace::position());
        let q = qdeg(&[10.0, 50.0, 0.0, -60.0, 10.0, 0.0]);
        singular_kinematics::update_kinematics(&model, &mut kin, &q, &DVector::zeros(6));
        analyze(&model, &kin, &params, &mut other);
        let ctx = context(&model, &kin, &other, &params, &goal);
        assert_eq!(
            ctrl.step(&ctx).status,
            Status::InvalidInput,
            "{kind} with a mismatched analysis"
        );
        analyze(&model, &kin, &params, &mut data);
        let q2 = qdeg(&[11.0, 50.0, 0.0, -60.0, 10.0, 0.0]);
        singular_kinematics::update_kinematics(&model, &mut kin, &q2, &DVector::zeros(6));
        let ctx = context(&model, &kin, &data, &params, &goal);
        assert_eq!(
            ctrl.step(&ctx).status,
            Status::InvalidInput,
            "{kind} with a stale analysis"
        );
    }
}

#[test]
fn a_state_of_the_wrong_length_is_refused_by_the_stack() {
    let model = ntu_ideal();
    let q = qdeg(&[10.0, 50.0, 0.0, -60.0, 10.0, 0.0]);
    let goal: GoalSpec = toml::from_str("kind = \"hold\"").unwrap();
    for kind in ControllerSpec::KINDS {
        let spec = ControllerSpec::default_for(kind).unwrap();
        let mut stack = ControlStack::from_specs(&model, &spec, &goal, &q, 1e-3).unwrap();
        let good = stack.tick(0.0, &q, &DVector::zeros(6)).clone();
        assert_ne!(good.status, Status::InvalidInput, "{kind} at a valid state");
        let pose = stack.kinematics().world_from_tip;
        for (qa, qda) in [
            (DVector::zeros(5), DVector::zeros(6)),
            (DVector::zeros(7), DVector::zeros(6)),
            (q.clone(), DVector::zeros(5)),
            (q.clone(), DVector::zeros(0)),
        ] {
            let sol = stack.tick(1e-3, &qa, &qda);
            assert_eq!(
                sol.status,
                Status::InvalidInput,
                "{kind}: q {} q̇ {}",
                qa.len(),
                qda.len()
            );
            assert_eq!(sol.command.len(), 6);
            assert!(
                sol.command.iter().all(|x| *x == 0.0),
                "{kind}: a refused tick commands zero"
            );
            assert_eq!(sol.kind, good.kind);
        }
        // the kinematics keep the last good state, and the next good tick works
        assert_eq!(stack.kinematics().world_from_tip, pose, "{kind}");
        let again = stack.tick(2e-3, &q, &DVector::zeros(6));
        assert_ne!(
            again.status,
            Status::InvalidInput,
            "{kind} after a refused tick"
        );
    }
}

/// A step context at t = 0 put together by hand: these checks feed the controller data no
/// `ControlStack` would build (NaN, another task, a stale analysis).
fn context<'a>(
    model: &'a singular_model::RobotModel,
    kin: &'a singular_kinematics::KinematicsData,
    analysis: &'a SingularityData,
    analysis_params: &'a AnalysisParams,
    goal: &'a Goal,
) -> StepContext<'a> {
    StepContext::new(model, kin, analysis, analysis_params, goal, 0.0, 1e-3)
}

#[test]
fn status_names_and_mode_changes() {
    let names: Vec<_> = Status::ALL.iter().map(|s| s.name()).collect();
    assert_eq!(
        names,
        [
            "tracking",
            "near_singular",
            "saturated",
            "boundary_fold_back",
            "resuming",
            "internal_collapsed",
            "self_motion",
            "escape_through",
            "boundary_motion",
            "invalid_input",
            "reflect"
        ]
    );
    for (i, s) in Status::ALL.iter().enumerate() {
        assert_eq!(s.code() as usize, i);
        assert_eq!(s.to_string(), s.name());
    }
    let mut m = ModeTracker::default();
    let seq = [
        Status::Tracking,
        Status::Saturated,
        Status::Tracking,
        Status::BoundaryFoldBack,
        Status::BoundaryFoldBack,
        Status::Resuming,
        Status::Tracking,
    ];
    let changes: Vec<_> = seq
        .iter()
        .filter_map(|s| m.update(*s))
        .map(|t| t.to.name())
        .collect();
    assert_eq!(
        changes,
        ["tracking", "boundary_fold_back", "resuming", "tracking"]
    );
}

/// The torque family's gains: the flat keys of the older format load into the same
/// `[gains]` table; giving both is an error naming the key; unknown keys stay errors.
#[test]
fn flat_gain_keys_still_load_and_both_forms_at_once_is_an_error() {
    for kind in ["osc", "osc_dls", "osc_svf", "osc_type2"] {
        let flat: ControllerSpec = toml::from_str(&format!(
            "kind = \"{kind}\"\nk_p = 100.0\nk_v = 20.0\nk_p_orientation = 50.0\nnull_damping = 0.5"
        ))
        .unwrap_or_else(|e| panic!("{kind}: {e}"));
        let nested: ControllerSpec = toml::from_str(&format!(
            "kind = \"{kind}\"\nnull_damping = 0.5\n[gains]\nk_p = 100.0\nk_v = 20.0\nk_p_orientation = 50.0"
        ))
        .unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(flat, nested, "{kind}");
        assert_ne!(flat, ControllerSpec::default_for(kind).unwrap(), "{kind}");
        let both = toml::from_str::<ControllerSpec>(&format!(
            "kind = \"{kind}\"\nk_v = 20.0\ngains.k_p = 100.0"
        ))
        .expect_err("flat and nested at once must fail")
        .to_string();
        assert!(
            both.contains("`k_v`") && both.contains("gains"),
            "{kind}: {both}"
        );
        let unknown = toml::from_str::<ControllerSpec>(&format!("kind = \"{kind}\"\nk_q = 1.0"))
            .expect_err("unknown key must fail")
            .to_string();
        assert!(unknown.contains("k_q"), "{kind}: {unknown}");
        let unknown_gain =
            toml::from_str::<ControllerSpec>(&format!("kind = \"{kind}\"\ngains.k_q = 1.0"));
        assert!(unknown_gain.is_err(), "{kind}");
    }
}
