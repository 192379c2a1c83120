//! Option values by name, as Python passes them (the CLI parses its own
//! arguments with clap, whose refusals name the flag).

use crate::{AppError, Bank, SandWaves, Surface};
use wobble_calibrate::{GlobalMethod, ParameterSet};
use wobble_formats::Heads;
use wobble_sim::{SitePattern, SonarKind};

/// `em2040` or `em1002`, in any case.
pub fn sonar(name: &str) -> Result<SonarKind, AppError> {
    match name.to_ascii_lowercase().as_str() {
        "em2040" => Ok(SonarKind::Em2040),
        "em1002" => Ok(SonarKind::Em1002),
        other => Err(AppError::UnknownSonar(other.into())),
    }
}

/// `reciprocal`, `cross` or `star`.
pub fn pattern(name: &str) -> Result<SitePattern, AppError> {
    match name {
        "reciprocal" => Ok(SitePattern::Reciprocal),
        "cross" => Ok(SitePattern::Cross),
        "star" => Ok(SitePattern::Star),
        other => Err(AppError::UnknownPattern(other.into())),
    }
}

/// `de`, `ga` or `none`.
pub fn method(name: &str) -> Result<GlobalMethod, AppError> {
    name.parse().map_err(|reason| AppError::InvalidMethod {
        value: name.into(),
        reason,
    })
}

/// Comma-separated parameter names, or `site` for all nine.
pub fn solve(names: &str) -> Result<ParameterSet, AppError> {
    names.parse().map_err(|reason| AppError::InvalidSolve {
        value: names.into(),
        reason,
    })
}

/// A line's surface: `plane` or `quadric`.
pub fn line_surface(name: &str) -> Result<Surface, AppError> {
    match name {
        "plane" => Ok(Surface::Plane),
        "quadric" => Ok(Surface::Quadric),
        other => Err(AppError::InvalidSurface(other.into())),
    }
}

/// A joint calibration's surface: `plane`, `quadric` or `seabed` (one
/// shared seabed surface).
pub fn joint_surface(name: &str) -> Result<Surface, AppError> {
    match name {
        "seabed" => Ok(Surface::Seabed),
        "plane" | "quadric" => line_surface(name),
        other => Err(AppError::InvalidJointSurface(other.into())),
    }
}

/// Receive heads: a number from 1, or `all` (in any case).
pub fn heads(text: &str) -> Result<Heads, AppError> {
    if text.eq_ignore_ascii_case("all") {
        return Ok(Heads::All);
    }
    match text.parse::<u8>() {
        Ok(n) if n >= 1 => Ok(Heads::One(n)),
        _ => Err(AppError::InvalidHead(text.into())),
    }
}

/// Two or three finite numbers.
fn two_or_three(name: &'static str, usage: &'static str, values: &[f64]) -> Result<(f64, f64, Option<f64>), AppError> {
    if !(2..=3).contains(&values.len()) || !values.iter().all(|v| v.is_finite()) {
        return Err(AppError::InvalidNumbers { name, usage });
    }
    Ok((values[0], values[1], values.get(2).copied()))
}

/// `(amplitude m, wavelength m[, crest direction degrees from north])`.
pub fn sand_waves(values: &[f64]) -> Result<SandWaves, AppError> {
    let (amplitude_m, wavelength_m, crests_deg) = two_or_three(
        "sand_waves",
        "(amplitude m, wavelength m[, crest direction degrees from north]) of finite numbers",
        values,
    )?;
    Ok(SandWaves {
        amplitude_m,
        wavelength_m,
        crests_deg,
    })
}

/// `(height m, width m[, crest direction degrees from north])`.
pub fn bank(values: &[f64]) -> Result<Bank, AppError> {
    let (height_m, width_m, crest_direction_deg) = two_or_three(
        "bank",
        "(height m, width m[, crest direction degrees from north]) of finite numbers",
        values,
    )?;
    Ok(Bank {
        height_m,
        width_m,
        crest_direction_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_bad_ones_are_refused_in_the_parsers_words() {
        assert_eq!(sonar("EM1002").ok(), Some(SonarKind::Em1002));
        assert_eq!(pattern("star").ok(), Some(SitePattern::Star));
        assert_eq!(solve("site").ok(), Some(ParameterSet::site()));
        let message = |e: AppError| e.to_string();
        assert_eq!(
            sonar("em712").map_err(message).err().as_deref(),
            Some("unknown sonar `em712` (expected em2040 or em1002)")
        );
        assert!(
            method("sa")
                .map_err(message)
                .err()
                .is_some_and(|m| m.contains("unknown method `sa` (expected de, ga or none)"))
        );
        assert!(
            solve("latency,pitch")
                .map_err(message)
                .err()
                .is_some_and(|m| m.contains("unknown parameter `pitch`"))
        );
        assert!(
            line_surface("cubic")
                .map_err(message)
                .err()
                .is_some_and(|m| m.contains("expected plane or quadric"))
        );
        assert!(pattern("ring").is_err());
        assert_eq!(joint_surface("seabed").ok(), Some(Surface::Seabed));
        assert_eq!(joint_surface("plane").ok(), Some(Surface::Plane));
        assert!(
            joint_surface("cubic")
                .map_err(message)
                .err()
                .is_some_and(|m| m.contains("expected plane, quadric or seabed"))
        );
        assert_eq!(heads("ALL").ok(), Some(Heads::All));
        assert_eq!(heads("2").ok(), Some(Heads::One(2)));
        assert_eq!(
            heads("0").map_err(message).err().as_deref(),
            Some("`0` is not a receive head: give 1, 2, … or all")
        );
        assert_eq!(
            sand_waves(&[0.3, 25.0]).ok(),
            Some(SandWaves {
                amplitude_m: 0.3,
                wavelength_m: 25.0,
                crests_deg: None
            })
        );
        assert!(sand_waves(&[0.3]).is_err() && bank(&[1.0, f64::NAN]).is_err());
    }
}
