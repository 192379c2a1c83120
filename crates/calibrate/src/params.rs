//! The parameters (the five wobble errors and the four site errors),
//! subsets of them and their bounds.

use serde::{Deserialize, Serialize};
use wobble_motion::{ErrorParameters, PARAMETER_COUNT};

/// One of the parameters: the five wobble errors (interchange §3) and the
/// four site errors of a patch test (§3b).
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
    /// Boresight roll, rad (§3b).
    BoresightRoll,
    /// Boresight pitch, rad (§3b).
    BoresightPitch,
    /// Boresight heading, rad (§3b).
    BoresightHeading,
    /// Surface sound speed error, m/s (§3b).
    SurfaceSoundSpeed,
}

impl Parameter {
    /// All nine, in the order of [`ErrorParameters::to_all_array`].
    pub const ALL: [Parameter; PARAMETER_COUNT] = [
        Parameter::Latency,
        Parameter::RollScale,
        Parameter::YawMisalignment,
        Parameter::LeverArmX,
        Parameter::LeverArmY,
        Parameter::BoresightRoll,
        Parameter::BoresightPitch,
        Parameter::BoresightHeading,
        Parameter::SurfaceSoundSpeed,
    ];
    /// The five wobble parameters of §3.
    pub const WOBBLE: [Parameter; 5] = [
        Parameter::Latency,
        Parameter::RollScale,
        Parameter::YawMisalignment,
        Parameter::LeverArmX,
        Parameter::LeverArmY,
    ];
    /// Position in [`ErrorParameters::to_all_array`] (the first five are
    /// also [`ErrorParameters::to_array`]'s).
    pub fn index(self) -> usize {
        self as usize
    }
    /// Whether this is one of the §3b site errors.
    pub fn is_site(self) -> bool {
        self.index() >= 5
    }
    /// The short name used on the command line.
    pub fn cli_name(self) -> &'static str {
        [
            "latency",
            "roll_scale",
            "yaw_misalignment",
            "lever_arm_x",
            "lever_arm_y",
            "boresight_roll",
            "boresight_pitch",
            "boresight_heading",
            "surface_sound_speed",
        ][self.index()]
    }
    /// The key used in files (`latency_s`, ...; angles in degrees in files).
    pub fn file_key(self) -> &'static str {
        [
            "latency_s",
            "roll_scale",
            "yaw_misalignment_deg",
            "lever_arm_error_x_m",
            "lever_arm_error_y_m",
            "boresight_roll_deg",
            "boresight_pitch_deg",
            "boresight_heading_deg",
            "surface_sound_speed_error_m_per_s",
        ][self.index()]
    }
    /// Whether the parameter is an angle (radians inside, degrees in files
    /// and on screen).
    pub fn is_angle(self) -> bool {
        matches!(
            self,
            Parameter::YawMisalignment
                | Parameter::BoresightRoll
                | Parameter::BoresightPitch
                | Parameter::BoresightHeading
        )
    }
    /// Converts an SI value to the unit of files (° for angles, else SI).
    pub fn to_file(self, si: f64) -> f64 {
        if self.is_angle() { si.to_degrees() } else { si }
    }
    /// Converts an SI value to the unit shown to people (ms, -, °, m, m/s).
    pub fn to_display(self, si: f64) -> f64 {
        match self {
            Parameter::Latency => si * 1e3,
            _ => self.to_file(si),
        }
    }
    /// The unit shown to people.
    pub fn display_unit(self) -> &'static str {
        ["ms", "", "deg", "m", "m", "deg", "deg", "deg", "m/s"][self.index()]
    }
    /// A typical size of the parameter, used to scale finite differences
    /// and tolerances.
    pub fn typical_step(self) -> f64 {
        [1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-3, 1e-3, 1e-3, 0.1][self.index()]
    }
}

/// A subset of the parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ParameterSet([bool; PARAMETER_COUNT]);

impl Default for ParameterSet {
    /// The five wobble parameters.
    fn default() -> Self {
        Self::wobble()
    }
}

impl ParameterSet {
    /// The five wobble parameters of §3 (what one line can observe).
    pub fn wobble() -> Self {
        Self::from_members(&Parameter::WOBBLE)
    }
    /// All nine: the five and the §3b site errors (`--solve site`).
    pub fn site() -> Self {
        Self([true; PARAMETER_COUNT])
    }
    /// None.
    pub fn none() -> Self {
        Self([false; PARAMETER_COUNT])
    }
    /// The set of `members`.
    pub fn from_members(members: &[Parameter]) -> Self {
        members.iter().fold(Self::none(), |s, p| s.with(*p))
    }
    /// With `p` added.
    pub fn with(mut self, p: Parameter) -> Self {
        self.0[p.index()] = true;
        self
    }
    /// With `p` removed.
    pub fn without(mut self, p: Parameter) -> Self {
        self.0[p.index()] = false;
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
    /// The wobble members (the §3b site errors removed).
    pub fn wobble_part(&self) -> Self {
        Self::from_members(&self.members().into_iter().filter(|p| !p.is_site()).collect::<Vec<_>>())
    }
    /// Whether any §3b site error is a member.
    pub fn has_site(&self) -> bool {
        self.members().iter().any(|p| p.is_site())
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
        let mut all = fixed.to_all_array();
        for (value, p) in x.iter().zip(self.members()) {
            all[p.index()] = *value;
        }
        ErrorParameters::from_all_array(all)
    }
    /// The members' values of `params`.
    pub fn project(&self, params: &ErrorParameters) -> Vec<f64> {
        let all = params.to_all_array();
        self.members().iter().map(|p| all[p.index()]).collect()
    }
}

impl std::str::FromStr for ParameterSet {
    type Err = String;
    /// Comma-separated names (command-line or file names), or `site` for
    /// all nine.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut set = Self::none();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            if name == "site" {
                set = Self::site();
                continue;
            }
            let p = Parameter::ALL
                .into_iter()
                .find(|p| p.cli_name() == name || p.file_key() == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = Parameter::ALL.iter().map(|p| p.cli_name()).collect();
                    format!(
                        "unknown parameter `{name}` (expected any of {}, or site for all)",
                        names.join(", ")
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

/// Search bounds for each parameter (SI units: s, -, rad, m, m, rad, rad,
/// rad, m/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// (lower, upper) per parameter in [`Parameter::ALL`] order.
    pub ranges: [(f64, f64); PARAMETER_COUNT],
}

impl Default for Bounds {
    /// Latency ±50 ms, roll scale 0.95–1.05, yaw misalignment ±5°, lever
    /// arms ±3 m, boresight angles ±5°, surface sound speed error ±30 m/s.
    fn default() -> Self {
        let five = 5f64.to_radians();
        Self {
            ranges: [
                (-0.05, 0.05),
                (0.95, 1.05),
                (-five, five),
                (-3.0, 3.0),
                (-3.0, 3.0),
                (-five, five),
                (-five, five),
                (-five, five),
                (-30.0, 30.0),
            ],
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
        let site: ParameterSet = "site".parse().expect("parses");
        assert_eq!(site.len(), 9);
        assert_eq!(site.wobble_part(), ParameterSet::wobble());
        let one: ParameterSet = "boresight_heading_deg,surface_sound_speed".parse().expect("parses");
        assert_eq!(
            one.members(),
            vec![Parameter::BoresightHeading, Parameter::SurfaceSoundSpeed]
        );
        let q = one.expand(&[0.01, 2.0], &ErrorParameters::PAPER_COMBINED);
        assert_eq!(q.boresight_heading_rad, 0.01);
        assert_eq!(q.surface_sound_speed_error_m_per_s, 2.0);
        assert_eq!(q.latency_s, ErrorParameters::PAPER_COMBINED.latency_s);
        assert!("".parse::<ParameterSet>().is_err());
    }
}
