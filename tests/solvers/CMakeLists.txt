telewalk_add_test(NAME solvers_unit_test
  SOURCES qp_problem_test.cpp settings_registry_test.cpp active_set_solver_test.cpp
          backends_test.cpp warm_start_test.cpp maros_meszaros_test.cpp
  LIBS telewalk_solvers
  LABELS unit)
telewalk_add_test(NAME solvers_active_set_regression_test
  SOURCES active_set_regression_test.cpp
  LIBS telewalk_solvers
  LABELS unit)
# The standard test set, read in place from ../shared (TELEWALK_QP_DATA overrides the folder).
telewalk_add_test(NAME solvers_maros_meszaros_suite_test
  SOURCES maros_meszaros_suite_test.cpp
  LIBS telewalk_solvers
  LABELS unit)
target_compile_definitions(solvers_maros_meszaros_suite_test PRIVATE
  TELEWALK_QP_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/qp/maros-meszaros-small")
telewalk_add_test(NAME solvers_alloc_test
  SOURCES active_set_alloc_test.cpp
  LIBS telewalk_solvers telewalk_test_support
  LABELS alloc)
# The command lives in telewalk_apps (it reports errors and the version through the apps' and the
# runtime's helpers), so the test links the library rather than compiling the one file.
telewalk_add_test(NAME solvers_qp_commands_test
  SOURCES qp_commands_test.cpp
  LIBS telewalk_apps
  LABELS unit)
target_include_directories(solvers_qp_commands_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
telewalk_add_test(NAME solvers_qp_recording_test
  SOURCES qp_recording_test.cpp
  LIBS telewalk_solvers
  LABELS unit)
telewalk_add_test(NAME solvers_mat_input_test
  SOURCES mat_input_test.cpp
  LIBS telewalk_solvers
  LABELS unit)
telewalk_add_test(NAME solvers_nlp_test
  SOURCES nlp_problem_test.cpp nlp_backends_test.cpp nlp_mpc_test.cpp nlp_recording_test.cpp
  LIBS telewalk_solvers
  LABELS unit)
telewalk_add_test(NAME solvers_nlp_alloc_test
  SOURCES nlp_alloc_test.cpp
  LIBS telewalk_solvers telewalk_test_support
  LABELS alloc)
