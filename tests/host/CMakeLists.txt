vergence_add_subdirectories(common topics record live link gpio vision slam active grid nav coop report
                            scenario robot app sim)
