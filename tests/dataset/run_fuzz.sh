#!/usr/bin/env bash
# Fuzzing of bopeval's input readers (libFuzzer, ASan + UBSan).
#   bash tests/dataset/run_fuzz.sh [SECONDS_PER_TARGET [BUILD_DIR]]   (default 10, build-asan)
# 1. Without BUILD_DIR: configures build-asan/ with clang, -DBOPEVAL_FUZZ=ON (ASan + UBSan incl.
#    float-cast-overflow, no recovery) and builds only the harness
#    (tests/dataset/fuzz_readers.cc). With BUILD_DIR (tests/run_sanitizers.sh passes its own),
#    that folder's built harness is used.
# 2. Fuzzes each reader for SECONDS_PER_TARGET, seeded from tests/data, and fails on a crash,
#    a sanitizer report, a hang (> 10 s per input) or > 2 GB of memory. Crash inputs are kept
#    in BUILD_DIR/fuzz-artifacts/. Prints the execs per target as a table.
# A longer run, e.g. an hour per target: bash tests/dataset/run_fuzz.sh 3600
# The unit tests under the same sanitizers: tests/run_sanitizers.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
SECONDS_PER_TARGET=${1:-10}
if (($# >= 2)); then
  B=$2
  [[ -x $B/tests/dataset/fuzz_readers ]] || {
    echo "run_fuzz: $B/tests/dataset/fuzz_readers is not built (-DBOPEVAL_FUZZ=ON)" >&2
    exit 1
  }
else
  B=build-asan
  command -v clang++ >/dev/null || {
    echo "run_fuzz: clang++ is missing (apt-get install clang)" >&2
    exit 1
  }
  cmake -S . -B $B -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DBOPEVAL_FUZZ=ON -DBOPEVAL_BUILD_TESTS=ON >/dev/null
  cmake --build $B -j"$(nproc)" --target fuzz_readers --target fuzz_shard_parts
fi
# ASAN_OPTIONS as given (run_sanitizers.sh turns the leak check off where LeakSanitizer cannot run)
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/tests/dataset/lsan.supp

WORK=$(mktemp -d "${TMPDIR:-/tmp}/bopeval-fuzz-run-XXXXXX")
trap 'rm -rf "$WORK"' EXIT
ART=$B/fuzz-artifacts
mkdir -p "$ART"
D=tests/data
G=$D/golden/dev/icmi
seeds() {  # TARGET -> the seed files from tests/data
  case $1 in
    results_csv) ls $D/golden/dev/results/*.csv; ls $D/real_csv/*.csv ;;
    json) echo $G/test/000001/scene_gt.json $G/models_eval/models_info.json $D/mrcnet_fixture/detections.json ;;
    scene_gt) ls $G/test/*/scene_gt.json ;;
    scene_camera) ls $G/test/*/scene_camera.json ;;
    scene_gt_info) ls $G/test/*/scene_gt_info.json ;;
    models_info) echo $G/models_eval/models_info.json ;;
    targets) echo $G/test_targets_bop19.json $D/ycbv_slice/ycbv/test_targets_bop19.json ;;
    detections) echo $D/mrcnet_fixture/detections.json ;;
    ply) echo $G/models_eval/obj_000002.ply $D/fuzz_seeds/tetra_*.ply ;;
    depth_png) echo $D/fuzz_seeds/depth_* ;;
    mask_png) ls $G/test/000001/mask_visib/*.png | head -1; echo $D/fuzz_seeds/mask_8x6.png ;;
    rgb_image) echo $D/fuzz_seeds/rgb_* $D/fuzz_seeds/gray_* ;;
    coco_results) ls $D/coco/crowd_case/results/*.json $D/coco/synth_case/results/*.json ;;
    coco_gt) ls $D/coco/crowd_case/synth/test/*/scene_gt_coco.json ;;
    ablation_config) echo examples/ablation_synth/config.json ;;
    shard_parts) ls $D/fuzz_seeds/shard_parts_*.txt ;;
  esac
}
# The harness hands the path readers each input as a file in a private folder; in memory
# (tmpfs) where the machine has one, which is 2-3x the execs of a disk. That folder is inside
# one of this script's, removed at exit also when a crash or a timeout skipped the harness's
# own clean-up.
HARNESS_PARENT=${TMPDIR:-/tmp}
if [[ -d /dev/shm && -w /dev/shm ]]; then HARNESS_PARENT=/dev/shm; fi
HARNESS_TMP=$(mktemp -d "$HARNESS_PARENT/bopeval-fuzz-files-XXXXXX")
trap 'rm -rf "$WORK" "$HARNESS_TMP"' EXIT
printf '| reader | seconds | execs | execs/s | result |\n|---|---|---|---|---|\n'
fail=0
for t in results_csv json scene_gt scene_camera scene_gt_info models_info targets detections \
         ply depth_png mask_png rgb_image coco_results coco_gt ablation_config shard_parts; do
  mkdir -p "$WORK/$t"
  i=0
  for f in $(seeds $t); do cp "$f" "$WORK/$t/$((i++))-$(basename "$f")"; done
  log="$WORK/$t.log"
  harness=$B/tests/dataset/fuzz_readers
  if [[ $t == ablation_config ]]; then
    # A harness of its own (tests/ablation/), built only with the ablation folder: the CI
    # stage builds the folders up to eval only.
    harness=$B/tests/ablation/fuzz_ablation_config
    if [[ ! -x $harness ]]; then
      printf '| %s | - | - | - | not built |\n' "$t"
      continue
    fi
  elif [[ $t == shard_parts ]]; then
    # `bopeval merge`'s parts folders (tests/eval/fuzz_shard_parts.cc), built with eval.
    harness=$B/tests/eval/fuzz_shard_parts
    if [[ ! -x $harness ]]; then
      printf '| %s | - | - | - | not built |\n' "$t"
      continue
    fi
  fi
  if TMPDIR=$HARNESS_TMP BOPEVAL_FUZZ_TARGET=$t "$harness" "$WORK/$t" \
      -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -max_len=262144 \
      -artifact_prefix="$ART/$t-" -print_final_stats=1 >"$log" 2>&1; then
    result=ok
  else
    result=FAILED; fail=1
    tail -40 "$log" >&2
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  secs=$(sed -n 's/^stat::.*total_time.*: *//p' "$log" | tail -1)
  printf '| %s | %s | %s | %s | %s |\n' "$t" "$SECONDS_PER_TARGET" "${execs:-?}" \
    "$(( ${execs:-0} / (SECONDS_PER_TARGET > 0 ? SECONDS_PER_TARGET : 1) ))" "$result"
done
exit $fail
