dem_add_test_suite(lab_unit_tests LABEL unit
  SOURCES micro_params_test.cpp echelon_joints_test.cpp window_void_ratio_test.cpp converged_settings_test.cpp
          bridge_measure_test.cpp registry_test.cpp loading_control_test.cpp inputs_reference_test.cpp
          brazilian_carve_test.cpp curve_landmarks_test.cpp
  LIBS dem_engine)
dem_add_test_suite(lab_verification_tests LABEL verification
  SOURCES sample_homogeneity_test.cpp lab_tests_test.cpp direct_shear_test.cpp checkpoint_resume_test.cpp
  LIBS dem_engine)
