# Storage tests: in-memory or temporary-file databases, each concern in its own file.
file(GLOB STORAGE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
shakelab_gtest(shakelab_storage_tests SOURCES ${STORAGE_TESTS} LIBS shakelab_storage
  LABELS storage)
target_include_directories(shakelab_storage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The storage parsers' libFuzzer targets (tests/fuzz/fuzz_archive_url.cpp, fuzz_table_selector)
# replay their seed corpora here in the ordinary build; the clang build fuzzes them.
foreach(target archive_url table_selector)
  add_executable(replay_fuzz_${target} fuzz_replay.cpp
                 ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_${target}.cpp)
  target_link_libraries(replay_fuzz_${target} PRIVATE shakelab_storage PostgreSQL::PostgreSQL)
  add_test(NAME fuzz_corpus_${target}
           COMMAND replay_fuzz_${target} ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/${target})
  set_tests_properties(fuzz_corpus_${target} PROPERTIES LABELS storage)
endforeach()
