facedrive_module(candide DEPS mpeg4)
