# The running service: the only module that sees all the others.
file(GLOB_RECURSE SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/export/netcdf_writer.cpp)
add_subdirectory(export)
add_library(shakelab_server STATIC ${SERVER_SOURCES})
shakelab_module_includes(shakelab_server server api engine storage)
target_link_libraries(shakelab_server PUBLIC shakelab_engine shakelab_storage shakelab_api
  shakelab_netcdf  Boost::system spdlog::spdlog CLI11::CLI11 OpenSSL::Crypto Threads::Threads)
target_compile_definitions(shakelab_server PUBLIC SHAKELAB_VERSION="${PROJECT_VERSION}")
# The checkout's path only where it is used: as a definition of every server and test object it
# made each worktree's objects differ, so ccache could share none of them between checkouts.
set_source_files_properties(app/service.cpp reproduce/reproduce.cpp PROPERTIES
  COMPILE_DEFINITIONS SHAKELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(shakelab main.cpp)
target_link_libraries(shakelab PRIVATE shakelab_server)
