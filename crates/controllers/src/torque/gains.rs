//! The task-space PD gains of the torque family (`[controller.gains]`), shared by OSC,
//! OSC-DLS, OSC-SVF and type-II, and the one place that still reads the flat gain keys of
//! the older scenario format (`k_p = 400.0` next to `kind`).

use std::collections::BTreeMap;

use nalgebra::Vector6;
use serde::de::{Error as _, IgnoredAny};
use serde::{Deserialize, Deserializer, Serialize};

use crate::error::non_negative;
use crate::error::ControllerError;

/// Task-space PD gains: `F* = ẍ_d + K_v (ẋ_d − ẋ) + K_p e`, linear rows first.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OscGains {
    /// K_p on the position error (1/s²). Default 400 [STAND-IN: ω_n = 20 rad/s].
    pub k_p: f64,
    /// K_v on the linear velocity error (1/s). Default 40 [STAND-IN: critically damped].
    pub k_v: f64,
    /// K_p on the orientation error (1/s²); default = `k_p`.
    pub k_p_orientation: Option<f64>,
    /// K_v on the angular velocity error (1/s); default = `k_v`.
    pub k_v_orientation: Option<f64>,
}

impl Default for OscGains {
    fn default() -> Self {
        OscGains {
            k_p: 400.0,
            k_v: 40.0,
            k_p_orientation: None,
            k_v_orientation: None,
        }
    }
}

impl OscGains {
    /// Checks every gain (error fields `gains.k_p`, …).
    pub fn validate(&self) -> Result<(), ControllerError> {
        non_negative("gains.k_p", self.k_p)?;
        non_negative("gains.k_v", self.k_v)?;
        if let Some(v) = self.k_p_orientation {
            non_negative("gains.k_p_orientation", v)?;
        }
        if let Some(v) = self.k_v_orientation {
            non_negative("gains.k_v_orientation", v)?;
        }
        Ok(())
    }

    /// `(K_p, K_v)` per 6-vector row (linear rows first).
    pub fn per_row(&self) -> (Vector6<f64>, Vector6<f64>) {
        let kpo = self.k_p_orientation.unwrap_or(self.k_p);
        let kvo = self.k_v_orientation.unwrap_or(self.k_v);
        (
            Vector6::new(self.k_p, self.k_p, self.k_p, kpo, kpo, kpo),
            Vector6::new(self.k_v, self.k_v, self.k_v, kvo, kvo, kvo),
        )
    }
}

/// Parameters that hold an [`OscGains`] table.
pub(crate) trait HasGains {
    fn gains_mut(&mut self) -> &mut OscGains;
}

/// Deserialises torque-controller parameters `T` written either way: the nested `[gains]`
/// table, or the flat keys `k_p`, `k_v`, `k_p_orientation`, `k_v_orientation` of the older
/// format (converted here, nowhere else). Both at once is an error naming the flat key.
pub(crate) fn with_flat_gains<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + HasGains,
{
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields, bound = "T: Deserialize<'de>")]
    struct Compat<T> {
        k_p: Option<f64>,
        k_v: Option<f64>,
        k_p_orientation: Option<f64>,
        k_v_orientation: Option<f64>,
        /// Every other key, seen without consuming it (to tell whether `gains` was given).
        #[serde(flatten)]
        keys: BTreeMap<String, IgnoredAny>,
        #[serde(flatten)]
        params: T,
    }
    let c = Compat::<T>::deserialize(d)?;
    let flat = [
        ("k_p", c.k_p),
        ("k_v", c.k_v),
        ("k_p_orientation", c.k_p_orientation),
        ("k_v_orientation", c.k_v_orientation),
    ];
    let mut params = c.params;
    if let Some((name, _)) = flat.iter().find(|(_, v)| v.is_some()) {
        if c.keys.contains_key("gains") {
            return Err(D::Error::custom(format!(
                "`{name}` given both flat and in `[gains]`: write the gains once, as `gains.{name}`"
            )));
        }
    }
    let g = params.gains_mut();
    let [(_, kp), (_, kv), (_, kpo), (_, kvo)] = flat;
    if let Some(v) = kp {
        g.k_p = v;
    }
    if let Some(v) = kv {
        g.k_v = v;
    }
    if kpo.is_some() {
        g.k_p_orientation = kpo;
    }
    if kvo.is_some() {
        g.k_v_orientation = kvo;
    }
    Ok(params)
}
