# telewalk_solvers: the QP interface, the in-house active-set solver and the Ipopt, NLopt and Ceres
# backends, plus Maros-Meszaros .mat IO; and the NLP interface (nlp/: the in-house SQP over any QP
# backend, Ipopt, NLopt SLSQP). Depends on Eigen, Ipopt, NLopt, Ceres and matio only.
# The backends are registered in one table in registry.cpp (no static registration objects), so
# linking the static library keeps every backend.
add_library(telewalk_solvers
  qp_problem.cpp
  solver_settings.cpp
  qp_solver.cpp
  active_set_solver.cpp
  ipopt_solver.cpp
  nlopt_solver.cpp
  ceres_solver.cpp
  multiplier_estimate.cpp
  registry.cpp
  maros_meszaros.cpp
  qp_recording.cpp
  nlp/nlp_problem.cpp
  nlp/nlp_solver.cpp
  nlp/sqp_solver.cpp
  nlp/ipopt_nlp_solver.cpp
  nlp/nlopt_nlp_solver.cpp
  nlp/nlp_registry.cpp
  nlp/problem_families.cpp
  nlp/derivative_check.cpp
  nlp/nlp_recording.cpp
)
add_library(telewalk::solvers ALIAS telewalk_solvers)
set_target_properties(telewalk_solvers PROPERTIES EXPORT_NAME solvers)
target_include_directories(telewalk_solvers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                   $<INSTALL_INTERFACE:include/telewalk> $<INSTALL_INTERFACE:include>)
find_package(ZLIB REQUIRED)  # the .mat reader checks compressed variables before matio reads them
target_link_libraries(telewalk_solvers
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres NLopt::nlopt PkgConfig::IPOPT PkgConfig::MATIO ZLIB::ZLIB)
