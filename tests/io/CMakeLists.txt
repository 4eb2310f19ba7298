telewalk_add_test(NAME io_operator_link_test SOURCES operator_link_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_config_test SOURCES config_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_input_limits_test SOURCES input_limits_test.cpp LIBS telewalk_io LABELS unit)
telewalk_add_test(NAME io_robot_protocol_test SOURCES robot_protocol_test.cpp LIBS telewalk_io LABELS unit)
