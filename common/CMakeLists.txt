# The math core, one library per concern (docs/architecture.md draws the tree). The folders of
# include/trajswarm/ are mirrored in src/; each library links only the ones below it, so a layer
# that reaches up does not link. tests/support/check_layering.py checks the includes themselves.
#
#   core        error, byte streams, seeded random numbers, document limits   (no dependency)
#   spatial     poses                                                          (Eigen)
#   robot       URDF model and limits, forward kinematics, IK, dynamics        (urdfdom, yaml-cpp)
#   collision   obstacles, FCL distances                                       (FCL)
#   path        NURBS, decision vector to path, time parameterisation
#   problem     scenario loading, the cost, export, the verdict, torques       (yaml-cpp)
#   optim       the ask/tell base, bounds, budget, the registry; algorithms/   (Eigen/Core only)
#   planning    PlanSession, planner defaults, the batch evaluator, plan()     (threads)
#   control     computed-torque tracking and its GA-tuned gains
# No transport anywhere here: the DDS layer is common/dds, services compose them.
set(TRAJSWARM_CORE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

function(trajswarm_core_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${TRAJSWARM_CORE_ROOT}/src/${folder}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${TRAJSWARM_CORE_ROOT}/include)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

trajswarm_core_library(trajswarm_base core)

add_library(trajswarm_spatial INTERFACE)
target_include_directories(trajswarm_spatial INTERFACE ${TRAJSWARM_CORE_ROOT}/include)
target_link_libraries(trajswarm_spatial INTERFACE Eigen3::Eigen)

trajswarm_core_library(trajswarm_robot robot)
target_link_libraries(trajswarm_robot
  PUBLIC trajswarm_base trajswarm_spatial
  PRIVATE urdfdom::urdfdom_model console_bridge yaml-cpp)

trajswarm_core_library(trajswarm_collision collision)
target_link_libraries(trajswarm_collision PUBLIC trajswarm_base trajswarm_spatial PRIVATE fcl)

trajswarm_core_library(trajswarm_path path)
target_link_libraries(trajswarm_path PUBLIC trajswarm_base trajswarm_spatial)

trajswarm_core_library(trajswarm_problem problem)
target_link_libraries(trajswarm_problem
  PUBLIC trajswarm_robot trajswarm_collision trajswarm_path
  PRIVATE yaml-cpp fcl)

file(GLOB TRAJSWARM_OPTIM_SOURCES CONFIGURE_DEPENDS
  ${TRAJSWARM_CORE_ROOT}/src/optim/*.cpp ${TRAJSWARM_CORE_ROOT}/src/optim/algorithms/*.cpp)
add_library(trajswarm_optim STATIC ${TRAJSWARM_OPTIM_SOURCES})
target_include_directories(trajswarm_optim PUBLIC ${TRAJSWARM_CORE_ROOT}/include)
set_target_properties(trajswarm_optim PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Eigen/Core for CMA-ES's matrices; nothing of Eigen's geometry, FCL or urdfdom.
target_link_libraries(trajswarm_optim PUBLIC trajswarm_base Eigen3::Eigen)

find_package(Threads REQUIRED)
trajswarm_core_library(trajswarm_planning planning)
target_link_libraries(trajswarm_planning PUBLIC trajswarm_problem trajswarm_optim Threads::Threads)

trajswarm_core_library(trajswarm_control control)
target_link_libraries(trajswarm_control PUBLIC trajswarm_problem trajswarm_optim)

# Everything above, for the services, the tests and the benchmarks.
add_library(trajswarm_core INTERFACE)
target_link_libraries(trajswarm_core INTERFACE
  trajswarm_base trajswarm_spatial trajswarm_robot trajswarm_collision trajswarm_path
  trajswarm_problem trajswarm_optim trajswarm_planning trajswarm_control)
target_compile_definitions(trajswarm_core INTERFACE TRAJSWARM_DEPLOY_DIR="${TRAJSWARM_DEPLOY_DIR}")
