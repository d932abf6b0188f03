# API contract tests: validation paths, round trips, AT2 parsing, mapping, OpenAPI document.
set(API_TEST_DATA_DIR "${CMAKE_SOURCE_DIR}/tests/data")
foreach(t problem json_body spec_validation spec_roundtrip at2 identification_request
          run_request mapping openapi utf8 query media_type conditioning enum_json)
  shakelab_gtest(test_api_${t} SOURCES test_${t}.cpp LIBS shakelab_api LABELS api)
  target_compile_definitions(test_api_${t} PRIVATE
    SHAKELAB_TEST_DATA_DIR="${API_TEST_DATA_DIR}" SHAKELAB_VERSION="${PROJECT_VERSION}")
endforeach()
