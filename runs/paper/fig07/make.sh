#!/bin/sh
# Paper Fig. 7, reduced: I_p of Eq. (32) for pusher and puller
# monolayers at area fractions 0.12 0.24 0.48 and Re = 0.01 and 1 (`i_p`), from the monolayer
# suite of runs/paper/monolayers (full.toml at the paper's size, reduced.toml, suite.sh).
# Usage: sh runs/paper/fig07/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; ARGS go to every `squirm run`, e.g. --steps 4 for a smoke test)
exec sh "$(dirname "$0")/../monolayers/figure.sh" i_p "0.12 0.24 0.48" "$@"
