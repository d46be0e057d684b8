facedrive_module(mpeg4 DEPS core)
