# The contract: request/response types, validation, JSON mapping, problem+json, OpenAPI.
# Sees engine value types; never the server, never SQL, never Beast.
file(GLOB API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The OpenAPI document (api/openapi.json, the contract's one source) is embedded as a string:
# editing it re-runs this step.
set(SHAKELAB_OPENAPI_JSON ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SHAKELAB_OPENAPI_JSON})
file(READ ${SHAKELAB_OPENAPI_JSON} SHAKELAB_OPENAPI_TEXT)
if(SHAKELAB_OPENAPI_TEXT MATCHES "\\)shakelab_openapi\"")
  message(FATAL_ERROR "api/openapi.json contains the raw-string delimiter )shakelab_openapi\"")
endif()
configure_file(openapi_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_text.cpp @ONLY)

add_library(shakelab_api STATIC ${API_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/openapi_text.cpp)
shakelab_module_includes(shakelab_api api engine)
target_link_libraries(shakelab_api PUBLIC shakelab_engine nlohmann_json::nlohmann_json)
target_compile_definitions(shakelab_api PRIVATE SHAKELAB_VERSION="${PROJECT_VERSION}")
shakelab_forbid_includes(shakelab_api DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PATTERNS "boost/" "sqlite" "\"storage/" "\"server/")
