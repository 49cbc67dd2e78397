# Reports of eval folders (HTML, Markdown, LaTeX, JSON, cairo figures, pose overlays) and
# `bopeval compare`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(bopeval_reports compare.cc eval_run.cc html.cc object_names.cc overlay.cc plots.cc
  report.cc tables.cc)
target_include_directories(bopeval_reports PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_reports
  PUBLIC bopeval_dataset
  PRIVATE bopeval_eval bopeval_synth bopeval_render fmt::fmt PkgConfig::CAIRO opencv::imgproc opencv::core)
