vergence_add_subdirectories(core boot board)
