# The SQLite archive. Knows no other module of ours.
file(GLOB STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shakelab_storage STATIC ${STORAGE_SOURCES})
shakelab_module_includes(shakelab_storage storage)
target_link_libraries(shakelab_storage PUBLIC SQLite::SQLite3)
# Migrations are compiled in, so a binary never runs against a missing migrations folder.
file(GLOB MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql)
target_compile_definitions(shakelab_storage PRIVATE
  SHAKELAB_MIGRATIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/migrations")
shakelab_forbid_includes(shakelab_storage DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PATTERNS "boost/" "nlohmann" "Eigen" "fftw" "\"engine/" "\"api/" "\"server/")
