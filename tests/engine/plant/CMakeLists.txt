# The nonlinear plant, its linearisation and the simulated sensors (issue 3).
file(GLOB PLANT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS PLANT_TESTS)
  get_filename_component(name ${src} NAME_WE)
  shakelab_gtest(plant_${name} SOURCES ${src} LIBS shakelab_engine LABELS engine plant)
endforeach()
