#!/bin/sh
# Paper Fig. 11, reduced: (a) trajectories and (b) MSD of the circular (cc) and the wedge-like
# cylinder (wc60, gamma = pi/3) in pusher monolayers at 12% and 36%, and the inset of (b): the
# wedge's mean migration speed (and MSD slope) against gamma = 30, 60, 90, 120 degrees
# (`migration`, joined across runs), from the obstacle suite (runs/paper/obstacles: full.toml
# at the paper's size, reduced.toml, suite.sh), which this runs first unless complete.
# Usage: sh runs/paper/fig11/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; OUTDIR default out/paper/obstacles, shared by Figs. 11-13; ARGS go
# to every `squirm run`, e.g. --steps 4 for a smoke test; PYTHON: a Python with matplotlib,
# default python3)
. "$(dirname "$0")/../obstacles/prelude.sh"
PY=${PYTHON:-python3}
for phi in 0.12 0.36; do
  for case in cc wc60; do
    $B replay $O/phi$phi/$case --stats trajectory,msd --quiet
  done
  $B replay $O/phi$phi/cc --stats msd --quiet --out $O/panels/msd_phi$phi --compare $O/phi$phi/wc60
  $B replay $O/phi$phi/wc30 --stats migration --quiet --out $O/panels/migration_phi$phi \
    --compare $O/phi$phi/wc60 $O/phi$phi/wc90 $O/phi$phi/wc120
  # The inset's table and panel (docs/paper.md's numbers): every wedge's own tables first.
  for gamma in 30 60 90 120; do
    $B replay $O/phi$phi/wc$gamma --stats trajectory,msd,migration --quiet
  done
  $PY runs/paper/obstacles/migration_sweep.py $O/phi$phi/wc30 $O/phi$phi/wc60 $O/phi$phi/wc90 $O/phi$phi/wc120 \
    --png $O/panels/migration_phi$phi/inset.png > $O/panels/migration_phi$phi/inset.md
done
echo "panels in $O/phi*/{cc,wc60}/stats/trajectory.png, $O/panels/msd_phi*/, $O/panels/migration_phi*/ (inset.png, inset.md)"
