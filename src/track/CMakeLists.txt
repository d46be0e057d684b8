facedrive_module(track DEPS aam mpeg4 detect LIBS ${OpenCV_LIBS})
