-- wingbeat service schema, version 1. Times are integers in milliseconds since the Unix epoch.

CREATE TABLE boots (
  id          TEXT PRIMARY KEY,          -- per-boot owner id prefix (random, unique per start)
  pid         INTEGER NOT NULL,
  started_at  INTEGER NOT NULL,
  stopped_at  INTEGER                    -- set on a clean stop
);

CREATE TABLE sweeps (
  id               INTEGER PRIMARY KEY,
  created_at       INTEGER NOT NULL,
  mode             TEXT NOT NULL CHECK (mode IN ('grid', 'zip')),
  base_json        TEXT NOT NULL,        -- the base spec as submitted
  parameters_json  TEXT NOT NULL,        -- [{path, values}]
  size             INTEGER NOT NULL
);

CREATE TABLE runs (
  id                INTEGER PRIMARY KEY,
  kind              TEXT NOT NULL DEFAULT 'quasi_steady',
  preset            TEXT,
  state             TEXT NOT NULL CHECK (state IN ('queued', 'running', 'retry_wait',
                      'succeeded', 'failed', 'cancelled', 'timed_out')),
  spec_json         TEXT NOT NULL,       -- as submitted
  resolved_json     TEXT NOT NULL,       -- preset chain and overrides merged
  spec_hash         TEXT NOT NULL,       -- of the resolved spec (idempotency check)
  work              REAL NOT NULL,       -- blade-element evaluations the run will make
  idempotency_key   TEXT UNIQUE,
  sweep_id          INTEGER REFERENCES sweeps(id),
  sweep_index       INTEGER,
  params_json       TEXT,                -- the sweep member's parameter values {path: value}
  priority          INTEGER NOT NULL DEFAULT 0,
  attempt           INTEGER NOT NULL DEFAULT 0,   -- claims so far; fences every write
  retries           INTEGER NOT NULL DEFAULT 0,   -- infrastructure failures so far
  max_retries       INTEGER NOT NULL DEFAULT 3,
  run_after         INTEGER NOT NULL,
  lease_owner       TEXT,                -- "<boot id>/w<worker>"
  lease_expires     INTEGER,
  heartbeat_at      INTEGER,
  cancel_requested  INTEGER NOT NULL DEFAULT 0,
  progress          REAL NOT NULL DEFAULT 0,      -- 0..1
  progress_message  TEXT NOT NULL DEFAULT '',
  progress_at       INTEGER,
  time_limit_s      REAL NOT NULL,
  error_code        TEXT,
  error_message     TEXT,
  created_at        INTEGER NOT NULL,
  started_at        INTEGER,             -- first claim
  claimed_at        INTEGER,             -- this attempt's claim
  finished_at       INTEGER,
  updated_at        INTEGER NOT NULL,
  version           INTEGER NOT NULL DEFAULT 1,   -- bumped by every change (ETag)
  summary_json      TEXT,                -- the result's summary object (query with json_extract)
  result_json       TEXT                 -- the result document without its time series
);

CREATE INDEX runs_claim ON runs (priority DESC, run_after, id)
  WHERE state IN ('queued', 'retry_wait') AND cancel_requested = 0;
CREATE INDEX runs_by_state ON runs (state, created_at, id);
CREATE INDEX runs_by_sweep ON runs (sweep_id, sweep_index);
CREATE INDEX runs_by_preset ON runs (preset, created_at, id);
CREATE INDEX runs_leases ON runs (lease_expires) WHERE state = 'running';
CREATE INDEX runs_by_created ON runs (created_at, id);

CREATE TABLE artifacts (
  id          INTEGER PRIMARY KEY,
  run_id      INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name        TEXT NOT NULL,
  media_type  TEXT NOT NULL,
  size        INTEGER NOT NULL,          -- bytes
  sha256      TEXT NOT NULL,             -- hex
  file        TEXT,                      -- relative to <data>/artifacts when stored as a file
  content     BLOB,                      -- inline when small
  created_at  INTEGER NOT NULL,
  UNIQUE (run_id, name),
  CHECK ((file IS NULL) <> (content IS NULL))
);
