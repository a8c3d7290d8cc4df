#!/usr/bin/env bash
# OpenFOAM half of the Re = 100 circular-cylinder benchmark (wingbeat bench/cfd_cylinder).
#
# Writes an OpenFOAM 1912 (Debian package `openfoam`) pimpleFoam case for the unconfined
# cylinder (D = 1 m, U = 1 m/s, nu = 0.01 m^2/s, so Re = U D / nu = 100) on a body-fitted polar
# O-grid made with blockMesh, runs it on ONE core with a forceCoeffs function object, and turns
# the force history into OUTDIR/forces.csv with the header `t,wall_s,cd,cl`:
#   t       simulated time [s] (= convective units D/U, since D = U = 1)
#   wall_s  wall-clock seconds since the solver started, from the `ClockTime` of the solver log,
#           made sub-second by linear interpolation between the steps where it ticks
#   cd, cl  drag and lift coefficients, F / (0.5 rho U^2 D span), span = 1 m
# and OUTDIR/forces_cpu.csv, the same with the solver's CPU time (`ExecutionTime`, 0.01 s
# resolution) in the wall_s column: on a shared machine the wall clock also counts time the
# pinned core gave to other processes, the CPU time does not.
# Then it runs analyse_forces.py on both and writes OUTDIR/analysis.json and analysis_cpu.json.
#
# Not part of the test suite: it installs OpenFOAM (apt-get, only if missing) and runs minutes.
#
# Usage:
#   bench/cfd_cylinder/openfoam_case.sh OUTDIR [options] [END_TIME]
#     END_TIME              simulated end time [s], default 60
#   options (defaults = the final benchmark mesh, see README.md):
#     --ntheta N            cells around the cylinder (multiple of 4), default 160
#     --radius R            far-field radius [D], default 40
#     --first-cell H        radial size of the wall cell [D], default 0.01
#     --dt DT               fixed time step [s], default 0.0125 (max Courant ~0.75)
#     --kick-omega W        cylinder spin rate of the start-up kick [rad/s], default 1
#                           (wall speed W*D/2 = 0.5 U); 0 = no kick
#     --kick-time T         the spin is held until T [s] and ramped linearly to 0 at 1.5 T,
#                           default 2
#     --convection S        div(phi,U) scheme: linearUpwind (default) or LUST
#     --core C              CPU core the solver is pinned to (taskset), default 1
#     --no-run              only write the case and the mesh
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; }

# ---------------------------------------------------------------- arguments
ntheta=160       # cells around the circumference
radius=40        # far-field radius [D]
first_cell=0.01  # radial wall-cell size [D]
dt=0.0125        # time step [s]
kick_omega=1     # start-up spin [rad/s]
kick_time=2      # spin held until this time [s]
core=1           # CPU core for the solver
convection=linearUpwind  # div(phi,U) scheme
run=1
positional=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --ntheta) ntheta="$2"; shift 2 ;;
    --radius) radius="$2"; shift 2 ;;
    --first-cell) first_cell="$2"; shift 2 ;;
    --dt) dt="$2"; shift 2 ;;
    --kick-omega) kick_omega="$2"; shift 2 ;;
    --kick-time) kick_time="$2"; shift 2 ;;
    --core) core="$2"; shift 2 ;;
    --convection) convection="$2"; shift 2 ;;
    --no-run) run=0; shift ;;
    -h|--help) usage; exit 0 ;;
    --*) echo "unknown option $1" >&2; usage >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
if [[ ${#positional[@]} -lt 1 || ${#positional[@]} -gt 2 ]]; then usage >&2; exit 2; fi
outdir="${positional[0]}"
end_time="${positional[1]:-60}"
if (( ntheta % 4 != 0 )); then echo "--ntheta must be a multiple of 4" >&2; exit 2; fi
case "$convection" in
  linearUpwind|LUST) ;;
  *) echo "--convection must be linearUpwind or LUST" >&2; exit 2 ;;
esac

# ---------------------------------------------------------------- OpenFOAM install / environment
if ! command -v pimpleFoam >/dev/null 2>&1; then
  echo "pimpleFoam not found: installing the Debian package openfoam" >&2
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y openfoam
fi
# Debian's OpenFOAM keeps its etc/ in /usr/share/openfoam; the binaries are in /usr/bin.
export WM_PROJECT_DIR=/usr/share/openfoam
if [[ -f "$WM_PROJECT_DIR/etc/bashrc" ]]; then
  set +eu   # the OpenFOAM bashrc is not written for set -eu
  # shellcheck disable=SC1091
  source "$WM_PROJECT_DIR/etc/bashrc" >/dev/null 2>&1 || true
  set -eu
fi
export WM_PROJECT_DIR=/usr/share/openfoam

mkdir -p "$outdir"
outdir="$(cd "$outdir" && pwd)"
case_dir="$outdir/case"
rm -rf "$case_dir"
mkdir -p "$case_dir/0" "$case_dir/constant" "$case_dir/system"

# ---------------------------------------------------------------- mesh: polar O-grid
# Radial cells: geometric growth from first_cell with ratio q = 1 + dtheta, so that the cells
# become square (dr = r dtheta) away from the wall; nr is what it takes to reach the radius.
read -r nr grading q <<<"$(python3 - "$ntheta" "$radius" "$first_cell" <<'EOF'
import math, sys
ntheta, radius, h0 = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
r0 = 0.5                                   # cylinder radius [D]
q = 1.0 + 2.0 * math.pi / ntheta           # radial growth ratio per cell
nr = math.ceil(math.log(1.0 + (radius - r0) * (q - 1.0) / h0) / math.log(q))
# re-fit q so that nr cells starting at h0 end exactly at the radius (bisection)
lo, hi = 1.0 + 1e-9, 2.0
for _ in range(200):
    mid = 0.5 * (lo + hi)
    if h0 * (mid ** nr - 1.0) / (mid - 1.0) > radius - r0: hi = mid
    else: lo = mid
q = 0.5 * (lo + hi)
print(nr, q ** (nr - 1), q)                 # blockMesh expansion = last / first cell
EOF
)"
nq=$(( ntheta / 4 ))   # cells per 90-degree block
cells=$(( ntheta * nr ))
echo "mesh: ntheta=$ntheta nr=$nr cells=$cells radius=${radius}D first_cell=${first_cell}D growth=$q" >&2

python3 - "$radius" "$nq" "$nr" "$grading" >"$case_dir/system/blockMeshDict" <<'EOF'
import math, sys
R, nq, nr, grading = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
r0 = 0.5                                             # cylinder radius [m]
ang = [math.radians(45 + 90 * k) for k in range(4)]  # block corners at 45, 135, 225, 315 deg
pt = lambda r, a, z: "(%.12g %.12g %.12g)" % (r * math.cos(a), r * math.sin(a), z)
print("FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }")
print("scale 1;")
print("vertices (")
for z in (-0.5, 0.5):                                # span 1 m in z (one cell, 2-D)
    for k in range(4): print("  " + pt(r0, ang[k], z))   # inner k     (+8 on the z+ side)
    for k in range(4): print("  " + pt(R, ang[k], z))    # outer 4+k
print(");")
print("blocks (")
for k in range(4):
    i0, i1, o0, o1 = k, (k + 1) % 4, 4 + k, 4 + (k + 1) % 4
    # local x1 = radial (grading), x2 = counter-clockwise azimuth, x3 = +z
    print("  hex (%d %d %d %d %d %d %d %d) (%d %d 1) simpleGrading (%.12g 1 1)"
          % (i0, o0, o1, i1, i0 + 8, o0 + 8, o1 + 8, i1 + 8, nr, nq, grading))
print(");")
print("edges (")
for z, off in ((-0.5, 0), (0.5, 8)):
    for k in range(4):
        mid = 0.5 * (ang[k] + ang[k] + math.pi / 2)
        print("  arc %d %d %s" % (k + off, (k + 1) % 4 + off, pt(r0, mid, z)))
        print("  arc %d %d %s" % (4 + k + off, 4 + (k + 1) % 4 + off, pt(R, mid, z)))
print(");")
faces = lambda a, b: "(%d %d %d %d)" % (a, b, b + 8, a + 8)
print("boundary (")
print("  cylinder { type wall; faces (%s); }"
      % " ".join(faces(k, (k + 1) % 4) for k in range(4)))
print("  farfield { type patch; faces (%s); }"
      % " ".join(faces(4 + k, 4 + (k + 1) % 4) for k in range(4)))
print("  frontAndBack { type empty; faces (%s); }" % " ".join(
    "(%d %d %d %d) (%d %d %d %d)" % (k, (k + 1) % 4, 4 + (k + 1) % 4, 4 + k,
                                     k + 8, 4 + k + 8, 4 + (k + 1) % 4 + 8, (k + 1) % 4 + 8)
    for k in range(4)))
print(");")
EOF

# ---------------------------------------------------------------- case files
hdr() { printf 'FoamFile { version 2.0; format ascii; class %s; object %s; }\n' "$1" "$2"; }

{ hdr dictionary transportProperties
  echo 'transportModel Newtonian;'
  echo 'nu 0.01;            // kinematic viscosity [m^2/s]: Re = U D / nu = 100'
} >"$case_dir/constant/transportProperties"

{ hdr dictionary turbulenceProperties   # 1912 (ESI) name; the Foundation's is momentumTransport
  echo 'simulationType laminar;'
} >"$case_dir/constant/turbulenceProperties"

# Start-up kick: the cylinder spins at kick_omega [rad/s] until kick_time [s], the spin ramps
# linearly to 0 at 1.5 kick_time, and the wall is a plain no-slip wall after that.
if python3 -c "import sys; sys.exit(0 if float('$kick_omega') != 0 else 1)"; then
  kick_end=$(python3 -c "print(1.5 * float('$kick_time'))")
  cyl_u="type rotatingWallVelocity; origin (0 0 0); axis (0 0 1);
        omega table ((0 $kick_omega) ($kick_time $kick_omega) ($kick_end 0) (1e9 0));
        value uniform (0 0 0);"
else
  cyl_u="type noSlip;"
fi
{ hdr volVectorField U
  cat <<EOF
dimensions [0 1 -1 0 0 0 0];
internalField uniform (1 0 0);   // U = 1 m/s along +x
boundaryField
{
    cylinder { $cyl_u }
    farfield { type freestreamVelocity; freestreamValue uniform (1 0 0); value uniform (1 0 0); }
    frontAndBack { type empty; }
}
EOF
} >"$case_dir/0/U"

{ hdr volScalarField p
  cat <<'EOF'
dimensions [0 2 -2 0 0 0 0];     // kinematic pressure p / rho [m^2/s^2]
internalField uniform 0;
boundaryField
{
    cylinder { type zeroGradient; }
    farfield { type freestreamPressure; freestreamValue uniform 0; value uniform 0; }
    frontAndBack { type empty; }
}
EOF
} >"$case_dir/0/p"

{ hdr dictionary controlDict
  cat <<EOF
application     pimpleFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         $end_time;        // [s]
deltaT          $dt;              // [s], fixed
adjustTimeStep  no;
writeControl    runTime;
writeInterval   $end_time;        // fields only at the end
purgeWrite      0;
writeFormat     binary;
writePrecision  8;
timeFormat      general;
timePrecision   8;
runTimeModifiable false;
functions
{
    forceCoeffs1
    {
        type            forceCoeffs;
        libs            ("libforces.so");
        writeControl    timeStep;
        writeInterval   1;           // every step
        log             false;
        patches         (cylinder);
        rho             rhoInf;
        rhoInf          1;           // [kg/m^3]
        CofR            (0 0 0);
        liftDir         (0 1 0);
        dragDir         (1 0 0);
        pitchAxis       (0 0 1);
        magUInf         1;           // [m/s]
        lRef            1;           // D [m]
        Aref            1;           // D * span [m^2]
    }
    courant1
    {
        type            CourantNo;
        libs            ("libfieldFunctionObjects.so");
        writeControl    writeTime;
        log             false;
    }
}
EOF
} >"$case_dir/system/controlDict"

{ hdr dictionary fvSchemes
  cat <<EOF
ddtSchemes { default backward; }
gradSchemes { default Gauss linear; }
divSchemes
{
    default none;
    div(phi,U) Gauss $convection grad(U);
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
EOF
} >"$case_dir/system/fvSchemes"

{ hdr dictionary fvSolution
  cat <<'EOF'
solvers
{
    p { solver GAMG; smoother GaussSeidel; tolerance 1e-6; relTol 0.05; }
    pFinal { $p; relTol 0; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-7; relTol 0; }
    UFinal { $U; }
}
PIMPLE
{
    momentumPredictor yes;
    nOuterCorrectors 1;              // PISO mode
    nCorrectors 2;
    nNonOrthogonalCorrectors 0;      // the polar O-grid is orthogonal
}
EOF
} >"$case_dir/system/fvSolution"

cat >"$outdir/params.txt" <<EOF
ntheta=$ntheta
nr=$nr
cells=$cells
radius_D=$radius
first_cell_D=$first_cell
radial_growth=$q
dt_s=$dt
end_time_s=$end_time
kick_omega_rad_s=$kick_omega
kick_time_s=$kick_time
convection=$convection
EOF

( cd "$case_dir" && blockMesh >log.blockMesh 2>&1 && checkMesh >log.checkMesh 2>&1 ) || {
  echo "blockMesh/checkMesh failed, see $case_dir/log.*" >&2; exit 1; }
grep -E 'cells:|Max aspect|Mesh non-orth|Mesh OK|Failed' "$case_dir/log.checkMesh" >&2 || true

if [[ $run -eq 0 ]]; then exit 0; fi

# ---------------------------------------------------------------- run on one core
echo "pimpleFoam on core $core, dt=${dt}s, end=${end_time}s ..." >&2
start_epoch=$(date +%s.%N)
( cd "$case_dir" && taskset -c "$core" pimpleFoam >log.pimpleFoam 2>&1 ) || {
  echo "pimpleFoam failed, see $case_dir/log.pimpleFoam" >&2; exit 1; }
end_epoch=$(date +%s.%N)
python3 -c "print('solver wall time (date): %.1f s' % ($end_epoch - $start_epoch))" >&2

# ---------------------------------------------------------------- force history -> CSV
python3 - "$case_dir" "$outdir/forces.csv" "$outdir/forces_cpu.csv" <<'EOF'
import glob, os, re, sys
case, out, out_cpu = sys.argv[1], sys.argv[2], sys.argv[3]

# Solver log: "Time = t" starts a step, "ExecutionTime = a s  ClockTime = b s" ends it.
steps = []                      # (t [s], clock [s], cpu [s])
t = None
for line in open(os.path.join(case, "log.pimpleFoam")):
    m = re.match(r"^Time = (\S+)", line)
    if m:
        t = float(m.group(1)); continue
    m = re.search(r"ExecutionTime = (\S+) s\s+ClockTime = (\S+) s", line)
    if m and t is not None:
        steps.append((t, float(m.group(2)), float(m.group(1)))); t = None
if not steps:
    sys.exit("no time steps in log.pimpleFoam")

# ClockTime ticks in whole seconds: the first step that reports k is taken as k s, and the
# steps in between get linearly interpolated values (in step index); steps before the first
# tick are interpolated from (step -1, 0 s).
ticks = [(-1, 0.0)]
for i, (_, c, _) in enumerate(steps):
    if c > ticks[-1][1]:
        ticks.append((i, c))
wall = []
j = 0
for i in range(len(steps)):
    while j + 1 < len(ticks) and ticks[j + 1][0] <= i:
        j += 1
    if j + 1 < len(ticks):
        (i0, c0), (i1, c1) = ticks[j], ticks[j + 1]
        wall.append(c0 + (c1 - c0) * (i - i0) / (i1 - i0))
    else:   # after the last tick: extrapolate with the mean rate so far
        i0, c0 = ticks[j]
        rate = c0 / (i0 + 1) if i0 >= 0 else 0.0
        wall.append(c0 + rate * (i - i0))
wall_of = {round(t, 9): w for (t, _, _), w in zip(steps, wall)}
cpu_of = {round(t, 9): c for (t, _, c) in steps}

# forceCoeffs output (1912: postProcessing/forceCoeffs1/0/forceCoeffs.dat; later versions
# coefficient.dat). Columns are found from the header comment.
files = sorted(glob.glob(os.path.join(case, "postProcessing", "forceCoeffs1", "*", "*.dat")))
files = [f for f in files if os.path.basename(f) in ("forceCoeffs.dat", "coefficient.dat")]
if not files:
    sys.exit("no forceCoeffs output")
rows = []
for f in files:
    icd = icl = None
    for line in open(f):
        if line.startswith("#"):
            cols = line[1:].split()
            if "Cd" in cols and "Cl" in cols:
                icd, icl = cols.index("Cd"), cols.index("Cl")
            continue
        v = line.split()
        if not v or icd is None:
            continue
        tt = float(v[0])
        w = wall_of.get(round(tt, 9))
        if w is None:
            continue
        rows.append((tt, w, cpu_of[round(tt, 9)], float(v[icd]), float(v[icl])))
rows.sort()
for path, col in ((out, 1), (out_cpu, 2)):
    with open(path, "w") as fh:
        fh.write("t,wall_s,cd,cl\n")
        for r in rows:
            fh.write("%.6f,%.3f,%.8f,%.8f\n" % (r[0], r[col], r[3], r[4]))
n = len(steps)
print("steps=%d  solver clock=%.0f s (%.1f ms/step)  cpu=%.1f s (%.1f ms/step)  rows=%d -> %s"
      % (n, steps[-1][1], 1000.0 * steps[-1][1] / n, steps[-1][2],
         1000.0 * steps[-1][2] / n, len(rows), out), file=sys.stderr)
EOF

python3 "$here/analyse_forces.py" "$outdir/forces_cpu.csv" >"$outdir/analysis_cpu.json"
python3 "$here/analyse_forces.py" "$outdir/forces.csv" | tee "$outdir/analysis.json"
