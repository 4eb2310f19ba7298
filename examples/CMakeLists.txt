# Programs that use telewalk as an installed package, the way another project would:
#   cmake --install build --prefix P
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=P && cmake --build build-examples
# Each example checks its own result and exits non-zero when it is wrong (CI runs them).
cmake_minimum_required(VERSION 3.25)
project(telewalk_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(telewalk 0.2 REQUIRED)

# (1) A QP through the solver interface, with every registered backend.
add_executable(solve_qp solve_qp.cpp)
target_link_libraries(solve_qp PRIVATE telewalk::solvers)

# (2) The walking controller inside one's own program, against one's own RobotInterface.
add_executable(embed_controller embed_controller.cpp)
target_link_libraries(embed_controller PRIVATE telewalk::control)
target_compile_definitions(embed_controller PRIVATE TELEWALK_DATA_DIR="${TELEWALK_DATA_DIR}")

# (3) A QP backend from outside the project, registered at start-up and used by the controller.
add_executable(custom_backend custom_backend.cpp)
target_link_libraries(custom_backend PRIVATE telewalk::control)
target_compile_definitions(custom_backend PRIVATE TELEWALK_DATA_DIR="${TELEWALK_DATA_DIR}")
