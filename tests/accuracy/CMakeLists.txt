# The accuracy study of issue 19: prints figures (identification + run with noise, error against
# the simulator's true acceleration, by band and seed). Not a test; ctest does not run it.
add_executable(accuracy_study accuracy_study.cpp)
target_link_libraries(accuracy_study PRIVATE shakelab_engine)
# What the specimen feels during an identification (peak and rms storey acceleration, stroke,
# spool, valve) for a given excitation. Not a test.
add_executable(excitation_study excitation_study.cpp)
target_link_libraries(excitation_study PRIVATE shakelab_engine)
