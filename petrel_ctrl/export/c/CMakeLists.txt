# A PETREL autopilot exported by petrel-ctrl.  Build:
#     cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build
# Gives libpetrel_autopilot.a (link it into the flight software: include/petrel_autopilot.h),
# libpetrel_autopilot_sil.so (the workbench's software-in-the-loop binding) and
# petrel_footprint (prints the static memory the controller needs).
cmake_minimum_required(VERSION 3.13)
project(petrel_autopilot C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(PETREL_SOURCES src/petrel_autopilot.c src/petrel_design.c)
# -ffp-contract=off: no fused multiply-adds, so every product is rounded as the
# workbench's Python rounds it (the back-to-back test compares to 1e-9 of the range)
set(PETREL_FLAGS -Wall -Wextra -Werror -std=c99 -pedantic -ffp-contract=off)

add_library(petrel_autopilot STATIC ${PETREL_SOURCES})
target_include_directories(petrel_autopilot PUBLIC include PRIVATE src)
target_compile_options(petrel_autopilot PRIVATE ${PETREL_FLAGS})
target_link_libraries(petrel_autopilot PUBLIC m)

add_library(petrel_autopilot_sil SHARED ${PETREL_SOURCES})
target_include_directories(petrel_autopilot_sil PUBLIC include PRIVATE src)
target_compile_options(petrel_autopilot_sil PRIVATE ${PETREL_FLAGS})
target_link_libraries(petrel_autopilot_sil PUBLIC m)

add_executable(petrel_footprint src/petrel_footprint.c)
target_compile_options(petrel_footprint PRIVATE ${PETREL_FLAGS})
target_link_libraries(petrel_footprint petrel_autopilot)
