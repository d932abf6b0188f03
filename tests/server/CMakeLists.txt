shakelab_gtest(shakelab_server_tests
  SOURCES test_config.cpp test_tokens.cpp test_router.cpp
  LIBS shakelab_server
  LABELS server)
add_subdirectory(export)
