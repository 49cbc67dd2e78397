# The golden LM-O BOP'24 files are stored gzip-compressed (tests/data/lmo_bop24).
find_package(ZLIB REQUIRED)
bopeval_add_test(eval_test
  SOURCES golden_parity_test.cc scores_stage_test.cc bop24_test.cc paper_metrics_test.cc
          multi_sensor_test.cc coco_eval_test.cc
  LIBS bopeval_eval bopeval_synth ZLIB::ZLIB fmt::fmt)
