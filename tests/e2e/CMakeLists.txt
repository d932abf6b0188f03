# Client-side tests of issue 7, both against the real server binary started in fast mode:
#  - clients_pytest: the Python client, CLI, UFF export and example scripts (python3-pytest);
#  - e2e_monitor: the web monitor in headless Debian chromium driven by playwright-core (npm);
#  - e2e_report: a run's HTML test report (issue 15) in the same browser: plots render, no request.
# Each starts its own server on a free loopback port with a temporary data dir.
find_program(SHAKELAB_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SHAKELAB_NODE node)

if(SHAKELAB_PYTHON3)
  add_test(NAME clients_pytest
    COMMAND ${SHAKELAB_PYTHON3} -m pytest -q -p no:cacheprovider clients/python/tests
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(clients_pytest PROPERTIES
    ENVIRONMENT "SHAKELAB_BIN=$<TARGET_FILE:shakelab>;MPLBACKEND=Agg"
    LABELS "clients;integration" TIMEOUT 900)
endif()

if(SHAKELAB_NODE)
  add_test(NAME e2e_monitor
    COMMAND ${SHAKELAB_NODE} tests/e2e/monitor.test.mjs
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  # 77: chromium or clients/web/node_modules (scripts/setup runs npm install) is missing.
  set_tests_properties(e2e_monitor PROPERTIES
    ENVIRONMENT "SHAKELAB_BIN=$<TARGET_FILE:shakelab>;SHAKELAB_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts"
    LABELS "clients;e2e" TIMEOUT 300 SKIP_RETURN_CODE 77)
  add_test(NAME e2e_report
    COMMAND ${SHAKELAB_NODE} tests/e2e/report.test.mjs
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(e2e_report PROPERTIES
    ENVIRONMENT "SHAKELAB_BIN=$<TARGET_FILE:shakelab>;SHAKELAB_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts"
    LABELS "clients;e2e" TIMEOUT 300 SKIP_RETURN_CODE 77)
else()
  message(STATUS "node not found: the browser tests (e2e_monitor, e2e_report) are not registered")
endif()
