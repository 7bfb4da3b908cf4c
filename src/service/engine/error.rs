//! What can go wrong when the engine forecasts a mission, in the domain's words.
//!
//! The engine does not know HTTP: the handlers turn these into problem+json answers
//! ([`crate::service::problem`]), the worker into a job's error text.

use crate::store::StoreError;

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The plan does not fit the vehicle or the glider (`field` is a path into the plan, from
    /// `plan`).
    #[error("{field}: {message}")]
    InvalidPlan { field: String, message: String },
    /// A glider's calibration does not make a vehicle.
    #[error("calibration: {0}")]
    InvalidCalibration(String),
    /// The report cannot be forecast from (a non-finite forecast, a model without a fix).
    #[error("{0}")]
    InvalidReport(String),
    /// The forecast took the server's step budget.
    #[error(
        "the simulation was stopped after {steps} steps (this server's max_forecast_steps is \
         {budget}): the plan costs more than the server runs per forecast; use adaptive steps \
         (time_step.mode = \"adaptive\"), a larger fixed step or a shorter \
         limits.max_duration_days"
    )]
    TooCostly { steps: u64, budget: u64 },
    #[error("no mission {0}")]
    NoMission(String),
    /// The mission is not in a state for this, or kept changing meanwhile.
    #[error("{0}")]
    Conflict(String),
    #[error("the server is shutting down")]
    ShuttingDown,
    /// A bug or lost data: a stored plan missing, a task that panicked.
    #[error("{0}")]
    Internal(String),
}

pub type EngineResult<T> = Result<T, EngineError>;
