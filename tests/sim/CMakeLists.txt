# The realistic variant of the iCub URDF (root x backward / y right, ~170 extra fixed links, mesh-only
# geometry, mass on fixed chains) is generated at build time by the model's own generator.
set(_variant ${CMAKE_CURRENT_BINARY_DIR}/icub_realistic.urdf)
add_custom_command(OUTPUT ${_variant}
  COMMAND ${TELEWALK_PYTHON} ${PROJECT_SOURCE_DIR}/models/icub/generate_icub_urdf.py --variant realistic --out ${_variant}
  DEPENDS ${PROJECT_SOURCE_DIR}/models/icub/generate_icub_urdf.py
  COMMENT "Generating the realistic iCub URDF variant")
add_custom_target(icub_realistic_urdf DEPENDS ${_variant})

telewalk_add_test(NAME sim_simbody_crosscheck_test SOURCES simbody_crosscheck_test.cpp
                  LIBS telewalk_sim telewalk_model telewalk_test_support LABELS unit)
add_dependencies(sim_simbody_crosscheck_test icub_realistic_urdf)
target_compile_definitions(sim_simbody_crosscheck_test PRIVATE TELEWALK_REALISTIC_URDF="${_variant}")

telewalk_add_test(NAME sim_simbody_plant_test SOURCES simbody_plant_test.cpp
                  LIBS telewalk_sim telewalk_model LABELS unit)
add_dependencies(sim_simbody_plant_test icub_realistic_urdf)
target_compile_definitions(sim_simbody_plant_test PRIVATE TELEWALK_REALISTIC_URDF="${_variant}")

# Issue 14: the plant profile (mismatch, sensors, latency, terrain, pushes) and the first step's torques.
telewalk_add_test(NAME sim_plant_profile_test SOURCES plant_profile_test.cpp
                  LIBS telewalk_sim telewalk_model LABELS unit)

# Issue 30: time-true simulation (the time-true robot's timeline, overruns, profiles, its config, the
# plant's integration within a period, no allocation per cycle).
telewalk_add_test(NAME sim_cycle_timing_test SOURCES cycle_timing_test.cpp
                  LIBS telewalk_sim telewalk_model telewalk_test_support LABELS unit)

# Issue 25: the MuJoCo robot against the Simbody plant (standing mass, CoM and foot forces; joint
# trajectories in free fall), its torque mode and lag, its refusals, a loop without allocation (~10 s).
telewalk_add_test(NAME sim_mujoco_robot_test SOURCES mujoco_robot_test.cpp
                  LIBS telewalk_sim telewalk_model telewalk_test_support LABELS unit)
