# One name table per enum (engine/enum_names.hpp): every table of the engine, complete and exact.
shakelab_gtest(test_enum_names SOURCES test_enum_names.cpp LIBS shakelab_engine LABELS engine)
