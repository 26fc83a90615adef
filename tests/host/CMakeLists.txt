vergence_add_subdirectories(common link gpio vision slam active grid nav coop app sim)
