#!/usr/bin/env bash
# A profile-guided (PGO) release build of aosd.
#
#   bash scripts/pgo.sh            # → target/pgo/aosd
#
# Builds an instrumented release binary, serves a training run with it on 127.0.0.1
# (every built-in example on every POST endpoint in JSON, CSV and SVG, a few bad
# requests, the GET routes, then the baseline response repeated), merges the profile
# and rebuilds with it. The replies are the same bytes as the plain release build's
# (PGO moves code and changes inlining, not floating-point operations); what it buys is
# measured in the README's performance section. Each run profiles the checkout as it
# is, so no profile is kept in the repository.
#
# Needs llvm-profdata of rustc's own LLVM: the `llvm-tools` rustup component, installed
# here if it is missing (that download is from static.rust-lang.org); exit status 3 when
# it cannot be had.
#
# Environment:
#   PGO_DIR          where the builds, the profile and the binary go (default target/pgo)
#   PGO_REQUESTS     baseline POST /v1/response requests in the training run (default 300)
#   TARGET_CPU       -C target-cpu of both builds (default native, as .cargo/config.toml)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/lib.sh
source "$ROOT/scripts/lib.sh"
PGO_DIR="${PGO_DIR:-$ROOT/target/pgo}"
PGO_REQUESTS="${PGO_REQUESTS:-300}"
TARGET_CPU="${TARGET_CPU:-native}"

die() { printf 'pgo.sh: %s\n' "$*" >&2; exit 1; }
[[ "$PGO_REQUESTS" =~ ^[1-9][0-9]*$ ]] && ((PGO_REQUESTS <= 10000)) \
    || die "PGO_REQUESTS must be 1-10000 (got '$PGO_REQUESTS')"
command -v python3 >/dev/null 2>&1 || die "python3 is needed for the training client"
# Absolute: the instrumented binary writes its profile there from wherever it runs.
mkdir -p "$PGO_DIR"
PGO_DIR="$(cd "$PGO_DIR" && pwd)"

SYSROOT="$(rustc --print sysroot)"
HOST="$(rustc -vV | sed -n 's/^host: //p')"
PROFDATA="$SYSROOT/lib/rustlib/$HOST/bin/llvm-profdata"
# Exit status 3: no llvm-profdata to be had (CI carries on without the PGO check).
no_tools() { printf 'pgo.sh: %s\n' "$*" >&2; exit 3; }
if [[ ! -x "$PROFDATA" ]]; then
    command -v rustup >/dev/null 2>&1 || no_tools "llvm-profdata is missing and rustup is not available"
    echo "pgo.sh: installing the llvm-tools component (rustup)"
    timeout 300 rustup component add llvm-tools || no_tools "rustup could not install llvm-tools"
fi
[[ -x "$PROFDATA" ]] || no_tools "no llvm-profdata at $PROFDATA"

cd "$ROOT"
# RUSTFLAGS replaces .cargo/config.toml's flags: the CPU is given again.
BASE_FLAGS="-C target-cpu=$TARGET_CPU"
RAW="$PGO_DIR/raw"

echo "pgo.sh: building the instrumented binary"
RUSTFLAGS="$BASE_FLAGS -C profile-generate=$RAW" \
    cargo build --release --locked --target-dir "$PGO_DIR/gen"
# Build scripts ran instrumented too: only the server's own run is kept.
rm -rf -- "$RAW"
mkdir -p "$RAW"

PORT="$(free_port)"
SERVER_PID=""
cleanup() {
    if [[ -n "$SERVER_PID" ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
        kill -KILL "$SERVER_PID" 2>/dev/null || true
    fi
}
trap cleanup EXIT

echo "pgo.sh: training on 127.0.0.1:$PORT"
# The reply cache off: every request is solved, as in the load test.
AOSD_REPLY_CACHE=0 "$PGO_DIR/gen/release/aosd" serve --addr "127.0.0.1:$PORT" \
    >"$PGO_DIR/train-server.log" 2>&1 &
SERVER_PID=$!

python3 - "$PORT" "$PGO_REQUESTS" <<'EOF'
import http.client, json, sys, time

port, repeats = int(sys.argv[1]), int(sys.argv[2])
deadline = time.time() + 30
while True:
    try:
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        c.request("GET", "/healthz")
        if c.getresponse().status == 200:
            break
    except OSError:
        pass
    if time.time() > deadline:
        sys.exit("pgo.sh: no healthy server within 30 s")
    time.sleep(0.2)

conn = None
count = {"requests": 0, "server errors": 0}

def call(method, path, body=None, accept="application/json", ctype="application/json"):
    global conn
    headers = {"Accept": accept}
    if body is not None:
        headers["Content-Type"] = ctype
    for attempt in (1, 2):
        if conn is None:
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
        try:
            conn.request(method, path, body=body, headers=headers)
            r = conn.getresponse()
            data = r.read()
            break
        except (ConnectionError, http.client.HTTPException):
            # A refused request's unread body makes the server close the connection.
            conn.close()
            conn = None
            if attempt == 2:
                raise
    if r.getheader("Connection", "").lower() == "close":
        conn.close()
        conn = None
    count["requests"] += 1
    if r.status >= 500:
        count["server errors"] += 1
    return r.status, data

for path in ["/healthz", "/readyz", "/metrics", "/openapi.json", "/docs/", "/v1/examples"]:
    call("GET", path, accept="*/*")
names = [e["name"] for e in json.loads(call("GET", "/v1/examples")[1])["examples"]]
bodies = {n: call("GET", f"/v1/examples/{n}")[1] for n in names}
for name, body in bodies.items():
    for endpoint in ["response", "modes", "sweep", "placement"]:
        for accept in ["application/json", "text/csv", "image/svg+xml"]:
            call("POST", f"/v1/{endpoint}", body, accept=accept)
# The error paths: malformed JSON, a bad field, a wrong content type, an unknown route.
call("POST", "/v1/response", b"{not json")
call("POST", "/v1/response", b'{"string": [], "aot": {"frequency": -1}}')
call("POST", "/v1/response", bodies[names[0]], ctype="text/plain")
call("GET", "/v1/nowhere")
baseline = bodies.get("aot3-baseline", bodies[names[0]])
for _ in range(repeats):
    call("POST", "/v1/response", baseline)
print(f"pgo.sh: {count['requests']} training requests, {count['server errors']} server errors")
if count["server errors"]:
    sys.exit(1)
EOF

# A clean exit writes the profile: SIGTERM is the graceful shutdown.
kill -TERM "$SERVER_PID"
wait "$SERVER_PID" || die "the instrumented server did not exit cleanly"
SERVER_PID=""
compgen -G "$RAW/*.profraw" >/dev/null || die "the training run wrote no profile"
"$PROFDATA" merge -o "$PGO_DIR/aosd.profdata" "$RAW"/*.profraw

echo "pgo.sh: building with the profile"
RUSTFLAGS="$BASE_FLAGS -C profile-use=$PGO_DIR/aosd.profdata" \
    cargo build --release --locked --target-dir "$PGO_DIR/use"
cp "$PGO_DIR/use/release/aosd" "$PGO_DIR/aosd"
echo "pgo.sh: built $PGO_DIR/aosd"
