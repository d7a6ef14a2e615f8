#!/bin/sh
# Paper Fig. 10, reduced: <|u|> and <|U_p|> against the area fraction for pusher and puller
# monolayers at area fractions 0.06 0.12 0.24 0.48 and Re = 0.01 and 1 (`mean_speeds`), from the monolayer
# suite of runs/paper/monolayers (full.toml at the paper's size, reduced.toml, suite.sh).
# Usage: sh runs/paper/fig10/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; ARGS go to every `squirm run`, e.g. --steps 4 for a smoke test)
exec sh "$(dirname "$0")/../monolayers/figure.sh" mean_speeds "0.06 0.12 0.24 0.48" "$@"
