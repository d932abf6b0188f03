# The I/O layer: the unit protocol, the channel map, the I/O-unit emulator and UdpPlant
# (issue 14). Each test_*.cpp is one executable.
file(GLOB IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS IO_TESTS)
  get_filename_component(name ${src} NAME_WE)
  shakelab_gtest(io_${name} SOURCES ${src} LIBS shakelab_engine LABELS engine io
    RESOURCE_LOCK realtime_link)
endforeach()
