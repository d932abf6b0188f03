# Storage tests: in-memory or temporary-file databases, each concern in its own file.
file(GLOB STORAGE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
shakelab_gtest(shakelab_storage_tests SOURCES ${STORAGE_TESTS} LIBS shakelab_storage
  LABELS storage)
target_include_directories(shakelab_storage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
