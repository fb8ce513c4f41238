# polibot-plan: offline planning tool (generate / plan / bench vs OMPL / drive, PNG pictures).
# OMPL's CMake config lists the boost .so dev symlinks (libboost_serialization.so, ...) and "ode"
# among OMPL_LIBRARIES; on machines without libboost-serialization-dev / libboost-filesystem-dev
# those files do not exist and linking polibot_ompl fails. libompl.so carries its own dependencies,
# so only the entries that exist are kept.
set(_plan_ompl_libs)
foreach(_lib ${OMPL_LIBRARIES})
  if(EXISTS ${_lib})
    list(APPEND _plan_ompl_libs ${_lib})
  endif()
endforeach()
add_library(polibot_plan_ompl INTERFACE)
target_include_directories(polibot_plan_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(polibot_plan_ompl INTERFACE ${_plan_ompl_libs})

add_library(polibot_plan_tool STATIC plan_commands.cpp plan_generate.cpp)
target_include_directories(polibot_plan_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(polibot_plan_tool PUBLIC polibot_planner polibot_maps polibot_plan_ompl polibot_opencv
  PRIVATE polibot_planner_node)

# The drive subcommand runs the planner Node in closed loop (needs the node library).
add_library(polibot_plan_drive STATIC plan_drive.cpp)
target_link_libraries(polibot_plan_drive PUBLIC polibot_plan_tool polibot_planner_node polibot_msgs polibot_node_runner
  polibot_opencv)


add_executable(polibot-plan plan_main.cpp)
target_link_libraries(polibot-plan PRIVATE polibot_plan_drive)
polibot_install_programs(polibot-plan)

# hypre's BoomerAMG runs side by side with the planner's own solver in the benchmark (issue 13).
# Debian's libhypre-dev is built with MPI (Open MPI). Benchmark only: the onboard solver does not
# link it. Missing -> a loud configure error naming the package (tools/install_deps.sh has it).
find_path(POLIBOT_HYPRE_INCLUDE_DIR HYPRE_parcsr_ls.h PATH_SUFFIXES hypre)
find_library(POLIBOT_HYPRE_LIBRARY HYPRE)
find_package(MPI COMPONENTS C CXX)
if(NOT POLIBOT_HYPRE_INCLUDE_DIR OR NOT POLIBOT_HYPRE_LIBRARY OR NOT MPI_C_FOUND OR NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "hypre (BoomerAMG) with MPI not found, needed by polibot-bench-planner: "
    "install libhypre-dev (make deps / tools/install_deps.sh). include=${POLIBOT_HYPRE_INCLUDE_DIR} "
    "lib=${POLIBOT_HYPRE_LIBRARY} mpi=${MPI_C_FOUND}")
endif()
add_executable(polibot-bench-planner bench_planner.cpp hypre_laplace.cpp)
target_include_directories(polibot-bench-planner SYSTEM PRIVATE ${POLIBOT_HYPRE_INCLUDE_DIR})
target_link_libraries(polibot-bench-planner PRIVATE polibot_plan_tool polibot_core
  ${POLIBOT_HYPRE_LIBRARY} MPI::MPI_CXX MPI::MPI_C)
target_compile_definitions(polibot-bench-planner PRIVATE POLIBOT_SOURCE_DIR="${POLIBOT_SOURCE_DIR}")
set_property(GLOBAL APPEND PROPERTY POLIBOT_BENCHMARKS polibot-bench-planner)
