#!/bin/sh
# One statistic of the monolayer suite (suite.sh) over the second half of each run, overlaid
# across the concentrations, one panel per (Re, beta): OUTDIR/panels/<stat>_re<Re>_beta<beta>/.
# Usage: sh runs/paper/monolayers/replay.sh OUTDIR STAT "PHI..."
set -e
O=$1
STAT=$2
PHIS=$3
B=${SQUIRM:-target/release/squirm}
for re in 0.01 1.0; do
  for beta in -3 3; do
    set -- $PHIS
    FIRST=$O/re$re/beta$beta/phi$1
    shift
    OTHERS=""
    for phi in "$@"; do OTHERS="$OTHERS $O/re$re/beta$beta/phi$phi"; done
    FROM=$(awk -F' *= *' '$1 == "dt" { dt = $2 } $1 == "steps" { n = $2 } END { print dt * n / 2 }' $FIRST/run.toml)
    $B replay $FIRST --stats $STAT --from $FROM --quiet --out $O/panels/${STAT}_re${re}_beta$beta --compare $OTHERS
  done
done
echo "panels in $O/panels/${STAT}_re*_beta*/$STAT.png"
