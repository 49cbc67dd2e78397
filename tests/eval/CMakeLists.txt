bopeval_add_test(eval_test SOURCES golden_parity_test.cc scores_stage_test.cc LIBS bopeval_eval fmt::fmt)
