//! glidepath: an underwater glider mission simulator.
//!
//! Data flow one way: a mission plan and a vehicle configuration, through the environment
//! (currents, bathymetry), into the dive and mission simulation, out to metrics and logs.
//!
//! - [`env`]: current fields and bathymetry, gridded and analytic, and the built-in scenario.
//! - [`vehicle`]: the glider level behind the [`vehicle::Vehicle`] trait (SeaExplorer).
//! - [`dive`]: one surfacing-to-surfacing cycle.
//! - [`mission`]: plans, the resumable mission state, the mission loop, fleets, metrics.
//! - [`planning`]: adjacency matrices flown with the simulator, tours, routes and fleets.
//! - [`report`]: CSV, JSON and GeoJSON outputs and the text tables.
//! - [`geo`]: WGS84 geodesy and the longitude/latitude boxes datasets cover.
//! - [`names`]: the rule for names people give things.
//!
//! The simulation core is pure and deterministic: no files, no clock, randomness only from the
//! plan's seed. It is [`geo`], [`stats`], [`time`], [`vehicle`], [`dive`], [`mission`],
//! [`supervision`], [`planning`], [`report`] (which formats; callers write) and [`env`] except
//! `env::netcdf`, `env::spec::load`, `env::fetch` and `env::data_dirs`. Those read files and the network, as do [`io`], [`store`]
//! (the database) and [`service`] (HTTP, clocks); the `glidepath` binary is the CLI over all.

pub mod dive;
pub mod env;
pub mod geo;
pub mod io;
pub mod mission;
pub mod names;
pub mod planning;
pub mod report;
pub mod service;
pub mod stats;
pub mod store;
pub mod supervision;
pub mod time;
pub mod vehicle;
