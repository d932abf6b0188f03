# Plans and executors: one orchestration path for the service and the reproduction.
shakelab_gtest(test_jobs_plan SOURCES test_plan_executors.cpp test_reference.cpp
  LIBS shakelab_engine LABELS engine jobs)
# engine/jobs: the memory a job states before it is accepted (issue 11).
shakelab_gtest(test_jobs_memory SOURCES test_job_memory.cpp LIBS shakelab_engine
  LABELS engine jobs)
# Jobs built by engine/jobs and run through the loop's cycle code on the simulated plant.
shakelab_gtest(test_jobs_planned_stop_sim SOURCES test_planned_stop_sim.cpp LIBS shakelab_engine
  LABELS engine jobs)
foreach(t verdict run_metrics prediction acceptance)
  shakelab_gtest(test_jobs_${t} SOURCES test_${t}.cpp LIBS shakelab_engine LABELS engine jobs)
endforeach()
# Issue 19: the reference as played against the reference as given.
shakelab_gtest(jobs_test_played_reference SOURCES test_played_reference.cpp
  LIBS shakelab_engine LABELS engine jobs)
# The prediction's tracking error against noisy simulated runs of El Centro (issue 15).
shakelab_gtest(test_jobs_prediction_sim SOURCES test_prediction_sim.cpp
  LIBS shakelab_engine shakelab_api LABELS engine jobs)
