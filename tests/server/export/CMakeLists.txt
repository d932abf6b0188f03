# The netCDF writer, read back by the readers lab engineers use (Debian's python3-netcdf4 and
# python3-xarray).
add_executable(netcdf_fixture netcdf_fixture.cpp)
target_link_libraries(netcdf_fixture PRIVATE shakelab_netcdf)
add_test(NAME netcdf_writer_readback
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_netcdf_writer.py)
set_tests_properties(netcdf_writer_readback PROPERTIES
  ENVIRONMENT "NETCDF_FIXTURE=$<TARGET_FILE:netcdf_fixture>" LABELS server)
