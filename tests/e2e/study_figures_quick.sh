#!/usr/bin/env bash
# `microbed figures --quick` runs and every output parses: CSVs with headers and numeric columns, a
# manifest per figure, plots.json, summary.json without errors; the paper's trends hold within the quick
# runs' error bars. A second run reuses every cached run. (Its wall time is printed, not judged.)
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$1
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
start=$(date +%s)
"$M" figures --quick --out "$W/fig" -j 2 -q
took=$(( $(date +%s) - start ))
echo "figures --quick took ${took}s"
python3 - "$W/fig" <<'PY'
import csv, json, math, os, sys
d = sys.argv[1]
figs = ["fig3_r_pdf", "fig4_v_pdf", "fig5_6_vs_gamma", "bizon_vs_vdrc", "fig7_sim_exp_rand", "fig8_spectrum"]
summary = json.load(open(os.path.join(d, "summary.json")))
assert summary["errors"] == [], summary["errors"]
plots = json.load(open(os.path.join(d, "plots.json")))
assert len(plots) >= 6
for f in figs:
    m = json.load(open(os.path.join(d, f, "manifest.json")))
    for k in ("parameters", "statistics", "version", "run_wall_s_sum", "points", "files"):
        assert k in m, (f, k)
    assert m["statistics"]["quick"] is True
    assert len(m["points"]) > 0, f
    for name in m["files"]:
        rows = list(csv.reader(open(os.path.join(d, f, name))))
        assert len(rows) >= 2, (f, name, "no data rows")
        head = rows[0]
        assert all(h and not h[0].isdigit() for h in head), (f, name, head)
        for r in rows[1:]:
            assert len(r) == len(head), (f, name, r)
            for h, v in zip(head, r):
                if h in ("law", "curve") or v == "": continue
                assert math.isfinite(float(v)), (f, name, h, v)
# Content checks that hold for any statistics.
# Fig. 3's histograms are drawn on the CSV's bin grid: every bin is in the plot, empty ones as null (dropping
# them widened the bins around each gap into plateaus).
f3rows = list(csv.DictReader(open(os.path.join(d, "fig3_r_pdf", "data.csv"))))
p3 = [p for p in plots if p["png"].endswith(os.path.join("fig3_r_pdf", "plot.png"))]
assert len(p3) == 1, [p["png"] for p in plots]
for se in p3[0]["series"]:
    assert se["style"] == "steps", se["style"]
    assert len(se["x"]) == len(f3rows), (se["name"], len(se["x"]), len(f3rows))
    col = "pdf_" + se["name"]
    for y, r in zip(se["y"], f3rows):
        v = float(r[col])
        assert (y is None) == (v == 0), (se["name"], y, v)
f5 = list(csv.DictReader(open(os.path.join(d, "fig5_6_vs_gamma", "data.csv"))))
assert {r["law"] for r in f5} == {"vdrc", "crc"}
assert all(float(r["lambda"]) > -1e-9 for r in f5 if r["lambda"])
f7 = list(csv.DictReader(open(os.path.join(d, "fig7_sim_exp_rand", "data.csv"))))
assert {r["n"] for r in f7} == {"10", "30"}
assert all(r["lambda_exp"] and r["lambda_rand"] for r in f7), "missing lambda_exp or lambda_rand"
# The paper's trends, within the quick runs' error bars (seed errors of 2 seeds: each has one degree of
# freedom, so the differences are averaged over the Γ grid, which pools them, and judged at 4 of their
# combined standard errors).
def mean_diff(pairs):  # [(a, a_err, b, b_err)] -> mean of a - b over the pairs, its standard error
    n = len(pairs)
    return (sum(a - b for a, _, b, _ in pairs) / n,
            math.sqrt(sum(ea * ea + eb * eb for _, ea, _, eb in pairs)) / n)
lam = {(r["law"], float(r["g_scale"]), float(r["gamma"])): (float(r["lambda"]), float(r["lambda_err"])) for r in f5}
for gs, want in ((1e-4, "above"), (1.0, "equal")):
    pairs = [lam[("vdrc", gs, gm)] + lam[("crc", gs, gm)] for (law, g_, gm) in lam if law == "vdrc" and g_ == gs]
    assert len(pairs) >= 2, pairs
    dm, de = mean_diff(pairs)
    print(f"lambda VDRC - CRC at {gs:g} g, mean over {len(pairs)} Gamma: {dm:.4f} +- {de:.4f}")
    if want == "above":
        assert dm > 4 * de, ("VDRC lambda not above CRC at 1e-4 g", dm, de)
    else:
        assert abs(dm) < 4 * de, ("VDRC and CRC lambda differ at g", dm, de)
rows10 = [r for r in f7 if r["n"] == "10"]
assert len(rows10) >= 2, rows10
for other in ("exp", "rand"):
    dm, de = mean_diff([(float(r["lambda_" + other]), float(r["lambda_" + other + "_err"]),
                         float(r["lambda_sim"]), float(r["lambda_sim_err"])) for r in rows10])
    print(f"lambda_{other} - lambda_sim at N = 10, mean over {len(rows10)} Gamma: {dm:.4f} +- {de:.4f}")
    assert dm > 4 * de, (f"lambda_sim not below lambda_{other} at N = 10", dm, de)
peaks = list(csv.DictReader(open(os.path.join(d, "fig8_spectrum", "peaks.csv"))))
assert any(p["curve"] == "vdrc_1e-4g" for p in peaks)
# fig9_map: the quick (Γ, g) map, a map folder (tests/e2e/study_map.sh checks its content).
m9 = json.load(open(os.path.join(d, "fig9_map", "manifest.json")))
assert m9["figure"] == "fig9_map" and m9["quick"] is True and m9["points"] == m9["total_points"], m9
r9 = list(csv.DictReader(open(os.path.join(d, "fig9_map", "map.csv"))))
assert len(r9) == m9["rows"] > 0 and all(r["regime"] for r in r9)
assert "fig9_map" in summary["figures"]
for png in ("ratio.png", "regime.png", "lambda_vdrc.png"):
    assert os.path.getsize(os.path.join(d, "fig9_map", png)) > 0, png
print("figures --quick outputs ok:", len(figs), "figures,", summary["runs"], "runs")
PY
"$M" figures --quick --out "$W/fig" -j 2 2> "$W/again.log"
grep -q "(0 computed" "$W/again.log" || { cat "$W/again.log" >&2; echo "FAIL: rerun recomputed runs" >&2; exit 1; }
# Another fig 7 Γ grid (--fig7-gammas) on a copy of the cache: only the new Γ's runs are made, fig 7's table has
# exactly the new grid's rows (both N), the rows shared with the default grid are unchanged, the other figures too.
cp -r "$W/fig" "$W/fig7g"
"$M" figures --quick --out "$W/fig7g" -j 2 --fig7-gammas 3,10 2> "$W/g7.log" || { cat "$W/g7.log" >&2; echo "FAIL: --fig7-gammas run" >&2; exit 1; }
python3 - "$W" <<'PY'
import csv, json, sys
w = sys.argv[1]
rows = lambda d: list(csv.DictReader(open(f"{w}/{d}/fig7_sim_exp_rand/data.csv")))
new, old = rows("fig7g"), rows("fig")
grid = sorted({float(r["gamma"]) for r in new})
assert grid == [3.0, 10.0], grid
assert len(new) == 2 * len(grid), len(new)
shared = {(r["n"], r["gamma"]): r for r in old if float(r["gamma"]) == 10.0}
for r in new:
    if float(r["gamma"]) == 10.0:
        assert r == shared[(r["n"], r["gamma"])], (r, shared[(r["n"], r["gamma"])])
for f in ("fig5_6_vs_gamma", "bizon_vs_vdrc", "fig3_r_pdf", "fig4_v_pdf"):
    assert open(f"{w}/fig7g/{f}/data.csv").read() == open(f"{w}/fig/{f}/data.csv").read(), f
s = json.load(open(f"{w}/fig7g/summary.json"))
assert s["statistics"]["fig7_gammas"] == [3, 10], s["statistics"]
print("--fig7-gammas ok: grid", grid, "computed", s.get("runs_computed"))
PY
echo ok
