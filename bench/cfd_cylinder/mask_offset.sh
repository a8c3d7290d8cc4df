#!/usr/bin/env bash
# Calibrates the mask offset (FlowConfig::mask_offset, docs/CFD.md "Mask") on a case that is
# not the Re = 100 validation: the steady cylinder at Re = 40. For each offset it runs three
# grids on the same box. At the offset where C_D does not change from 16 to 32 cells per D,
# C_D's first-order change with the grid vanishes. It is read off where C_D(16) - C_D(32)
# crosses zero between two neighbouring offsets (linear interpolation; give the offsets in
# ascending order). No reference value enters.
#
# The fitted C_inf of every offset should be the same limit (they are to about 1 % on this
# box); the fit's a term itself is too noisy over three grids to locate the zero, so the
# criterion is the plain change from 16 to 32 cells per D.
#
# usage: bench/cfd_cylinder/mask_offset.sh OUTDIR [OFFSET...]   (default 0.25 0.375 0.4 0.43 0.5 0.75)
#   Two runs at a time (one core each); about 40 min on two cores for the default six offsets
#   (16, 24 and 32 cells per D, x in [-12, 20] D, y in [-12, 12] D, vorticity sponge, t = 60).
#   Needs the wb_cfd_cylinder target (WB_CFD_CYLINDER overrides its path). Runs already in
#   OUTDIR (a CSV reaching t = 60) are reused.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:?usage: mask_offset.sh OUTDIR [OFFSET...]}"
shift
offsets=("$@")
[ ${#offsets[@]} -gt 0 ] || offsets=(0.25 0.375 0.4 0.43 0.5 0.75)
bin="${WB_CFD_CYLINDER:-$root/build/release/bench/wb_cfd_cylinder}"
[ -x "$bin" ] || { echo "mask_offset.sh: $bin missing (build the wb_cfd_cylinder target)" >&2; exit 1; }
mkdir -p "$out"
export bin out
for p in 32 24 16; do
  for o in "${offsets[@]}"; do
    f="$out/re40_o${o}_p${p}.csv"
    if [ -f "$f" ] && awk -F, 'NR > 1 { t = $1 + 0 } END { exit !(t >= 59.99) }' "$f"; then continue; fi
    echo "$o $p"
  done
done | xargs -r -P 2 -n 2 sh -c '"$bin" "$out/re40_o$0_p$1.csv" --re 40 --kick-omega 0 \
  --x0 -12 --x1 20 --half-height 12 --ppd "$1" --end 60 --mask-offset "$0" \
  > "$out/re40_o$0_p$1.json"'

python3 - "$out" "${offsets[@]}" <<'PY'
import csv, sys
out, offsets = sys.argv[1], sys.argv[2:]
ppd = [16, 24, 32]
h = [1.0 / p for p in ppd]

def final_cd(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return float(rows[-1]["cd"])

def fit(c):
    # exact quadratic through the three points: C_inf + a h + b h^2 (Cramer's rule)
    m = [[1.0, x, x * x] for x in h]
    def det(a):
        return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    d = det(m)
    sol = []
    for k in range(3):
        mk = [row[:] for row in m]
        for i in range(3):
            mk[i][k] = c[i]
        sol.append(det(mk) / d)
    return sol

rows = []
print("| offset | C_D, 16 cells per D | 24 | 32 | C_D(16) - C_D(32) | C_inf of C_inf + a h + b h^2 |")
print("|---|---|---|---|---|---|")
for o in offsets:
    c = [final_cd(f"{out}/re40_o{o}_p{p}.csv") for p in ppd]
    cinf = fit(c)[0]
    rows.append((float(o), c[0] - c[2]))
    print(f"| {o} | {c[0]:.4f} | {c[1]:.4f} | {c[2]:.4f} | {c[0] - c[2]:+.4f} | {cinf:.4f} |")

zero = None
for (o0, y0), (o1, y1) in zip(rows, rows[1:]):
    if y0 == 0 or y0 * y1 < 0:
        zero = o0 if y0 == 0 else o0 + (o1 - o0) * y0 / (y0 - y1)
        break
print("\nC_D(16) - C_D(32) crosses zero at offset " +
      (f"{zero:.3f}" if zero is not None else "(none between the offsets given)"))
PY
