facedrive_module(candide DEPS mpeg4 LIBS opencv_core opencv_imgproc opencv_imgcodecs)
