include(GoogleTest)

# shakelab_gtest(NAME src... LIBS lib...): one GoogleTest executable registered with ctest.
function(shakelab_gtest name)
  # RESOURCE_LOCK: tests that hold the CPU in real time (a 10 kHz loop busy-waiting on a unit)
  # take this lock, so ctest -j never runs two of them at once on a 2-core machine.
  cmake_parse_arguments(T "" "RESOURCE_LOCK" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  # A list would be split into separate properties by gtest_discover_tests: escape it.
  string(REPLACE ";" "\\;" labels "${T_LABELS}")
  set(lock)
  if(T_RESOURCE_LOCK)
    set(lock RESOURCE_LOCK ${T_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}" ${lock}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endfunction()

foreach(sub engine io storage api server telemetry integration e2e fuzz accuracy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
