facedrive_module(aam DEPS candide detect LIBS ${OpenCV_LIBS})
