# Tests of vergence::slam: models (Jacobians vs finite differences), filter (against the dense
# EKF, deletion, known and prior landmarks, symmetry), selection (V_S), lookahead, and Monte
# Carlo consistency on synthetic scenarios (NEES/NIS in their chi^2 bounds, §V-A experiment).
vergence_add_gtest(slam_test
  SOURCES
    motion_model_test.cpp
    head_model_test.cpp
    filter_test.cpp
    selection_test.cpp
    lookahead_test.cpp
    consistency_test.cpp
    test_support.cpp
  LIBS vergence::slam
  TIMEOUT 240)
