telewalk_add_test(NAME trajectory_unicycle_planner_test SOURCES unicycle_planner_test.cpp
                  LIBS telewalk_trajectory LABELS unit)
telewalk_add_test(NAME trajectory_dcm_trajectory_test SOURCES dcm_trajectory_test.cpp
                  LIBS telewalk_trajectory LABELS unit)
telewalk_add_test(NAME trajectory_feet_trajectory_test SOURCES feet_trajectory_test.cpp
                  LIBS telewalk_trajectory LABELS unit)
telewalk_add_test(NAME trajectory_walking_trajectory_test SOURCES walking_trajectory_test.cpp
                  LIBS telewalk_trajectory LABELS unit)
telewalk_add_test(NAME trajectory_alloc_test SOURCES trajectory_alloc_test.cpp
                  LIBS telewalk_trajectory telewalk_test_support LABELS alloc)
telewalk_add_test(NAME trajectory_support_polygon_test SOURCES support_polygon_test.cpp
                  LIBS telewalk_trajectory LABELS unit)
# Issue 16: replanning split into prepare / compute / install for a worker thread.
telewalk_add_test(NAME trajectory_plan_handover_test SOURCES plan_handover_test.cpp
                  LIBS telewalk_trajectory Threads::Threads LABELS unit)
