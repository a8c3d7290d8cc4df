#!/usr/bin/env python3
"""Analyse a cylinder force history for the Re = 100 benchmark (Python 3 standard library only).

Input: a CSV with the header ``t,wall_s,cd,cl``:
  t       simulated time [s] (convective units D/U, D = U = 1)
  wall_s  wall-clock seconds since the solver started
  cd, cl  drag and lift coefficients

Shedding periods are delimited by the zero up-crossings of the lift (linear interpolation
between samples). Over the last N whole periods (--periods, default 3) it gives
  st       Strouhal number f D / U = 1 / (mean period) with D = U = 1
  cd_mean  mean drag, the time average of cd over those periods (trapezoidal)
  cl_amp   lift amplitude, half of the peak-to-peak of cl over those periods
and the "time to accuracy": at every up-crossing, the running estimate over the latest
--window (default 3) full periods is checked against st within --st-tol (default 1 %) of
--st-ref (default 0.165) and cd_mean within --cd-tol (default 2 %) of --cd-ref (default 1.34);
the time to accuracy is the earliest up-crossing at which the check passes and keeps passing at
every later up-crossing to the end of the record. Its wall_s (interpolated at the crossing)
and t are reported, or the string "never".

Output: JSON on stdout.
"""
import argparse
import csv
import json
import sys


def read_csv(path):
    t, wall, cd, cl = [], [], [], []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            t.append(float(row["t"]))
            wall.append(float(row["wall_s"]))
            cd.append(float(row["cd"]))
            cl.append(float(row["cl"]))
    return t, wall, cd, cl


def up_crossings(t, wall, cl):
    """Lift zero up-crossings as (index i with cl[i] < 0 <= cl[i+1], t_cross, wall_cross)."""
    out = []
    for i in range(len(t) - 1):
        if cl[i] < 0.0 <= cl[i + 1]:
            f = -cl[i] / (cl[i + 1] - cl[i])
            out.append((i, t[i] + f * (t[i + 1] - t[i]), wall[i] + f * (wall[i + 1] - wall[i])))
    return out


def interp(t, y, i, tc):
    """y at time tc, which lies between samples i and i+1."""
    if t[i + 1] == t[i]:
        return y[i]
    f = (tc - t[i]) / (t[i + 1] - t[i])
    return y[i] + f * (y[i + 1] - y[i])


def window_stats(t, cd, cl, c0, c1, n_periods):
    """St, mean cd and cl amplitude between up-crossings c0 and c1 (n_periods apart)."""
    (i0, t0, _), (i1, t1, _) = c0, c1
    # trapezoidal integral of cd from t0 to t1, with the interpolated end points
    pts = [(t0, interp(t, cd, i0, t0))]
    pts += [(t[k], cd[k]) for k in range(i0 + 1, i1 + 1)]
    pts.append((t1, interp(t, cd, i1, t1)))
    area = sum(0.5 * (pts[k][1] + pts[k + 1][1]) * (pts[k + 1][0] - pts[k][0])
               for k in range(len(pts) - 1))
    seg = cl[i0 + 1:i1 + 1]
    return {
        "st": n_periods / (t1 - t0),
        "cd_mean": area / (t1 - t0),
        "cl_amp": 0.5 * (max(seg) - min(seg)) if seg else 0.0,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", help="force history CSV with header t,wall_s,cd,cl")
    ap.add_argument("--periods", type=int, default=3,
                    help="whole shedding periods at the end of the record for st/cd/cl")
    ap.add_argument("--window", type=int, default=3,
                    help="periods in the running estimate used for the time to accuracy")
    ap.add_argument("--st-ref", type=float, default=0.165)
    ap.add_argument("--st-tol", type=float, default=0.01, help="relative tolerance on St")
    ap.add_argument("--cd-ref", type=float, default=1.34)
    ap.add_argument("--cd-tol", type=float, default=0.02, help="relative tolerance on mean C_D")
    args = ap.parse_args(argv)

    t, wall, cd, cl = read_csv(args.csv)
    if len(t) < 2:
        print("too few rows in %s" % args.csv, file=sys.stderr)
        return 1
    cr = up_crossings(t, wall, cl)

    def ok(s):
        return (abs(s["st"] - args.st_ref) <= args.st_tol * args.st_ref
                and abs(s["cd_mean"] - args.cd_ref) <= args.cd_tol * args.cd_ref)

    result = {
        "csv": args.csv,
        "st": None, "cd_mean": None, "cl_amp": None,
        "periods_used": 0,
        "t_end": t[-1], "wall_end_s": wall[-1],
        "samples": len(t),
        "up_crossings": len(cr),
        "time_to_accuracy_wall_s": "never", "time_to_accuracy_t": "never",
        "st_ref": args.st_ref, "st_tol": args.st_tol,
        "cd_ref": args.cd_ref, "cd_tol": args.cd_tol,
        "window_periods": args.window,
        "st_pass": False, "cd_pass": False, "pass": False, "accuracy_reached": False,
    }

    n = min(args.periods, len(cr) - 1)
    if n >= 1:
        s = window_stats(t, cd, cl, cr[-1 - n], cr[-1], n)
        result.update(s)
        result["periods_used"] = n
        result["st_pass"] = abs(s["st"] - args.st_ref) <= args.st_tol * args.st_ref
        result["cd_pass"] = abs(s["cd_mean"] - args.cd_ref) <= args.cd_tol * args.cd_ref
        result["pass"] = result["st_pass"] and result["cd_pass"] and n >= args.periods

    # running estimate at each up-crossing k >= window over crossings k-window .. k
    w = args.window
    checks = [(k, ok(window_stats(t, cd, cl, cr[k - w], cr[k], w))) for k in range(w, len(cr))]
    first = None
    for k, good in reversed(checks):      # earliest crossing from which all later ones pass
        if not good:
            break
        first = k
    if first is not None:
        result["time_to_accuracy_wall_s"] = cr[first][2]
        result["time_to_accuracy_t"] = cr[first][1]
        result["accuracy_reached"] = True
    result["running_checks"] = len(checks)
    json.dump(result, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
