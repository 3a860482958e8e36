# The math core: robot model, kinematics, NURBS, timing, cost, optimisers. No transport, no threads
# inside the algorithms. One concept per file: every src/*.cpp is part of the library.
file(GLOB TRAJSWARM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(trajswarm_core STATIC ${TRAJSWARM_CORE_SOURCES})
target_include_directories(trajswarm_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trajswarm_core
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model console_bridge fcl yaml-cpp)
target_compile_definitions(trajswarm_core PUBLIC
  TRAJSWARM_DEPLOY_DIR="${TRAJSWARM_DEPLOY_DIR}")
set_target_properties(trajswarm_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
