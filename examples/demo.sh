#!/usr/bin/env bash
# The main job on the embedded default: sets up the dependencies, builds
# bopeval and scores the embedded golden BOP case (the icmi-format synthetic
# dataset in tests/data/golden with 86 predictions) with the full BOP'19
# protocol plus ADD/ADD-S/ADD(-S); prints the scores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBOPEVAL_BUILD_TESTS=OFF >/dev/null
cmake --build build -j"$(nproc)" --target bopeval
OUT=${OUT:-demo_out}
./build/cli/bopeval eval \
  --datasets-path tests/data/golden/dev \
  --results tests/data/golden/dev/results/synth_icmi-test.csv \
  --errors vsd,mssd,mspd,ad,add,adi \
  --out "$OUT"
echo "scores: $OUT/synth_icmi-test/scores_bop19.json"
cat "$OUT/synth_icmi-test/scores_bop19.json"; echo
