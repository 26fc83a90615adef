# The robot-PC side. Order follows the dependency directions: common, topics, link, gpio, vision,
# slam, active, grid, nav, coop, report, app; then sim (the simulated robot and vehicles, on app's
# robot port, and the only host library that links hil/), which the `vergence` executable links
# when VERGENCE_WITH_SIM is ON.
vergence_add_subdirectories(common topics link gpio vision slam active grid nav coop report app)
if(VERGENCE_WITH_SIM)
  vergence_add_subdirectories(sim)
endif()
