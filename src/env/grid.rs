//! Regular gridded fields in memory: 4-D currents (time, depth, lat, lon) and 2-D bathymetry.
//!
//! Axes may be non-uniform (ocean models space depth levels unevenly). Queries outside an axis
//! are clamped to its end values: the field is held constant beyond the data. Missing values
//! (NaN over land or below the seabed) never reach the caller: interpolation uses the valid
//! neighbours only and falls back to zero where there are none, and counts such samples.
//!
//! This file holds the axes (and longitudes on a circle); [`currents`] the 4-D current field,
//! [`bathymetry`] the 2-D seabed, [`curvilinear`] currents on ocean models' own grids (2-D
//! latitude/longitude, staggered components, levels that vary from column to column).

pub mod bathymetry;
pub mod currents;
pub mod curvilinear;

use serde::{Deserialize, Serialize};

/// How a gridded field is sampled between its nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// The value of the nearest node in every dimension: cheapest.
    Nearest,
    /// Multilinear in all dimensions.
    #[default]
    Linear,
}

impl std::str::FromStr for Interpolation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "nearest" => Ok(Self::Nearest),
            "linear" => Ok(Self::Linear),
            other => Err(format!(
                "unknown interpolation '{other}': use 'nearest' or 'linear'"
            )),
        }
    }
}

/// Problems building a grid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GridError {
    #[error("axis '{axis}' is empty")]
    EmptyAxis { axis: &'static str },
    #[error("axis '{axis}' has a non-finite value at index {index}")]
    NonFiniteAxis { axis: &'static str, index: usize },
    #[error("axis '{axis}' is not strictly ascending at index {index}")]
    NotAscending { axis: &'static str, index: usize },
    #[error("'{name}' holds {got} values but the axes need {expected}")]
    WrongLength {
        name: &'static str,
        expected: usize,
        got: usize,
    },
}

/// One coordinate axis: strictly ascending values, with a fast path when evenly spaced.
#[derive(Debug, Clone)]
pub struct Axis {
    values: Vec<f64>,
    /// `Some((first, 1/step))` when the spacing is uniform.
    uniform: Option<(f64, f64)>,
}

/// Where a coordinate falls on an axis: the two bracketing indices and the weight of the upper.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bracket {
    lower: usize,
    upper: usize,
    upper_weight: f64,
}

impl Bracket {
    fn nearest(&self) -> usize {
        if self.upper_weight >= 0.5 {
            self.upper
        } else {
            self.lower
        }
    }
}

impl Axis {
    pub fn new(axis: &'static str, values: Vec<f64>) -> Result<Self, GridError> {
        if values.is_empty() {
            return Err(GridError::EmptyAxis { axis });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(GridError::NonFiniteAxis { axis, index });
        }
        if let Some(index) = values.windows(2).position(|w| w[1] <= w[0]) {
            return Err(GridError::NotAscending {
                axis,
                index: index + 1,
            });
        }
        let uniform = if values.len() >= 2 {
            let step = (values[values.len() - 1] - values[0]) / (values.len() - 1) as f64;
            let tolerance = step.abs() * 1e-9;
            values
                .windows(2)
                .all(|w| ((w[1] - w[0]) - step).abs() <= tolerance)
                .then_some((values[0], 1.0 / step))
        } else {
            None
        };
        Ok(Self { values, uniform })
    }

    /// An evenly spaced axis of `count` values from `first` with `step`.
    pub fn regular(
        axis: &'static str,
        first: f64,
        step: f64,
        count: usize,
    ) -> Result<Self, GridError> {
        Self::new(axis, (0..count).map(|i| first + step * i as f64).collect())
    }

    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    pub fn first(&self) -> f64 {
        self.values[0]
    }

    pub fn last(&self) -> f64 {
        self.values[self.values.len() - 1]
    }

    /// "61 latitude (42.000–44.500°)": count, name and range, for summaries.
    pub fn summary(&self, name: &str, unit: &str, decimals: usize) -> String {
        format!(
            "{} {name} ({:.decimals$}–{:.decimals$}{unit})",
            self.len(),
            self.first(),
            self.last()
        )
    }

    fn bracket(&self, x: f64) -> Bracket {
        let n = self.values.len();
        if n == 1 || x.is_nan() || x <= self.values[0] {
            return Bracket {
                lower: 0,
                upper: 0,
                upper_weight: 0.0,
            };
        }
        if x >= self.values[n - 1] {
            return Bracket {
                lower: n - 1,
                upper: n - 1,
                upper_weight: 0.0,
            };
        }
        let lower = match self.uniform {
            Some((first, inv_step)) => (((x - first) * inv_step) as usize).min(n - 2),
            // partition_point: the first index whose value exceeds x, minus one.
            None => self.values.partition_point(|&v| v <= x) - 1,
        };
        let (a, b) = (self.values[lower], self.values[lower + 1]);
        Bracket {
            lower,
            upper: lower + 1,
            upper_weight: (x - a) / (b - a),
        }
    }
}

/// Longitudes on a circle: queries in any turn are moved into the axis's, and a global axis
/// interpolates across its seam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonWrap {
    first: f64,
    last: f64,
    periodic: bool,
}

impl LonWrap {
    /// For an ascending longitude axis.
    pub fn for_axis(axis: &Axis) -> Self {
        let (first, last) = (axis.first(), axis.last());
        let step = if axis.len() > 1 {
            (last - first) / (axis.len() - 1) as f64
        } else {
            360.0
        };
        Self {
            first,
            last,
            periodic: axis.len() > 1 && last - first + step >= 360.0 - 1e-6 * step,
        }
    }

    fn bracket(&self, axis: &Axis, lon: f64) -> Bracket {
        let mut q = self.first + (lon - self.first).rem_euclid(360.0);
        if q > self.last {
            if self.periodic {
                let n = axis.len();
                let gap = self.first + 360.0 - self.last;
                return Bracket {
                    lower: n - 1,
                    upper: 0,
                    upper_weight: ((q - self.last) / gap).clamp(0.0, 1.0),
                };
            }
            // Beyond a regional grid: hold the nearer edge.
            if self.first + 360.0 - q < q - self.last {
                q -= 360.0;
            }
        }
        axis.bracket(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_axes_are_refused() {
        assert_eq!(
            Axis::new("depth", vec![0.0, 2.0, 2.0]).unwrap_err(),
            GridError::NotAscending {
                axis: "depth",
                index: 2
            }
        );
        assert_eq!(
            Axis::new("lat", vec![0.0, f64::NAN]).unwrap_err(),
            GridError::NonFiniteAxis {
                axis: "lat",
                index: 1
            }
        );
    }

    #[test]
    fn non_uniform_axis_brackets_by_search() {
        let a = Axis::new("depth", vec![1.0, 3.0, 7.0, 20.0]).unwrap();
        assert!(a.uniform.is_none());
        let b = a.bracket(10.0);
        assert_eq!((b.lower, b.upper), (2, 3));
        assert!((b.upper_weight - 3.0 / 13.0).abs() < 1e-12);
    }
}
