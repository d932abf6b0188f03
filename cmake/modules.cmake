# Each module sees only the modules it may depend on. Headers are included as
# "engine/...", "storage/...", "api/...", "server/..."; a target's include path holds a
# private folder of links to exactly the module roots it is allowed, so an arrow running the
# wrong way (engine -> storage, storage -> engine, api -> server) does not compile.
function(shakelab_module_includes target)
  set(dir "${CMAKE_BINARY_DIR}/module_includes/${target}")
  file(MAKE_DIRECTORY "${dir}")
  foreach(mod IN LISTS ARGN)
    if(NOT EXISTS "${dir}/${mod}")
      file(CREATE_LINK "${CMAKE_SOURCE_DIR}/${mod}" "${dir}/${mod}" SYMBOLIC)
    endif()
  endforeach()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE "${dir}")
  else()
    target_include_directories(${target} PUBLIC "${dir}")
  endif()
endfunction()

# Third-party headers live in /usr/include where every target can reach them, so the
# forbidden ones are checked before the module compiles: the build fails on a violation.
function(shakelab_forbid_includes target)
  cmake_parse_arguments(F "" "DIR" "PATTERNS" ${ARGN})
  add_custom_target(${target}_layering
    COMMAND ${CMAKE_COMMAND} -DDIR=${F_DIR} "-DPATTERNS=${F_PATTERNS}" -DMODULE=${target}
            -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake
    COMMENT "Checking ${target} includes only what its layer allows"
    VERBATIM)
  add_dependencies(${target} ${target}_layering)
endfunction()
