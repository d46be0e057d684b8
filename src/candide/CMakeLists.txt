facedrive_module(candide DEPS mpeg4 LIBS opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(facedrive_candide PRIVATE FACEDRIVE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
