//! What a run's environment is made of, as `--currents`, `--bathymetry` and `--density` name it:
//! parsed into an [`EnvironmentSpec`], then loaded for a mission's area and time window
//! ([`EnvironmentSpec::load`], in [`load`]) after the coverage rules of [`coverage`].
//!
//! The forms, and what each stands for:
//! - currents: `none`, `ligurian` (the synthetic scenario on its MEDSEA-like grid),
//!   `ligurian-analytic`, `uniform:EAST,NORTH` (m/s), or NetCDF files (comma-separated, globs
//!   allowed: a time series, or the two components in separate files);
//! - bathymetry: `none`, `ligurian`, `flat:DEPTH_M`, or one NetCDF grid;
//! - density: `standard`, a `depth_m,density_kg_m3` table, or logs whose CTD samples make a
//!   profile (read by a [`load::DensityLogReader`]: the vehicles' log parsers are above env).

pub mod coverage;
pub mod load;

use super::grid::Interpolation;
use std::path::PathBuf;
use std::str::FromStr;

/// A form that does not parse, saying what to write instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SpecError {
    pub message: String,
}

fn spec_error(message: String) -> SpecError {
    SpecError { message }
}

/// Comma-separated paths or glob patterns, trimmed.
fn patterns(list: &str) -> impl Iterator<Item = String> + '_ {
    list.split(',').map(|p| p.trim().to_string())
}

/// Where the currents come from.
#[derive(Debug, Clone, PartialEq)]
pub enum CurrentsSpec {
    /// Still water (`none`).
    None,
    /// The synthetic Ligurian Sea sampled on its MEDSEA-like grid (`ligurian`).
    LigurianGridded,
    /// The synthetic Ligurian Sea evaluated analytically (`ligurian-analytic`).
    LigurianAnalytic,
    /// The same current everywhere and always (`uniform:EAST,NORTH`).
    Uniform { east_mps: f64, north_mps: f64 },
    /// NetCDF files or glob patterns, empty entries dropped.
    Files(Vec<String>),
}

impl FromStr for CurrentsSpec {
    type Err = SpecError;

    fn from_str(spec: &str) -> Result<Self, SpecError> {
        Ok(match spec {
            "none" => Self::None,
            "ligurian" => Self::LigurianGridded,
            "ligurian-analytic" => Self::LigurianAnalytic,
            _ => match spec.strip_prefix("uniform:") {
                Some(pair) => {
                    let (east_mps, north_mps) = parse_uniform_pair(pair)?;
                    Self::Uniform {
                        east_mps,
                        north_mps,
                    }
                }
                None => Self::Files(patterns(spec).filter(|p| !p.is_empty()).collect()),
            },
        })
    }
}

/// `EAST,NORTH` of `uniform:EAST,NORTH`: two finite numbers.
fn parse_uniform_pair(pair: &str) -> Result<(f64, f64), SpecError> {
    let mut parts = pair.split(',').map(|p| p.trim().parse::<f64>());
    match (parts.next(), parts.next(), parts.next()) {
        (Some(Ok(a)), Some(Ok(b)), None) if a.is_finite() && b.is_finite() => Ok((a, b)),
        _ => Err(spec_error(format!(
            "uniform current '{pair}' must be two numbers separated by a comma, e.g. uniform:0.1,-0.05"
        ))),
    }
}

/// Where the seabed comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum BathymetrySpec {
    /// Deep water everywhere (`none`).
    None,
    /// The synthetic Ligurian Sea's seabed (`ligurian`).
    Ligurian,
    /// The same depth everywhere (`flat:DEPTH_M`).
    Flat { depth_m: f64 },
    /// One NetCDF grid.
    File(PathBuf),
}

impl FromStr for BathymetrySpec {
    type Err = SpecError;

    fn from_str(spec: &str) -> Result<Self, SpecError> {
        Ok(match spec {
            "none" => Self::None,
            "ligurian" => Self::Ligurian,
            _ => match spec.strip_prefix("flat:") {
                Some(depth) => Self::Flat {
                    depth_m: depth.trim().parse().map_err(|_| {
                        spec_error(format!(
                            "--bathymetry '{spec}': the depth must be a number of metres, e.g. flat:200"
                        ))
                    })?,
                },
                None => Self::File(PathBuf::from(spec)),
            },
        })
    }
}

/// Where the water's density comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum DensitySpec {
    /// The standard ocean (`standard`).
    Standard,
    /// One profile table, or logs with CTD samples: which, is known once the patterns are
    /// expanded.
    Files(Vec<String>),
}

impl FromStr for DensitySpec {
    type Err = SpecError;

    fn from_str(spec: &str) -> Result<Self, SpecError> {
        Ok(match spec {
            "standard" => Self::Standard,
            files => Self::Files(patterns(files).collect()),
        })
    }
}

/// What to do when a plan reaches beyond its current data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutsidePolicy {
    /// Refuse the run (`error`).
    #[default]
    Error,
    /// Hold the field at its edges and last time, and say so (`hold`).
    Hold,
}

impl OutsidePolicy {
    /// The forms, as options list them.
    pub const NAMES: [&'static str; 2] = ["error", "hold"];
}

impl FromStr for OutsidePolicy {
    type Err = SpecError;

    fn from_str(s: &str) -> Result<Self, SpecError> {
        match s {
            "error" => Ok(Self::Error),
            "hold" => Ok(Self::Hold),
            _ => Err(spec_error(format!(
                "--outside '{s}': give `error` (refuse a plan beyond the data) or `hold` (hold the field at its edges)"
            ))),
        }
    }
}

/// A run's environment as named: each part, the variable names to use where the files' own
/// attributes do not say, and the rules for gridded currents.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentSpec {
    pub currents: CurrentsSpec,
    /// The eastward and northward variables of the current files (found by `standard_name`
    /// when `None`).
    pub east_var: Option<String>,
    pub north_var: Option<String>,
    pub interpolation: Interpolation,
    pub outside: OutsidePolicy,
    pub bathymetry: BathymetrySpec,
    /// The bathymetry variable (found by `standard_name` or the usual names when `None`).
    pub bathymetry_var: Option<String>,
    pub density: DensitySpec,
}

impl EnvironmentSpec {
    /// The three parts from their forms, everything else at its default.
    pub fn parse(currents: &str, bathymetry: &str, density: &str) -> Result<Self, SpecError> {
        Ok(Self {
            currents: currents.parse()?,
            east_var: None,
            north_var: None,
            interpolation: Interpolation::default(),
            outside: OutsidePolicy::default(),
            bathymetry: bathymetry.parse()?,
            bathymetry_var: None,
            density: density.parse()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn every_currents_form_parses() {
        let cases = [
            ("none", CurrentsSpec::None),
            ("ligurian", CurrentsSpec::LigurianGridded),
            ("ligurian-analytic", CurrentsSpec::LigurianAnalytic),
            (
                "uniform:0.1,-0.05",
                CurrentsSpec::Uniform {
                    east_mps: 0.1,
                    north_mps: -0.05,
                },
            ),
            (
                "uniform: 0.2 , 0",
                CurrentsSpec::Uniform {
                    east_mps: 0.2,
                    north_mps: 0.0,
                },
            ),
            ("a.nc", CurrentsSpec::Files(strings(&["a.nc"]))),
            (
                "u.nc, v.nc,,data/*.nc",
                CurrentsSpec::Files(strings(&["u.nc", "v.nc", "data/*.nc"])),
            ),
        ];
        for (form, expected) in cases {
            assert_eq!(form.parse::<CurrentsSpec>(), Ok(expected), "{form}");
        }
    }

    #[test]
    fn a_uniform_current_needs_two_finite_numbers() {
        for (form, pair) in [
            ("uniform:0.1", "0.1"),
            ("uniform:0.1,0.2,0.3", "0.1,0.2,0.3"),
            ("uniform:east,north", "east,north"),
            ("uniform:inf,0", "inf,0"),
            ("uniform:NaN,0", "NaN,0"),
            ("uniform:", ""),
        ] {
            let err = form.parse::<CurrentsSpec>().unwrap_err();
            assert_eq!(
                err.message,
                format!(
                    "uniform current '{pair}' must be two numbers separated by a comma, e.g. uniform:0.1,-0.05"
                ),
                "{form}"
            );
        }
    }

    #[test]
    fn every_bathymetry_form_parses() {
        let cases = [
            ("none", BathymetrySpec::None),
            ("ligurian", BathymetrySpec::Ligurian),
            ("flat:200", BathymetrySpec::Flat { depth_m: 200.0 }),
            ("flat: 35.5", BathymetrySpec::Flat { depth_m: 35.5 }),
            ("gebco.nc", BathymetrySpec::File(PathBuf::from("gebco.nc"))),
        ];
        for (form, expected) in cases {
            assert_eq!(form.parse::<BathymetrySpec>(), Ok(expected), "{form}");
        }
    }

    #[test]
    fn a_flat_seabed_needs_a_depth_in_metres() {
        for form in ["flat:", "flat:deep", "flat:200m"] {
            let err = form.parse::<BathymetrySpec>().unwrap_err();
            assert_eq!(
                err.message,
                format!(
                    "--bathymetry '{form}': the depth must be a number of metres, e.g. flat:200"
                )
            );
        }
    }

    #[test]
    fn every_density_form_parses() {
        assert_eq!("standard".parse(), Ok(DensitySpec::Standard));
        assert_eq!(
            "cast.csv".parse(),
            Ok(DensitySpec::Files(strings(&["cast.csv"])))
        );
        assert_eq!(
            "logs/*.pld1.sub.*, extra.pld1.raw.3".parse(),
            Ok(DensitySpec::Files(strings(&[
                "logs/*.pld1.sub.*",
                "extra.pld1.raw.3"
            ])))
        );
    }

    #[test]
    fn the_outside_policy_is_error_or_hold() {
        assert_eq!("error".parse(), Ok(OutsidePolicy::Error));
        assert_eq!("hold".parse(), Ok(OutsidePolicy::Hold));
        for name in OutsidePolicy::NAMES {
            assert!(name.parse::<OutsidePolicy>().is_ok(), "{name}");
        }
        let err = "clamp".parse::<OutsidePolicy>().unwrap_err();
        assert!(
            err.message.contains("'clamp'") && err.message.contains("`hold`"),
            "{}",
            err.message
        );
    }

    #[test]
    fn a_spec_parses_its_three_parts_and_stops_at_the_first_bad_one() {
        let spec = EnvironmentSpec::parse("uniform:0.1,0", "flat:50", "standard").unwrap();
        assert_eq!(
            spec.currents,
            CurrentsSpec::Uniform {
                east_mps: 0.1,
                north_mps: 0.0
            }
        );
        assert_eq!(spec.bathymetry, BathymetrySpec::Flat { depth_m: 50.0 });
        assert_eq!(spec.density, DensitySpec::Standard);
        assert_eq!(spec.outside, OutsidePolicy::Error);
        let err = EnvironmentSpec::parse("none", "flat:x", "standard").unwrap_err();
        assert!(err.message.starts_with("--bathymetry 'flat:x'"), "{err}");
    }
}
