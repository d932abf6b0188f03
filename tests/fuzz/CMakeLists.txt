# libFuzzer targets (configure with -DSHAKELAB_FUZZ=ON and clang; tests/fuzz/run does it): one
# executable per fuzz_<name>.cpp, its seed corpus in corpus/<name>/. FUZZ_LIBS_<name> names
# what a target links; by default the server library, which brings every module.
set(FUZZ_LIBS_io_protocol shakelab_engine)

file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS FUZZ_SOURCES)
  get_filename_component(target ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  if(DEFINED FUZZ_LIBS_${name})
    set(libs ${FUZZ_LIBS_${name}})
  else()
    set(libs shakelab_server)
  endif()
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE ${libs})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
