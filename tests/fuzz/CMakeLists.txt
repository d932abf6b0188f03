# libFuzzer targets: one per fuzz_<name>.cpp, its seed corpus in corpus/<name>/. FUZZ_LIBS_<name>
# names what a target links; by default the server library, which brings every module.
#  - SHAKELAB_FUZZ (clang; tests/fuzz/run configures it): fuzz_<name>, linked with libFuzzer,
#    every library instrumented for coverage and built with ASan and UBSan.
#  - the ordinary build (gcc, SHAKELAB_BUILD_TESTS): replay_fuzz_<name>, the same target with
#    replay.cpp's main() instead of libFuzzer, and the ctest test fuzz_corpus_<name> that feeds
#    it every seed of its corpus, so the default suite re-checks every seed and every fixed
#    finding on every build without clang.
set(FUZZ_LIBS_io_protocol shakelab_engine)
set(FUZZ_LIBS_archive_url shakelab_storage PostgreSQL::PostgreSQL)
set(FUZZ_LIBS_table_selector shakelab_storage)
set(FUZZ_LIBS_signal_codec shakelab_storage)
set(FUZZ_LIBS_query shakelab_api)
set(FUZZ_LIBS_at2 shakelab_api)
set(FUZZ_LIBS_run_request shakelab_api)
set(FUZZ_LIBS_identification_request shakelab_api)
set(FUZZ_LIBS_telemetry_message shakelab_api)

file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS FUZZ_SOURCES)
  get_filename_component(target ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  if(DEFINED FUZZ_LIBS_${name})
    set(libs ${FUZZ_LIBS_${name}})
  else()
    set(libs shakelab_server)
  endif()
  if(SHAKELAB_FUZZ)
    add_executable(${target} ${src})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target replay_${target})
    add_executable(${target} replay.cpp ${src})
    add_test(NAME fuzz_corpus_${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS fuzz)
  endif()
  target_link_libraries(${target} PRIVATE ${libs})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
