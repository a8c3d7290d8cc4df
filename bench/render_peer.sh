#!/usr/bin/env bash
# Plot rendering against a peer, in one run (docs/PERFORMANCE.md "Plots"): wingbeat's
# 1200x800 line plot of 10,000 points (wb_bench_render, one core) and gnuplot 5 (pngcairo,
# Debian gnuplot-nox) drawing the same two 10,000-point curves with title, labels and legend,
# 20 plots in one gnuplot process. Usage: bench/render_peer.sh [build dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
command -v gnuplot >/dev/null || { echo "render_peer: needs gnuplot (apt-get install gnuplot-nox)"; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
awk 'BEGIN { pi = atan2(0, -1); for (i = 0; i < 10000; i++) { t = i / 10000;
  printf "%.6f %.9g %.9g\n", t, 1e3 * (1e-3 * sin(2*pi*5*t) + 2e-4 * sin(2*pi*37*t)), 1e3 * 5e-4 * cos(2*pi*3*t) } }' > "$tmp/data.txt"
{
  echo "set terminal pngcairo size 1200,800 font 'DejaVu Sans,11'"
  echo "set title 'Benchmark: 10,000-point time series'; set xlabel 'time (t/T)'; set ylabel 'force (mN)'; set grid"
  for i in $(seq 1 20); do
    echo "set output '$tmp/g$i.png'"
    echo "plot '$tmp/data.txt' using 1:2 with lines lw 2 title 'signal', '' using 1:3 with lines lw 2 dt 2 title 'second'"
  done
} > "$tmp/plot.gp"
echo "== gnuplot $(gnuplot --version | awk '{print $2}'): 20 plots, one core"
start=$(date +%s.%N)
taskset -c 0 gnuplot "$tmp/plot.gp"
end=$(date +%s.%N)
gp=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", (b - a) / 20 * 1000 }')
echo "gnuplot: $gp ms per plot ($(stat -c %s "$tmp/g1.png") bytes)"
echo "== wingbeat (wb_bench_render), one core"
out=$(LP_NUM_THREADS=0 taskset -c 0 "$build/bench/wb_bench_render" --benchmark_filter='BM_LinePlot10kPng' \
  --benchmark_min_time=1 2>/dev/null | grep BM_LinePlot10kPng)
echo "$out"
wb=$(awk '{print $2}' <<<"$out")
awk -v g="$gp" -v w="$wb" 'BEGIN { printf "wingbeat: %.1f ms per plot, %.1f plots/s; gnuplot / wingbeat = %.2f\n", w, 1000 / w, g / w }'
