-- A report, and a telemetry file, is the same one again only within the same mission: the same
-- fix posted after the glider's mission changed belongs to the new mission. SQLite cannot drop
-- a table constraint, so both tables are rebuilt with the new one.
CREATE TABLE surfacings_per_mission (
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
    UNIQUE (mission_id, report_key)
);
INSERT INTO surfacings_per_mission
    SELECT id, glider_id, mission_id, report_key, time_s, dive, lat_deg, lon_deg, report, flag,
           forecast_id, received_at
    FROM surfacings;
DROP TABLE surfacings;
ALTER TABLE surfacings_per_mission RENAME TO surfacings;
CREATE INDEX surfacings_mission_time ON surfacings (mission_id, time_s);
CREATE INDEX surfacings_glider_received ON surfacings (glider_id, received_at);

CREATE TABLE telemetry_files_per_mission (
    id           TEXT PRIMARY KEY,
    glider_id    TEXT NOT NULL REFERENCES gliders (id),
    mission_id   TEXT REFERENCES missions (id),
    name         TEXT NOT NULL,
    sha256       TEXT NOT NULL,
    kind         TEXT NOT NULL CHECK (kind IN ('navigation', 'payload')),
    cycle        BIGINT NOT NULL,
    size_bytes   BIGINT NOT NULL,
    content      BLOB NOT NULL,
    summary      TEXT NOT NULL,
    surfacing_id TEXT,
    forecast_id  TEXT,
    received_at  TEXT NOT NULL,
    UNIQUE (mission_id, name, sha256)
);
INSERT INTO telemetry_files_per_mission
    SELECT id, glider_id, mission_id, name, sha256, kind, cycle, size_bytes, content, summary,
           surfacing_id, forecast_id, received_at
    FROM telemetry_files;
DROP TABLE telemetry_files;
ALTER TABLE telemetry_files_per_mission RENAME TO telemetry_files;
CREATE INDEX telemetry_files_mission ON telemetry_files (mission_id, cycle);
