#!/bin/sh
# Finite-Re trend of the swimming speed (docs/validation.md): beta = -3, 0, 3 at Re = 0.5,
# a/dx = 4, boxes of 4, 8 and 12 radii, viscous number dt/(Re dx^2) = 0.4 (dt = 0.0125), 3000 steps.
# Usage: sh runs/validation/finite_re_study.sh OUTDIR; python3 runs/validation/speed.py --table OUTDIR
set -e
O=${1:-out/finite-re}
B=target/release/squirm
C=runs/validation/squirmer_speed.toml
for L in 4 8 12; do
  n=$((4 * L)); c=$(python3 -c "print($L / 2)")
  for beta in -3 0 3; do
    echo "L$L beta $beta"
    $B run $C --out $O/L${L}_b$beta --force --quiet --set domain.length=[$L.0,$L.0,$L.0] --set domain.cells=[$n,$n,$n] \
      --set squirmers.list.0.position=[$c,$c,$c] --set fluid.re=0.5 --set time.dt=0.0125 --set time.steps=3000 --set squirmers.beta=$beta
  done
done
# The Stokes-limit reference of the same boxes (Re = 0.01, dt = 0.00025, same viscous number).
for L in 8 12; do
  n=$((4 * L)); c=$(python3 -c "print($L / 2)")
  for beta in -3 0 3; do
    echo "L$L beta $beta Re 0.01"
    $B run $C --out $O/stokes_L${L}_b$beta --force --quiet --set domain.length=[$L.0,$L.0,$L.0] --set domain.cells=[$n,$n,$n] \
      --set squirmers.list.0.position=[$c,$c,$c] --set fluid.re=0.01 --set time.dt=0.00025 --set time.steps=3000 --set squirmers.beta=$beta
  done
done
