// A shared library that links and loads but registers nothing: loading it as
// a plug-in must be an error, not a silent no-op (tests/validation_test.cc).
extern "C" int graspflow_empty_plugin_marker() { return 42; }
