#!/bin/sh
# Paper Fig. 2b, c, reduced: two pushers (beta = -3) and two pullers (beta = 3) side by side
# (centres 2.5 apart in y, both swimming along z) at Re = 0.1 and 1, a/dx 5, dt 0.002, to t = 10;
# replayed from the logs into the pair's centre distance and F_H,y against time (`separation`,
# the insets of Fig. 2b, c) and the trajectories (`trajectory`), pushers and pullers overlaid.
# Usage: sh runs/paper/fig02/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; ARGS go to every `squirm run`, e.g. --steps 4 for a smoke test)
set -e
O=${1:-out/paper/fig02}
[ $# -gt 0 ] && shift
B=${SQUIRM:-target/release/squirm}
HERE=$(dirname "$0")
for re in 0.1 1.0; do
  for beta in -3 3; do
    $B run $HERE/reduced.toml --out $O/re$re/beta$beta --force --quiet \
      --set squirmers.beta=$beta --set fluid.re=$re "$@"
    $B replay $O/re$re/beta$beta --stats separation,trajectory --quiet
  done
  $B replay $O/re$re/beta-3 --stats separation --quiet --out $O/panel_re$re --compare $O/re$re/beta3
done
for re in 0.1 1.0; do
  for beta in -3 3; do
    echo "Re $re beta $beta: centre distance at t = 0.05 (the first logged step), 2, 5, 10:"
    awk -F, 'NR == 1 { next } { t = $1 + 0 } t == 0.05 || t == 2 || t == 5 || t == 10 { print "  t", $1, "d", $2 }' \
      $O/re$re/beta$beta/stats/separation.csv
  done
done
