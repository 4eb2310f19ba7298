# The runtime as a library: scripted walks on the simulated robots.
telewalk_add_test(NAME runtime_walk_test SOURCES walk_test.cpp LIBS telewalk_runtime telewalk_test_support LABELS slow)
add_dependencies(runtime_walk_test telewalk)
# Issue 16: the short walk with the planner and the MPC on a worker thread (about 10 s, serial).
telewalk_add_test(NAME runtime_worker_walk_test SOURCES worker_walk_test.cpp LIBS telewalk_runtime LABELS timing SERIAL)
# Issue 11: the same walk configs on the realistic (mesh-only) iCub, the ergoCub-class robot and the
# iCub, full scripted walks included (the ergoCub's on the ideal and on the realistic plant; about 5 minutes in all).
telewalk_add_test(NAME runtime_robot_walk_test SOURCES robot_walk_test.cpp LIBS telewalk_runtime telewalk_test_support LABELS slow)
add_dependencies(runtime_robot_walk_test telewalk icub_realistic_urdf)
target_compile_definitions(runtime_robot_walk_test PRIVATE
                           TELEWALK_REALISTIC_URDF="${PROJECT_BINARY_DIR}/tests/sim/icub_realistic.urdf")
# Issue 16: controller and robot in separate processes (robot protocol); about 30 s.
# Label timing, serial: two processes in wall time (answered cycles and losses depend on the load).
telewalk_add_test(NAME runtime_process_boundary_test SOURCES process_boundary_test.cpp LIBS telewalk_test_support LABELS timing SERIAL)
add_dependencies(runtime_process_boundary_test telewalk)
telewalk_add_test(NAME runtime_realtime_test SOURCES realtime_test.cpp LIBS telewalk_runtime LABELS unit)
# Issue 14: the short walk under the realistic plant with one disturbance each (slopes, soft ground,
# friction, pushes, other mismatch seeds, noise and latency alone, the 1.5 cm step up and down, the step up
# without the foot stabilizer); about 8-15 s per walk, 3 minutes in all.
telewalk_add_test(NAME runtime_disturbance_test SOURCES disturbance_test.cpp LIBS telewalk_runtime telewalk_test_support LABELS slow)
add_dependencies(runtime_disturbance_test telewalk)
# Issue 14: the short walk with the DCM MPC in the loop and with the instantaneous law, realistic plant:
# no fall, no ZMP clipping, chatter bounds (about 20 s).
telewalk_add_test(NAME runtime_mpc_walk_test SOURCES mpc_walk_test.cpp LIBS telewalk_runtime telewalk_test_support LABELS slow)
# Issue 16: replanning and the DCM MPC on a worker thread beside the loop (the paced ideal walk, ~5 s,
# label timing), and neither thread allocating per cycle (in lockstep: no wall time).
telewalk_add_test(NAME runtime_control_worker_test SOURCES control_worker_test.cpp LIBS telewalk_runtime LABELS unit)
telewalk_add_test(NAME runtime_control_worker_paced_test SOURCES control_worker_paced_test.cpp LIBS telewalk_runtime
                  LABELS timing SERIAL)
telewalk_add_test(NAME runtime_control_worker_alloc_test SOURCES control_worker_alloc_test.cpp
                  LIBS telewalk_control telewalk_test_support Threads::Threads LABELS alloc)
# Issue 17: the live view's per-cycle work allocates nothing, with a client streaming (about 3 s).
telewalk_add_test(NAME runtime_live_view_alloc_test SOURCES live_view_alloc_test.cpp
                  LIBS telewalk_runtime telewalk_test_support LABELS alloc)
pkg_check_modules(RUNTIME_TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # the test plays the browser
target_link_libraries(runtime_live_view_alloc_test PRIVATE PkgConfig::RUNTIME_TEST_HTTPLIB)
# Issue 15: the campaign's machinery without the robot (campaign TOML validation, job expansion, the
# bisection on a fake oracle, the store, the scheduler driving a fake telewalk script); a few seconds.
telewalk_add_test(NAME runtime_campaign_test SOURCES campaign_test.cpp LIBS telewalk_runtime LABELS unit)
# Issue 30: the short walk on a robot that does not wait for the controller (profile mode with
# synthetic cycle times: deterministic; a measured run's profile replayed); about a minute.
telewalk_add_test(NAME runtime_time_true_walk_test SOURCES time_true_walk_test.cpp LIBS telewalk_runtime telewalk_test_support LABELS slow)
add_dependencies(runtime_time_true_walk_test telewalk)
# Issue 24: the short walk with the torque-level whole-body layer, iCub and ergoCub.
telewalk_add_test(NAME runtime_torque_walk_test SOURCES torque_walk_test.cpp LIBS telewalk_runtime telewalk_test_support LABELS slow)
add_dependencies(runtime_torque_walk_test telewalk)
# Issue 25: the short walk on the MuJoCo robot, ideal and time-true, beside the same walk on Simbody, and
# the full scripted walk on MuJoCo (~4 s).
telewalk_add_test(NAME runtime_mujoco_walk_test SOURCES mujoco_walk_test.cpp LIBS telewalk_runtime LABELS slow)
# Issue 23: a tampered deploy bundle is refused at its key (no checks run: under a second).
telewalk_add_test(NAME runtime_deploy_bundle_test SOURCES deploy_bundle_test.cpp LIBS telewalk_runtime LABELS unit)
# Issue 23: every numeric key of walk.toml at NaN, +-inf, 0, negative, 1e308: refused or runs (each
# variant its own process with a 30 s limit; about a minute in all).
telewalk_add_test(NAME runtime_config_schema_property_test SOURCES config_schema_property_test.cpp LIBS telewalk_runtime LABELS slow)
