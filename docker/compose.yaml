# sim, learner, evolver and recorder as separate containers talking over DDS on one bridge network.
#   docker compose -f docker/compose.yaml up
x-erlap: &erlap
  build: {context: .., dockerfile: docker/Dockerfile}
  image: erlap
  environment:
    ROS_DOMAIN_ID: "42"
    ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET   # containers are separate hosts on the bridge
  networks: [ros]

services:
  sim:
    <<: *erlap
    command: [scripts/run_node, erlap_sim, sim_node, --ros-args, --params-file, ros2_ws/src/erlap_sim/config/sim.yaml]
  learner:
    <<: *erlap
    command: [scripts/run_node, erlap_learner, learner_node, --ros-args, --params-file, ros2_ws/src/erlap_learner/config/learner.yaml]
    volumes: [../runs:/erlap/runs]
    depends_on: [sim]
  evolver:
    <<: *erlap
    command: [scripts/run_node, erlap_evolver, evolver_node, --ros-args, --params-file, ros2_ws/src/erlap_evolver/config/evolver.yaml]
    volumes: [../runs:/erlap/runs]
    depends_on: [sim, learner]
  recorder:
    <<: *erlap
    command: [scripts/run_node, erlap_learner, recorder, --ros-args, -p, bag_path:=runs/compose-bag]
    volumes: [../runs:/erlap/runs]

networks:
  ros: {}
