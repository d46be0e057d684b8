find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
facedrive_module(anatomy DEPS afm LIBS opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads
                 ${CHOLMOD_LIBRARY})
if(TARGET facedrive_anatomy)
    get_target_property(anatomy_type facedrive_anatomy TYPE)
    if(NOT anatomy_type STREQUAL "INTERFACE_LIBRARY")
        target_include_directories(facedrive_anatomy PRIVATE ${CHOLMOD_INCLUDE_DIR})
        # Where data/anatomy/*.json is found unless $FACEDRIVE_DATA says otherwise.
        target_compile_definitions(facedrive_anatomy PRIVATE FACEDRIVE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
    endif()
endif()
