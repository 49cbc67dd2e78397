bopeval_add_test(cli_test SOURCES cli_test.cc LIBS bopeval_dataset fmt::fmt)
add_dependencies(cli_test bopeval)
