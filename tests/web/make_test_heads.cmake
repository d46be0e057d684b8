# The browser tests' heads: the synthetic AFM, and the demo's ICT head with a few targets (the jaw and
# lips), so the test stays short; rebuilt only when missing or older than the facedrive binary.
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${WRITE_SYNTHETIC} ${WORK}/synthetic.afm.glb RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "writing the synthetic head failed")
endif()
if(NOT EXISTS ${WORK}/ict.afm.glb OR ${FACEDRIVE} IS_NEWER_THAN ${WORK}/ict.afm.glb)
    execute_process(COMMAND ${FACEDRIVE} build-head ${SOURCE_DIR}/data/heads/ict.head.json
        --out ${WORK}/ict.afm.glb --faps 3,4,5,12,13,19,20 RESULT_VARIABLE rc OUTPUT_QUIET)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "facedrive build-head (ICT, a few FAPs) failed")
    endif()
endif()
