facedrive_module(render DEPS afm detect LIBS ${OpenCV_LIBS})
