# Telemetry tests: the hub with fake clients and a real in-process WebSocket session (C++), and
# the WebSocket endpoint of a real server (python, needs the shakelab binary).
file(GLOB TELEMETRY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
shakelab_gtest(shakelab_telemetry_tests SOURCES ${TELEMETRY_TESTS} LIBS shakelab_server
  LABELS telemetry)
target_include_directories(shakelab_telemetry_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME telemetry_ws COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
         ${CMAKE_CURRENT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(telemetry_ws PROPERTIES ENVIRONMENT "SHAKELAB_BIN=$<TARGET_FILE:shakelab>"
                     LABELS telemetry TIMEOUT 600)
