-- A glider flies one mission at a time: two concurrent starts cannot both succeed.
CREATE UNIQUE INDEX missions_one_flown_per_glider ON missions (glider_id)
    WHERE status IN ('active', 'paused');
