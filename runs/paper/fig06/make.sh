#!/bin/sh
# Paper Fig. 6, reduced: C_uu of Eq. (30) for pusher and puller
# monolayers at area fractions 0.06 0.12 0.24 0.48 and Re = 0.01 and 1 (`c_uu`), from the monolayer
# suite of runs/paper/monolayers (full.toml at the paper's size, reduced.toml, suite.sh).
# Usage: sh runs/paper/fig06/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; ARGS go to every `squirm run`, e.g. --steps 4 for a smoke test)
exec sh "$(dirname "$0")/../monolayers/figure.sh" c_uu "0.06 0.12 0.24 0.48" "$@"
