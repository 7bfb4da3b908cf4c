-- Planning jobs (PostgreSQL; the same schema on both backends). A planning is one request (a cost
-- matrix over a graph, and for a tour or a route the path planned on it); its legs are flown
-- in blocks of rows (the legs leaving a range of nodes), each claimed by one server, and
-- assembled by one `planning` job once every block is done.
CREATE TABLE plannings (
    id           TEXT PRIMARY KEY,
    kind         TEXT NOT NULL CHECK (kind IN ('matrix', 'tour', 'route')),
    -- The checked request everything is rebuilt from (JSON).
    request      TEXT NOT NULL,
    state        TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    nodes        BIGINT NOT NULL,
    legs_total   BIGINT NOT NULL,
    blocks_total BIGINT NOT NULL,
    -- What the planning found (JSON): the summary, and the path of a tour or route.
    result       TEXT,
    -- The assembled matrix and graph (JSON), for the downloads.
    matrix       TEXT,
    error        TEXT,
    -- The job that assembles the blocks, once every block is done (set once).
    assembly_job TEXT,
    created_by   TEXT NOT NULL,
    created_at   TEXT NOT NULL,
    finished_at  TEXT
);
CREATE INDEX plannings_created ON plannings (created_at);

CREATE TABLE planning_blocks (
    planning_id TEXT NOT NULL REFERENCES plannings (id) ON DELETE CASCADE,
    block       BIGINT NOT NULL,
    -- Dense node indices [row_start, row_end): the legs leaving them.
    row_start   BIGINT NOT NULL,
    row_end     BIGINT NOT NULL,
    state       TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done')),
    claimed_by  TEXT,
    claimed_at  TEXT,
    attempts    BIGINT NOT NULL DEFAULT 0,
    -- The block's flown legs (JSON), until the planning is assembled.
    legs        TEXT,
    created_at  TEXT NOT NULL,
    finished_at TEXT,
    PRIMARY KEY (planning_id, block)
);
CREATE INDEX planning_blocks_queue ON planning_blocks (state, created_at);
