#!/usr/bin/env bash
# Side by side on the Re = 100 cylinder, in one run: OpenFOAM's pimpleFoam on a body-fitted
# O-grid (openfoam_case.sh) and wingbeat's engine/cfd on a uniform grid (wb_cfd_cylinder), each
# on one core (taskset), both with the same start-up kick; analyse_forces.py gives each the
# wall time to St within 1 % and mean C_D within 2 % of 0.165 and 1.34 (README.md).
#
# usage: bench/cfd_cylinder/compare.sh OUTDIR [END_TIME] [wingbeat options...]
#   END_TIME simulated time in D/U for both (default 80); wingbeat options are passed to
#   wb_cfd_cylinder (e.g. --ppd 24 --cfl 0.5). Needs a release build with benchmarks:
#   cmake --preset release && cmake --build --preset release --target wb_cfd_cylinder
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:?usage: compare.sh OUTDIR [END_TIME] [wingbeat options]}"
end="${2:-80}"
shift $(( $# >= 2 ? 2 : 1 ))
bin="${WB_CFD_CYLINDER:-$root/build/release/bench/wb_cfd_cylinder}"
[ -x "$bin" ] || { echo "compare.sh: $bin missing (build the wb_cfd_cylinder target)" >&2; exit 1; }
core="${WB_BENCH_CORE:-1}"
mkdir -p "$out"

echo "== wingbeat (engine/cfd), core $core" >&2
taskset -c "$core" "$bin" "$out/wingbeat_forces.csv" --end "$end" "$@" > "$out/wingbeat_run.json"
python3 "$here/analyse_forces.py" "$out/wingbeat_forces.csv" > "$out/wingbeat_analysis.json"

echo "== OpenFOAM pimpleFoam, core $core" >&2
"$here/openfoam_case.sh" "$out/openfoam" --core "$core" "$end" > "$out/openfoam_log.txt" 2>&1
cp "$out/openfoam/analysis.json" "$out/openfoam_analysis.json"

python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
w = json.load(open(f"{out}/wingbeat_analysis.json"))
o = json.load(open(f"{out}/openfoam_analysis.json"))
run = json.load(open(f"{out}/wingbeat_run.json"))
def row(name, a):
    t = a.get("time_to_accuracy_wall_s")
    return (f"| {name} | {a['st']:.4f} | {a['cd_mean']:.4f} | {a['cl_amp']:.3f} | "
            f"{t if isinstance(t, str) else f'{t:.1f}'} | {a.get('time_to_accuracy_t')} |")
print("| solver | St | mean C_D | C_L' | wall s to accuracy | t at accuracy |")
print("|---|---|---|---|---|---|")
print(row("wingbeat", w))
print(row("OpenFOAM", o))
tw, to = w.get("time_to_accuracy_wall_s"), o.get("time_to_accuracy_wall_s")
if isinstance(tw, (int, float)) and isinstance(to, (int, float)):
    print(f"\nOpenFOAM / wingbeat wall time to accuracy: {to / tw:.2f}")
else:
    print("\nratio: not defined (a solver never reached the accuracy)")
print(f"wingbeat: {run['cells']} cells, {run['ns_per_cell_step']:.1f} ns per cell and step")
PY
