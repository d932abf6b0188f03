# HTTP integration tests: pytest starts the real shakelab binary (fast pace, temporary data dirs).
add_test(NAME integration_api
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_api PROPERTIES ENVIRONMENT "SHAKELAB_BIN=$<TARGET_FILE:shakelab>"
                     LABELS integration TIMEOUT 600
                     RESOURCE_LOCK realtime_link)  # test_udp_plant runs realtime sessions
