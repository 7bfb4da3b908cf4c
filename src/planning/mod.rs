//! Path planning on simulator costs: which plan is best, for one glider or a fleet.
//!
//! The simulator is the cost oracle. A [`graph::Graph`] of nodes (a grid over a box or a list of
//! places) is joined by legs; every leg is flown with the full simulator ([`cost::SimulatedCost`]:
//! glider, profile, payload, currents, seabed, compensation) for each navigation profile and
//! departure slot, in parallel, into a [`matrix::CostMatrix`] of time, energy and distance
//! through water and over ground. Planners minimise over it:
//!
//! - [`tour`]: coverage and Hamiltonian paths (lawn mower, exact Held–Karp, heuristic with
//!   2-opt and Or-opt) with a lower bound and the gap to it;
//! - [`route`]: the time-dependent fastest or least-energy route between two nodes, the profile
//!   chosen per leg, around [`nogo`] zones;
//! - [`fleet`]: k gliders sharing the nodes.
//!
//! [`planner`] runs them on a matrix and expands their answers into legs; [`planned`] turns a
//! path into a mission plan (and so a SeaExplorer `.msn`) and flies it end to end to confirm it;
//! [`export`] writes matrices as CSV, JSON and GeoJSON; [`demo`] is the reference paper's
//! experiment. Everything here is pure and deterministic: no files, no clock.

pub mod cost;
pub mod demo;
pub mod export;
pub mod fleet;
pub mod graph;
pub mod matrix;
pub mod nogo;
pub mod planned;
pub mod planner;
pub mod route;
pub mod tour;
