//! The five parameters, subsets of them and their bounds.

use serde::{Deserialize, Serialize};
use wobble_motion::ErrorParameters;

/// One of the five wobble parameters (interchange §3 names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Parameter {
    /// Latency, s.
    Latency,
    /// Roll scale.
    RollScale,
    /// Yaw misalignment, rad.
    YawMisalignment,
    /// Lever-arm error x, m.
    LeverArmX,
    /// Lever-arm error y, m.
    LeverArmY,
}

impl Parameter {
    /// All five, in the order of [`ErrorParameters::to_array`].
    pub const ALL: [Parameter; 5] = [
        Parameter::Latency,
        Parameter::RollScale,
        Parameter::YawMisalignment,
        Parameter::LeverArmX,
        Parameter::LeverArmY,
    ];
    /// Position in [`ErrorParameters::to_array`].
    pub fn index(self) -> usize {
        self as usize
    }
    /// The short name used on the command line.
    pub fn cli_name(self) -> &'static str {
        [
            "latency",
            "roll_scale",
            "yaw_misalignment",
            "lever_arm_x",
            "lever_arm_y",
        ][self.index()]
    }
    /// The key used in files (`latency_s`, ...; yaw in degrees in files).
    pub fn file_key(self) -> &'static str {
        [
            "latency_s",
            "roll_scale",
            "yaw_misalignment_deg",
            "lever_arm_error_x_m",
            "lever_arm_error_y_m",
        ][self.index()]
    }
    /// Converts an SI value to the unit shown to people (ms, -, °, m).
    pub fn to_display(self, si: f64) -> f64 {
        match self {
            Parameter::Latency => si * 1e3,
            Parameter::YawMisalignment => si.to_degrees(),
            _ => si,
        }
    }
    /// The unit shown to people.
    pub fn display_unit(self) -> &'static str {
        ["ms", "", "deg", "m", "m"][self.index()]
    }
    /// A typical size of the parameter, used to scale finite differences
    /// and tolerances.
    pub fn typical_step(self) -> f64 {
        [1e-3, 1e-3, 1e-3, 1e-2, 1e-2][self.index()]
    }
}

/// A subset of the five parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ParameterSet([bool; 5]);

impl Default for ParameterSet {
    fn default() -> Self {
        Self::all()
    }
}

impl ParameterSet {
    /// All five.
    pub fn all() -> Self {
        Self([true; 5])
    }
    /// None.
    pub fn none() -> Self {
        Self([false; 5])
    }
    /// With `p` added.
    pub fn with(mut self, p: Parameter) -> Self {
        self.0[p.index()] = true;
        self
    }
    /// Whether `p` is in the set.
    pub fn contains(&self, p: Parameter) -> bool {
        self.0[p.index()]
    }
    /// The members, in canonical order.
    pub fn members(&self) -> Vec<Parameter> {
        Parameter::ALL.into_iter().filter(|p| self.contains(*p)).collect()
    }
    /// Number of members.
    pub fn len(&self) -> usize {
        self.members().len()
    }
    /// Whether empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The full parameters for a vector of the members' values, the others
    /// taken from `fixed`.
    pub fn expand(&self, x: &[f64], fixed: &ErrorParameters) -> ErrorParameters {
        let mut all = fixed.to_array();
        for (value, p) in x.iter().zip(self.members()) {
            all[p.index()] = *value;
        }
        ErrorParameters::from_array(all)
    }
    /// The members' values of `params`.
    pub fn project(&self, params: &ErrorParameters) -> Vec<f64> {
        let all = params.to_array();
        self.members().iter().map(|p| all[p.index()]).collect()
    }
}

impl std::str::FromStr for ParameterSet {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mut set = Self::none();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let p = Parameter::ALL
                .into_iter()
                .find(|p| p.cli_name() == name || p.file_key() == name)
                .ok_or_else(|| {
                    format!(
                        "unknown parameter `{name}` (expected any of latency, roll_scale, yaw_misalignment, lever_arm_x, lever_arm_y)"
                    )
                })?;
            set = set.with(p);
        }
        if set.is_empty() {
            return Err("no parameter to solve".into());
        }
        Ok(set)
    }
}

/// Search bounds for each parameter (SI units: s, -, rad, m, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// (lower, upper) per parameter in [`Parameter::ALL`] order.
    pub ranges: [(f64, f64); 5],
}

impl Default for Bounds {
    /// Latency ±50 ms, roll scale 0.95–1.05, yaw misalignment ±5°, lever
    /// arms ±3 m.
    fn default() -> Self {
        let yaw = 5f64.to_radians();
        Self {
            ranges: [(-0.05, 0.05), (0.95, 1.05), (-yaw, yaw), (-3.0, 3.0), (-3.0, 3.0)],
        }
    }
}

impl Bounds {
    /// The bounds of a parameter.
    pub fn of(&self, p: Parameter) -> (f64, f64) {
        self.ranges[p.index()]
    }
    /// Whether `value` of `p` lies within 0.1 % of the bounds' width of
    /// either bound (the search stopped there, not at a minimum).
    pub fn on_bound(&self, p: Parameter, value: f64) -> bool {
        let (lo, hi) = self.of(p);
        let tol = 1e-3 * (hi - lo);
        value - lo < tol || hi - value < tol
    }
    /// The bounds of a set's members.
    pub fn for_set(&self, set: &ParameterSet) -> Vec<(f64, f64)> {
        set.members().iter().map(|p| self.of(*p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_expand() {
        let set: ParameterSet = "latency, lever_arm_y".parse().expect("parses");
        assert_eq!(set.members(), vec![Parameter::Latency, Parameter::LeverArmY]);
        let p = set.expand(&[0.01, 0.5], &ErrorParameters::NONE);
        assert_eq!(p.latency_s, 0.01);
        assert_eq!(p.lever_arm_error_y_m, 0.5);
        assert_eq!(p.roll_scale, 1.0);
        assert_eq!(set.project(&p), vec![0.01, 0.5]);
        assert!("latency,bogus".parse::<ParameterSet>().is_err());
        assert!("".parse::<ParameterSet>().is_err());
    }
}
