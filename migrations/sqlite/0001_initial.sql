-- glidepath: the first schema (SQLite). Times are RFC 3339 text at the edges and
-- seconds since the Unix epoch (double precision) where they are computed with; JSON
-- documents are text so that SQLite and PostgreSQL store them the same way.

CREATE TABLE gliders (
    id            TEXT PRIMARY KEY,
    name          TEXT NOT NULL UNIQUE,
    serial        TEXT,
    vehicle_model TEXT NOT NULL,
    battery_pack  TEXT,
    sensors       TEXT NOT NULL,
    calibration   TEXT NOT NULL,
    created_at    TEXT NOT NULL
);

CREATE TABLE tokens (
    id         TEXT PRIMARY KEY,
    token_hash TEXT NOT NULL UNIQUE,
    role       TEXT NOT NULL CHECK (role IN ('admin', 'pilot', 'ingest')),
    glider_id  TEXT REFERENCES gliders (id),
    label      TEXT NOT NULL,
    created_at TEXT NOT NULL,
    revoked_at TEXT,
    CHECK ((role = 'ingest') = (glider_id IS NOT NULL))
);

CREATE TABLE missions (
    id           TEXT PRIMARY KEY,
    name         TEXT NOT NULL,
    glider_id    TEXT REFERENCES gliders (id),
    status       TEXT NOT NULL CHECK (status IN ('planned', 'active', 'paused', 'ended')),
    plan_version BIGINT NOT NULL,
    revision     BIGINT NOT NULL,
    created_at   TEXT NOT NULL,
    updated_at   TEXT NOT NULL
);
CREATE INDEX missions_glider ON missions (glider_id, status);

CREATE TABLE mission_plans (
    mission_id TEXT NOT NULL REFERENCES missions (id),
    version    BIGINT NOT NULL,
    plan       TEXT NOT NULL,
    amendment  TEXT,
    author     TEXT NOT NULL,
    created_at TEXT NOT NULL,
    PRIMARY KEY (mission_id, version)
);

CREATE TABLE mission_events (
    id         TEXT PRIMARY KEY,
    mission_id TEXT NOT NULL REFERENCES missions (id),
    action     TEXT NOT NULL,
    detail     TEXT,
    author     TEXT NOT NULL,
    created_at TEXT NOT NULL
);
CREATE INDEX mission_events_mission ON mission_events (mission_id, created_at);

CREATE TABLE forecasts (
    id           TEXT PRIMARY KEY,
    mission_id   TEXT NOT NULL REFERENCES missions (id),
    trigger      TEXT NOT NULL,
    surfacing_id TEXT,
    job_id       TEXT,
    plan_version BIGINT NOT NULL,
    created_at   TEXT NOT NULL,
    body         TEXT NOT NULL
);
CREATE INDEX forecasts_mission ON forecasts (mission_id, created_at);

CREATE TABLE surfacings (
    id          TEXT PRIMARY KEY,
    glider_id   TEXT NOT NULL REFERENCES gliders (id),
    mission_id  TEXT NOT NULL REFERENCES missions (id),
    report_key  TEXT NOT NULL,
    time_s      DOUBLE PRECISION NOT NULL,
    dive        BIGINT NOT NULL,
    lat_deg     DOUBLE PRECISION NOT NULL,
    lon_deg     DOUBLE PRECISION NOT NULL,
    report      TEXT NOT NULL,
    flag        TEXT,
    forecast_id TEXT,
    received_at TEXT NOT NULL,
    UNIQUE (glider_id, report_key)
);
CREATE INDEX surfacings_mission_time ON surfacings (mission_id, time_s);

CREATE TABLE datasets (
    id           TEXT PRIMARY KEY,
    kind         TEXT NOT NULL CHECK (kind IN ('currents', 'bathymetry')),
    name         TEXT NOT NULL,
    source       TEXT NOT NULL,
    local_path   TEXT,
    east_var     TEXT,
    north_var    TEXT,
    variable     TEXT,
    valid_from_s DOUBLE PRECISION,
    valid_to_s   DOUBLE PRECISION,
    lat_min_deg  DOUBLE PRECISION,
    lat_max_deg  DOUBLE PRECISION,
    lon_min_deg  DOUBLE PRECISION,
    lon_max_deg  DOUBLE PRECISION,
    status       TEXT NOT NULL CHECK (status IN ('fetching', 'ready', 'failed')),
    error        TEXT,
    created_at   TEXT NOT NULL
);

CREATE TABLE jobs (
    id          TEXT PRIMARY KEY,
    kind        TEXT NOT NULL,
    state       TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    payload     TEXT NOT NULL,
    result      TEXT,
    error       TEXT,
    attempts    BIGINT NOT NULL DEFAULT 0,
    claimed_by  TEXT,
    cancel      BIGINT NOT NULL DEFAULT 0,
    created_at  TEXT NOT NULL,
    started_at  TEXT,
    finished_at TEXT
);
CREATE INDEX jobs_queue ON jobs (state, created_at);

CREATE TABLE schedules (
    name       TEXT PRIMARY KEY,
    next_run_s DOUBLE PRECISION NOT NULL
);
