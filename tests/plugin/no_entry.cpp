// A test-only shared library that is not a mimic plugin: it has no mimic_plugin_info.
extern "C" int mimic_test_not_a_plugin() { return 42; }
