//! The SeaExplorer's own planning files, read into mission plans: a `.msn` mission file into a
//! [`MissionPlan`](crate::mission::MissionPlan) ([`msn`]), and a `seapayload.cfg` payload
//! configuration into a [`PayloadProfile`](crate::mission::plan::PayloadProfile)
//! ([`seapayload`]). They live with the mission, not the vehicle, because what they produce is
//! a plan; the vehicle's own syntax they use (the `saw(...)` profile, NMEA positions) comes from
//! [`crate::vehicle::seaexplorer`].

pub mod msn;
pub mod seapayload;
