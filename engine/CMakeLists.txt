# engine/: the pure library (no I/O, JSON, threads or clock). One target: pingpong_engine.
add_library(pingpong_engine
  physics/linear_flight.cpp
  physics/world_flight.cpp
  physics/landing.cpp
  physics/contact.cpp
  physics/simulator.cpp
  planner/strike.cpp
  planner/strike_planner.cpp
  planner/compensation.cpp
  planner/evaluation_bound.cpp
  robot/robot.cpp
  robot/motion.cpp
  robot/wrist_motion.cpp
  robot/actuator.cpp
  match/opponent.cpp
  match/referee.cpp
  match/robot_turn.cpp
  match/drill.cpp
  match/match.cpp
  match/serve_book.cpp
  match/serve_shelf.cpp
  world/world.cpp
  world/camera.cpp
  perception/ball_filter.cpp
  perception/sigma_points.cpp
)
add_library(pingpong::engine ALIAS pingpong_engine)
target_link_libraries(pingpong_engine PUBLIC pingpong_options Eigen3::Eigen)
