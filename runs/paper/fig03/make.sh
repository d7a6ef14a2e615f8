#!/bin/sh
# Paper Fig. 3, reduced: C_uu (Eq. 30) and g(r) (Eq. 31) of a puller monolayer (beta = 3, 24%,
# Re = 0.01) with Lz = 25.6 and 51.2, replayed from the logs over the second half of the run and
# overlaid, one panel per statistic.
# Usage: sh runs/paper/fig03/make.sh [OUTDIR] [--set KEY=VALUE ...]   (from the repository root,
# after `cargo build --release`; extra arguments go to both runs, e.g. --steps 20 for a smoke test)
set -e
O=${1:-out/paper/fig03}
[ $# -gt 0 ] && shift
B=${SQUIRM:-target/release/squirm}
HERE=$(dirname "$0")
$B run $HERE/reduced.toml --out $O/lz25.6 --force --quiet "$@"
$B run $HERE/reduced.toml --out $O/lz51.2 --force --quiet \
  --set "domain.length=[25.6,25.6,51.2]" --set "domain.cells=[128,128,256]" \
  --set output.planes.0.coordinate=25.6 "$@"
# The second half of the run: past the start-up from the random placement.
FROM=$(awk -F' *= *' '$1 == "dt" { dt = $2 } $1 == "steps" { n = $2 } END { print dt * n / 2 }' $O/lz25.6/run.toml)
for L in 25.6 51.2; do
  $B replay $O/lz$L --stats c_uu,g_r,q6 --from $FROM --quiet
done
$B replay $O/lz25.6 --stats c_uu,g_r --from $FROM --quiet --out $O/panels --compare $O/lz51.2
echo "panels in $O/panels (c_uu.png, g_r.png), from t = $FROM"
