telewalk_add_test(NAME io_operator_link_test SOURCES operator_link_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_config_test SOURCES config_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_input_limits_test SOURCES input_limits_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_robot_protocol_test SOURCES robot_protocol_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_robot_state_link_test SOURCES robot_state_link_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_view_server_test SOURCES view_server_test.cpp LIBS telewalk_io LABELS unit)
pkg_check_modules(TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # the test plays the browser
target_link_libraries(io_view_server_test PRIVATE PkgConfig::TEST_HTTPLIB)
telewalk_add_test(NAME io_sha256_test SOURCES sha256_test.cpp LIBS telewalk_io LABELS unit)
