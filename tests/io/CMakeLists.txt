# The I/O-unit emulator as a process (`shakelab io-unit`), driven by the engine's UdpPlant.
shakelab_gtest(io_unit_process_tests SOURCES test_io_unit_process.cpp
  LIBS shakelab_engine nlohmann_json::nlohmann_json LABELS io RESOURCE_LOCK realtime_link)
target_compile_definitions(io_unit_process_tests PRIVATE SHAKELAB_BIN="$<TARGET_FILE:shakelab>")
add_dependencies(io_unit_process_tests shakelab)
