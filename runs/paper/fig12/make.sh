#!/bin/sh
# Paper Fig. 12, reduced: p_theta of the obstacle's velocity U_cyl, F_H, F_C and the surface
# integral F_S of Eq. (33) in its body frame (`p_theta`), for the circular (cc) and the
# wedge-like cylinder (wc60) at 12% and 36%, from the obstacle suite (runs/paper/obstacles),
# which this runs first unless complete.
# Usage: sh runs/paper/fig12/make.sh [OUTDIR] [ARGS...]   (as fig11/make.sh)
. "$(dirname "$0")/../obstacles/prelude.sh"
for phi in 0.12 0.36; do
  for case in cc wc60; do
    $B replay $O/phi$phi/$case --stats p_theta --quiet
  done
done
echo "panels in $O/phi*/{cc,wc60}/stats/p_theta.png"
