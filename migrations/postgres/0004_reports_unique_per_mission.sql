-- A report, and a telemetry file, is the same one again only within the same mission: the same
-- fix posted after the glider's mission changed belongs to the new mission.
ALTER TABLE surfacings DROP CONSTRAINT surfacings_glider_id_report_key_key;
ALTER TABLE surfacings ADD CONSTRAINT surfacings_mission_id_report_key_key
    UNIQUE (mission_id, report_key);
CREATE INDEX surfacings_glider_received ON surfacings (glider_id, received_at);

ALTER TABLE telemetry_files DROP CONSTRAINT telemetry_files_glider_id_name_sha256_key;
ALTER TABLE telemetry_files ADD CONSTRAINT telemetry_files_mission_id_name_sha256_key
    UNIQUE (mission_id, name, sha256);
