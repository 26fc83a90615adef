vergence_add_subdirectories(link gpio vision slam grid nav coop app)
