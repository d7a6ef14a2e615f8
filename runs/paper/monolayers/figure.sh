#!/bin/sh
# One figure of Figs. 5-10 from the monolayer suite: run the suite (suite.sh) unless complete,
# then replay STAT overlaid across the area fractions PHIS (replay.sh).
# Usage: sh runs/paper/monolayers/figure.sh STAT "PHI..." [OUTDIR] [ARGS...]   (OUTDIR default
# out/paper/monolayers, shared by Figs. 5-10; ARGS go to every `squirm run`)
set -e
STAT=$1
PHIS=$2
shift 2
O=${1:-out/paper/monolayers}
[ $# -gt 0 ] && shift
HERE=$(dirname "$0")
sh $HERE/suite.sh $O "$@"
sh $HERE/replay.sh $O $STAT "$PHIS"
