#!/usr/bin/env bash
# Load benchmark of the supervision service: 200 simulated gliders posting surfacings
# concurrently to one server on loopback, each surfacing triggering a full forecast of the rest
# of a ~35-day mission on a gridded (MEDSEA-like, 1/24°, 74 levels) current field. Prints one
# JSON object per database and rate (throughput, p50/p90/p99 latency, errors).
#
#   benches/service_load.sh [GLIDERS] [SURFACINGS_PER_GLIDER] [RATES...]
# PostgreSQL: GLIDEPATH_TEST_POSTGRES_URL (an account that may create databases), else a scratch
# cluster from .ci/start-postgres.
set -euo pipefail
cd "$(dirname "$0")/.."
GLIDERS=${1:-200}
SURFACINGS=${2:-5}
shift 2 || true
RATES=("${@:-0 50}")
read -r -a RATES <<<"${RATES[*]}"

cargo build --release -q --bin glidepath
BIN=${CARGO_TARGET_DIR:-target}/release/glidepath
WORK=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$WORK"' EXIT
"$BIN" data export-scenario "$WORK/currents.nc" --days 40 >/dev/null
export GLIDEPATH_ADMIN_TOKEN=gp_load_benchmark_admin_token
# The server reads registered datasets only from its data directories.
export GLIDEPATH_DATASET_DIRS="[\"$WORK\"]"
export GLIDEPATH_TOKEN=$GLIDEPATH_ADMIN_TOKEN
PG_ADMIN=${GLIDEPATH_TEST_POSTGRES_URL:-$(.ci/start-postgres /var/tmp/glidepath-bench-pg 55434)}

run() { # label database-url rate
    "$BIN" serve --listen 127.0.0.1:0 --database-url "$2" >"$WORK/server.out" 2>"$WORK/server.err" &
    local pid=$!
    for _ in $(seq 100); do grep -q listening "$WORK/server.out" 2>/dev/null && break; sleep 0.1; done
    local url
    url=$(sed -n 's/^listening on //p' "$WORK/server.out")
    GLIDEPATH_SERVER=$url "$BIN" client load --gliders "$GLIDERS" --surfacings "$SURFACINGS" \
        --rate "$3" --dataset "$WORK/currents.nc" --label "$1" 2>"$WORK/client.err" || { cat "$WORK/client.err" "$WORK/server.err" >&2; exit 1; }
    kill -TERM $pid
    wait $pid || true
}

for rate in "${RATES[@]}"; do
    run sqlite "sqlite:$WORK/load-$rate.db" "$rate"
    db="glidepath_load_${rate//./_}_$$"
    psql -q "$PG_ADMIN" -c "CREATE DATABASE $db" >/dev/null
    run postgres "${PG_ADMIN%/*}/$db" "$rate"
    psql -q "$PG_ADMIN" -c "DROP DATABASE $db" >/dev/null
done
