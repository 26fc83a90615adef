vergence_add_subdirectories(link gpio vision slam active grid nav coop app)
