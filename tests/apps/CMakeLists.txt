telewalk_add_test(NAME apps_cli_test SOURCES cli_test.cpp LIBS telewalk_apps LABELS unit)
add_dependencies(apps_cli_test telewalk)
telewalk_add_test(NAME apps_walk_test SOURCES walk_test.cpp LIBS telewalk_apps LABELS slow)
add_dependencies(apps_walk_test telewalk)
