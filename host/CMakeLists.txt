# The robot-PC side. Order follows the dependency directions: common, topics, link, gpio, vision, slam,
# active, grid, nav, coop, report, app.
vergence_add_subdirectories(common topics link gpio vision slam active grid nav coop report app)
