// A shared library that is no control-law plugin: it lacks the entry point.
extern "C" __attribute__((visibility("default"))) int pkm_something_else() {
  return 42;
}
