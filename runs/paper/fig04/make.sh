#!/bin/sh
# Paper Fig. 4, reduced: the in-plane flow of pusher (beta = -3) and puller (beta = 3)
# monolayers at area fractions 6, 24 and 48% with every squirmer coloured by |q6|^2
# (`monolayer_flow`, panels a-c, e-g), the vertical plane y = Ly/2 (`vertical_flow`, d, h) and
# the decay of |u| away from the monolayer (`speed_decay`, the inset of h), replayed from the
# logs at the end of each run. A case that finished before (its `.complete` marker) is not run
# again.
# Usage: sh runs/paper/fig04/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; ARGS go to every `squirm run`, e.g. --steps 4 for a smoke test)
set -e
O=${1:-out/paper/fig04}
[ $# -gt 0 ] && shift
B=${SQUIRM:-target/release/squirm}
HERE=$(dirname "$0")
for beta in -3 3; do
  for phi in 0.06 0.24 0.48; do
    R=$O/beta$beta/phi$phi
    # Random placement of 48% jams with the default surface gap of 2 cells (76 of 100 placed).
    GAP=2.0
    [ $phi = 0.48 ] && GAP=0.5
    if [ ! -f $R/.complete ]; then
      $B run $HERE/reduced.toml --out $R --force --quiet --set squirmers.beta=$beta \
        --set squirmers.random.area_fraction=$phi --set squirmers.random.min_gap=$GAP "$@"
      touch $R/.complete
    fi
    $B replay $R --stats monolayer_flow,vertical_flow,speed_decay,q6 --quiet
  done
  # The inset of (h): the decay of |u| at the three concentrations in one plot.
  $B replay $O/beta$beta/phi0.06 --stats speed_decay --quiet --out $O/decay_beta$beta \
    --compare $O/beta$beta/phi0.24 $O/beta$beta/phi0.48
done
echo "panels in $O/beta*/phi*/stats/{monolayer_flow,vertical_flow}.png, $O/decay_beta*/speed_decay.png"
