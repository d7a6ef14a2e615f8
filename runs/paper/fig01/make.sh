#!/bin/sh
# Paper Fig. 1a, reduced: U_p(t) of a pusher, a neutral squirmer and a puller at Re = 1 (a/dx 8,
# dt 0.002), in periodic boxes of 8 and 12, replayed from the logs, plotted against the steady
# speeds the paper compares with, and the box-extrapolated steady speeds in steady_speeds.csv.
# Usage: sh runs/paper/fig01/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; Python 3 standard library only; ARGS go to every `squirm run`,
# e.g. --steps 4 for a smoke test)
set -e
O=${1:-out/paper/fig01}
[ $# -gt 0 ] && shift
B=${SQUIRM:-target/release/squirm}
PY=${PYTHON:-python3}
HERE=$(dirname "$0")
for L in 8 12; do
  N=$((L * 8))
  C="$((L / 2)).0"
  for beta in -3 0 3; do
    R=$O/box$L/beta$beta
    $B run $HERE/reduced.toml --out $R --force --quiet \
      --set squirmers.beta=$beta \
      --set "domain.length=[$L.0,$L.0,$L.0]" --set "domain.cells=[$N,$N,$N]" \
      --set "squirmers.list.0.position=[$C,$C,$C]" \
      --set "output.planes.0.coordinate=$C" "$@"
    # Panels (b-d): the co-moving flow on the plane y = L/2 through the swimmer's axis.
    $B replay $R --stats speed,comoving_flow --quiet
  done
  # Panel (a) for this box: the three speeds against time in one plot.
  $B replay $O/box$L/beta-3 --stats speed --quiet --out $O/panel_a_box$L \
    --compare $O/box$L/beta0 $O/box$L/beta3
done
$PY $HERE/steady_speeds.py $O > $O/steady_speeds.csv
cat $O/steady_speeds.csv
