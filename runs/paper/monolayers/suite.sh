#!/bin/sh
# The monolayer suite of Figs. 5-10, reduced: beta = -3 and 3, area fractions 6, 12, 24, 48%,
# Re = 0.01 and 1, into OUTDIR/re<Re>/beta<beta>/phi<phi>. A case that finished before (its
# `.complete` marker) is not run again, so each figure's make.sh can call this.
# Usage: sh runs/paper/monolayers/suite.sh OUTDIR [ARGS...]   (ARGS go to every `squirm run`)
set -e
O=$1
shift
B=${SQUIRM:-target/release/squirm}
HERE=$(dirname "$0")
for re in 0.01 1.0; do
  for beta in -3 3; do
    for phi in 0.06 0.12 0.24 0.48; do
      R=$O/re$re/beta$beta/phi$phi
      [ -f $R/.complete ] && continue
      # Random placement of 48% jams with the default surface gap of 2 cells.
      GAP=2.0
      [ $phi = 0.48 ] && GAP=0.5
      $B run $HERE/reduced.toml --out $R --force --quiet --set fluid.re=$re --set squirmers.beta=$beta \
        --set squirmers.random.area_fraction=$phi --set squirmers.random.min_gap=$GAP "$@"
      touch $R/.complete
    done
  done
done
