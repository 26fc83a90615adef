vergence_add_subdirectories(common topics link gpio vision slam active grid nav coop report scenario
                            robot app sim)
