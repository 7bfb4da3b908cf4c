//! Reading a plan's text (TOML or JSON) into a [`MissionPlan`], and the error every step of
//! reading and checking a plan reports: the file, the field at fault (with its line when the
//! parser knows it) and what is wrong.

use super::MissionPlan;

/// A plan that could not be read or does not make sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {field}: {message}")]
pub struct PlanError {
    /// The file (or "built-in plan").
    pub origin: String,
    /// Where in the plan, e.g. `segments[2].navigation_profile`.
    pub field: String,
    pub message: String,
}

/// Plan file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanFormat {
    Toml,
    Json,
}

impl PlanFormat {
    /// From a file name's extension (`.toml`, `.json`).
    pub fn from_path(path: &str) -> Option<Self> {
        let lower = path.to_ascii_lowercase();
        if lower.ends_with(".toml") {
            Some(Self::Toml)
        } else if lower.ends_with(".json") {
            Some(Self::Json)
        } else {
            None
        }
    }
}

impl MissionPlan {
    /// Parses a plan's text. `origin` names it in errors.
    pub fn parse(text: &str, format: PlanFormat, origin: &str) -> Result<Self, PlanError> {
        let error = |field: String, message: String| PlanError {
            origin: origin.into(),
            field,
            message,
        };
        match format {
            PlanFormat::Toml => {
                let de = toml::Deserializer::new(text);
                serde_path_to_error::deserialize(de).map_err(|e| {
                    let path = e.path().to_string();
                    let inner = e.into_inner();
                    let line = inner
                        .span()
                        .map(|span| text[..span.start.min(text.len())].matches('\n').count() + 1);
                    let field = match (path.as_str(), line) {
                        ("." | "", Some(line)) => format!("line {line}"),
                        ("." | "", None) => "plan".into(),
                        (path, Some(line)) => format!("{path} (line {line})"),
                        (path, None) => path.to_string(),
                    };
                    error(field, inner.message().to_string())
                })
            }
            PlanFormat::Json => {
                let de = &mut serde_json::Deserializer::from_str(text);
                serde_path_to_error::deserialize(de).map_err(|e| {
                    let path = e.path().to_string();
                    let inner = e.into_inner();
                    let field = if path == "." || path.is_empty() {
                        format!("line {}", inner.line())
                    } else {
                        format!("{path} (line {})", inner.line())
                    };
                    error(field, inner.to_string())
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::segment;
    use super::*;
    use crate::mission::plan::WaypointRef;

    #[test]
    fn a_plan_without_segments_parses_and_keeps_the_omission() {
        let text = crate::mission::scenarios::NICE_CALVI_TOML;
        let cut = &text[..text.find("[[segments]]").unwrap()];
        let plan = MissionPlan::parse(cut, PlanFormat::Toml, "cut.toml").unwrap();
        assert!(plan.segments.is_empty());
        assert_eq!(
            plan.segments_to_fly("cut.toml").unwrap(),
            vec![segment(WaypointRef::Index(0), WaypointRef::Index(1))]
        );
        let again = MissionPlan::parse(
            &toml::to_string_pretty(&plan).unwrap(),
            PlanFormat::Toml,
            "again.toml",
        )
        .unwrap();
        assert_eq!(again, plan);
    }
}
