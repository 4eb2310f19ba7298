telewalk_add_test(NAME control_dcm_controller_test SOURCES dcm_controller_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_closed_loop_test SOURCES closed_loop_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_dcm_mpc_backends_test SOURCES dcm_mpc_backends_test.cpp
                  LIBS telewalk_control LABELS slow)
telewalk_add_test(NAME control_walking_layers_config_test SOURCES walking_layers_config_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_simplified_model_alloc_test SOURCES simplified_model_alloc_test.cpp
                  LIBS telewalk_control telewalk_test_support LABELS alloc)
telewalk_add_test(NAME control_whole_body_qp_test SOURCES whole_body_qp_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_whole_body_qp_alloc_test SOURCES whole_body_qp_alloc_test.cpp
                  LIBS telewalk_control telewalk_test_support LABELS alloc)
telewalk_add_test(NAME control_simplified_model_test SOURCES simplified_model_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_walking_controller_alloc_test SOURCES walking_controller_alloc_test.cpp
                  LIBS telewalk_control telewalk_test_support LABELS alloc)
telewalk_add_test(NAME control_walking_controller_test SOURCES walking_controller_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_robot_geometry_test SOURCES robot_geometry_test.cpp
                  LIBS telewalk_control LABELS unit)
# Issue 14: every sample's ZMP inside the polygon of its whole sample, the plan's ZMP on the plan, the gain.
telewalk_add_test(NAME control_dcm_mpc_test SOURCES dcm_mpc_test.cpp LIBS telewalk_control LABELS unit)
# Issue 16: the DCM MPC's QP on a worker (hand-over through triple buffers), driven on one thread.
telewalk_add_test(NAME control_dcm_mpc_worker_test SOURCES dcm_mpc_worker_test.cpp LIBS telewalk_control LABELS unit)
# Issue 14: foot-level stabilisation (wrench distribution, ankle admittance, force difference, touchdowns).
telewalk_add_test(NAME control_foot_stabilizer_test SOURCES foot_stabilizer_test.cpp LIBS telewalk_control LABELS unit)
# Issue 24: the torque-level whole-body QP (dynamics against Simbody, friction pyramids, torque limits).
telewalk_add_test(NAME control_torque_qp_test SOURCES torque_qp_test.cpp
                  LIBS telewalk_control telewalk_sim LABELS unit)
# Issue 26: the centroidal MPC's NLP (derivatives, standing, walking, push, options).
telewalk_add_test(NAME control_centroidal_mpc_problem_test SOURCES centroidal_mpc_problem_test.cpp
                  LIBS telewalk_control LABELS unit)
telewalk_add_test(NAME control_centroidal_mpc_problem_alloc_test SOURCES centroidal_mpc_problem_alloc_test.cpp
                  LIBS telewalk_control telewalk_test_support LABELS alloc)
