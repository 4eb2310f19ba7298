# Tests that run build/bin/telewalk (and through it python3 or chromium) as processes are labelled `cli`:
# fast, run by the normal test command, but left out of the sanitizer job, which checks the libraries
# in-process and does not build the tool.
telewalk_add_test(NAME apps_cli_test SOURCES cli_test.cpp LIBS telewalk_apps LABELS cli)
add_dependencies(apps_cli_test telewalk icub_realistic_urdf)
target_compile_definitions(apps_cli_test PRIVATE
                           TELEWALK_REALISTIC_URDF="${PROJECT_BINARY_DIR}/tests/sim/icub_realistic.urdf")
telewalk_add_test(NAME apps_bench_record_replay_test SOURCES bench_record_replay_test.cpp LIBS telewalk_apps LABELS slow)
add_dependencies(apps_bench_record_replay_test telewalk)
# telewalk plot (figures from a log): a synthetic log (unit) and a real short walk (slow).
telewalk_add_test(NAME apps_plot_test SOURCES plot_test.cpp LIBS telewalk_apps LABELS cli)
add_dependencies(apps_plot_test telewalk)
telewalk_add_test(NAME apps_plot_walk_test SOURCES plot_walk_test.cpp LIBS telewalk_apps LABELS slow)
add_dependencies(apps_plot_walk_test telewalk)
# Label timing, serial: operator and robot processes in wall time (latency, deadline misses, a kill at
# 4.5 s of the script), which another test beside them on two cores would move.
telewalk_add_test(NAME apps_teleop_test SOURCES teleop_test.cpp LIBS telewalk_apps LABELS timing SERIAL)
add_dependencies(apps_teleop_test telewalk)
telewalk_add_test(NAME apps_deploy_test SOURCES deploy_test.cpp LIBS telewalk_apps LABELS slow)
add_dependencies(apps_deploy_test telewalk)
telewalk_add_test(NAME apps_bench_budget_test SOURCES bench_budget_test.cpp LIBS telewalk_apps LABELS cli)
add_dependencies(apps_bench_budget_test telewalk)
# telewalk view --replay in headless Chromium (software WebGL, about 25 s).
telewalk_add_test(NAME apps_view_test SOURCES view_test.cpp LIBS telewalk_apps LABELS slow)
add_dependencies(apps_view_test telewalk)
# Issue 28: the command line (--version, --json errors, options blamed, --force), benchmark conventions,
# a deploy bundle that moves (one short walk, about 10 s).
telewalk_add_test(NAME apps_ux_test SOURCES ux_test.cpp LIBS telewalk_apps LABELS cli)
add_dependencies(apps_ux_test telewalk)
# Issue 13: bad input through the tool (exit 2, file:line:key and the accepted range).
telewalk_add_test(NAME apps_input_guarantees_test SOURCES input_guarantees_test.cpp LIBS telewalk_apps LABELS cli)
add_dependencies(apps_input_guarantees_test telewalk)
# Issue 17, end to end: a teleoperated run (robot + scripted operator processes) with the live view and
# the operator page in headless Chromium over the DevTools protocol (python3, no extra package): eye
# view not blank and turning with the head, >= 30 frames/s, head-to-frame latency, the e-stop button
# stopping the robot. About 40 s; the screenshots stay in build/test_artifacts/operator_page/.
add_test(NAME apps_operator_page_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/operator_page_test.py $<TARGET_FILE:telewalk>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_artifacts/operator_page)
# RUN_SERIAL: it measures the eye view's frame rate, which a Simbody walk beside it on two cores halves.
set_tests_properties(apps_operator_page_test PROPERTIES LABELS timing TIMEOUT 120 RUN_SERIAL TRUE)
# Issue 15: `telewalk campaign` with real short walks: bad input, a timed-out job reported, Ctrl-C and
# resume without rerunning finished jobs, the report's files (about 40 s).
telewalk_add_test(NAME apps_campaign_test SOURCES campaign_test.cpp LIBS telewalk_apps LABELS slow)
add_dependencies(apps_campaign_test telewalk)
# Issue 15: a one-node Slurm cluster (munged, slurmctld, slurmd) brought up in a temp folder, a 4-job
# campaign through it, torn down (about 30 s). Fails, naming the package, when slurm-wlm is missing.
add_test(NAME apps_campaign_slurm_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign_slurm_test.sh ${PROJECT_BINARY_DIR}/bin/telewalk ${PROJECT_SOURCE_DIR})
set_tests_properties(apps_campaign_slurm_test PROPERTIES LABELS slow TIMEOUT 300)
telewalk_add_test(NAME apps_bench_nlp_test SOURCES bench_nlp_test.cpp LIBS telewalk_apps telewalk_solvers LABELS cli)
add_dependencies(apps_bench_nlp_test telewalk)
# walk --pace: wall time against simulated time (a lower bound only), serial as the other wall-clock tests.
telewalk_add_test(NAME apps_pace_test SOURCES pace_test.cpp LIBS telewalk_apps LABELS timing SERIAL)
add_dependencies(apps_pace_test telewalk)
