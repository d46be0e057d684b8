facedrive_module(head DEPS mpeg4)
