-- The ensemble of a forecast (issue 11), computed after the forecast was answered and stored
-- beside it, keyed by the forecast it spreads (the same schema on both backends).
CREATE TABLE forecast_ensembles (
    forecast_id TEXT PRIMARY KEY REFERENCES forecasts(id) ON DELETE CASCADE,
    created_at  TEXT NOT NULL,
    -- The ensemble forecast (JSON): its members' quantiles, probabilities and fan charts.
    body        TEXT NOT NULL
);
