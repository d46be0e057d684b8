facedrive_module(aam DEPS candide LIBS ${OpenCV_LIBS})
