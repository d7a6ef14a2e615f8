#!/bin/sh
# Particle-fluid coupling at the paper's time step (docs/validation.md, "Particle-fluid coupling"):
# the explicit scheme and the implicit one at 2, 4, 8 and 30 iterations per step.
# Usage: sh runs/validation/coupling_study.sh OUTDIR   (about 10 minutes on 2 cores)
# then:  python3 runs/validation/coupling_history.py OUTDIR/<run>
set -e
O=${1:-out/coupling-study}
B=target/release/squirm
C=runs/validation/paper_regime_speed.toml
$B run $C --out $O/explicit --force --quiet --set forcing.coupling=\"explicit\"
for k in 2 4 8 30; do
  $B run $C --out $O/implicit_$k --force --quiet --set forcing.coupling=\"implicit\" --set forcing.max_iterations=$k
done
