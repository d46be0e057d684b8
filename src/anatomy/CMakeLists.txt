facedrive_module(anatomy DEPS afm)
