shakelab_gtest(shakelab_server_tests
  SOURCES test_config.cpp test_io_config.cpp test_tokens.cpp test_router.cpp test_session_guard.cpp
          test_static_files.cpp test_job_scheduler.cpp test_route_table.cpp
          test_report.cpp test_plant_factory.cpp test_prometheus.cpp test_name_tables.cpp
  LIBS shakelab_server
  LABELS server)
add_subdirectory(export)
