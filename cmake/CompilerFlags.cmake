# Flags shared by every target of the project (interface library `dem_flags`).
add_library(dem_flags INTERFACE)

if(PORTABLE)
  set(DEM_ARCH_FLAG -march=x86-64-v2)
else()
  set(DEM_ARCH_FLAG -march=native)
endif()

target_compile_options(dem_flags INTERFACE
  ${DEM_ARCH_FLAG}
  # errno-free sqrt lets GCC vectorise the contact loops.
  -fno-math-errno
  # No fused multiply-add contraction: results can be compared digit for digit with LAMMPS.
  -ffp-contract=off
  -Wall -Wextra -Wpedantic -Wno-unknown-pragmas)
