"""Write inclination-golden.json: the /v1/response figures of every example and three
variants, from a running aosd. It was run once against the build of commit 5e87029 (before
the soft-string normal force existed), so tests/api/well.rs can check that the default
`normal_force: "inclination"` path still gives the same bits.

Usage, from the repository root, with that build serving on PORT:
    python3 tests/data/well/gen-golden.py PORT tests/data/well/inclination-golden.json

With --uniform (after the two arguments) the wave cases are solved on the uniform mesh,
as the test asks for them, while the requests are recorded as they are: how the file was
re-recorded when the two-point elements moved every wave answer by more than the test's
1e-5 δ (the inclination path itself was unchanged: the test still compares it with the
explicit "inclination" bit for bit).
"""
import json, copy, urllib.request, sys
port = sys.argv[1]
uniform = "--uniform" in sys.argv[3:]
cases = {}
for n in ["aot3-baseline","aot3-baseline-field","aot3-stiff","aot3-paper","aot1-functional","aot2-functional"]:
    cases[n] = json.load(open(f"cases/{n}.json"))
b = cases["aot3-baseline"]
v = copy.deepcopy(b); v["well"]["survey"] = [{"md":0,"inclination":0,"azimuth":0},{"md":1500,"inclination":0,"azimuth":0},{"md":2400,"inclination":90,"azimuth":30},{"md":4027.1,"inclination":90,"azimuth":30}]
v["well"]["mud_density"] = 1200.0
cases["baseline-build-survey"] = v
v = copy.deepcopy(b); v["well"]["inclination"] = 60.0; v["well"]["mud_density"] = 1100.0
v["string"][1]["inclination"] = 85.0
cases["baseline-inclined-override"] = v
v = copy.deepcopy(b); v["model"] = {"type":"wave","excitation":"force"}; v["well"]["viscous_damping"] = 50.0
cases["baseline-force-viscous"] = v
out = {}
for n, c in cases.items():
    posted = copy.deepcopy(c)
    if uniform and posted.get("model", {}).get("type") != "paper":
        posted.setdefault("model", {"type": "wave"})["mesh"] = "uniform"
    req = urllib.request.Request(f"http://127.0.0.1:{port}/v1/response", data=json.dumps(posted).encode(), headers={"content-type":"application/json"})
    r = json.load(urllib.request.urlopen(req))
    out[n] = {"request": c,
              "stations": [[s["distance_from_bit"], s["displacement"], s["phase"], s["velocity"], s["axial_force"]] for s in r["stations"]],
              "natural_frequencies": r["natural_frequencies"],
              "iterations": r["solver"]["iterations"], "residual": r["solver"]["residual"]}
    print(n, len(r["stations"]), r["solver"]["iterations"], r["summary"]["tool_displacement"])
json.dump(out, open(sys.argv[2], "w"), separators=(",", ":"))
