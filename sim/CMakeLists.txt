# SPDX-License-Identifier: Apache-2.0
# The simulated cell: physics only; knows nothing of Scheme or sockets.
file(GLOB ARMMON_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/contact/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/fidelity/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/drawing/*.cc)
add_library(armmon_sim STATIC ${ARMMON_SIM_SOURCES})
add_library(armmon::sim ALIAS armmon_sim)
target_include_directories(armmon_sim PUBLIC ${CMAKE_SOURCE_DIR})
# PUBLIC so BT_USE_DOUBLE_PRECISION reaches every target that includes Bullet headers.
target_link_libraries(armmon_sim PUBLIC PkgConfig::BULLET Eigen3::Eigen Threads::Threads)
