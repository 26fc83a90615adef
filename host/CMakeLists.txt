# The robot-PC side. Order follows the dependency directions: common, topics, record (the MCAP
# files of the stream), live (the live view's server), link, gpio, vision, slam, active, grid,
# nav, coop, report, scenario (the scenario files), robot (the robot port, the real robot over
# the link, the front end over either), app; then sim (the simulated robot and vehicles, on
# the robot port and the scenario files, and the only host library that links hil/), which the `vergence` executable links when VERGENCE_WITH_SIM is ON.
vergence_add_subdirectories(common topics record live link gpio vision slam active grid nav coop
                            report scenario robot app)
if(VERGENCE_WITH_SIM)
  vergence_add_subdirectories(sim)
endif()
