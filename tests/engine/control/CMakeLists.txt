# Control laws (paper Sections 3.1, 3.3, 3.4, 4.2): pure laws first, then in the simulator.
foreach(t bdf4 tvc complementary_filter feedback_linearization drive classical response_shaping
    drive_refinement low_frequency_if)
  shakelab_gtest(test_control_${t} SOURCES test_${t}.cpp LIBS shakelab_engine LABELS engine control)
endforeach()
file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_*.cpp)
foreach(src IN LISTS _sim_tests)
  get_filename_component(n ${src} NAME_WE)
  string(REPLACE "test_" "" n ${n})
  shakelab_gtest(test_control_${n} SOURCES ${src} LIBS shakelab_engine LABELS engine control)
endforeach()
