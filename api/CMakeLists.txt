# The contract: request/response types, validation, JSON mapping, problem+json, OpenAPI.
# Sees engine value types; never the server, never SQL, never Beast.
file(GLOB API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shakelab_api STATIC ${API_SOURCES})
shakelab_module_includes(shakelab_api api engine)
target_link_libraries(shakelab_api PUBLIC shakelab_engine nlohmann_json::nlohmann_json)
shakelab_forbid_includes(shakelab_api DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PATTERNS "boost/" "sqlite" "\"storage/" "\"server/")
