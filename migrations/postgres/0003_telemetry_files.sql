-- Telemetry files as the glider sent them (SeaExplorer navigation and payload logs), kept
-- whole: the model can be rerun from them, and a file posted twice is stored once.
CREATE TABLE telemetry_files (
    id           TEXT PRIMARY KEY,
    glider_id    TEXT NOT NULL REFERENCES gliders (id),
    mission_id   TEXT REFERENCES missions (id),
    name         TEXT NOT NULL,
    sha256       TEXT NOT NULL,
    kind         TEXT NOT NULL CHECK (kind IN ('navigation', 'payload')),
    cycle        BIGINT NOT NULL,
    size_bytes   BIGINT NOT NULL,
    content      BYTEA NOT NULL,
    summary      TEXT NOT NULL,
    surfacing_id TEXT,
    forecast_id  TEXT,
    received_at  TEXT NOT NULL,
    UNIQUE (glider_id, name, sha256)
);
CREATE INDEX telemetry_files_mission ON telemetry_files (mission_id, cycle);
