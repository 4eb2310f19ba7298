telewalk_add_test(NAME estimation_contact_detector_test SOURCES contact_detector_test.cpp
                  LIBS telewalk_estimation LABELS unit)
telewalk_add_test(NAME estimation_base_estimator_test SOURCES base_estimator_test.cpp
                  LIBS telewalk_estimation LABELS unit)
telewalk_add_test(NAME estimation_base_estimator_alloc_test SOURCES base_estimator_alloc_test.cpp
                  LIBS telewalk_estimation telewalk_test_support LABELS alloc)
