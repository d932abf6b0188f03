# The running service: the only module that sees all the others.
file(GLOB_RECURSE SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/export/netcdf_writer.cpp)
add_subdirectory(export)
add_library(shakelab_server STATIC ${SERVER_SOURCES})
shakelab_module_includes(shakelab_server server api engine storage)
target_link_libraries(shakelab_server PUBLIC shakelab_engine shakelab_storage shakelab_api
  shakelab_netcdf  Boost::system spdlog::spdlog CLI11::CLI11 OpenSSL::Crypto Threads::Threads)
target_compile_definitions(shakelab_server PUBLIC
  SHAKELAB_VERSION="${PROJECT_VERSION}"
  SHAKELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(shakelab main.cpp)
target_link_libraries(shakelab PRIVATE shakelab_server)
