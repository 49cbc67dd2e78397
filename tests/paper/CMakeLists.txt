# BOP'24 detection and the papers' ADD(-S) / AUC metrics (eval/bop24.cc,
# eval/paper_metrics.cc) and their CLI glue (cli/paper_commands.cc).

# The golden LM-O BOP'24 files are stored gzip-compressed (tests/data/lmo_bop24).
find_package(ZLIB REQUIRED)

bopeval_add_test(paper_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../eval/bop24_test.cc
          ${CMAKE_CURRENT_SOURCE_DIR}/../eval/paper_metrics_test.cc
  LIBS bopeval_paper bopeval_eval ZLIB::ZLIB fmt::fmt)

bopeval_add_test(paper_cli_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../cli/paper_commands_test.cc
  LIBS bopeval_cli bopeval_paper bopeval_eval CLI11::CLI11 TBB::tbb fmt::fmt)
