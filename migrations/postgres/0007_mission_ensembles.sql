-- How a mission's ensembles are drawn (issue 11): its member count, stated errors, recovery
-- points and extra current datasets, set by a pilot and read at every ensemble (JSON).
CREATE TABLE mission_ensembles (
    mission_id TEXT PRIMARY KEY REFERENCES missions(id),
    settings   TEXT NOT NULL,
    author     TEXT NOT NULL,
    updated_at TEXT NOT NULL
);
