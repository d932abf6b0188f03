# The netCDF-4 writer: plain arrays and attributes in, file bytes out. Knows no module of ours,
# so its test links it alone; the server builds run and identification exports on top of it.
add_library(shakelab_netcdf STATIC netcdf_writer.cpp)
shakelab_module_includes(shakelab_netcdf server)
target_link_libraries(shakelab_netcdf PRIVATE PkgConfig::NETCDF)
