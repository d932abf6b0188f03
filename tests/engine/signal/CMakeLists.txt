file(GLOB SIGNAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS SIGNAL_TESTS)
  get_filename_component(name ${src} NAME_WE)
  shakelab_gtest(signal_${name} SOURCES ${src} LIBS shakelab_engine LABELS engine signal)
  # The real ground-motion records (PEER .AT2) the conditioning tests read.
  target_compile_definitions(signal_${name} PRIVATE
    SHAKELAB_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
endforeach()
