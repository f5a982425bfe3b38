# Shared shell helpers of the scripts in scripts/. Source, do not run.
# Sets ERLAP_ROOT, and erlap_env() puts the built workspace on the environment.

ERLAP_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
ERLAP_VENV_LINK=$ERLAP_ROOT/.venv          # symlink to the cached virtualenv, made by scripts/setup
ERLAP_WS=$ERLAP_ROOT/ros2_ws

erlap_has_distro() { [ -f /opt/ros/jazzy/setup.bash ]; }

# Source a setup file written for bash without tripping `set -u`.
erlap_source() { set +u; . "$1"; set -u; }

# Activate the venv, the ROS 2 underlay (distro or wheels) and the workspace overlay.
erlap_env() {
    if [ ! -e "$ERLAP_VENV_LINK/bin/activate" ]; then
        echo "erlap: no virtualenv at $ERLAP_VENV_LINK; run scripts/setup first" >&2
        return 1
    fi
    if erlap_has_distro; then erlap_source /opt/ros/jazzy/setup.bash; fi
    erlap_source "$ERLAP_VENV_LINK/bin/activate"
    if ! erlap_has_distro; then
        # The PyPI wheels install the ROS prefix (share/, lib/) into the venv itself.
        local prefix
        prefix=$(readlink -f "$ERLAP_VENV_LINK")
        export AMENT_PREFIX_PATH=$prefix${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}
        export CMAKE_PREFIX_PATH=$prefix${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}
    fi
    if [ -f "$ERLAP_WS/install/setup.bash" ]; then erlap_source "$ERLAP_WS/install/setup.bash"; fi
    # Discovery stays on this machine unless the user says otherwise.
    export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
    export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
    export MUJOCO_GL=${MUJOCO_GL:-osmesa}
}
