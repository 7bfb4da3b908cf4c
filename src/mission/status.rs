//! A mission's life cycle, as the service keeps it: planned, then active (or paused), then
//! ended, by the pilot or by the surfacing that completes the plan.

use serde::{Deserialize, Serialize};

/// A mission's life-cycle state (`?status=` filters on it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum MissionStatus {
    Planned,
    Active,
    Paused,
    Ended,
}

impl MissionStatus {
    pub const ALL: [MissionStatus; 4] = [
        MissionStatus::Planned,
        MissionStatus::Active,
        MissionStatus::Paused,
        MissionStatus::Ended,
    ];

    /// The word stored and shown (`planned`, `active`, `paused`, `ended`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Planned => "planned",
            Self::Active => "active",
            Self::Paused => "paused",
            Self::Ended => "ended",
        }
    }

    /// The status a stored word names, if any.
    pub fn parse(word: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.as_str() == word)
    }

    /// Being flown: the glider's reports drive it (at most one such mission per glider).
    pub fn is_flown(self) -> bool {
        matches!(self, Self::Active | Self::Paused)
    }
}

impl std::fmt::Display for MissionStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_reads_back_from_its_word_and_serde_agrees() {
        for s in MissionStatus::ALL {
            assert_eq!(MissionStatus::parse(s.as_str()), Some(s));
            assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
        }
        assert_eq!(MissionStatus::parse("Active"), None);
        assert!(MissionStatus::Paused.is_flown() && !MissionStatus::Ended.is_flown());
    }
}
