# The archive: SQLite (embedded default) or PostgreSQL (a lab's shared archive) behind one
# interface. Knows no other module of ours.
file(GLOB STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# Migrations are compiled in (generated at build time from migrations/DIALECT/NNN_name.sql), so
# an installed binary never runs against a missing or mismatched migrations folder.
file(GLOB MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*/*.sql)
set(EMBEDDED_MIGRATIONS ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_migrations.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_MIGRATIONS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED_MIGRATIONS}
          -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/migrations
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${MIGRATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding storage migrations"
  VERBATIM)

add_library(shakelab_storage STATIC ${STORAGE_SOURCES} ${EMBEDDED_MIGRATIONS})
shakelab_module_includes(shakelab_storage storage)
target_link_libraries(shakelab_storage PUBLIC SQLite::SQLite3 Threads::Threads
  PRIVATE PostgreSQL::PostgreSQL PkgConfig::ZSTD OpenSSL::Crypto)
shakelab_forbid_includes(shakelab_storage DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PATTERNS "boost/" "nlohmann" "Eigen" "fftw" "\"engine/" "\"api/" "\"server/")
