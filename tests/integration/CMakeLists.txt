# Hard cases a user would try that no issue named (docs/STABILITY.md lists every hard case the
# suites run): real solver runs and a real recording cut mid-chunk. Suites are named Hard*.
fluidcast_test(test_hard_sph_cases SOURCES test_hard_sph_cases.cpp LIBS fluidcast::sph fluidcast::scene
  LABELS unit)
fluidcast_test(test_hard_cut_recording SOURCES test_hard_cut_recording.cpp
  LIBS fluidcast::sph fluidcast::scene fluidcast::mcap LABELS unit)
