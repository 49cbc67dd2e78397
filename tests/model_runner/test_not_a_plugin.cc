// A shared library without the runner entry points (for the plugin error test).
extern "C" int bopeval_test_not_a_plugin() { return 7; }
