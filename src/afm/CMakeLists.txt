facedrive_module(afm DEPS head)
