# ERLAP on a real ROS 2 Jazzy (Ubuntu 24.04). Build from the repository root:
#   docker build -f docker/Dockerfile -t erlap .
# Not built in this project's CI (no Docker engine there); scripts/setup takes the /opt/ros/jazzy path here.
FROM ros:jazzy

RUN apt-get update && apt-get install -y --no-install-recommends \
        python3-venv python3-pip python3-colcon-common-extensions libosmesa6 \
    && rm -rf /var/lib/apt/lists/*

ENV ERLAP_CACHE_DIR=/opt/erlap-cache \
    MUJOCO_GL=osmesa
WORKDIR /erlap
COPY requirements requirements
COPY scripts scripts
COPY ros2_ws/src ros2_ws/src
RUN scripts/setup
COPY docker/entrypoint.sh docker/entrypoint.sh

# Any node: docker run --rm erlap scripts/run_node erlap_sim sim_node --ros-args -p task:=stack
ENTRYPOINT ["/erlap/docker/entrypoint.sh"]
CMD ["scripts/run_node", "erlap_sim", "sim_node"]
