# The committed fuzz corpus replayed through the fuzz targets (fuzz/), in every build.
dem_add_test_suite(fuzz_corpus_tests LABEL unit
  SOURCES corpus_replay_test.cpp
  LIBS dem_fuzz_targets)
