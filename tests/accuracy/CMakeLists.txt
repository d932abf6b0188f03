# The accuracy study of issue 19: prints figures (identification + run with noise, error against
# the simulator's true acceleration, by band and seed). Not a test; ctest does not run it.
add_executable(accuracy_study accuracy_study.cpp)
target_link_libraries(accuracy_study PRIVATE shakelab_engine)
