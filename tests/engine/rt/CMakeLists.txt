# The real-time loop: handoffs, interlocks, loop figures (issue 6).
set(RT_LIBS shakelab_engine)
shakelab_gtest(test_rt_spsc_ring SOURCES test_spsc_ring.cpp LIBS ${RT_LIBS} LABELS engine rt)
shakelab_gtest(test_rt_loop_stats SOURCES test_loop_stats.cpp LIBS ${RT_LIBS} LABELS engine rt)
shakelab_gtest(test_rt_interlocks SOURCES test_interlocks.cpp LIBS ${RT_LIBS} LABELS engine rt)
shakelab_gtest(test_rt_envelope SOURCES test_envelope.cpp LIBS ${RT_LIBS} LABELS engine rt)
shakelab_gtest(test_rt_velocity_estimator SOURCES test_velocity_estimator.cpp LIBS ${RT_LIBS}
  LABELS engine rt)
shakelab_gtest(test_rt_no_alloc SOURCES test_no_alloc.cpp LIBS ${RT_LIBS} LABELS engine rt)
shakelab_gtest(test_rt_interlock_trips SOURCES test_interlock_trips.cpp LIBS ${RT_LIBS}
  LABELS engine rt)
shakelab_gtest(test_rt_abort_realtime SOURCES test_abort_realtime.cpp LIBS ${RT_LIBS}
  LABELS engine rt)
shakelab_gtest(test_rt_loop_handoffs SOURCES test_loop_handoffs.cpp LIBS ${RT_LIBS}
  LABELS engine rt)
shakelab_gtest(test_rt_sim_plant_safe_stop SOURCES test_sim_plant_safe_stop.cpp LIBS ${RT_LIBS}
  LABELS engine rt)
shakelab_gtest(test_rt_recording SOURCES test_recording.cpp LIBS ${RT_LIBS} LABELS engine rt)
shakelab_gtest(test_rt_stop_planner SOURCES test_stop_planner.cpp LIBS ${RT_LIBS} LABELS engine rt)
