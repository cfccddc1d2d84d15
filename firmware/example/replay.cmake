# firmware_replay_paper: simulate scenarios/paper.toml (30 min), replay the
# log through the host's regd and through the firmware under QEMU, and
# compare their Bias frames (compare_bias.py): identical when both use the
# same precision (SAME_PRECISION=1), else within one resolution step.
foreach(v PYTHON REGD)
    if(NOT ${v} OR NOT EXISTS ${${v}})
        message(FATAL_ERROR "firmware_replay_paper needs ${v} (got '${${v}}'): configure with "
            "-DRADREG_PYTHON=<.venv/bin/python> and -DRADREG_HOST_REGD=<host build>/tools/regd/regd")
    endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
macro(run)
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc WORKING_DIRECTORY ${WORK})
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "failed (${rc}): ${ARGN}")
    endif()
endmacro()
run(${PYTHON} -m radsim simulate ${SRC}/scenarios/paper.toml --out ${WORK}/sim)
run(${PYTHON} -m radsim regd-config ${WORK}/sim/scenario.json --out ${WORK}/regd.ini)
run(${REGD} --config ${WORK}/regd.ini --no-state --replay ${WORK}/sim/plots.log
    --replay-out ${WORK}/regd_out.log)
run(${EMULATOR} ${FIRMWARE} ${WORK}/sim/plots.log ${WORK}/firmware_out.log)
if(SAME_PRECISION)
    set(mode --identical)
else()
    set(mode --within-one-step)
endif()
run(${PYTHON} ${SRC}/firmware/example/compare_bias.py ${mode} --dbc ${SRC}/drivers/can/radreg.dbc
    ${WORK}/regd_out.log ${WORK}/firmware_out.log)
