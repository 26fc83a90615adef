# The robot-PC side. Order follows the dependency directions: link, gpio, vision, slam, grid,
# nav, coop, app.
vergence_add_subdirectories(link gpio vision slam grid nav coop app)
