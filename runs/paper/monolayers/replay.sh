#!/bin/sh
# One statistic of the monolayer suite (suite.sh) over the second half of each run, overlaid
# across the concentrations, one panel per (Re, beta): OUTDIR/panels/<stat>_re<Re>_beta<beta>/.
# Usage: sh runs/paper/monolayers/replay.sh OUTDIR STAT "PHI..."
# RES and BETAS (default "0.01 1.0" and "-3 3") choose the panels, to replay part of the suite:
# RES=1.0 sh runs/paper/monolayers/replay.sh out/paper/monolayers g_r "0.06 0.12 0.24 0.48"
set -e
O=$1
STAT=$2
PHIS=$3
B=${SQUIRM:-target/release/squirm}
for re in ${RES:-0.01 1.0}; do
  for beta in ${BETAS:--3 3}; do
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
