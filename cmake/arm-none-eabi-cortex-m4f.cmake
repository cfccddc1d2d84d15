# Toolchain file: Cortex-M4F (ARMv7E-M, single-precision FPU), bare metal with
# newlib; executables run under QEMU on the MPS2 AN386 board (ctest uses
# cmake/qemu-mps2 as CMAKE_CROSSCOMPILING_EMULATOR). Use with float rr_real
# (the FPU is single precision; double would be emulated in software):
#   cmake --preset m4f     (CMakePresets.json), or
#   cmake -S . -B build-m4f -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi-cortex-m4f.cmake \
#         -DRADREG_REAL_FLOAT=ON -DRADREG_CAN_REAL_FLOAT=ON
set(RADREG_MCU_FLAGS "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16")
set(RADREG_BOARD mps2-an386)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-mps2.cmake)
