// Compiles solvers/qp_recording.cpp into telewalk_apps until solvers/CMakeLists.txt lists it (the
// solvers library's source list is not owned by the bench/deploy work; move it there and delete this).
#include "solvers/qp_recording.cpp"  // NOLINT(bugprone-suspicious-include)
