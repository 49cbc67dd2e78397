#!/usr/bin/env bash
# Training throughput of model_runner/mrcnet/train/train_mrcnet.py against the script as it was
# at commit 7e06808 (before the hand-written correlation backward, the instance-norm view of the
# grouped BatchNorm, the ASPP centre taps and mixed-object batches), in the same run on the same
# samples: crops per second, forward + backward + optimizer step, at the study's size (reduced
# widths, 64 px, K = 4608) and at the official size (official widths, 256 px, K = 4608, 1000
# depth bins, 64 x 64 cells). Prints a Markdown table (bench/README.md).
#
#   bash bench/train_throughput.sh BOPEVAL_BINARY OUT_DIR [THREADS]
#
# Needs git (the old script comes from the repository's history), Debian's python3-torch.
set -euo pipefail
BIN=${1:?bopeval binary}
OUT=${2:?output folder}
THREADS=${3:-2}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=${BOPEVAL_PYTHON:-/usr/bin/python3}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

# The old scripts, from history (train/ and export/ side by side as in the tree).
OLD=$OUT/old
mkdir -p "$OLD/train" "$OLD/export"
git -C "$ROOT" show 7e06808:model_runner/mrcnet/train/train_mrcnet.py > "$OLD/train/train_mrcnet.py"
git -C "$ROOT" show 7e06808:model_runner/mrcnet/export/mrcnet_net.py > "$OLD/export/mrcnet_net.py"

if [[ ! -f $OUT/data/done ]]; then
  "$BIN" synth --out "$OUT/data" --split train_pbr --random-appearance --poses resting --seed 5 \
    --scenes 4 --images 5 -q > /dev/null
  touch "$OUT/data/done"
fi
[[ -f $OUT/s64/samples.json ]] ||
  "$BIN" mrcnet-samples --dataset-dir "$OUT/data/synth" --out "$OUT/s64" --rotation-bins 4608 \
    --input-size 64 --xy-cells 16 --depth-bins 200 --depth-range 0.2 5.0 -q
[[ -f $OUT/s256/samples.json ]] ||
  "$BIN" mrcnet-samples --dataset-dir "$OUT/data/synth" --out "$OUT/s256" --rotation-bins 4608 \
    --input-size 256 --xy-cells 64 --depth-bins 1000 --depth-range 0.05 1.25 -q

OFFICIAL='{"base": 64, "blocks": [3, 4, 6, 3], "emb": 64, "down": 128, "reg": 256, "hidden": 256, "groups": 32}'
# crops per second of one run: steps x batch x 4 / train_s (step 0 included)
rate() {
  "$PY" - "$1" "$2" "$3" <<'EOF'
import json, sys
log, steps, batch = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
j = json.load(open(log))
print(f"{steps * batch * 4 / j['train_s']:.1f}")
EOF
}
run() {  # NAME SCRIPT SAMPLES STEPS BATCH WIDTHS
  local name=$1 script=$2 samples=$3 steps=$4 batch=$5 widths=$6
  "$PY" "$script" --samples "$samples" --out "$OUT/$name.pth" --steps "$steps" --batch "$batch" \
    --warmup 1 --threads "$THREADS" --widths "$widths" --quiet
  rate "$OUT/$name.log.json" "$steps" "$batch"
}

echo "| size | crops per step | script at 7e06808 (crops/s) | this script (crops/s) | ratio |"
echo "|---|---|---|---|---|"
for cfg in "study 4 40" "study 32 12" "official 1 4" "official 4 4"; do
  read -r size batch steps <<< "$cfg"
  if [[ $size == study ]]; then samples=$OUT/s64; widths='{}'; else samples=$OUT/s256; widths=$OFFICIAL; fi
  old=$(run "old_${size}_$batch" "$OLD/train/train_mrcnet.py" "$samples" "$steps" "$batch" "$widths")
  new=$(run "new_${size}_$batch" "$ROOT/model_runner/mrcnet/train/train_mrcnet.py" "$samples" "$steps" "$batch" "$widths")
  ratio=$("$PY" -c "print(f'{$new / $old:.1f}x')")
  echo "| $size | $((4 * batch)) | $old | $new | $ratio |"
done
