# The engine: physics, control, identification and the real-time loop.
# Eigen and FFTW (and zlib's CRC-32 for the I/O-unit protocol): no HTTP, JSON, SQL or file I/O.
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/plant/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sysid/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/signal/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/rt/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/experiments/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cpp)
add_library(shakelab_engine STATIC ${ENGINE_SOURCES})
shakelab_module_includes(shakelab_engine engine)
target_link_libraries(shakelab_engine PUBLIC Eigen3::Eigen PkgConfig::FFTW3 Threads::Threads
  ZLIB::ZLIB)
target_compile_options(shakelab_engine PRIVATE -O3)
# The plant's step takes 8-10 square roots a cycle; nothing reads errno after them, and without
# -fno-math-errno each std::sqrt carries a compare and a branch to the libm call that would set
# it. The flag permits no value-changing transformation (test_trajectory_reference, bit for bit).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/plant/dynamics.cpp
  PROPERTIES COMPILE_OPTIONS -fno-math-errno)
shakelab_forbid_includes(shakelab_engine DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PATTERNS "boost/" "sqlite" "nlohmann" "spdlog" "fmt/" "CLI/" "<fstream>" "<iostream>"
           "\"storage/" "\"api/" "\"server/")
