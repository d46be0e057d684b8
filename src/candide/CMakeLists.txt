facedrive_module(candide DEPS mpeg4 LIBS opencv_core opencv_imgproc opencv_imgcodecs)
get_target_property(candide_type facedrive_candide TYPE)
if(NOT candide_type STREQUAL "INTERFACE_LIBRARY")
    # Where data/candide/*.json and data/landmarks/*.json are found unless $FACEDRIVE_DATA says otherwise.
    target_compile_definitions(facedrive_candide PRIVATE FACEDRIVE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
endif()
