//! Controllers as data: the serde tagged enum a scenario TOML deserialises, and
//! [`ControllerSpec::build`].
//!
//! ```
//! use singular_control::spec::ControllerSpec;
//! let spec: ControllerSpec = toml::from_str(r#"
//!     kind = "dls_variable"
//!     lambda_max = 0.1
//!     epsilon = 0.05
//! "#).unwrap();
//! let model = singular_model::sample::planar(&[1.0, 1.0, 1.0]);
//! // a 6-row task on a planar arm is allowed for damped methods; here use the planar rows
//! let spec: ControllerSpec = toml::from_str("kind = \"svf\"\ntask = \"planar\"").unwrap();
//! let ctrl = spec.build(&model).unwrap();
//! assert_eq!(ctrl.kind(), "svf");
//! ```

use serde::{Deserialize, Serialize};
use singular_analysis::TaskSpace;
use singular_model::RobotModel;

use crate::controller::Controller;
use crate::error::ControllerError;
use crate::solution::CommandKind;
use crate::torque::gains::with_flat_gains;
use crate::torque::osc::{Osc, OscParams};
use crate::torque::osc_dls::{OscDls, OscDlsParams};
use crate::torque::osc_svf::{OscSvf, OscSvfParams};
use crate::torque::osc_type2::{OscType2, OscType2Params};
use crate::velocity::dls::{Dls, DlsParams};
use crate::velocity::dls_selective::{DlsSelective, DlsSelectiveParams};
use crate::velocity::dls_variable::{DlsVariable, DlsVariableParams};
use crate::velocity::pinv::{Pinv, PinvParams};
use crate::velocity::resolved_rate::ResolvedRate;
use crate::velocity::sc_adjoint::{ScAdjoint, ScAdjointParams};
use crate::velocity::sr_inverse::{SrInverse, SrInverseParams};
use crate::velocity::svf::{Svf, SvfParams};
use crate::velocity::virtual_control::{VirtualControl, VirtualControlParams};

/// Which controller, with its parameters (every field has a serde default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Pseudo-inverse resolved rate (reference).
    Pinv(PinvParams),
    /// Constant-λ DLS (Wampler), Cholesky.
    Dls(DlsParams),
    /// Variable damping (λ² law of theory §8).
    DlsVariable(DlsVariableParams),
    /// Nakamura–Hanafusa SR-inverse.
    SrInverse(SrInverseParams),
    /// Selective damping of the smallest mode.
    DlsSelective(DlsSelectiveParams),
    /// Singular value filtering (Colomé–Torras).
    Svf(SvfParams),
    /// Singularity-consistent adjoint method (Tsumaki et al. (1997)).
    ScAdjoint(ScAdjointParams),
    /// Mamunuzzaman and Mareczek's (2023) virtual control.
    VirtualControl(VirtualControlParams),
    /// Operational-space control (pseudo-inverse of Λ⁻¹).
    Osc(#[serde(deserialize_with = "with_flat_gains")] OscParams),
    /// OSC with DLS damping of Λ⁻¹ (type-I baseline).
    OscDls(#[serde(deserialize_with = "with_flat_gains")] OscDlsParams),
    /// OSC on the SVF-filtered Jacobian (type-I baseline).
    OscSvf(#[serde(deserialize_with = "with_flat_gains")] OscSvfParams),
    /// The type-II paper's type-II algorithm.
    OscType2(#[serde(deserialize_with = "with_flat_gains")] OscType2Params),
}

impl ControllerSpec {
    /// Every kind name, in declaration order.
    pub const KINDS: [&'static str; 12] = [
        "pinv",
        "dls",
        "dls_variable",
        "sr_inverse",
        "dls_selective",
        "svf",
        "sc_adjoint",
        "virtual_control",
        "osc",
        "osc_dls",
        "osc_svf",
        "osc_type2",
    ];

    /// The default spec of a kind (`None` for an unknown name).
    pub fn default_for(kind: &str) -> Option<Self> {
        Some(match kind {
            "pinv" => ControllerSpec::Pinv(Default::default()),
            "dls" => ControllerSpec::Dls(Default::default()),
            "dls_variable" => ControllerSpec::DlsVariable(Default::default()),
            "sr_inverse" => ControllerSpec::SrInverse(Default::default()),
            "dls_selective" => ControllerSpec::DlsSelective(Default::default()),
            "svf" => ControllerSpec::Svf(Default::default()),
            "sc_adjoint" => ControllerSpec::ScAdjoint(Default::default()),
            "virtual_control" => ControllerSpec::VirtualControl(Default::default()),
            "osc" => ControllerSpec::Osc(Default::default()),
            "osc_dls" => ControllerSpec::OscDls(Default::default()),
            "osc_svf" => ControllerSpec::OscSvf(Default::default()),
            "osc_type2" => ControllerSpec::OscType2(Default::default()),
            _ => return None,
        })
    }

    /// The kind name.
    pub fn kind(&self) -> &'static str {
        match self {
            ControllerSpec::Pinv(_) => "pinv",
            ControllerSpec::Dls(_) => "dls",
            ControllerSpec::DlsVariable(_) => "dls_variable",
            ControllerSpec::SrInverse(_) => "sr_inverse",
            ControllerSpec::DlsSelective(_) => "dls_selective",
            ControllerSpec::Svf(_) => "svf",
            ControllerSpec::ScAdjoint(_) => "sc_adjoint",
            ControllerSpec::VirtualControl(_) => "virtual_control",
            ControllerSpec::Osc(_) => "osc",
            ControllerSpec::OscDls(_) => "osc_dls",
            ControllerSpec::OscSvf(_) => "osc_svf",
            ControllerSpec::OscType2(_) => "osc_type2",
        }
    }

    /// Velocity or torque.
    pub fn command_kind(&self) -> CommandKind {
        match self {
            ControllerSpec::Osc(_)
            | ControllerSpec::OscDls(_)
            | ControllerSpec::OscSvf(_)
            | ControllerSpec::OscType2(_) => CommandKind::JointTorque,
            _ => CommandKind::JointVelocity,
        }
    }

    /// The task rows (build the `SingularityData` with the same).
    pub fn task(&self) -> TaskSpace {
        match self {
            ControllerSpec::Pinv(p) => p.task,
            ControllerSpec::Dls(p) => p.task,
            ControllerSpec::DlsVariable(p) => p.task,
            ControllerSpec::SrInverse(p) => p.task,
            ControllerSpec::DlsSelective(p) => p.task,
            ControllerSpec::Svf(p) => p.task,
            ControllerSpec::ScAdjoint(p) => p.task,
            ControllerSpec::VirtualControl(p) => p.task,
            ControllerSpec::Osc(p) => p.task,
            ControllerSpec::OscDls(p) => p.task,
            ControllerSpec::OscSvf(p) => p.task,
            ControllerSpec::OscType2(p) => p.task,
        }
        .task_space()
    }

    /// Validates the parameters and builds the controller for `model` (all buffers sized).
    pub fn build(&self, model: &RobotModel) -> Result<Box<dyn Controller>, ControllerError> {
        let task = self.task();
        Ok(match self {
            ControllerSpec::Pinv(p) => {
                p.validate()?;
                Box::new(ResolvedRate::new(model, task, Pinv { params: *p })?)
            }
            ControllerSpec::Dls(p) => {
                p.validate()?;
                Box::new(ResolvedRate::new(model, task, Dls { params: *p })?)
            }
            ControllerSpec::DlsVariable(p) => {
                p.validate()?;
                Box::new(ResolvedRate::new(model, task, DlsVariable { params: *p })?)
            }
            ControllerSpec::SrInverse(p) => {
                p.validate()?;
                Box::new(ResolvedRate::new(model, task, SrInverse { params: *p })?)
            }
            ControllerSpec::DlsSelective(p) => {
                p.validate()?;
                Box::new(ResolvedRate::new(model, task, DlsSelective { params: *p })?)
            }
            ControllerSpec::Svf(p) => {
                p.validate()?;
                Box::new(ResolvedRate::new(model, task, Svf { params: *p })?)
            }
            ControllerSpec::ScAdjoint(p) => {
                Box::new(ResolvedRate::new(model, task, ScAdjoint::new(model, *p)?)?)
            }
            ControllerSpec::VirtualControl(p) => Box::new(ResolvedRate::new(
                model,
                task,
                VirtualControl::new(model, *p)?,
            )?),
            ControllerSpec::Osc(p) => Box::new(Osc::new(model, *p)?),
            ControllerSpec::OscDls(p) => Box::new(OscDls::new(model, *p)?),
            ControllerSpec::OscSvf(p) => Box::new(OscSvf::new(model, *p)?),
            ControllerSpec::OscType2(p) => Box::new(OscType2::new(model, *p)?),
        })
    }
}
