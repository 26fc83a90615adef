vergence_add_subdirectories(common topics record link gpio vision slam active grid nav coop report
                            scenario robot app sim)
