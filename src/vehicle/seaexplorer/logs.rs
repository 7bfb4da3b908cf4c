//! The SeaExplorer log parsers under their former path: everything now lives in
//! [`super::formats`] (file names, gzip, `gli` navigation and `pld` payload files), re-exported
//! here so that `vehicle::seaexplorer::logs::...` keeps working.

pub use super::formats::{
    CtdSample, LogError, LogKind, LogName, LogRate, NavRecord, decode_log, log_name,
    nmea_to_degrees, parse_gli, parse_pld1_ctd,
};
