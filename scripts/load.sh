#!/usr/bin/env bash
# A bounded loopback load test of aosd with wrk.
#
#   bash scripts/load.sh
#
# Builds the release binary, starts it on a free port on 127.0.0.1, fetches the
# `aot3-baseline` example from it, and runs wrk twice: POST /v1/response with that
# case, then GET /healthz. Prints requests/s and p50/p99 latency for each, then stops
# the server. Traffic goes to 127.0.0.1 only.
#
# Environment:
#   LOAD_SECONDS      duration of each wrk run, 1-300 (default 10)
#   LOAD_THREADS      wrk threads (default 2)
#   LOAD_CONNECTIONS  wrk connections (default 16)
#   LOAD_RUNS         wrk runs of POST /v1/response, 1-20 (default 1); with more than one,
#                     a last line gives the median requests/s and p99 over them (this
#                     VM's speed drifts by ±15 % within minutes: one run is one sample)
#   AOSD_BIN          an already built aosd binary to use (skips the build)
#   AOSD_REPLY_CACHE  the server's reply cache, replies (default 0 here: every request is
#                     solved, which is what the throughput target is about; the same body
#                     repeated would otherwise be answered from the cache after the first)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/lib.sh
source "$ROOT/scripts/lib.sh"
LOAD_SECONDS="${LOAD_SECONDS:-10}"
LOAD_THREADS="${LOAD_THREADS:-2}"
LOAD_CONNECTIONS="${LOAD_CONNECTIONS:-16}"
LOAD_RUNS="${LOAD_RUNS:-1}"
REPLY_CACHE="${AOSD_REPLY_CACHE:-0}"
EXAMPLE="aot3-baseline"

die() { printf 'load.sh: %s\n' "$*" >&2; exit 1; }

[[ "$REPLY_CACHE" =~ ^[0-9]+$ ]] || die "AOSD_REPLY_CACHE must be a count of replies (got '$REPLY_CACHE')"
for name in LOAD_SECONDS LOAD_THREADS LOAD_CONNECTIONS LOAD_RUNS; do
    [[ "${!name}" =~ ^[1-9][0-9]*$ ]] || die "$name must be a positive integer (got '${!name}')"
done
((LOAD_SECONDS <= 300)) || die "LOAD_SECONDS is capped at 300 (got $LOAD_SECONDS)"
((LOAD_CONNECTIONS <= 1024)) || die "LOAD_CONNECTIONS is capped at 1024"
((LOAD_RUNS <= 20)) || die "LOAD_RUNS is capped at 20 (got $LOAD_RUNS)"
((LOAD_THREADS <= LOAD_CONNECTIONS)) || die "LOAD_THREADS must not exceed LOAD_CONNECTIONS"

command -v wrk >/dev/null 2>&1 || apt_install wrk || die "cannot install wrk"
command -v curl >/dev/null 2>&1 || apt_install curl || die "cannot install curl"

cd "$ROOT"
if [[ -z "${AOSD_BIN:-}" ]]; then
    cargo build --release --locked
    AOSD_BIN="$ROOT/target/release/aosd"
fi
[[ -x "$AOSD_BIN" ]] || die "$AOSD_BIN is missing or not executable"

WORK_DIR="$(mktemp -d "${TMPDIR:-/tmp}/aosd-load.XXXXXX")"
SERVER_PID=""
cleanup() {
    if [[ -n "$SERVER_PID" ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
        kill -TERM "$SERVER_PID" 2>/dev/null || true
        for _ in 1 2 3 4 5 6 7 8 9 10; do
            kill -0 "$SERVER_PID" 2>/dev/null || break
            sleep 0.5
        done
        kill -KILL "$SERVER_PID" 2>/dev/null || true
        wait "$SERVER_PID" 2>/dev/null || true
    fi
    rm -rf -- "$WORK_DIR"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

PORT="$(free_port)"
BASE="http://127.0.0.1:$PORT"

echo "load.sh: starting $AOSD_BIN serve --addr 127.0.0.1:$PORT (reply cache: $REPLY_CACHE replies)"
AOSD_LOG_FORMAT=json AOSD_REPLY_CACHE="$REPLY_CACHE" "$AOSD_BIN" serve --addr "127.0.0.1:$PORT" >"$WORK_DIR/server.log" 2>&1 &
SERVER_PID=$!

deadline=$((SECONDS + 30))
until curl -fsS -o /dev/null --max-time 2 "$BASE/healthz" 2>/dev/null; do
    kill -0 "$SERVER_PID" 2>/dev/null || { tail -n 30 "$WORK_DIR/server.log" >&2; die "the server exited"; }
    ((SECONDS < deadline)) || { tail -n 30 "$WORK_DIR/server.log" >&2; die "no healthy server within 30 s"; }
    sleep 0.3
done

BODY="$WORK_DIR/$EXAMPLE.json"
curl -fsS --max-time 10 -o "$BODY" "$BASE/v1/examples/$EXAMPLE" || die "GET /v1/examples/$EXAMPLE failed"
status="$(curl -sS --max-time 30 -o "$WORK_DIR/check.json" -w '%{http_code}' \
    -H 'Content-Type: application/json' --data-binary "@$BODY" "$BASE/v1/response")"
[[ "$status" == "200" ]] || { head -c 2000 "$WORK_DIR/check.json" >&2; echo >&2; die "POST /v1/response with the $EXAMPLE example answered $status, not 200"; }

# The server's CPU time so far, user and system, in clock ticks (fields 14 and 15 of
# /proc/PID/stat, counted after the command name, which may hold spaces); empty where
# there is no /proc.
server_ticks() {
    local stat
    stat="$(cat "/proc/$SERVER_PID/stat" 2>/dev/null)" || return 0
    stat="${stat##*) }"
    # shellcheck disable=SC2086 # split into fields on purpose
    set -- $stat
    echo "${12} ${13}"
}
TICKS_PER_SECOND="$(getconf CLK_TCK 2>/dev/null || echo 100)"

# Runs wrk and prints one summary line; keeps the full output beside it. The line ends
# with the server's CPU time per request over the run (user + system): what a request
# costs, which, unlike the rate, does not depend on how much of the machine wrk takes.
# $1 label, $2 URL, rest: extra wrk arguments.
run_wrk() {
    local label=$1 url=$2 out before after
    shift 2
    out="$WORK_DIR/wrk-${label//[^a-z0-9]/_}.txt"
    echo
    echo "== $label: wrk -t$LOAD_THREADS -c$LOAD_CONNECTIONS -d${LOAD_SECONDS}s --latency ${*:+$* }$url"
    before="$(server_ticks)"
    timeout $((LOAD_SECONDS + 30)) \
        wrk "-t$LOAD_THREADS" "-c$LOAD_CONNECTIONS" "-d${LOAD_SECONDS}s" --timeout 10s --latency "$@" "$url" \
        | tee "$out"
    after="$(server_ticks)"
    awk -v label="$label" -v before="$before" -v after="$after" -v hz="$TICKS_PER_SECOND" '
        /^ *50%/ { p50 = $2 }
        /^ *99%/ { p99 = $2 }
        /^Requests\/sec:/ { rps = $2 }
        / requests in / { n = $1 + 0 }
        /^ *Non-2xx or 3xx responses:/ { bad = $NF }
        END {
            printf "SUMMARY %-22s requests/s %10s   p50 %9s   p99 %9s", label, rps, p50, p99
            if (bad != "") printf "   non-2xx: %s", bad
            split(before, b, " "); split(after, a, " ")
            if (n > 0 && before != "" && after != "")
                printf "   server CPU/request %.3fms (user %.3f, system %.3f)", \
                    1000 * (a[1] + a[2] - b[1] - b[2]) / hz / n, \
                    1000 * (a[1] - b[1]) / hz / n, 1000 * (a[2] - b[2]) / hz / n
            printf "\n"
        }' "$out" | tee -a "$WORK_DIR/summary.txt"
}

export AOSD_LOAD_BODY="$BODY"
for ((run = 1; run <= LOAD_RUNS; run++)); do
    label="POST /v1/response"
    ((LOAD_RUNS == 1)) || label="POST /v1/response #$run"
    run_wrk "$label" "$BASE/v1/response" -s "$ROOT/scripts/post.lua"
done
run_wrk "GET /healthz" "$BASE/healthz"
if ((LOAD_RUNS > 1)); then
    # wrk prints p99 with its unit (us, ms, s): compared in ms.
    awk 'BEGIN { n = 0; ncpu = 0 }
        /^SUMMARY POST/ {
            for (i = 1; i < NF; i++) {
                if ($i == "requests/s") rps[n] = $(i + 1) + 0
                if ($i == "CPU/request") { cpu[n] = $(i + 1) + 0; ncpu++ }
                if ($i == "p99") {
                    v = $(i + 1); ms = v + 0
                    if (v ~ /us$/) ms /= 1000; else if (v !~ /ms$/) ms *= 1000
                    p99[n] = ms
                }
            }
            n++
        }
        function median(a, n,    i, j, t) {
            for (i = 0; i < n; i++) for (j = i + 1; j < n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
            return n % 2 ? a[int(n / 2)] : (a[n / 2 - 1] + a[n / 2]) / 2
        }
        END {
            lo = hi = rps[0]
            for (i = 1; i < n; i++) { if (rps[i] < lo) lo = rps[i]; if (rps[i] > hi) hi = rps[i] }
            printf "SUMMARY POST /v1/response, median of %d runs: requests/s %.2f (%.2f-%.2f)   p99 %.2fms", n, median(rps, n), lo, hi, median(p99, n)
            if (ncpu == n) printf "   server CPU/request %.3fms", median(cpu, n)
            printf "\n"
        }' "$WORK_DIR/summary.txt" >"$WORK_DIR/median.txt"
    cat "$WORK_DIR/median.txt" >>"$WORK_DIR/summary.txt"
fi

# The solved rate as a share of what the framework alone answers under the same load
# (the issue asks for both; /healthz also shows the VM's speed of the moment, which
# drifts by up to 2x between phases).
awk '/^SUMMARY POST \/v1\/response/ { for (i = 1; i < NF; i++) if ($i == "requests/s") r = $(i + 1) + 0 }
    /^SUMMARY GET \/healthz/ { for (i = 1; i < NF; i++) if ($i == "requests/s") h = $(i + 1) + 0 }
    END { if (h > 0) printf "SUMMARY POST /v1/response against GET /healthz: %.2f %% of what the framework alone answers\n", 100 * r / h }' \
    "$WORK_DIR/summary.txt" >"$WORK_DIR/ratio.txt"
cat "$WORK_DIR/ratio.txt" >>"$WORK_DIR/summary.txt"

echo
if ((REPLY_CACHE == 0)); then served="every request solved"; else served="reply cache of $REPLY_CACHE: repeats are not solved"; fi
echo "== summary ($LOAD_THREADS threads, $LOAD_CONNECTIONS connections, ${LOAD_SECONDS}s each, example $EXAMPLE, $served, $(nproc) CPUs shared by wrk and the server)"
cat "$WORK_DIR/summary.txt"
if grep -q 'non-2xx' "$WORK_DIR/summary.txt"; then
    die "some responses were not 2xx/3xx"
fi
