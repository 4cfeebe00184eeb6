#!/usr/bin/env bash
# Bounded loopback soak and fault test of aosd.
#
#   bash scripts/soak.sh
#
# Builds the release binary (or uses AOSD_BIN), then, each time with a fresh server on a
# free port on 127.0.0.1 (traffic never leaves loopback; every server is stopped on exit):
#
#   (a) mixed load: POST /v1/response, /v1/modes, /v1/sweep and /v1/placement rotated over
#       SOAK_CONNECTIONS keep-alive connections for SOAK_SECONDS; every answer must be 200;
#       requests/s, p50, p99 and max per route. Every request is distinct (the server
#       keeps a reply cache; identical bodies would measure the cache, not the solver);
#       every request in (b), (c) and (e) is distinct too;
#   (d) memory: the server's VmRSS (/proc/PID/status) before and after the load, and
#       sampled every 5 s during it; flat means the RSS after the load is within 10 % +
#       8 MiB of the sample at 10 s (when the reply cache has filled);
#   (c) disconnect: a 5,000-candidate placement scan run to completion (wall time and
#       server CPU from /proc/PID/stat utime+stime), then the same scan (renamed, so the
#       reply cache cannot answer it) abandoned by its client (TCP reset) after a quarter
#       of that time, at most 1 s; the server's CPU over the next DISCONNECT_WINDOW
#       seconds must be under a tenth of the completed scan's rate. For comparison (no
#       verdict) a 2,000-frequency sweep is abandoned the same way: its CPU afterwards,
#       the in-flight gauge, how long it runs on, and how long SIGTERM then takes;
#   (b) burst: a server started with --compute-concurrency 1 --max-queue 2 gets
#       BURST_REQUESTS simultaneous heavy placement scans; it must answer 200 or 503, every
#       503 with Retry-After and a problem body, and stay healthy;
#   (e) drain: DRAIN_REQUESTS slow scans in flight, then SIGTERM; every one must finish
#       with 200 and the process must exit 0;
#   (f) reply-cache memory: CACHE_REQUESTS distinct requests whose replies are ~5 MB
#       (16,000 stations); the server's VmRSS may grow by at most 160 MiB (the cache's
#       budget is 64 MiB).
#
# The load client is scripts/soak_client.py (Python 3 standard library only). Prints a
# summary block with every figure at the end; exits 1 if any check failed.
#
# Environment:
#   SOAK_SECONDS        duration of the mixed load, 1-600 (default 60)
#   SOAK_CONNECTIONS    client connections of the mixed load, 1-256 (default 8)
#   SOAK_REPEAT         1: the mixed load repeats the same four bodies, so after the first
#                       round the server's reply cache answers them (default 0: every
#                       request is distinct, its top component renamed, and is solved)
#   BURST_REQUESTS      simultaneous requests of the burst, 5-500 (default 50)
#   DISCONNECT_WINDOW   seconds of CPU measured after the disconnect, 1-30 (default 3)
#   DRAIN_REQUESTS      slow requests in flight at SIGTERM, 1-32 (default 4)
#   CACHE_REQUESTS      large-reply requests of (f), 32-1024 (default 256)
#   AOSD_BIN            an already built aosd binary (skips the build)
#   CARGO_TARGET_DIR    where cargo builds (default ./target)
#   SOAK_KEEP           a directory to keep the logs and phase results in (default: a
#                       temporary directory, removed on exit)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/lib.sh
source "$ROOT/scripts/lib.sh"
SOAK_SECONDS="${SOAK_SECONDS:-60}"
SOAK_CONNECTIONS="${SOAK_CONNECTIONS:-8}"
SOAK_REPEAT="${SOAK_REPEAT:-0}"
BURST_REQUESTS="${BURST_REQUESTS:-50}"
DISCONNECT_WINDOW="${DISCONNECT_WINDOW:-3}"
DRAIN_REQUESTS="${DRAIN_REQUESTS:-4}"
CACHE_REQUESTS="${CACHE_REQUESTS:-256}"

die() { printf 'soak.sh: %s\n' "$*" >&2; exit 1; }
say() { printf '\nsoak.sh: %s\n' "$*"; }

for name in SOAK_SECONDS SOAK_CONNECTIONS BURST_REQUESTS DISCONNECT_WINDOW DRAIN_REQUESTS CACHE_REQUESTS; do
    [[ "${!name}" =~ ^[1-9][0-9]*$ ]] || die "$name must be a positive integer (got '${!name}')"
done
[[ "$SOAK_REPEAT" == 0 || "$SOAK_REPEAT" == 1 ]] || die "SOAK_REPEAT must be 0 or 1"
((SOAK_SECONDS <= 600)) || die "SOAK_SECONDS is capped at 600 (got $SOAK_SECONDS)"
((SOAK_CONNECTIONS <= 256)) || die "SOAK_CONNECTIONS is capped at 256"
((BURST_REQUESTS >= 5 && BURST_REQUESTS <= 500)) || die "BURST_REQUESTS must be 5-500"
((DISCONNECT_WINDOW <= 30)) || die "DISCONNECT_WINDOW is capped at 30"
((DRAIN_REQUESTS <= 32)) || die "DRAIN_REQUESTS is capped at 32"
((CACHE_REQUESTS >= 32 && CACHE_REQUESTS <= 1024)) || die "CACHE_REQUESTS must be 32-1024"

command -v python3 >/dev/null 2>&1 || die "python3 is needed for the load client"
[[ -r /proc/self/stat ]] || die "/proc is needed for the CPU and memory figures"

cd "$ROOT"
if [[ -z "${AOSD_BIN:-}" ]]; then
    cargo build --release --locked --bin aosd
    AOSD_BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/aosd"
fi
[[ -x "$AOSD_BIN" ]] || die "$AOSD_BIN is missing or not executable"

if [[ -n "${SOAK_KEEP:-}" ]]; then
    WORK_DIR="$SOAK_KEEP"
    mkdir -p "$WORK_DIR"
else
    WORK_DIR="$(mktemp -d "${TMPDIR:-/tmp}/aosd-soak.XXXXXX")"
fi
CLIENT=(python3 "$ROOT/scripts/soak_client.py" --dir "$WORK_DIR")
SERVER_PID=""
PORT=""

# stop_server [max seconds to wait after TERM, default 10]; sets STOP_TOOK.
stop_server() {
    local wait_s=${1:-10} t0=$SECONDS
    STOP_TOOK=""
    if [[ -n "$SERVER_PID" ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
        kill -TERM "$SERVER_PID" 2>/dev/null || true
        for _ in $(seq 1 $((wait_s * 4))); do
            kill -0 "$SERVER_PID" 2>/dev/null || break
            sleep 0.25
        done
        if kill -0 "$SERVER_PID" 2>/dev/null; then
            kill -KILL "$SERVER_PID" 2>/dev/null || true
            STOP_TOOK="over ${wait_s} s (killed)"
        else
            STOP_TOOK="$((SECONDS - t0)) s"
        fi
    fi
    if [[ -n "$SERVER_PID" ]]; then
        wait "$SERVER_PID" 2>/dev/null || true
    fi
    SERVER_PID=""
}
cleanup() {
    stop_server
    [[ -n "${SOAK_KEEP:-}" ]] || rm -rf -- "$WORK_DIR"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# start_server LABEL [aosd flags...]: a fresh server on a free loopback port.
start_server() {
    local label=$1
    shift
    PORT="$(free_port)"
    AOSD_LOG_FORMAT=json RUST_LOG=warn "$AOSD_BIN" serve --addr "127.0.0.1:$PORT" "$@" \
        >"$WORK_DIR/server-$label.log" 2>&1 &
    SERVER_PID=$!
    local deadline=$((SECONDS + 30))
    until python3 - "$PORT" <<'EOF' 2>/dev/null
import socket, sys
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=2)
s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
sys.exit(0 if s.recv(64).startswith(b"HTTP/1.1 200") else 1)
EOF
    do
        kill -0 "$SERVER_PID" 2>/dev/null || { tail -n 30 "$WORK_DIR/server-$label.log" >&2; die "the $label server exited"; }
        ((SECONDS < deadline)) || die "no healthy $label server within 30 s"
        sleep 0.2
    done
    echo "soak.sh: $label server pid $SERVER_PID on 127.0.0.1:$PORT ($*)"
}

rss() { awk '/^VmRSS:/ { print $2 }' "/proc/$1/status"; }

declare -A VERDICT
FAILED=0
verdict() { # name rc
    if [[ "$2" == 0 ]]; then VERDICT[$1]=pass; else VERDICT[$1]=FAIL; FAILED=1; fi
}

# ---------------------------------------------------------------- (a) (d) (c)
start_server main
"${CLIENT[@]}" bodies --port "$PORT"
RSS_BEFORE="$(rss "$SERVER_PID")"

say "(a) mixed load for $SOAK_SECONDS s over $SOAK_CONNECTIONS connections"
rc=0
"${CLIENT[@]}" load --port "$PORT" --pid "$SERVER_PID" --seconds "$SOAK_SECONDS" \
    --connections "$SOAK_CONNECTIONS" --out "$WORK_DIR/load.result.json" \
    $( ((SOAK_REPEAT)) && echo --repeat) || rc=$?
verdict load "$rc"
RSS_AFTER="$(rss "$SERVER_PID")"
# Flat: no growth after the first 10 s (by then the reply cache is full), within 10 % + 8 MiB.
WARM_SAMPLE="$(python3 -c 'import json,sys
s = json.load(open(sys.argv[1]))["rss_samples_kib"]
print(next((k for t, k in s if t >= 10), s[-1][1]))' "$WORK_DIR/load.result.json")"
if ((RSS_AFTER <= WARM_SAMPLE * 11 / 10 + 8192)); then verdict memory 0; else verdict memory 1; fi

say "(c) disconnect from a 5000-candidate placement scan"
rc=0
"${CLIENT[@]}" disconnect --port "$PORT" --pid "$SERVER_PID" --window "$DISCONNECT_WINDOW" \
    --out "$WORK_DIR/disconnect.result.json" || rc=$?
verdict disconnect "$rc"
stop_server 20
MAIN_EXIT_AFTER_TERM="$STOP_TOOK"

# ---------------------------------------------------------------- (b)
say "(b) burst of $BURST_REQUESTS past --compute-concurrency 1 --max-queue 2"
start_server burst --compute-concurrency 1 --max-queue 2
rc=0
"${CLIENT[@]}" burst --port "$PORT" --count "$BURST_REQUESTS" --out "$WORK_DIR/burst.result.json" || rc=$?
verdict burst "$rc"
stop_server

# ---------------------------------------------------------------- (e)
say "(e) SIGTERM with $DRAIN_REQUESTS slow requests in flight"
start_server drain --compute-concurrency "$DRAIN_REQUESTS"
rc=0
"${CLIENT[@]}" drain --port "$PORT" --pid "$SERVER_PID" --count "$DRAIN_REQUESTS" --delay 0.5 \
    --out "$WORK_DIR/drain.result.json" || rc=$?
DRAIN_EXIT=timeout
for _ in $(seq 1 240); do
    if ! kill -0 "$SERVER_PID" 2>/dev/null; then
        DRAIN_EXIT=0
        wait "$SERVER_PID" || DRAIN_EXIT=$?
        SERVER_PID=""
        break
    fi
    sleep 0.25
done
[[ "$DRAIN_EXIT" == 0 ]] || rc=1
verdict drain "$rc"
stop_server

# ---------------------------------------------------------------- (f)
say "(f) reply-cache memory: $CACHE_REQUESTS distinct requests with ~5 MB replies"
start_server cache
rc=0
"${CLIENT[@]}" cachemem --port "$PORT" --pid "$SERVER_PID" --count "$CACHE_REQUESTS" \
    --out "$WORK_DIR/cachemem.result.json" || rc=$?
verdict cache_memory "$rc"
stop_server

# ---------------------------------------------------------------- summary
VERDICTS_JSON="{"
for k in load memory disconnect burst drain cache_memory; do
    VERDICTS_JSON+="\"$k\": \"${VERDICT[$k]:-not run}\","
done
VERDICTS_JSON="${VERDICTS_JSON%,}}"
cat >"$WORK_DIR/meta.result.json" <<EOF
{"bin": "$AOSD_BIN", "cpus": $(nproc), "rss_before_kib": $RSS_BEFORE, "rss_after_kib": $RSS_AFTER,
 "drain_exit": "$DRAIN_EXIT", "main_exit_after_term": "$MAIN_EXIT_AFTER_TERM", "verdicts": $VERDICTS_JSON}
EOF
"${CLIENT[@]}" summary
if [[ -n "${SOAK_KEEP:-}" ]]; then echo "soak.sh: logs and results kept in $WORK_DIR"; fi
exit "$FAILED"
