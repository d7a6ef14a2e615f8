#!/bin/sh
# Paper Fig. 13, reduced: the time-averaged number density of the pushers around the obstacle
# in its body frame (`density`), for cc, wc60, wc90 and wc120 at 12% and 36% side by side, from
# the obstacle suite (runs/paper/obstacles), which this runs first unless complete.
# Usage: sh runs/paper/fig13/make.sh [OUTDIR] [ARGS...]   (as fig11/make.sh)
. "$(dirname "$0")/../obstacles/prelude.sh"
for phi in 0.12 0.36; do
  $B replay $O/phi$phi/cc --stats density --quiet --out $O/panels/density_phi$phi \
    --compare $O/phi$phi/wc60 $O/phi$phi/wc90 $O/phi$phi/wc120
done
echo "panels in $O/panels/density_phi*/density.png"
