telewalk_add_test(NAME model_kinematics_test SOURCES kinematics_test.cpp
                  LIBS telewalk_model telewalk_test_support LABELS unit)
telewalk_add_test(NAME model_robot_description_test SOURCES robot_description_test.cpp
                  LIBS telewalk_model telewalk_test_support LABELS unit)
# The mesh-only realistic iCub variant (generated in tests/sim) is the robot with no contact geometry.
add_dependencies(model_robot_description_test icub_realistic_urdf)
target_compile_definitions(model_robot_description_test PRIVATE
                           TELEWALK_REALISTIC_URDF="${PROJECT_BINARY_DIR}/tests/sim/icub_realistic.urdf")
telewalk_add_test(NAME model_kinematics_alloc_test SOURCES kinematics_alloc_test.cpp
                  LIBS telewalk_model telewalk_test_support LABELS alloc)
telewalk_add_test(NAME model_urdf_validation_test SOURCES urdf_validation_test.cpp
                  LIBS telewalk_model LABELS unit)
telewalk_add_test(NAME model_dynamics_test SOURCES dynamics_test.cpp
                  LIBS telewalk_model LABELS unit)
