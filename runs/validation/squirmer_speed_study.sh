#!/bin/sh
# Steady swimming speed study (docs/validation.md): Re = 0.01, viscous number dt/(Re dx^2) = 0.4.
# Part 1: the current defaults (m = 4, retraction 0.3, spacing 1.0) and one-at-a-time variations.
# Usage: sh runs/validation/squirmer_speed_study.sh OUTDIR   (then python3 runs/validation/speed.py --table OUTDIR)
set -e
O=${1:-out/speed-study}
B=target/release/squirm
C=runs/validation/squirmer_speed.toml
OLD="--set squirmers.active_exponent=4 --set forcing.retraction=0.3 --set forcing.point_spacing=1.0"
L4="--set domain.length=[4.0,4.0,4.0] --set squirmers.list.0.position=[2.0,2.0,2.0] --set fluid.re=0.01 $OLD"
run() { name=$1; shift; echo "$name"; $B run $C --out $O/$name --force --quiet "$@"; }
for beta in -3 0 3; do
  run L4_a4_b$beta   $L4 --set domain.cells=[16,16,16] --set time.dt=0.00025   --set time.steps=4000 --set squirmers.beta=$beta
  run L4_a8_b$beta   $L4 --set domain.cells=[32,32,32] --set time.dt=0.0000625 --set time.steps=5000 --set squirmers.beta=$beta
done
run L8_a4_b0 $OLD --set fluid.re=0.01 --set domain.cells=[32,32,32] --set time.dt=0.00025 --set time.steps=4000
for v in "m2 squirmers.active_exponent=2" "r0.2 forcing.retraction=0.2" "r0.5 forcing.retraction=0.5" "h0.8 forcing.point_spacing=0.8" "h1.2 forcing.point_spacing=1.2" "m2r0.2 squirmers.active_exponent=2 forcing.retraction=0.2"; do
  set -- $v; name=$1; shift
  sets=""; for kv in "$@"; do sets="$sets --set $kv"; done
  run L4_a8_b0_$name $L4 --set domain.cells=[32,32,32] --set time.dt=0.0000625 --set time.steps=5000 $sets
done

# Part 2: spacing 1.2 (converges), retraction and m.
H12="--set domain.length=[4.0,4.0,4.0] --set squirmers.list.0.position=[2.0,2.0,2.0] --set fluid.re=0.01 --set domain.cells=[32,32,32] --set time.dt=0.0000625 --set time.steps=3000 --set forcing.point_spacing=1.2"
run L4_a8_b0_h1.2_m2_r0.3 $H12 --set squirmers.active_exponent=2 --set forcing.retraction=0.3
run L4_a8_b0_h1.2_m4_r0.1 $H12 --set squirmers.active_exponent=4 --set forcing.retraction=0.1
run L4_a8_b0_h1.2_m2_r0.1 $H12 --set squirmers.active_exponent=2 --set forcing.retraction=0.1
run L4_a8_b0_h1.2_m2_r0.25 $H12 --set squirmers.active_exponent=2 --set forcing.retraction=0.25
run L4_a8_b0_h1.1_m2_r0.32 $H12 --set squirmers.active_exponent=2 --set forcing.retraction=0.32 --set forcing.point_spacing=1.1
run L4_a8_b0_h1.15_m2_r0.32 $H12 --set squirmers.active_exponent=2 --set forcing.retraction=0.32 --set forcing.point_spacing=1.15
# Part 3: the periodic image law, a/dx 4, retraction 0.25, boxes 4-12; a/dx 8, boxes 4 and 8.
for L in 4 6 8 12; do
  n=$((4 * L)); c=$(python3 -c "print($L / 2)")
  run image_a4_L$L --set forcing.retraction=0.25 --set domain.length=[$L.0,$L.0,$L.0] --set domain.cells=[$n,$n,$n] \
    --set squirmers.list.0.position=[$c,$c,$c] --set fluid.re=0.01 --set time.dt=0.00025 --set time.steps=3000
done
run image_a8_L8_r0.25 --set forcing.retraction=0.25 --set fluid.re=0.01 --set domain.cells=[64,64,64] --set time.dt=0.0000625 --set time.steps=2500 --set output.log_every=25
# Part 4: the calibrated settings of squirmer_speed.toml (m 2, retraction 0.32, spacing 1.2).
C4="--set domain.length=[4.0,4.0,4.0] --set squirmers.list.0.position=[2.0,2.0,2.0] --set fluid.re=0.01"
for beta in 0 -3 3; do
  run cal_L4_a4_b$beta $C4 --set domain.cells=[16,16,16] --set time.dt=0.00025 --set time.steps=3000 --set squirmers.beta=$beta
  run cal_L4_a8_b$beta $C4 --set domain.cells=[32,32,32] --set time.dt=0.0000625 --set time.steps=3000 --set squirmers.beta=$beta
  run cal_L8_a8_b$beta --set fluid.re=0.01 --set domain.cells=[64,64,64] --set time.dt=0.0000625 --set time.steps=2500 --set output.log_every=25 --set squirmers.beta=$beta
done
run cal_L4_a16_b0 $C4 --set domain.cells=[64,64,64] --set time.dt=0.000015625 --set time.steps=5000 --set output.log_every=25
