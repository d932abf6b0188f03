include(GoogleTest)

# shakelab_gtest(NAME src... LIBS lib...): one GoogleTest executable registered with ctest.
function(shakelab_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  # A list would be split into separate properties by gtest_discover_tests: escape it.
  string(REPLACE ";" "\\;" labels "${T_LABELS}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}"
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endfunction()

foreach(sub engine io storage api server telemetry integration e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
