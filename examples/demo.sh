#!/usr/bin/env bash
# The main job on the embedded default: sets up the dependencies, builds
# bopeval, synthesizes the default BOP-format dataset (6 procedural objects
# with discrete/continuous symmetries, 4 scenes x 5 images, noisy depth with
# holes, occlusion, truncation) with a predictions CSV, evaluates it with the
# full BOP'19 protocol (VSD, MSSD, MSPD) plus ADD/ADD-S/ADD(-S) and their
# AUC, prints the scores and writes a report (HTML, Markdown, LaTeX, plots).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBOPEVAL_BUILD_TESTS=OFF -DCMAKE_UNITY_BUILD=ON \
  -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 >/dev/null
cmake --build build -j"$(nproc)" --target bopeval
OUT=${OUT:-demo_out}
BOPEVAL=./build/cli/bopeval
"$BOPEVAL" synth --out "$OUT/datasets" --seed 1
"$BOPEVAL" eval --datasets-path "$OUT/datasets" \
  --results "$OUT/datasets/results/synth_synth-test.csv" \
  --errors vsd,mssd,mspd,ad,add,adi --out "$OUT/eval"
"$BOPEVAL" paper --datasets-path "$OUT/datasets" \
  --results "$OUT/datasets/results/synth_synth-test.csv" --out "$OUT/eval" --quiet
"$BOPEVAL" report "$OUT/eval/synth_synth-test" --out "$OUT/report" \
  --datasets-path "$OUT/datasets" --results "$OUT/datasets/results/synth_synth-test.csv" \
  --overlays 3 --no-timestamp
echo "scores: $OUT/eval/synth_synth-test/scores_bop19.json"
cat "$OUT/eval/synth_synth-test/scores_bop19.json"; echo
echo "report: $OUT/report/report.html (Markdown: $OUT/report/report.md)"
