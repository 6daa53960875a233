# SPDX-License-Identifier: Apache-2.0
# The simulated cell: physics only; knows nothing of Scheme or sockets.
file(GLOB ARMMON_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/contact/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/fidelity/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/drawing/*.cc)
add_library(armmon_sim STATIC ${ARMMON_SIM_SOURCES})
add_library(armmon::sim ALIAS armmon_sim)
target_include_directories(armmon_sim PUBLIC ${CMAKE_SOURCE_DIR})
# PUBLIC so BT_USE_DOUBLE_PRECISION reaches every target that includes Bullet headers.
target_link_libraries(armmon_sim PUBLIC PkgConfig::BULLET Eigen3::Eigen Threads::Threads)

# MuJoCo side by side (issue #11, sim/mujoco): optional, built where Debian's libmujoco-dev is installed. Debian's
# mujocoConfig.cmake names a qhull include folder its package does not install, so the library is found directly.
option(ARMMON_MUJOCO "Build the bench's MuJoCo comparison where MuJoCo is installed" ON)
if(ARMMON_MUJOCO)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
  find_library(MUJOCO_LIBRARY mujoco)
endif()
if(ARMMON_MUJOCO AND MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  message(STATUS "MuJoCo: found (${MUJOCO_LIBRARY}): armmon bench compares it with the Bullet backends")
  add_library(armmon_mujoco STATIC ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/mujoco_push.cc)
  add_library(armmon::mujoco ALIAS armmon_mujoco)
  target_include_directories(armmon_mujoco SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(armmon_mujoco PUBLIC armmon::sim ${MUJOCO_LIBRARY})
  target_compile_definitions(armmon_mujoco PUBLIC ARMMON_HAVE_MUJOCO=1)
  set(ARMMON_HAVE_MUJOCO ON PARENT_SCOPE)
else()
  message(STATUS "MuJoCo: not found or ARMMON_MUJOCO=OFF (install libmujoco-dev): armmon bench runs without its MuJoCo rows")
  set(ARMMON_HAVE_MUJOCO OFF PARENT_SCOPE)
endif()
