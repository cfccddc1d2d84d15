# Common part of the Cortex-M toolchain files (included by
# arm-none-eabi-cortex-m4f.cmake and arm-none-eabi-cortex-m7.cmake, which set
# RADREG_MCU_FLAGS and RADREG_BOARD first): bare metal, newlib, and the MPS2
# board support in firmware/board, so that executables link and ctest runs
# them in QEMU (cmake/qemu-mps2) with ARM semihosting.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_RANLIB arm-none-eabi-ranlib)
set(CMAKE_NM arm-none-eabi-nm)
set(CMAKE_OBJDUMP arm-none-eabi-objdump)
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size for the cross target")
# try_compile builds static libraries: it needs no start-up code.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "${RADREG_MCU_FLAGS} -mthumb -mfloat-abi=hard -ffunction-sections -fdata-sections")

get_filename_component(_radreg_repo "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
# Board support: the memory map, newlib's semihosting syscalls (librdimon) and
# our own start-up (vector table, FPU enable, .data/.bss, argv), which every
# executable adds to its sources: RADREG_BOARD_SOURCES.
set(RADREG_BOARD_DIR "${_radreg_repo}/firmware/board")
set(RADREG_BOARD_SOURCES "${RADREG_BOARD_DIR}/startup.c")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "--specs=rdimon.specs -nostartfiles -T${RADREG_BOARD_DIR}/mps2.ld -Wl,--gc-sections")
set(CMAKE_CROSSCOMPILING_EMULATOR "${_radreg_repo}/cmake/qemu-mps2;${RADREG_BOARD}")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Packages (find_package(radreg)) from the prefixes given on the command line.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
