# Toolchain file: Cortex-M7 (ARMv7E-M, double-precision FPU), bare metal with
# newlib; executables run under QEMU on the MPS2 AN500 board (ctest uses
# cmake/qemu-mps2 as CMAKE_CROSSCOMPILING_EMULATOR). double rr_real runs in
# hardware here:
#   cmake --preset m7      (CMakePresets.json)
set(RADREG_MCU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16")
set(RADREG_BOARD mps2-an500)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-mps2.cmake)
