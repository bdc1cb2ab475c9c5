# The weathering study: campaign parsing, sweep plans and run keys, the command line (unit);
# full sweeps with a synthetic runner on temporary databases, resume, plots (integration).
dem_add_test_suite(study_unit_tests LABEL unit
  SOURCES campaign_test.cpp plan_test.cpp cli_test.cpp progress_view_test.cpp
  LIBS dem_study)
dem_add_test_suite(study_integration_tests LABEL integration
  SOURCES sweep_test.cpp plot_test.cpp
  LIBS dem_study)
